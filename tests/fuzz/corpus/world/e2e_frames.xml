<tvsim title="A pendulum filmed every 10 ms (a run directory with frames)">
  <param name="duration" value="0.5" unit="s"/>
  <physics dt="0.001" duration="${duration}" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.8"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
      <visual type="cylinder" radius="0.03" length="1" pos="0 0 -0.5" rgba="0.8 0.3 0.2 1"/>
      <visual type="sphere" radius="0.08" pos="0 0 -1" rgba="0.2 0.5 0.9 1"/>
    </link>
  </multibody>
  <camera name="side" mode="fixed" eye="0 -3 0.6" target="0 0 0.5" width="96" height="72" period="0.01"/>
  <log decimation="10" channels="*"/>
</tvsim>
