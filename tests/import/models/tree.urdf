<?xml version="1.0"?>
<!-- A floating-base tree for the import tests: a torso with a head, two two-link arms and
     a tail; rotated inertials with products of inertia, off-axis joints. -->
<robot name="tree">
  <link name="torso">
    <inertial>
      <origin xyz="-0.04 -0.036 0.014" rpy="0.015 -0.925 -0.133"/>
      <mass value="1.174"/>
      <inertia ixx="0.0023637" ixy="0" ixz="0" iyy="0.00371819" iyz="0" izz="0.00526787"/>
    </inertial>
    <visual><origin xyz="-0.04 -0.036 0.014"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="-0.007 -0.028 -0.032" rpy="0.953 -0.907 0.717"/>
      <mass value="2.533"/>
      <inertia ixx="0.0126639" ixy="0" ixz="0" iyy="0.0220749" iyz="0" izz="0.0253448"/>
    </inertial>
    <visual><origin xyz="-0.007 -0.028 -0.032"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="head_joint" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="-0.077 0.126 -0.128" rpy="0.082 0.139 -0.128"/>
    <axis xyz="0.1 -0.87 -0.88"/>
    <limit lower="-2" upper="2" effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="l_upper">
    <inertial>
      <origin xyz="0.036 0.029 0.081" rpy="0.589 0.398 -0.512"/>
      <mass value="0.856"/>
      <inertia ixx="0.00301569" ixy="0" ixz="0" iyy="0.00386482" iyz="0" izz="0.00465342"/>
    </inertial>
    <visual><origin xyz="0.036 0.029 0.081"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="l_upper_joint" type="revolute">
    <parent link="torso"/>
    <child link="l_upper"/>
    <origin xyz="0.092 -0.085 0.192" rpy="-0.382 -0.082 0.257"/>
    <axis xyz="-0.7 -0.02 -0.92"/>
    <limit lower="-2" upper="2" effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="l_lower">
    <inertial>
      <origin xyz="0.092 0.021 0.05" rpy="0.16 -0.088 0.68"/>
      <mass value="2.104"/>
      <inertia ixx="0.0156987" ixy="0" ixz="0" iyy="0.00980727" iyz="0" izz="0.011676"/>
    </inertial>
    <visual><origin xyz="0.092 0.021 0.05"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="l_lower_joint" type="continuous">
    <parent link="l_upper"/>
    <child link="l_lower"/>
    <origin xyz="-0.176 0.081 0.059" rpy="0.493 0.322 -0.215"/>
    <axis xyz="-0.23 0.34 -0.95"/>
    <limit effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="r_upper">
    <inertial>
      <origin xyz="0.017 0.032 0.083" rpy="-0.218 0.743 -0.839"/>
      <mass value="1.547"/>
      <inertia ixx="0.00248829" ixy="0" ixz="0" iyy="0.00916786" iyz="0" izz="0.00842744"/>
    </inertial>
    <visual><origin xyz="0.017 0.032 0.083"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="r_upper_joint" type="revolute">
    <parent link="torso"/>
    <child link="r_upper"/>
    <origin xyz="0.128 0.146 -0.089" rpy="-0.085 -0.141 0.384"/>
    <axis xyz="0.92 -0.7 -0.65"/>
    <limit lower="-2" upper="2" effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="r_lower">
    <inertial>
      <origin xyz="0.054 0.027 0.043" rpy="-0.261 0.133 0.906"/>
      <mass value="0.926"/>
      <inertia ixx="0.00204853" ixy="0" ixz="0" iyy="0.00288039" iyz="0" izz="0.00123365"/>
    </inertial>
    <visual><origin xyz="0.054 0.027 0.043"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="r_lower_joint" type="revolute">
    <parent link="r_upper"/>
    <child link="r_lower"/>
    <origin xyz="0.07 -0.178 0.16" rpy="0.28 0.375 0.298"/>
    <axis xyz="-0.22 -0.2 -0.79"/>
    <limit lower="-2" upper="2" effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="tail">
    <inertial>
      <origin xyz="0.005 -0.046 0.081" rpy="-1.0 -0.697 -0.797"/>
      <mass value="2.013"/>
      <inertia ixx="0.0037267" ixy="0" ixz="0" iyy="0.00204506" iyz="0" izz="0.00443407"/>
    </inertial>
    <visual><origin xyz="0.005 -0.046 0.081"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="tail_joint" type="continuous">
    <parent link="torso"/>
    <child link="tail"/>
    <origin xyz="0.046 -0.141 -0.099" rpy="-0.153 -0.136 -0.377"/>
    <axis xyz="0.7 0.99 -0.07"/>
    <limit effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
  <link name="tail_tip">
    <inertial>
      <origin xyz="-0.028 0.031 -0.046" rpy="-0.954 0.902 0.057"/>
      <mass value="1.606"/>
      <inertia ixx="0.00994701" ixy="0" ixz="0" iyy="0.00289947" iyz="0" izz="0.010661"/>
    </inertial>
    <visual><origin xyz="-0.028 0.031 -0.046"/><geometry><sphere radius="0.05"/></geometry></visual>
  </link>
  <joint name="tail_tip_joint" type="revolute">
    <parent link="tail"/>
    <child link="tail_tip"/>
    <origin xyz="0.011 0.191 0.145" rpy="0.196 -0.239 -0.133"/>
    <axis xyz="-0.67 0.54 0.07"/>
    <limit lower="-2" upper="2" effort="20" velocity="5"/>
    <dynamics damping="0.05"/>
  </joint>
</robot>
