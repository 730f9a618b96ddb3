<tvsim title="Small spacecraft: slew and burn with sloshing hydrazine">
  <description>
    A 150 kg hub (I about diag(30, 35, 25) kg m^2 with small products) carries 30 kg of
    hydrazine in two tanks: a spherical tank whose first slosh mode is a spherical pendulum,
    and a cylindrical tank along the thrust axis whose first mode is a spring-mass-damper
    with parameters derived from the fill and the current acceleration (Abramson, NASA
    SP-106; see scenes/README.md, "Spacecraft elements"). The craft slews to a new attitude
    (0..60 s), then fires its 22 N, Isp 220 s main engine for 40 s (60..100 s) while the
    attitude controller holds the attitude through three thruster couples (5 N m per axis,
    minimum impulse bit 2e-4 N m s: commands below 0.02 N m are not delivered) that also
    burn fuel. The slosh masses and the fuel's inertia drain with the burn; the spring
    stiffness follows the drained mass and the acceleration (k = m1 w1^2) so the slosh
    frequency stays physical. During the slew, first-order pumps move 4 kg of the two
    tanks' fuel into a small central tank on the thrust axis (time constant 1 / (2 eta)),
    so the inertia shrinks while the craft turns: a genuine H(t) with Hdot w.
    The controller is seed 000's switching adaptive control (sac); the baselines:
      tvsim run scenes/spacecraft_slosh.xml --set controller=pd_attitude
      tvsim run scenes/spacecraft_slosh.xml --set fill=10 --set eta=0.05 --set attitude_sensor=star --set rate_sensor=gyro
    fill (kg per tank) sets the slosh masses: the pendulum carries 0.3 fill, the spring
    mode's mass is derived from the fill. attitude_sensor=star, rate_sensor=gyro make the
    controller read the noisy star tracker and gyro (so the scene's seed matters; scenes/sweeps/slosh_mass_eta.xml).
  </description>

  <param name="controller" value="sac" doc="sac | adaptive_slotine_li | pd_attitude | computed_torque_attitude"/>
  <param name="burn_start" value="60" unit="s"/>
  <param name="burn_end" value="100" unit="s"/>
  <param name="fill" value="15" unit="kg" doc="hydrazine per tank at t = 0 (at most 32.5); the slosh masses follow"/>
  <param name="eta" value="0.2" unit="1/s" doc="rate constant of the pumps into the central tank"/>
  <param name="attitude_sensor" value="truth" doc="truth | star: the attitude the controller reads"/>
  <param name="rate_sensor" value="truth" doc="truth | gyro: the body rate the controller reads"/>

  <physics dt="0.01" duration="150" gravity="0 0 0" integrator="rk4" seed="1"/>

  <multibody name="sc" base="floating">
    <base pos="0 0 0" angular_velocity="0 0 0">
      <inertial mass="150" com="0 0 0" inertia="30 0.4 -0.3 35 0.5 25"/>
      <!-- translucent bus, so that the tanks inside it show in the frames (the tanks, their
           fuel and slosh masses, and the thrusters' plumes are drawn from the elements) -->
      <visual type="mesh" file="../assets/meshes/spacecraft_bus.obj" rgba="0.85 0.72 0.35 0.4"/>
    </base>
    <!-- Hydrazine 1021 kg/m^3. Sphere R = 0.2 m holds 34.2 kg; cylinder R = 0.15 m, L = 0.45 m holds 32.5 kg. -->
    <tank name="t1" shape="sphere" radius="0.2" density="1021" fill_mass="${fill}" pos="0 0.45 0"
          model="constant_density_sphere" settle_axis="-1 0 0">
      <!-- Pendulum analog of a half-full sphere: about 30 % of the liquid slosh, pendulum
           length ~ 0.5 R (given, SP-106 fig. 6.x gives these for spheres graphically). -->
      <slosh name="p" type="pendulum" mass_fraction="0.3" length="0.1" damping="0.004"/>
    </tank>
    <tank name="t2" shape="cylinder" radius="0.15" length="0.45" density="1021" fill_mass="${fill}"
          pos="0 -0.45 0" rpy="0 1.5707963267948966 0" model="uniform_burn_cylinder" min_accel="0.001">
      <slosh name="s" type="spring" derived="true" axis="1 0 0" damping="0.2"/>
    </tank>
    <!-- Central tank on the thrust axis (R = 0.12 m holds 7.4 kg), filled from both tanks by
         two first-order pumps: mdot = eta (4 kg - m_c) each, so m_c = 4 (1 - exp(-2 eta t)),
         2 kg from each side: the COM stays on the thrust axis. -->
    <tank name="c" radius="0.12" density="1021" fill_mass="0" model="constant_volume_sphere"/>
    <pump name="in1" from="t1" to="c" law="first_order" eta="${eta}" target="4"/>
    <pump name="in2" from="t2" to="c" law="first_order" eta="${eta}" target="4"/>
    <thruster name="main" pos="-0.6 0 0" direction="1 0 0" thrust="22" isp="220" tanks="t1 t2"
              schedule="${burn_start} ${burn_end}"/>
    <thruster_couples name="rcs" torque_limit="5" min_impulse="0.0002" period="0.01" arm="1.0" isp="220" tanks="t1 t2"/>
    <sensor name="gyro" type="rate" noise="1e-4" bias="1e-5 -2e-5 0" period="0.05"/>
    <sensor name="star" type="attitude" noise="2e-5" period="0.1"/>
  </multibody>

  <!-- Slew to the Gibbs vector (0.2, -0.1, 0.15) (0.51 rad) and hold through the burn.
       Gains of scenes/paper_sac.xml scaled by the inertia ratio: the composite inertia at
       t = 0 (fill = 15) is 36.27 0.60 -0.30 35.35 0.50 31.42 kg m^2, trace 103 against the
       paper's 52, a factor 1.98 ~ 2: P = 60 N m s, Gamma = 400, ahat0 = half the composite
       at t = 0. Lambda = 0.5 rather than 1: the couples give 5 N m for twice the paper's
       inertia, a quarter of its authority per unit inertia, and the slew asks for
       s-rates ~ Lambda |xt|. Metrics after the 20 s transient (the slew). -->
  <controller name="ctl" type="${controller}" body="sc" period="0.01"
              attitude_sensor="${attitude_sensor}" rate_sensor="${rate_sensor}"
              Lambda="0.5" P="60" Gamma="400" ahat0="18.13 0.30 -0.15 17.67 0.25 15.71"
              law="sat" phi="0.01" representation="gibbs" transient="20"
              xd_offset="0.2 -0.1 0.15" xd_amp="0 0 0" xd_omega="0 0 0"/>

  <log decimation="10" channels="sc.* ctl.*"/>
  <!-- Both cameras follow the craft's centre of mass (it drifts hundreds of metres during
       the burn) from a fixed offset; the inside view hides the bus. -->
  <camera name="main" mode="follow" body="sc" track="com" fit="0.8" eye="3 -3 2" width="640" height="480" period="0.5"/>
  <camera name="inside" mode="follow" body="sc" track="com" eye="1.3 -1.5 0.9" width="640" height="480" period="0.5">
    <overlay name="hide" value="sc"/>
    <overlay name="fuel" value="true"/>
  </camera>
  <!-- Plots: the error angle on a log axis shows the 0.51 rad slew and the ~3e-3 rad hold
       in one figure; the hold is also shown alone, per axis, on a linear axis. The two
       outer tanks drain alike (their curves coincide: the second one is drawn dashed with
       markers). The slosh figure has two panels: the spring's displacement [m] and the
       pendulum's swing rate [rad/s]. -->
  <plot name="error_angle" title="Attitude error angle (log scale)" channels="ctl.err" yscale="log"
        labels="error angle |θ|"/>
  <plot name="hold" title="Attitude error per axis during the hold and the burn (20-150 s)" channels="ctl.err.*"
        window="20 150"/>
  <plot name="torque" title="Torque delivered by the thruster couples" channels="sc.base.tau_*"/>
  <plot name="fuel" title="Fuel in the tanks (t1, t2 drain alike; c is filled by the pumps)"
        channels="sc.t1.mass sc.t2.mass sc.c.mass"/>
  <plot name="slosh" title="Slosh: spring displacement (t2) and pendulum swing rate (t1)"
        channels="sc.t2_s.q sc.t1_p.w*"/>
  <plot name="inertia" title="Composite inertia about the COM (body axes)" channels="sc.I.xx sc.I.yy sc.I.zz"/>
  <plot name="momentum" title="Angular momentum about the COM (world)" channels="sc.L.*"/>
</tvsim>
