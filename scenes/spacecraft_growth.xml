<tvsim title="A spacecraft whose inertia grows as seed 000 assumes: H(t) = H (1 - m exp(-eta t)), m from 0 to 0.6">
  <description>
    Seed 000's plant made genuine for any depth m of the inertia variation, for the controlled
    comparisons of scenes/studies/seed000_growth.xml. A 100 kg hub carries a central tank with
    60 kg of hydrazine and six outer tanks in three pairs; first-order pumps move
    target = 16.667 m kg into each outer tank (mdot = eta (target - m_B), eta = 0.2 1/s), so every
    outer tank holds target (1 - exp(-eta t)). All seven tanks are spheres of one radius
    (0.25 m) filled at constant volume, so the fuel's own sphere inertia, 2/5 R^2 x 60 kg =
    1.5 kg m^2, does not change as it moves; the pairs are symmetric, so the centre of mass stays
    at the hub's centre; the composite inertia about it is therefore exactly affine in
    exp(-eta t). The pairs lie along the principal axes of the final inertia H (a frame rotated
    by rpy = (0.3, -0.2, 0.5) from the body axes, so that H is a full tensor and all six
    regressor columns matter), at distances d_k from the centre chosen so that every principal
    moment grows by the same fraction: with H's principal moments (50, 42, 36) kg m^2 and
    2 target sum_{j != k} d_j^2 = m H_k at target = 16.667 m, d = (0.6481, 0.8124, 0.9165) m.
    The hub's own inertia is (1 - m) H less the fuel's sphere inertia (its entries per level are
    in the study file), so that H(0) = (1 - m) H and H(inf) = H for every m:
    H = [[47.914, 3.181, 1.507], [3.181, 43.030, 2.715], [1.507, 2.715, 37.056]] kg m^2.
    The pump "pump_p0" fits H(t) = H_inf (1 - m exp(-eta t)) to the composite inertia that
    the plant computes from its links and publishes the fit (pump_p0.fit.trace.m, ...).
    The attitude is driven by a pure body torque (no limit: a study compares the laws at a
    matched budget), disturbed by a sine per body axis; the controller tracks a trajectory of
    six frequencies that keeps the regressor excited.
      tvsim run scenes/spacecraft_growth.xml --set m=0.3 --set target=5 \
        --set hub_inertia="32.0400203 2.22651254 1.0547368 28.6208606 1.90042622 24.4391191"
  </description>

  <param name="controller" value="sac" doc="sac | adaptive_slotine_li | pd_attitude | computed_torque_attitude"/>
  <param name="m" value="0.3" doc="the depth of the inertia variation the level was built for (H(0) = (1 - m) H); a label: target and hub_inertia make it"/>
  <param name="target" value="5" unit="kg" doc="fuel pumped into each outer tank: 16.667 m"/>
  <param name="hub_inertia" value="32.0400203 2.22651254 1.0547368 28.6208606 1.90042622 24.4391191" unit="kg m^2"
         doc="the hub's inertia about its centre (xx xy xz yy yz zz): R diag((1 - m) (50, 42, 36) - 1.5) R^T"/>
  <param name="eta" value="0.2" unit="1/s" doc="pump rate constant (seed 000: eta = 0.2)"/>
  <param name="pump_start" value="0" unit="s" doc="when the pumps start (m = 0: after the run, so that nothing moves)"/>
  <param name="P" value="75" unit="N m s" doc="constant part of kD (the whole gain of the baselines)"/>
  <param name="Gamma" value="500" doc="adaptation gain"/>
  <param name="rpy0" value="0.2 -0.1 0.15" unit="rad" doc="initial attitude (roll pitch yaw)"/>
  <param name="w0" value="0 0 0" unit="rad/s" doc="initial angular velocity (world axes)"/>
  <param name="dist_ax" value="0" unit="N m"/> <param name="dist_ay" value="0" unit="N m"/> <param name="dist_az" value="0" unit="N m"/>
  <param name="dist_fx" value="0.1" unit="Hz"/> <param name="dist_fy" value="0.1" unit="Hz"/> <param name="dist_fz" value="0.1" unit="Hz"/>
  <param name="dist_px" value="0" unit="rad"/> <param name="dist_py" value="0" unit="rad"/> <param name="dist_pz" value="0" unit="rad"/>
  <param name="duration" value="60" unit="s"/>
  <param name="transient" value="10" unit="s" doc="metrics are taken after it"/>

  <physics dt="0.01" duration="${duration}" gravity="0 0 0" integrator="rk4" seed="3"/>

  <multibody name="sc" base="floating">
    <base pos="0 0 0" rpy="${rpy0}" angular_velocity="${w0}">
      <inertial mass="100" com="0 0 0" inertia="${hub_inertia}"/>
      <visual type="mesh" file="../assets/meshes/spacecraft_bus.obj"/>
    </base>
    <tank name="c"  radius="0.25" density="1021" fill_mass="60" model="constant_volume_sphere"/>
    <tank name="p0" radius="0.25" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0.557401598 0.304509881 0.128752442"/>
    <tank name="m0" radius="0.25" density="1021" fill_mass="0" model="constant_volume_sphere" pos="-0.557401598 -0.304509881 -0.128752442"/>
    <tank name="p1" radius="0.25" density="1021" fill_mass="0" model="constant_volume_sphere" pos="-0.413949236 0.658241426 0.235296100"/>
    <tank name="m1" radius="0.25" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0.413949236 -0.658241426 -0.235296100"/>
    <tank name="p2" radius="0.25" density="1021" fill_mass="0" model="constant_volume_sphere" pos="-0.022804527 -0.321088668 0.858127042"/>
    <tank name="m2" radius="0.25" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0.022804527 0.321088668 -0.858127042"/>
    <pump name="pump_p0" from="c" to="p0" law="first_order" eta="${eta}" target="${target}" start="${pump_start}" fit="true"/>
    <pump name="pump_m0" from="c" to="m0" law="first_order" eta="${eta}" target="${target}" start="${pump_start}"/>
    <pump name="pump_p1" from="c" to="p1" law="first_order" eta="${eta}" target="${target}" start="${pump_start}"/>
    <pump name="pump_m1" from="c" to="m1" law="first_order" eta="${eta}" target="${target}" start="${pump_start}"/>
    <pump name="pump_p2" from="c" to="p2" law="first_order" eta="${eta}" target="${target}" start="${pump_start}"/>
    <pump name="pump_m2" from="c" to="m2" law="first_order" eta="${eta}" target="${target}" start="${pump_start}"/>
    <torque_actuator name="ideal"/>
  </multibody>
  <load name="dx" type="torque" body="sc" frame="body"><sine amplitude="${dist_ax} 0 0" frequency="${dist_fx}" phase="${dist_px}"/></load>
  <load name="dy" type="torque" body="sc" frame="body"><sine amplitude="0 ${dist_ay} 0" frequency="${dist_fy}" phase="${dist_py}"/></load>
  <load name="dz" type="torque" body="sc" frame="body"><sine amplitude="0 0 ${dist_az}" frequency="${dist_fz}" phase="${dist_pz}"/></load>

  <!-- Gains of scenes/paper_sac_study.xml scaled by the inertia (trace of H 128 against 52
       kg m^2, x 2.5): Lambda = 1, P = 75 N m s, Gamma = 500, ahat(0) = H / 2. Control every
       10 ms. The trajectory: two sines per axis, six frequencies from 0.13 to 0.57 rad/s
       (as spacecraft_slosh_tracking.xml, larger). -->
  <controller name="ctl" type="${controller}" body="sc" period="0.01"
              Lambda="1" P="${P}" Gamma="${Gamma}" ahat0="23.957157 1.590366 0.753383 21.5149 1.357447 18.527942"
              law="sat" phi="0.01" representation="gibbs" transient="${transient}"
              xd_offset="0 0 0" xd_amp="0.12 0.1 0.09 0.08 0.07 0.08" xd_omega="0.13 0.19 0.23 0.41 0.53 0.57"
              xd_phase="0 0 0 0 0 0"/>

  <log decimation="10" channels="sc.* ctl.*"/>
  <camera name="inside" mode="follow" body="sc" track="com" eye="2.2 -2.4 1.5" width="640" height="480" period="1">
    <overlay name="hide" value="sc"/>
    <overlay name="fuel" value="true"/>
  </camera>
  <plot name="inertia" title="Composite inertia about the COM (body axes)" channels="sc.I.xx sc.I.yy sc.I.zz sc.I.xy sc.I.xz sc.I.yz"/>
  <plot name="tanks" title="Fuel in the tanks" channels="sc.c.mass sc.p0.mass sc.p1.mass sc.p2.mass"/>
  <plot name="tracking" title="Attitude error" channels="ctl.err.*"/>
  <plot name="torque" title="Control torque (body axes)" channels="ctl.tau.*"/>
</tvsim>
