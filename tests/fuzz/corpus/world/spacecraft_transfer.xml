<tvsim title="Spacecraft whose inertia grows by moving fuel outward: H(t) = H (1 - m exp(-eta t))">
  <param name="controller" value="pd_attitude" doc="pd_attitude | sac | adaptive_slotine_li | computed_torque_attitude"/>
  <param name="eta" value="0.2" unit="1/s" doc="pump rate constant (seed 000: eta = 0.2)"/>
  <physics dt="0.01" duration="60" gravity="0 0 0" integrator="rk4" seed="3"/>
  <multibody name="sc" base="floating">
    <base pos="0 0 0" quat="0.936585811581694 0.280975743474508 -0.187317162316339 0.093658581158169" angular_velocity="0 0 0">
      <inertial mass="150" com="0 0 0" inertia="30 0.4 -0.3 35 0.5 25"/>
      <visual type="sphere" radius="0.16" rgba="0.8 0.8 0.85 1"/>
      <visual type="sphere" radius="0.16" pos="0.5722085 0 0" rgba="0.8 0.6 0.2 1"/>
      <visual type="sphere" radius="0.16" pos="-0.5722085 0 0" rgba="0.8 0.6 0.2 1"/>
      <visual type="sphere" radius="0.16" pos="0 0.4676825 0" rgba="0.8 0.6 0.2 1"/>
      <visual type="sphere" radius="0.16" pos="0 -0.4676825 0" rgba="0.8 0.6 0.2 1"/>
      <visual type="sphere" radius="0.16" pos="0 0 0.6603925" rgba="0.8 0.6 0.2 1"/>
      <visual type="sphere" radius="0.16" pos="0 0 -0.6603925" rgba="0.8 0.6 0.2 1"/>
    </base>
    <tank name="c"  radius="0.16" density="1021" fill_mass="12" model="constant_volume_sphere"/>
    <tank name="px" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0.5722085 0 0"/>
    <tank name="mx" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="-0.5722085 0 0"/>
    <tank name="py" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 0.4676825 0"/>
    <tank name="my" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 -0.4676825 0"/>
    <tank name="pz" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 0 0.6603925"/>
    <tank name="mz" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 0 -0.6603925"/>
    <pump name="pump_px" from="c" to="px" law="first_order" eta="${eta}" target="2" fit="true"/>
    <pump name="pump_mx" from="c" to="mx" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_py" from="c" to="py" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_my" from="c" to="my" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_pz" from="c" to="pz" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_mz" from="c" to="mz" law="first_order" eta="${eta}" target="2"/>
    <thruster_couples name="rcs" torque_limit="18.9"/>
    <sensor name="gyro" type="rate" noise="1e-4" bias="0 0 0" period="0.1"/>
  </multibody>
  <controller name="ctl" type="${controller}" body="sc" period="0.01"
              Lambda="1" P="56.7" Gamma="378" ahat0="16.37 0.2 -0.15 19.09 0.25 13.655"
              law="sat" phi="0.01" representation="gibbs" transient="10"
              xd_offset="0 0 0" xd_amp="0.2 0.2 0.1" xd_omega="0.5 0.3 0.4" xd_phase="0 1 1.5707963267948966"/>
  <log decimation="10" channels="sc.* ctl.*"/>
  <camera name="main" mode="look_at" body="sc" eye="3 -3 2" width="320" height="240" period="0.5"/>
  <plot name="inertia" title="Composite inertia about the COM (body axes)" channels="sc.I.xx sc.I.yy sc.I.zz"/>
  <plot name="tanks" title="Fuel in the tanks" channels="sc.c.mass sc.px.mass sc.py.mass sc.pz.mass"/>
  <plot name="momentum" title="Angular momentum about the COM (world)" channels="sc.L.*"/>
  <plot name="tracking" title="Attitude error" channels="ctl.err.*"/>
</tvsim>
