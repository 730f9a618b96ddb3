<mujoco>
  <worldbody>
    <body name="b"> <!--here-->
  </worldbody>
</mujoco>
