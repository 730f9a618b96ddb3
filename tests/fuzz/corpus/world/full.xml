<tvsim title="Every element once">
  <param name="kp" value="100" unit="N m/rad" doc="proportional gain"/>
  <param name="l1_mass" value="2" unit="kg"/>
  <param name="gains" value="${kp} 10"/>
  <physics dt="0.001" duration="5" gravity="0 0 -1.62" seed="42" integrator="dopri5"
           rtol="1e-9" atol="1e-11" max_coordinate_velocity="500"/>
  <multibody name="sat" base="floating">
    <base pos="1 2 3" quat="0 1 0 0" velocity="0.1 0 0" angular_velocity="0.1 2 0.05">
      <inertial mass="100" com="0.01 0 0" inertia="10 -0.5 0.2 15 0.3 20"/>
    </base>
    <link name="wheel">
      <joint name="ball" type="spherical" quat0="1 0 0 0" w0="0 0 3" viscous="0.2"/>
      <inertial mass="1" diag="0.01 0.01 0.02"/>
    </link>
    <tank name="tank1" link="wheel" radius="0.2" density="1000">
      <slosh name="mode1" type="spring" mass_fraction="0.2" frequency="0.5"/>
      <param name="fill_fraction" value="0.8"/>
    </tank>
  </multibody>
  <ground height="-0.5" rgba="0.2 0.3 0.2 1"/>
  <load name="push" type="force" body="sat" frame="body" point="0 0 1">
    <constant value="0 0 ${kp}"/>
  </load>
  <load name="u2" type="joint_torque" body="arm" link="l1">
    <sine offset="1" amplitude="120" frequency="1.5" phase="0.25"/>
  </load>
  <load name="gust" type="torque" body="sat">
    <table>
      <row t="0" value="0 0 0"/>
      <row t="1" value="0 0 1"/>
      <row t="2.5" value="1 0 1"/>
    </table>
  </load>
  <controller name="ctl" type="pd" body="arm" period="0.002" kp="${kp}">
    <param name="kd" value="5"/>
    <param name="gains" value="${gains}"/>
  </controller>
  <controller name="hold" type="constant" body="sat"/>
  <log decimation="10" channels="arm.* ctl.*"/>
  <camera name="main" mode="follow" width="320" height="240" period="0.04" fovy="0.6"
          eye="2 -2 1" up="0 0 1" body="arm" link="tip" background="0 0 0 1" depth="true">
    <overlay name="time" value="true"/>
  </camera>
  <camera/>
  <plot name="tracking" title="Tracking error" channels="ctl.e* ctl.u" ylabel="rad"/>
  <tank name="aux" body="sat" radius="0.1" density="1000" fill_mass="1">
    <slosh name="m2" type="pendulum" mass_fraction="0.3" length="0.05" pos="1 0 0"/>
  </tank>
</tvsim>
