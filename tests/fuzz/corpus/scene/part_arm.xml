<tvsim>
  <!-- A two-link arm, included by full.xml. -->
  <param name="l2_mass" value="0.5" unit="kg"/>
  <multibody name="arm" base="fixed">
    <base pos="0 0 1" rpy="0 0 1.5707963267948966">
      <visual type="box" size="0.2 0.2 0.1"/>
    </base>
    <link name="l1" parent="base">
      <joint name="q1" type="revolute" axis="0 0 2" pos="0 0 0.05" lower="-2" upper="2"
             viscous="0.1" coulomb="0.01" q0="0.3" qd0="-0.2"/>
      <inertial mass="${l1_mass}" com="0.5 0 0" diag="0.01 0.1 0.1"/>
      <visual type="cylinder" radius="0.03" length="1" pos="0.5 0 0" quat="0.7071067811865476 0 0.7071067811865476 0" rgba="1 0 0 1"/>
      <collision type="capsule" radius="0.03" length="1"/>
    </link>
    <link name="l2" parent="l1">
      <joint name="q2" type="prismatic" axis="1,0,0" pos="1 0 0" actuated="false"/>
      <inertial mass="${l2_mass}" com="0.25 0 0" diag="0.005 0.02 0.02"/>
      <sensor name="enc2" kind="encoder" resolution="1e-4"/>
    </link>
    <link name="tip" parent="l2">
      <joint type="fixed" pos="0.5 0 0"/>
      <inertial mass="0.1" diag="1e-4 1e-4 1e-4"/>
      <visual type="sphere" radius="0.05"/>
    </link>
  </multibody>
</tvsim>
