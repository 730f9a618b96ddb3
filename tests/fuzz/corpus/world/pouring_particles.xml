<tvsim title="Pouring arm with a payload of real particles">
  <param name="count" value="200" doc="number of particles"/>
  <physics dt="0.001" duration="10" integrator="bullet"/>
  <ground height="0"/>
  <multibody name="arm_bt" base="fixed">
    <base pos="0 0 1"/>
    <link name="l1" parent="base">
      <joint name="joint1" type="revolute" axis="0 -1 0" viscous="0.05" q0="0.7853981633974483"/>
      <inertial mass="4" com="0.3 0 0" diag="0.01 0.12 0.12"/>
      <visual type="box" size="0.6 0.05 0.05" pos="0.3 0 0"/>
    </link>
    <link name="l2" parent="l1">
      <joint name="joint2" type="revolute" axis="0 -1 0" pos="0.6 0 0" viscous="0.05" q0="-0.7853981633974483"/>
      <inertial mass="2" com="0.25 0 0" diag="0.005 0.04 0.04"/>
      <visual type="box" size="0.5 0.04 0.04" pos="0.25 0 0" rgba="0.3 0.5 0.9 1"/>
      <collision type="box" size="0.12 0.12 0.01" pos="0.5 0 -0.005"/>
      <collision type="box" size="0.01 0.12 0.13" pos="0.555 0 0.06"/>
      <collision type="box" size="0.01 0.12 0.13" pos="0.445 0 0.06"/>
      <collision type="box" size="0.1 0.01 0.13" pos="0.5 0.055 0.06"/>
      <collision type="box" size="0.1 0.01 0.13" pos="0.5 -0.055 0.06"/>
      <visual type="box" size="0.12 0.12 0.01" pos="0.5 0 -0.005" rgba="0.8 0.8 0.9 1"/>
      <particles name="water" count="${count}" radius="0.008" density="1000" pos="0.5 0 0" size="0.1 0.1 0.12"/>
    </link>
  </multibody>
  <controller name="ctl" type="computed_torque" period="0.002" Kp="400" Kd="40"
              offset="0.7853981633974483 -1.5353981633974483" amplitude="0 0.75" frequency="0.1"
              phase="0 1.5707963267948966" transient="1"/>
  <camera name="side" mode="fixed" eye="0.45 -1.5 1.15" target="0.45 0 1.05" width="640" height="480" period="0.1">
    <overlay name="time" value="true"/>
  </camera>
  <log decimation="10" channels="arm_bt.* ctl.*"/>
  <plot name="payload" title="Particles inside the box" channels="arm_bt.water.mass" ylabel="kg"/>
  <plot name="tracking" title="Tracking error" channels="ctl.e*" ylabel="rad"/>
  <plot name="torques" title="Joint torques" channels="ctl.tau*" ylabel="N m"/>
</tvsim>
