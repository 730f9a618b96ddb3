<tvsim title="Cameras and every overlay">
  <physics dt="0.001" duration="0.02" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="p" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.08 0.08 1e-4"/>
      <visual type="cylinder" radius="0.03" length="1" pos="0 0 -0.5" rgba="0.8 0.3 0.2 1"/>
      <visual type="capsule" radius="0.05" length="0.2" pos="0 0 -1"/>
      <visual type="box" size="0.1 0.1 0.1"/>
    </link>
  </multibody>
  <ground height="-0.5" rgba="0.3 0.3 0.3 1"/>
  <camera name="fixed" mode="fixed" eye="0 -3 0.6" target="0 0 0.5" up="0 0 1" fovy="0.8" width="64" height="48"
          period="0.005" background="0 0 0 1" depth="true" segmentation="true">
    <overlay name="time" value="true"/>
    <overlay name="text" value="pendulum"/>
    <overlay name="text_scale" value="2"/>
    <overlay name="msaa" value="2"/>
    <overlay name="shadows" value="false"/>
    <overlay name="axes" value="p p/rod"/>
    <overlay name="axes_length" value="0.2"/>
    <overlay name="trail.tip.link" value="p/rod"/>
    <overlay name="trail.tip.point" value="0 0 -1"/>
    <overlay name="trail.tip.length" value="50"/>
    <overlay name="trail.tip.rgba" value="1 1 0"/>
    <overlay name="arrow.w.channels" value="p.q.qd p.q.qd p.q.qd"/>
    <overlay name="arrow.w.at" value="p/rod"/>
    <overlay name="arrow.w.offset" value="0 0 -0.5"/>
    <overlay name="arrow.w.frame" value="body"/>
    <overlay name="arrow.w.scale" value="0.1"/>
  </camera>
  <camera name="look" mode="look_at" body="p" link="rod" eye="2 -2 1" width="32" height="32" period="0.01"/>
  <camera name="follow" mode="follow" body="p" eye="0 -2 0" width="32" height="32" period="0.01"/>
  <log decimation="1" channels="p.*"/>
  <plot name="angle" channels="p.q*" x="time" ylabel="rad" width="300" height="200"/>
</tvsim>
