<mujoco>
  <worldbody>
    <body name="a">
      <joint type="hinge"/>
      <geom type="sphere" size="0.1"/>
      <body name="b"> <!--here-->
        <freejoint/>
        <geom type="sphere" size="0.1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
