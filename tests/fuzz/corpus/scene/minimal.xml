<tvsim title="Minimal pendulum">
  <description>One uniform rod (1 kg, 1 m) on a revolute joint about world y, released
    from 0.5 rad. Small-angle period 2 pi sqrt(2 l / (3 g)) = 1.6386 s.</description>
  <param name="length" value="1" unit="m" doc="rod length"/>
  <param name="mass" value="1" unit="kg" doc="rod mass"/>
  <param name="q0" value="0.5" unit="rad" doc="initial angle"/>
  <physics dt="0.001" duration="2" gravity="0 0 -9.81" seed="1" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="${q0}"/>
      <!-- rod hangs along -z; I about com = m l^2 / 12 about x and y -->
      <inertial mass="${mass}" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
      <visual type="cylinder" radius="0.02" length="${length}" pos="0 0 -0.5" rgba="0.8 0.3 0.2 1"/>
    </link>
  </multibody>
  <log decimation="1" channels="*"/>
</tvsim>
