<?xml version="1.0"?>
<!-- A five-link arm for the import tests: inertials rotated by rpy with products of
     inertia, joint axes off the coordinate axes, joint origins rotated, a prismatic and a
     fixed joint, damping, limits, effort and velocity limits, materials. -->
<robot name="arm">
  <material name="steel"><color rgba="0.6 0.62 0.66 1"/></material>
  <material name="orange"><color rgba="0.95 0.5 0.1 1"/></material>
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="pedestal"/>
    <origin xyz="0.1 -0.2 0.5" rpy="0.05 -0.1 0.3"/>
  </joint>
  <link name="pedestal">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.02"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1"/>
      <geometry><cylinder radius="0.08" length="0.2"/></geometry>
      <material name="steel"/>
    </visual>
  </link>
  <joint name="shoulder_yaw" type="continuous">
    <parent link="pedestal"/>
    <child link="upper"/>
    <origin xyz="0.01 0.02 0.22" rpy="0.1 0.2 -0.3"/>
    <axis xyz="0.1 -0.2 1"/>
    <limit effort="80" velocity="3"/>
    <dynamics damping="0.2"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.02 -0.01 0.15" rpy="0.4 -0.3 0.9"/>
      <mass value="2.2"/>
      <inertia ixx="0.031" ixy="0.0021" ixz="-0.0013" iyy="0.027" iyz="0.0017" izz="0.009"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.15"/>
      <geometry><box size="0.08 0.08 0.3"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0.03 0.3" rpy="-0.2 0.1 0.15"/>
    <axis xyz="0.3 0.9 0.1"/>
    <limit lower="-2.5" upper="2.5" effort="60" velocity="4"/>
    <dynamics damping="0.1"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0.12 0.01 -0.02" rpy="-0.7 0.25 0.5"/>
      <mass value="1.4"/>
      <inertia ixx="0.004" ixy="-0.0008" ixz="0.0005" iyy="0.012" iyz="0.0003" izz="0.011"/>
    </inertial>
    <visual>
      <origin xyz="0.12 0 0" rpy="0 1.5707963 0"/>
      <geometry><cylinder radius="0.03" length="0.24"/></geometry>
      <material name="steel"/>
    </visual>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="fore"/>
    <child link="ram"/>
    <origin xyz="0.24 0 0" rpy="0 0.3 0"/>
    <axis xyz="0.8 0.1 -0.2"/>
    <limit lower="-0.05" upper="0.1" effort="200" velocity="0.5"/>
    <dynamics damping="1.5"/>
  </joint>
  <link name="ram">
    <inertial>
      <origin xyz="0.05 0 0.01" rpy="0.3 0.6 -0.2"/>
      <mass value="0.6"/>
      <inertia ixx="0.0009" ixy="0.0001" ixz="-0.0002" iyy="0.0011" iyz="0.00015" izz="0.0013"/>
    </inertial>
    <visual>
      <origin xyz="0.05 0 0"/>
      <geometry><box size="0.1 0.04 0.04"/></geometry>
      <material name="orange"/>
    </visual>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="ram"/>
    <child link="hand"/>
    <origin xyz="0.1 0.01 0" rpy="0.5 0 -0.4"/>
    <axis xyz="-0.2 0.7 0.7"/>
    <limit lower="-1.8" upper="1.8" effort="10" velocity="6"/>
  </joint>
  <link name="hand">
    <inertial>
      <origin xyz="0.03 0.02 0" rpy="1.1 -0.4 0.2"/>
      <mass value="0.35"/>
      <inertia ixx="0.00021" ixy="-0.00002" ixz="0.00003" iyy="0.00018" iyz="-0.00001" izz="0.00025"/>
    </inertial>
    <visual>
      <origin xyz="0.03 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="steel"/>
    </visual>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="hand"/>
    <child link="tool"/>
    <origin xyz="0.07 0 0" rpy="0 0 0.5"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0.02 0 0" rpy="0.2 0.3 0.4"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0.00001" ixz="0" iyy="0.00012" iyz="0" izz="0.00009"/>
    </inertial>
  </link>
</robot>
