<tvsim title="Pendulum under an external plugin controller">
  <description>The minimal pendulum, damped by a controller from a plugin library.
    The test passes the library's path with --set plugin=... and --allow-root.</description>
  <param name="plugin" value="libtvsim_example_plugin.so"/>
  <param name="controller" value="example_damper"/>
  <param name="duration" value="1"/>
  <physics dt="0.001" duration="${duration}" gravity="0 0 -9.81" seed="1" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
    </link>
  </multibody>
  <plugin library="${plugin}"/>
  <controller name="ctl" type="${controller}" body="pendulum" period="0.005">
    <param name="damping" value="0.5"/>
  </controller>
  <log decimation="10" channels="*"/>
</tvsim>
