<?xml version="1.0"?>
<!-- Everything here that tvsim cannot represent is marked with the warning it must give
     on that line (tests/import/urdf_import_test.cc). -->
<robot name="warnings">
  <material name="skin">
    <color rgba="0.9 0.8 0.7 1"/>
    <texture filename="skin.png"/>
  </material>
  <link name="base_link">
    <inertial>
      <mass value="2"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1" iyx="0"/> <!--warn:unknown-attribute-->
    </inertial>
    <visual>
      <geometry><box size="0.1 0.1 0.1"/></geometry>
      <material name="skin"/> <!--warn:texture-->
    </visual>
    <collision> <!--warn:collision-->
      <geometry><box size="0.1 0.1 0.1"/></geometry>
    </collision>
    <sensor name="cam"/> <!--warn:unknown-element-->
  </link>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.1"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="finger/tip"> <!--warn:name-->
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
    <safety_controller soft_lower_limit="-0.9" soft_upper_limit="0.9" k_position="10" k_velocity="1"/> <!--warn:safety_controller-->
    <calibration rising="0.1"/> <!--warn:calibration-->
  </joint>
  <joint name="finger" type="prismatic">
    <parent link="arm"/>
    <child link="finger/tip"/>
    <origin xyz="0 0 0.2"/>
    <limit lower="0" upper="0.05" effort="5" velocity="1"/>
    <mimic joint="shoulder" multiplier="0.01"/> <!--warn:mimic-->
  </joint>
  <transmission name="shoulder_trans"> <!--warn:transmission-->
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder"/>
  </transmission>
  <gazebo reference="arm"/> <!--warn:gazebo-->
</robot>
