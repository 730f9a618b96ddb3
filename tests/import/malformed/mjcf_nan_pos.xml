<mujoco model="nan">
  <worldbody>
    <body name="b" pos="0 0 1">
      <joint type="hinge" axis="0 1 0"/>
      <geom size="0.1" pos="nan 0 0"/> <!--here-->
    </body>
  </worldbody>
</mujoco>
