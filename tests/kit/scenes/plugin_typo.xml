<tvsim title="A plugin controller with a misspelt parameter">
  <description>The example plugin's example_damper declares 'damping'; this scene writes
    'dampng'. The test passes the library's path with plugin=...</description>
  <param name="plugin" value="libtvsim_example_plugin.so"/>
  <param name="name" value="dampng"/>
  <physics dt="0.001" duration="0.1" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
    </link>
  </multibody>
  <plugin library="${plugin}"/>
  <controller name="ctl" type="example_damper" body="pendulum" period="0.005">
    <param name="${name}" value="0.5"/>
  </controller>
</tvsim>
