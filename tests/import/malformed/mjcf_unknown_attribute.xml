<mujoco>
  <worldbody>
    <body name="b">
      <joint type="hinge" axis="0 1 0" stifness="3"/> <!--here-->
      <geom type="sphere" size="0.1"/>
    </body>
  </worldbody>
</mujoco>
