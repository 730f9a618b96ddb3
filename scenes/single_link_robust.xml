<tvsim title="Seed 001, section 5: single link with time-varying inertia, robust switching law">
  <description>
    The seed's single link, eq. (21): I(t) qdd + Idot qd + fc sgn(qd) + fv qd = tau + d(t),
    I(t) = 3 + 1.5 sin(4 pi t) kg m^2, d(t) = 120 sin(3 pi t) N m, fv = 0.01 N m s, fc = 3 N m,
    tracking q_d = 0.5 sin(pi t) rad with the robust law of eqs. (22)-(23):
    tau = Ihat qr_ddot + fv qd + fc sgn(qd) - Kv ev - Us sgn(ev), Us > 1.5 |qr_ddot| + 18.8 |qd| + 120
    (set 5 % above each bound here: 1.575 |qr_ddot| + 19.79 |qd| + 126).
    The seed reports heavy chattering (control effort swinging over about +-200 N m).
    Compare with scenes/single_link_taylor.xml (same plant, same Kv and Lambda).
  </description>
  <param name="Kv" value="100" unit="N m s/rad" doc="velocity-error gain, shared with single_link_taylor.xml"/>
  <param name="Lambda" value="20" unit="1/s" doc="ev = e_dot + Lambda e"/>
  <param name="period" value="0.001" unit="s" doc="control period (zero-order hold)"/>
  <param name="plant" value="analytic" doc="analytic (eq. 21, RK4) | bullet (sliding mass on Bullet, RK4)"/>
  <!-- Both plants step at 0.1 ms (10 steps per control period). -->
  <physics dt="0.0001" duration="5" plant="${plant}" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="1.5" w_I="12.566370614359172"
            d0="120" w_d="9.42477796076938" fv="0.01" fc="3"/>
  <!-- The Bullet twin (plant=bullet): a link turning about z (gravity along the axis, so no
       gravity torque) with a 2 kg slider on a radial prismatic joint that is not actuated;
       <prescribed_motion> drives it along r(t) = sqrt((I(t) - I_rest) / m), so that the
       inertia about the axis is I_rest + m r^2 = 3 + 1.5 sin(4 pi t) kg m^2 for real
       (r from 0.5 to 1.32 m). I_rest = 0.999 (link) + 0.001 (slider about its COM) = 1.0.
       A point mass moving radially gives exactly d(I qd)/dt = tau: eq. (21). Joint 1 has
       the seed's friction, and d(t) is a joint torque load. -->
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

  <!-- Gains: the seed prints none. Lambda = 20 1/s puts the sliding-surface pole well above
       the 0.5 Hz trajectory; Kv = 100 N m s/rad gives an error time constant I/Kv = 30 ms,
       i.e. 30 control periods, far from the sampling limit. Ihat = 3 and the form of Us are
       the seed's eq. (23), which asks for Us strictly above the bounds |Itilde| <= 1.5 kg m^2,
       |Idot| <= 1.5 x 4 pi = 18.85 kg m^2/s and |d| <= 120 N m (the seed's 18.8 is just below
       18.85). Each coefficient is set 5 % above its bound: Us = 1.575 |qr_ddot| + 19.79 |qd|
       + 126, i.e. 6 N m above the disturbance bound (0.94 kg m^2/s above the Idot bound). -->
  <controller name="ctl" type="robust_switching" period="${period}"
              Ihat="3" fv="0.01" fc="3" Kv="${Kv}" Lambda="${Lambda}"
              Us_qrdd="1.575" Us_qd="19.79" Us_const="126"
              amplitude="0.5" frequency="0.5" transient="0.5"/>

  <log decimation="10" channels="link* ctl.*"/>

  <!-- The seed's figures 1-3. link*.q* is the link's angle and rate: units leaves out the
       slider's position and rate (link_bt.r.q [m], link_bt.r.qd [m/s]) of plant=bullet. -->
  <plot name="fig1_position_velocity" title="Angular position and velocity" channels="link*.q*" units="rad|rad/s"/>
  <plot name="fig1_tracking_error" title="Tracking error" channels="ctl.e1" ylabel="rad"/>
  <plot name="fig2_inertia" title="Time-varying moment of inertia" channels="link*.I" ylabel="kg m^2"/>
  <plot name="fig2_disturbance" title="Time-varying disturbance" channels="link*.d" ylabel="N m"/>
  <plot name="fig3_control_effort" title="Control effort (robust law)" channels="ctl.tau1" ylabel="N m"/>
</tvsim>
