<tvsim title="Seed 001, section 6: two-link experiment, link 1's friction estimated (eq. 27)">
  <description>
    The seed's two-link experiment (twolink_experiment.xml: link 2 spun by 4 N m, link 1
    tracking 0.5 sin(pi t) rad every 2 ms with taylor_adaptive on the single-link model,
    resolver of 156,400 counts per revolution) with link 1's friction not compensated from
    known coefficients but estimated with the inertia, as the seed's eq. (27) does: the
    regressor option friction="adapted" adds fv and fc (the viscous and Coulomb
    coefficients, constant: only their khat0 entries adapt) to the estimated parameters,
    starting from 0 against the plant's fv = 0.01 N m s, fc = 3 N m.
      tvsim run scenes/twolink_experiment_friction.xml
      tvsim compare --table friction     (known, adapted and ignored friction, both plants)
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


  <!-- Gains, boxes and robustness as in twolink_experiment.xml, and for the friction
       entries of phi = (I, fv, fc): initial estimates 0 (khat0 = 3 0 0), boxes fv in 0 +- 1,
       fc in 0 +- 10 N m, gains 10 (fv, regressor qd1 ~ 1.6 rad/s) and 1000 (fc, regressor
       sgn(qr_dot1) = +-1). The rate entries of the friction coefficients are held at 0
       (khat1_gamma's 0s: they are constant parameters). -->
  <controller name="ctl" type="taylor_adaptive" period="0.002" joints="1"
              model="single_link" friction="adapted" Kv="${Kv}" Lambda="${Lambda}"
              p="2" r="2" T="0.002" gamma_d="3e4 3e6"
              khat0="3 0 0" khat0_gamma="100 10 1000" khat1_gamma="1e4 0 0"
              khat0_rho="3 0 0" khat0_sigma="2 1 10" khat1_sigma="30" lhat0_sigma="300" lhat1_sigma="5000"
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
  <plot name="friction_estimates" title="Estimated friction of link 1 (true fv = 0.01 N m s, fc = 3 N m)" channels="ctl.fvhat ctl.fchat"/>
</tvsim>
