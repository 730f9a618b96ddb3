<tvsim title="Seed 001, section 6: two-link experiment with the Taylor-series adaptive law">
  <param name="plant" value="analytic" doc="analytic (eqs. 29-36, RK4) | bullet (the same arm as a Bullet multibody, RK4)"/>
  <param name="counts" value="156400" doc="resolver counts per revolution (0 = exact)"/>
  <param name="Kv" value="100" unit="N m s/rad"/>
  <param name="Lambda" value="20" unit="1/s"/>
  <physics dt="0.0001" duration="30" plant="${plant}" integrator="rk4"/>
  <analytic model="two_link" name="arm" p1="3.4" p2="0.4" p3="0.3" fv="0.01 0.2" fc="3 0"
            u2="4" resolver_counts="${counts}"/>
  <multibody name="arm_bt" base="fixed">
    <link name="l1" parent="base">
      <joint name="joint1" type="revolute" axis="0 0 1" viscous="0.01" coulomb="3"/>
      <inertial mass="2" com="0.5 0 0" diag="1 1 1.5"/>
      <visual type="box" size="1 0.06 0.06" pos="0.5 0 0"/>
    </link>
    <link name="l2" parent="l1">
      <joint name="joint2" type="revolute" axis="0 0 1" pos="1 0 0" viscous="0.2"/>
      <inertial mass="1" com="0.3 0 0" diag="0.2 0.2 0.31"/>
      <visual type="box" size="0.6 0.05 0.05" pos="0.3 0 0.07" rgba="0.3 0.5 0.9 1"/>
    </link>
    <sensor name="resolver" type="encoder" counts="${counts}"/>
    <joint_dynamics/>
  </multibody>
  <load name="u2" type="joint_torque" body="arm_bt" link="l2">
    <constant value="4"/>
  </load>
  <controller name="ctl" type="taylor_adaptive" period="0.002" joints="1"
              model="single_link" fv="0.01" fc="3" Kv="${Kv}" Lambda="${Lambda}"
              p="2" r="2" T="0.002" gamma="100 1e4" gamma_d="3e4 3e6"
              khat0_rho="3" khat0_sigma="2" khat1_sigma="30" lhat0_sigma="300" lhat1_sigma="5000"
              K1="0.002" K2="1.9" K3="0.085"
              amplitude="0.5" frequency="0.5" transient="3"/>
  <log decimation="20" channels="arm* ctl.*"/>
  <plot name="fig7_tracking_error" title="Tracking error of link 1" channels="ctl.e1" ylabel="rad"/>
  <plot name="fig7_rates" title="Joint rates" channels="arm*.qd*" ylabel="rad/s"/>
  <plot name="fig7_torques" title="Joint torques" channels="arm*.tau*" ylabel="N m"/>
  <plot name="fig8_inertia" title="I(t) of link 1 (eq. 34) and its estimate" channels="arm*.link1.I ctl.Ihat" ylabel="kg m^2"/>
  <plot name="fig8_disturbance" title="d(t) of link 1 (eq. 35) and its estimate" channels="arm*.link1.d ctl.dhat" ylabel="N m"/>
  <plot name="fig9_estimates" title="Estimated coefficients" channels="ctl.khat* ctl.lhat*"/>
</tvsim>
