<tvsim title="Minimal: a pendulum under joint PD">
  <description>A uniform rod (1 kg, 1 m) hanging from a revolute joint about world y,
    tracking q_d = 0.5 sin(pi t) rad under the built-in pd controller (gravity is not
    compensated: it shows in the tracking error). The ground is only drawn: nothing here has
    a collision shape, so the scene keeps tvsim's RK4.</description>
  <param name="Kp" value="50" unit="N m/rad" doc="proportional gain"/>
  <physics dt="0.001" duration="4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1.2"/>
    <link name="rod">
      <joint name="hinge" type="revolute" axis="0 1 0"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
      <visual type="cylinder" radius="0.02" length="1" pos="0 0 -0.5" rgba="0.8 0.3 0.2 1"/>
    </link>
  </multibody>
  <ground/>
  <controller name="ctl" type="pd" body="pendulum" period="0.002" Kp="${Kp}" Kd="5"
              inertia="0.333" amplitude="0.5" frequency="0.5"/>
  <log rate="100"/>
  <camera name="side" eye="0 -3 0.8" target="0 0 0.7" width="320" height="240" period="0.1"/>
  <plot name="tracking" title="Joint angle and tracking error" channels="pendulum.hinge.q ctl.e1"/>
</tvsim>
