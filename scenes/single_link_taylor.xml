<tvsim title="Seed 001, section 5: single link with time-varying inertia, Taylor-series adaptive law">
  <description>
    The seed's single link, eq. (21) (see single_link_robust.xml), tracking q_d = 0.5 sin(pi t)
    rad with the Taylor-series adaptive law of eqs. (25)-(28): p = r = 2 (I(t) and d(t) each
    estimated as a line on every T = 2 ms interval), estimates re-based at each interval so
    the estimated I(t), d(t) stay continuous, smooth projection onto boxes, and the seed's
    robustness term U = 0.002 |qr_ddot| + 0.95 |qd + qr_dot| + 0.085 (eq. 28).
    The seed reports a smooth control effort (no chattering) with this much smaller U.
  </description>
  <param name="Kv" value="100" unit="N m s/rad" doc="velocity-error gain, shared with single_link_robust.xml"/>
  <param name="Lambda" value="20" unit="1/s" doc="ev = e_dot + Lambda e"/>
  <param name="period" value="0.001" unit="s" doc="control period (zero-order hold)"/>
  <param name="plant" value="analytic" doc="analytic (eq. 21, RK4) | bullet (sliding mass on Bullet, RK4)"/>
  <param name="fc" value="3" unit="N m" doc="Coulomb friction of joint 1, both plants (the analytic one as fc sgn(qd); the Bullet joint sticks while the other torques stay within fc)"/>

  <!-- Both plants step at 0.1 ms (10 steps per control period). -->
  <physics dt="0.0001" duration="5" plant="${plant}" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="1.5" w_I="12.566370614359172"
            d0="120" w_d="9.42477796076938" fv="0.01" fc="${fc}"/>
  <!-- The Bullet twin (plant=bullet): a link turning about z (gravity along the axis, so no
       gravity torque) with a 2 kg slider on a radial prismatic joint that is not actuated;
       <prescribed_motion> drives it along r(t) = sqrt((I(t) - I_rest) / m), so that the
       inertia about the axis is I_rest + m r^2 = 3 + 1.5 sin(4 pi t) kg m^2 for real
       (r from 0.5 to 1.32 m). I_rest = 0.999 (link) + 0.001 (slider about its COM) = 1.0.
       A point mass moving radially gives exactly d(I qd)/dt = tau: eq. (21). Joint 1 has
       the seed's friction, and d(t) is a joint torque load. -->
  <multibody name="link_bt" base="fixed">
    <link name="arm" parent="base">
      <joint name="joint1" type="revolute" axis="0 0 1" viscous="0.01" coulomb="${fc}"/>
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

  <!-- Gains (the seed prints none):
       Kv, Lambda: as in the robust scene, so that only the law differs.
       gamma = 100 (khat0 = I), 1e4 (khat1 = Idot): I's regressor qr_ddot is at most ~5 rad/s^2,
         so these move Ihat by a few kg m^2 per second at errors of 0.01 rad/s.
       gamma_d = 3e4 (lhat0 = d), 3e6 (lhat1 = d rate): d changes by up to 1131 N m/s; with
         Kv = 100 and I = 3 the loop lhat0 -> ev is a second-order system with natural
         frequency sqrt(3e4 / 3) = 100 rad/s and damping Kv / (2 sqrt(3e4 * 3)) = 0.17, fast
         enough for the 1.5 Hz disturbance and stable under 1-2 ms sampling (1e5 / 1e7 were
         measured to lose smoothness at 2 ms). lhat1 enters only through (t - t0) <= T and
         the re-basing lhat0' = lhat0 + lhat1 T, hence its 100x larger gain.
       Boxes (rho +- sigma): I in 3 +- 2 (true 1.5..4.5), Idot within +-30 (true +-18.9),
         d within +-200 (true +-120), d rate within +-2000 (true +-1131); q = 4, eps = 0.1.
       K1, K2, K3: the seed's eq. (28), K2 = 2 x 0.95 since U = K1 |Y1| + K2/2 |Y2| + K3. -->
  <controller name="ctl" type="taylor_adaptive" period="${period}"
              model="single_link" fv="0.01" fc="3" Kv="${Kv}" Lambda="${Lambda}"
              p="2" r="2" T="0.002" gamma="100 1e4" gamma_d="3e4 3e6"
              khat0_rho="3" khat0_sigma="2" khat1_sigma="30" lhat0_sigma="200" lhat1_sigma="2000"
              proj_q="4" proj_eps="0.1" K1="0.002" K2="1.9" K3="0.085" robustness="eq28"
              amplitude="0.5" frequency="0.5" transient="0.5"/>

  <log decimation="10" channels="link* ctl.*"/>

  <!-- The seed's figures 4-5, and the estimates beside the truth. link*.q* is the link's
       angle and rate: units leaves out the slider's position and rate (link_bt.r.q [m],
       link_bt.r.qd [m/s]) of plant=bullet. -->
  <plot name="fig4_position_velocity" title="Angular position and velocity" channels="link*.q*" units="rad|rad/s"/>
  <plot name="fig4_tracking_error" title="Tracking error" channels="ctl.e1" ylabel="rad"/>
  <plot name="fig5_control_effort" title="Control effort (adaptive law)" channels="ctl.tau1" ylabel="N m"/>
  <plot name="inertia_estimate" title="I(t) and its estimate" channels="link*.I ctl.Ihat" ylabel="kg m^2"/>
  <plot name="disturbance_estimate" title="d(t) and its estimate" channels="link*.d ctl.dhat" ylabel="N m"/>
  <plot name="robustness_term" title="Robustness gain U" channels="ctl.U" ylabel="N m"/>
</tvsim>
