<tvsim title="Seed 001, section 6: two-link experiment with the Taylor-series adaptive law">
  <description>
    The seed's experiment on the analytic arm (eqs. 29-36): link 2 spun by a constant 4 N m
    (towards ~20 rad/s, so link 1's inertia I(t) varies at ~6 Hz and its disturbance d(t)
    reaches ~120 N m), link 1 tracking 0.5 sin(pi t) rad with taylor_adaptive on the
    single-link model I(t) q1dd + Idot q1d = u1 + d', every 2 ms with zero-order hold, the
    plant integrated at 0.1 ms. Positions are read through a resolver of 156,400 counts per
    revolution. The seed reports a peak link-1 tracking error below 0.04 rad.
  </description>
  <param name="plant" value="analytic" doc="analytic (eqs. 29-36, RK4) | bullet (the same arm as a Bullet multibody, RK4)"/>
  <param name="counts" value="156400" doc="resolver counts per revolution (0 = exact)"/>
  <param name="Kv" value="100" unit="N m s/rad"/>
  <param name="Lambda" value="20" unit="1/s"/>

  <physics dt="0.0001" duration="30" plant="${plant}" integrator="rk4"/>
  <!-- Joint 1: fv = 0.01 N m s, fc = 3 N m (the values of the seed's single link; the seed
       does not print the arm's), compensated by the controller with the same numbers.
       Joint 2: fv = 0.2 N m s so that 4 N m gives ~20 rad/s as in the seed. -->
  <analytic model="two_link" name="arm" p1="3.4" p2="0.4" p3="0.3" fv="0.01 0.2" fc="3 0"
            u2="4" resolver_counts="${counts}"/>
  <!-- The Bullet twin (plant=bullet), with the numbers of tests/analytic/two_link_bullet_test.cc:
       link 1: 2 kg, COM 0.5 m, Izz 1.5 kg m^2, length 1 m; link 2: 1 kg, COM 0.3 m,
       Izz 0.31 kg m^2, so p2 = 0.31 + 0.09 = 0.4, p3 = 1 x 1 x 0.3 = 0.3,
       p1 = 1.5 + 0.5 + 1 + 0.4 = 3.4 kg m^2. The same friction as the analytic arm, u2 as a
       constant joint torque load, the resolver as a joint encoder on both joints (the
       controller reads quantised q), and <joint_dynamics/> logs arm_bt.link1.I and
       arm_bt.link1.d measured from Bullet's dynamics (eqs. 34-35). -->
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


  <!-- Gains as in scenes/single_link_taylor.xml (same reasoning; I(t) is now 2.775..3.0
       and d up to ~125 N m at ~3 and ~6 Hz), with the d boxes widened to +-300 N m and
       +-5000 N m/s for the faster disturbance. Measured at 2 ms: they stay smooth, whereas
       gamma_d = 1e5 / 1e7 (fine at 1 ms) roughly triples the peak torque. -->
  <controller name="ctl" type="taylor_adaptive" period="0.002" joints="1"
              model="single_link" fv="0.01" fc="3" Kv="${Kv}" Lambda="${Lambda}"
              p="2" r="2" T="0.002" gamma="100 1e4" gamma_d="3e4 3e6"
              khat0_rho="3" khat0_sigma="2" khat1_sigma="30" lhat0_sigma="300" lhat1_sigma="5000"
              K1="0.002" K2="1.9" K3="0.085" robustness="eq28"
              amplitude="0.5" frequency="0.5" transient="3"/>

  <log decimation="20" channels="arm* ctl.*"/>

  <!-- The seed's figures 7-9. -->
  <plot name="fig7_tracking_error" title="Tracking error of link 1" channels="ctl.e1" ylabel="rad"/>
  <plot name="fig7_rates" title="Joint rates" channels="arm*.qd*" ylabel="rad/s"/>
  <plot name="fig7_torques" title="Joint torques" channels="arm*.tau*" ylabel="N m"/>
  <plot name="fig8_inertia" title="I(t) of link 1 (eq. 34) and its estimate" channels="arm*.link1.I ctl.Ihat" ylabel="kg m^2"/>
  <plot name="fig8_disturbance" title="d(t) of link 1 (eq. 35) and its estimate" channels="arm*.link1.d ctl.dhat" ylabel="N m"/>
  <plot name="fig9_estimates" title="Estimated coefficients" channels="ctl.khat* ctl.lhat*"/>
</tvsim>
