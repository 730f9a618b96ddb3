<?xml version="1.0"?>
<robot name="bad">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="c"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j1" type="continuous">
    <parent link="a"/><child link="b"/>
  </joint>
  <joint name="j2" type="floating"> <!--here-->
    <parent link="b"/><child link="c"/>
  </joint>
</robot>
