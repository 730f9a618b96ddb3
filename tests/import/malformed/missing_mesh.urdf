<?xml version="1.0"?>
<robot name="bad">
  <link name="a">
    <visual>
      <geometry>
        <mesh filename="meshes/none.stl"/> <!--here-->
      </geometry>
    </visual>
  </link>
</robot>
