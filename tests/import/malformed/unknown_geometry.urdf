<?xml version="1.0"?>
<robot name="bad">
  <link name="a">
    <visual>
      <geometry>
        <capsule radius="0.1" length="0.2"/> <!--here-->
      </geometry>
    </visual>
  </link>
</robot>
