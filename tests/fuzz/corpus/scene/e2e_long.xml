<tvsim title="A pendulum run long enough to be interrupted">
  <physics dt="0.001" duration="100000" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
    </link>
  </multibody>
  <log decimation="100" channels="*"/>
</tvsim>
