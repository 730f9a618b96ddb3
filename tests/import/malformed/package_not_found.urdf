<?xml version="1.0"?>
<robot name="bad">
  <link name="a">
    <visual>
      <geometry>
        <mesh filename="package://nowhere_description/meshes/a.stl"/> <!--here-->
      </geometry>
    </visual>
  </link>
</robot>
