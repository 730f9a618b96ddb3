<tvsim title="Sloshing spacecraft: persistently exciting attitude tracking while fuel burns, sloshes and moves">
  <description>
    The craft of scenes/spacecraft_slosh.xml (150 kg hub, 2 x 15 kg of hydrazine in a
    spherical tank with a pendulum slosh mode and a cylindrical tank with a spring mode whose
    parameters follow the fill and the acceleration, a central tank that two first-order
    pumps fill with 4 kg, a 22 N main engine, three thruster couples of 5 N m with a minimum
    impulse bit) given the kind of task seed 000 simulates: tracking an attitude trajectory
    that keeps the regressor excited (two sines per axis, six frequencies from 0.13 to
    0.57 rad/s) for 300 s, while the pumps move fuel inward (time constant 1 / (2 eta) = 10 s)
    and the main engine fires from 60 s to 240 s (1.8 kg burnt; the slosh masses and the
    spring's stiffness drain with it). The inertia changes for real and Hdot w is in the
    plant's dynamics (d(H w)/dt = tau); SAC and Slotine-Li neglect it, the oracle adds it.
      tvsim run scenes/spacecraft_slosh_tracking.xml --set controller=sac
      scripts/compare_attitude.sh --plants spacecraft_slosh_tracking
  </description>

  <param name="controller" value="sac" doc="sac | adaptive_slotine_li | pd_attitude | computed_torque_attitude"/>
  <param name="burn_start" value="60" unit="s"/>
  <param name="burn_end" value="240" unit="s"/>
  <param name="fill" value="15" unit="kg" doc="hydrazine per tank at t = 0"/>
  <param name="eta" value="0.05" unit="1/s" doc="rate constant of the pumps into the central tank"/>
  <param name="Gamma" value="2000" doc="adaptation gain, ahat_dot = -Gamma Y^T s"/>
  <param name="attitude_sensor" value="truth" doc="truth | star"/>
  <param name="rate_sensor" value="truth" doc="truth | gyro"/>

  <physics dt="0.01" duration="300" gravity="0 0 0" integrator="rk4" seed="1"/>

  <multibody name="sc" base="floating">
    <base pos="0 0 0" angular_velocity="0 0 0">
      <inertial mass="150" com="0 0 0" inertia="30 0.4 -0.3 35 0.5 25"/>
      <!-- translucent bus, so that the tanks inside it show in the frames -->
      <visual type="mesh" file="../assets/meshes/spacecraft_bus.obj" rgba="0.85 0.72 0.35 0.4"/>
      <visual type="sphere" radius="0.2" pos="0 0.45 0" rgba="0.8 0.6 0.2 1"/>
      <visual type="cylinder" radius="0.15" length="0.45" pos="0 -0.45 0" rpy="0 1.5707963 0" rgba="0.8 0.6 0.2 1"/>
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

  <!-- The task: x_d,i(t) = sum of two sines per axis (Gibbs vector), amplitudes 0.08 and
       0.05 (x), 0.07 and 0.04 (y), 0.06 and 0.05 (z), frequencies 0.13 and 0.41, 0.19 and
       0.53, 0.23 and 0.57 rad/s: attitude excursions up to ~0.26 rad and body rates up to
       ~0.1 rad/s, so that Y (through xr_ddot and the gyroscopic part) spans all six inertia
       parameters over a few minutes, while the couples' 5 N m suffice (the trajectory asks
       for ~2 N m). Gains as in spacecraft_slosh.xml (P = 60 N m s, ahat0 = half the
       composite inertia at t = 0, boundary-layer switching phi = 0.01 W, Lambda = 0.5)
       except Gamma = 2000 instead of 400: the craft starts on the trajectory (x(0) =
       x_d(0) = 0, at rest), so there is no large initial s for a high adaptation gain to
       throw the estimates about (the peak command is 1.94 N m with either gain), and the
       estimates converge within the run (relative error 0.50 -> 0.03 in 300 s; with
       Gamma = 400, 0.50 -> 0.18). Metrics after 30 s. -->
  <controller name="ctl" type="${controller}" body="sc" period="0.01"
              attitude_sensor="${attitude_sensor}" rate_sensor="${rate_sensor}"
              Lambda="0.5" P="60" Gamma="${Gamma}" ahat0="18.13 0.30 -0.15 17.67 0.25 15.71"
              law="sat" phi="0.01" representation="gibbs" transient="30"
              xd_offset="0 0 0"
              xd_amp="0.08 0.07 0.06 0.05 0.04 0.05"
              xd_omega="0.13 0.19 0.23 0.41 0.53 0.57"
              xd_phase="0 0 0 0 0 0"/>

  <log decimation="10" channels="sc.* ctl.*"/>
  <plot name="tracking" title="Attitude error" channels="ctl.err.*"/>
  <plot name="torque" title="Delivered torque (thruster couples)" channels="sc.base.tau_*"/>
  <plot name="estimates" title="Inertia estimates (diagonal)" channels="ctl.ahat.H11 ctl.ahat.H22 ctl.ahat.H33"/>
  <plot name="estimate_errors" title="Estimate errors against the current composite inertia" channels="ctl.aerr.*"/>
  <plot name="fuel" title="Fuel" channels="sc.t1.mass sc.t2.mass sc.c.mass"/>
  <plot name="slosh" title="Slosh modes" channels="sc.t1_p.q* sc.t2_s.q"/>
  <plot name="inertia" title="Composite inertia about the COM (body axes)" channels="sc.I.xx sc.I.yy sc.I.zz"/>
</tvsim>
