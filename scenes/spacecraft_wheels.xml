<tvsim title="Small spacecraft: reaction wheels, momentum dumping with thrusters, an IMU">
  <description>
    A 150 kg hub (I about diag(30, 35, 25) kg m^2 with small products) with 20 kg of
    hydrazine in a spherical tank (its first slosh mode a damped spherical pendulum) points
    with four reaction wheels in a pyramid (elevation 35.26 degrees, so each body axis has
    the same capacity: 0.05 kg m^2 rotors, 0.2 N m, 600 rad/s, viscous and Coulomb
    friction). The wheels start with 8.5 N m s of stored momentum (the hub at rest); twelve
    1 N jets in six couples (0.5 m arms) dump it: while the wheels hold more than 1 N m s
    the jets fire -0.02 h_w by pulse-width modulation in 0.1 s windows (minimum impulse bit
    2 mN s, shorter pulses carried to the next window), the wheels absorb the jets' torque,
    and the dumping stops at 0.2 N m s (after about 200 s). The jets burn 12 g of the tank's
    hydrazine (Isp 220 s), so the inertia drains a little. Meanwhile the
    attitude controller slews by 0.2 rad and holds, reading the body rate from the IMU's
    gyro (angle random walk 2e-5 rad/s^(1/2), bias instability 1e-5 rad/s, rate random
    walk 1e-7 rad/s^(3/2), 100 Hz); its torque command goes to the jets (which take none of
    it: they only dump) and then to the wheels (pseudo-inverse allocation with gyroscopic
    compensation). The total angular momentum changes only by the jets' torque.
      tvsim run scenes/spacecraft_wheels.xml
      tvsim run scenes/spacecraft_wheels.xml --set dump_gain=0 --set rate_sensor=truth
  </description>

  <param name="controller" value="pd_attitude" doc="pd_attitude | sac | adaptive_slotine_li | computed_torque_attitude"/>
  <param name="rate_sensor" value="imu" doc="imu | truth: the body rate the controller reads"/>
  <param name="dump_gain" value="0.02" unit="1/s" doc="momentum dumping gain of the jets (0: no dumping)"/>
  <param name="speed0" value="100" unit="rad/s" doc="initial speed of wheels 1 and 2 relative to the hub"/>
  <param name="speed0_w3" value="-50" unit="rad/s" doc="initial speed of wheel 3 (wheel 4 starts at rest)"/>

  <physics dt="0.01" duration="300" gravity="0 0 0" integrator="rk4" seed="4"/>

  <multibody name="sc" base="floating">
    <base pos="0 0 0" angular_velocity="0 0 0">
      <inertial mass="150" com="0 0 0" inertia="30 0.4 -0.3 35 0.5 25"/>
      <visual type="mesh" file="../assets/meshes/spacecraft_bus.obj" rgba="0.85 0.72 0.35 0.4"/>
    </base>
    <!-- Hydrazine 1021 kg/m^3: the sphere R = 0.2 m holds 34.2 kg. -->
    <tank name="t1" shape="sphere" radius="0.2" density="1021" fill_mass="20" pos="0 0.45 0"
          model="constant_density_sphere" settle_axis="-1 0 0">
      <slosh name="p" type="pendulum" mass_fraction="0.3" length="0.1" damping="0.004" angle0="0.05 0 0"/>
    </tank>
    <!-- Axes g_i = (cos e cos a_i, cos e sin a_i, sin e), e = 35.26 deg, a_i = 45, 135, 225, 315 deg. -->
    <reaction_wheels name="rwa" gyro_compensation="true">
      <wheel name="w1" axis="0.57735 0.57735 0.57735" pos="0.25 0.25 -0.3" mass="2.5" spin_inertia="0.05"
             max_torque="0.2" max_speed="600" viscous="2e-5" coulomb="2e-4" speed0="${speed0}"/>
      <wheel name="w2" axis="-0.57735 0.57735 0.57735" pos="-0.25 0.25 -0.3" mass="2.5" spin_inertia="0.05"
             max_torque="0.2" max_speed="600" viscous="2e-5" coulomb="2e-4" speed0="${speed0}"/>
      <wheel name="w3" axis="-0.57735 -0.57735 0.57735" pos="-0.25 -0.25 -0.3" mass="2.5" spin_inertia="0.05"
             max_torque="0.2" max_speed="600" viscous="2e-5" coulomb="2e-4" speed0="${speed0_w3}"/>
      <wheel name="w4" axis="0.57735 -0.57735 0.57735" pos="0.25 -0.25 -0.3" mass="2.5" spin_inertia="0.05"
             max_torque="0.2" max_speed="600" viscous="2e-5" coulomb="2e-4" speed0="0"/>
    </reaction_wheels>
    <!-- Six couples of 1 N jets, 0.5 m from the centre: about +-x, +-y, +-z (1 N m each). -->
    <rcs name="rcs" tanks="t1" isp="220" period="0.1" min_impulse="0.002" remainder="true" command="false"
         dump_gain="${dump_gain}" dump_start="1" dump_stop="0.2">
      <jet name="xp1" pos="0 0 0.5"  direction="0 -1 0" thrust="1"/>
      <jet name="xp2" pos="0 0 -0.5" direction="0 1 0"  thrust="1"/>
      <jet name="xm1" pos="0 0 0.5"  direction="0 1 0"  thrust="1"/>
      <jet name="xm2" pos="0 0 -0.5" direction="0 -1 0" thrust="1"/>
      <jet name="yp1" pos="0 0 0.5"  direction="1 0 0"  thrust="1"/>
      <jet name="yp2" pos="0 0 -0.5" direction="-1 0 0" thrust="1"/>
      <jet name="ym1" pos="0 0 0.5"  direction="-1 0 0" thrust="1"/>
      <jet name="ym2" pos="0 0 -0.5" direction="1 0 0"  thrust="1"/>
      <jet name="zp1" pos="0.5 0 0"  direction="0 1 0"  thrust="1"/>
      <jet name="zp2" pos="-0.5 0 0" direction="0 -1 0" thrust="1"/>
      <jet name="zm1" pos="0.5 0 0"  direction="0 -1 0" thrust="1"/>
      <jet name="zm2" pos="-0.5 0 0" direction="0 1 0"  thrust="1"/>
    </rcs>
    <imu name="imu" gyro_rate="100" accel_rate="50" gyro_arw="2e-5" gyro_bias_instability="1e-5" gyro_bias_time="100"
         gyro_rrw="1e-7" accel_noise="1e-4" accel_bias="1e-4 -2e-4 5e-5"/>
  </multibody>

  <!-- Slew to the Gibbs vector (0.1, -0.05, 0.05) (0.24 rad) and hold. Lambda = 0.05 1/s and
       P = 60 N m s keep the command within the wheels' authority (about 0.15 N m). -->
  <controller name="ctl" type="${controller}" body="sc" period="0.1" rate_sensor="${rate_sensor}"
              Lambda="0.05" P="60" Gamma="400" ahat0="18 0.3 -0.15 17.5 0.25 15.5"
              law="sat" phi="0.01" representation="gibbs" transient="220"
              xd_offset="0.1 -0.05 0.05" xd_amp="0 0 0" xd_omega="0 0 0"/>

  <log decimation="10" channels="sc.* ctl.*"/>
  <camera name="main" mode="follow" body="sc" track="com" fit="0.8" eye="3 -3 2" width="480" height="360" period="5"/>
  <plot name="error_angle" title="Attitude error angle (log scale)" channels="ctl.err" yscale="log" labels="error angle |θ|"/>
  <plot name="wheel_speeds" title="Wheel speeds relative to the hub" channels="sc.rwa.w*.speed"/>
  <plot name="wheel_momentum" title="Wheels' angular momentum (body axes)" channels="sc.rwa.h.*"/>
  <plot name="momentum" title="Total angular momentum about the COM (world): only the jets change it" channels="sc.L.*"/>
  <plot name="dumping" title="Jets' mean torque per window" channels="sc.rcs.tau.*"/>
  <plot name="gyro" title="IMU gyro (body axes)" channels="sc.imu.gyro.*"/>
</tvsim>
