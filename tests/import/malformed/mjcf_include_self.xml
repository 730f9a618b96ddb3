<mujoco model="loop">
  <!-- includes itself: an include cycle -->
  <include file="mjcf_include_self.xml"/> <!--here-->
  <worldbody>
    <body name="b"><joint type="hinge"/><geom size="0.1"/></body>
  </worldbody>
</mujoco>
