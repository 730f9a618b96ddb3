<?xml version="1.0"?>
<!-- each mass is finite, their sum (2e308 kg) is not: the composite mass overflows -->
<robot name="heavy">
  <link name="a"><inertial><mass value="1e308"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><origin xyz="0 0 -1"/><mass value="1e308"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link> <!--here-->
  <link name="c"><inertial><origin xyz="0 0 -1"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="weld" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="swing" type="continuous"><parent link="b"/><child link="c"/><axis xyz="1 0 0"/><origin rpy="0.3 0 0"/></joint>
</robot>
