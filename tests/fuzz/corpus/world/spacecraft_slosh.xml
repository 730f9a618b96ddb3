<tvsim title="Small spacecraft: slew and burn with sloshing hydrazine">
  <param name="controller" value="pd_attitude" doc="pd_attitude | sac | adaptive_slotine_li | computed_torque_attitude"/>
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
      <visual type="sphere" radius="0.2" pos="0 0.45 0" rgba="0.8 0.6 0.2 1"/>
      <visual type="cylinder" radius="0.15" length="0.45" pos="0 -0.45 0" rpy="0 1.5707963 0" rgba="0.8 0.6 0.2 1"/>
    </base>
    <tank name="t1" shape="sphere" radius="0.2" density="1021" fill_mass="${fill}" pos="0 0.45 0"
          model="constant_density_sphere" settle_axis="-1 0 0">
      <slosh name="p" type="pendulum" mass_fraction="0.3" length="0.1" damping="0.004"/>
    </tank>
    <tank name="t2" shape="cylinder" radius="0.15" length="0.45" density="1021" fill_mass="${fill}"
          pos="0 -0.45 0" rpy="0 1.5707963267948966 0" model="uniform_burn_cylinder" min_accel="0.001">
      <slosh name="s" type="spring" derived="true" axis="1 0 0" damping="0.2"/>
    </tank>
    <tank name="c" radius="0.12" density="1021" fill_mass="0" model="constant_volume_sphere"/>
    <pump name="in1" from="t1" to="c" law="first_order" eta="${eta}" target="4"/>
    <pump name="in2" from="t2" to="c" law="first_order" eta="${eta}" target="4"/>
    <thruster name="main" pos="-0.6 0 0" direction="1 0 0" thrust="22" isp="220" tanks="t1 t2"
              schedule="${burn_start} ${burn_end}"/>
    <thruster_couples name="rcs" torque_limit="5" min_impulse="0.0002" period="0.01" arm="1.0" isp="220" tanks="t1 t2"/>
    <sensor name="gyro" type="rate" noise="1e-4" bias="1e-5 -2e-5 0" period="0.05"/>
    <sensor name="star" type="attitude" noise="2e-5" period="0.1"/>
  </multibody>
  <controller name="ctl" type="${controller}" body="sc" period="0.01"
              attitude_sensor="${attitude_sensor}" rate_sensor="${rate_sensor}"
              Lambda="0.5" P="60" Gamma="400" ahat0="18.13 0.30 -0.15 17.67 0.25 15.71"
              law="sat" phi="0.01" representation="gibbs" transient="20"
              xd_offset="0.2 -0.1 0.15" xd_amp="0 0 0" xd_omega="0 0 0"/>
  <log decimation="10" channels="sc.* ctl.*"/>
  <camera name="main" mode="look_at" body="sc" eye="3 -3 2" width="320" height="240" period="0.5"/>
  <plot name="tracking" title="Attitude error" channels="ctl.err.*"/>
  <plot name="torque" title="Delivered torque (thruster couples)" channels="sc.base.tau_*"/>
  <plot name="fuel" title="Fuel" channels="sc.t1.mass sc.t2.mass"/>
  <plot name="slosh" title="Slosh modes" channels="sc.t1_p.q* sc.t2_s.q"/>
  <plot name="inertia" title="Composite inertia about the COM (body axes)" channels="sc.I.xx sc.I.yy sc.I.zz"/>
  <plot name="momentum" title="Angular momentum about the COM (world)" channels="sc.L.*"/>
</tvsim>
