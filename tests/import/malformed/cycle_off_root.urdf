<?xml version="1.0"?>
<!-- links a and b hang from each other, apart from the root r: a loop, not a tree -->
<robot name="bad">
  <link name="r"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="ab" type="continuous"> <!--here-->
    <parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="ba" type="continuous">
    <parent link="b"/><child link="a"/><axis xyz="0 0 1"/>
  </joint>
</robot>
