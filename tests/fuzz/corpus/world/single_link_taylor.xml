<tvsim title="Seed 001, section 5: single link with time-varying inertia, Taylor-series adaptive law">
  <param name="Kv" value="100" unit="N m s/rad" doc="velocity-error gain, shared with single_link_robust.xml"/>
  <param name="Lambda" value="20" unit="1/s" doc="ev = e_dot + Lambda e"/>
  <param name="period" value="0.001" unit="s" doc="control period (zero-order hold)"/>
  <param name="plant" value="analytic" doc="analytic (eq. 21, RK4) | bullet (sliding mass on Bullet, RK4)"/>
  <physics dt="0.0001" duration="5" plant="${plant}" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="1.5" w_I="12.566370614359172"
            d0="120" w_d="9.42477796076938" fv="0.01" fc="3"/>
  <multibody name="link_bt" base="fixed">
    <link name="arm" parent="base">
      <joint name="joint1" type="revolute" axis="0 0 1" viscous="0.01" coulomb="3"/>
      <inertial mass="1" com="0 0 0" diag="0.6 0.6 0.999"/>
      <visual type="box" size="1.5 0.05 0.05" pos="0.75 0 0"/>
    </link>
    <link name="slider" parent="arm">
      <joint name="r" type="prismatic" axis="1 0 0" actuated="false"/>
      <inertial mass="2" com="0 0 0" diag="0.001 0.001 0.001"/>
      <visual type="sphere" radius="0.06" rgba="0.9 0.5 0.2 1"/>
      <prescribed_motion name="slide" path="inertia" I0="3" I1="1.5" w_I="12.566370614359172" I_rest="1.0"/>
    </link>
    <joint_dynamics/>
  </multibody>
  <load name="d" type="joint_torque" body="link_bt" link="arm">
    <sine offset="0" amplitude="120" frequency="1.5" phase="0"/>
  </load>
  <controller name="ctl" type="taylor_adaptive" period="${period}"
              model="single_link" fv="0.01" fc="3" Kv="${Kv}" Lambda="${Lambda}"
              p="2" r="2" T="0.002" gamma="100 1e4" gamma_d="3e4 3e6"
              khat0_rho="3" khat0_sigma="2" khat1_sigma="30" lhat0_sigma="200" lhat1_sigma="2000"
              proj_q="4" proj_eps="0.1" K1="0.002" K2="1.9" K3="0.085"
              amplitude="0.5" frequency="0.5" transient="0.5"/>
  <log decimation="10" channels="link* ctl.*"/>
  <plot name="fig4_position_velocity" title="Angular position and velocity" channels="link*.q* link*.qd*"/>
  <plot name="fig4_tracking_error" title="Tracking error" channels="ctl.e1" ylabel="rad"/>
  <plot name="fig5_control_effort" title="Control effort (adaptive law)" channels="ctl.tau1" ylabel="N m"/>
  <plot name="inertia_estimate" title="I(t) and its estimate" channels="link*.I ctl.Ihat" ylabel="kg m^2"/>
  <plot name="disturbance_estimate" title="d(t) and its estimate" channels="link*.d ctl.dhat" ylabel="N m"/>
  <plot name="robustness_term" title="Robustness gain U" channels="ctl.U" ylabel="N m"/>
</tvsim>
