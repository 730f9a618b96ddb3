<tvsim title="A controller that diverges at t = 0.3 s">
  <param name="plugin" value="libtvsim_example_plugin.so"/>
  <physics dt="0.001" duration="1" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
    </link>
  </multibody>
  <plugin library="${plugin}"/>
  <controller name="ctl" type="example_blow_up" body="pendulum" period="0.001">
    <param name="fail_at" value="0.3"/>
  </controller>
  <log decimation="1" channels="*"/>
</tvsim>
