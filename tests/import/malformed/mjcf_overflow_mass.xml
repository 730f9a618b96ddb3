<mujoco model="overflow">
  <worldbody>
    <body name="b" pos="0 0 1">
      <joint type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 -0.5" mass="1e999" diaginertia="1 1 1"/> <!--here-->
    </body>
  </worldbody>
</mujoco>
