<?xml version="1.0"?>
<robot name="bad">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="continuous">
    <parent link="a"/><child link="b"/>
    <axis xyz="0 0 0"/> <!--here-->
  </joint>
</robot>
