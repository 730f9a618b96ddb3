<mujoco>
  <include file="nowhere.xml"/> <!--here-->
  <worldbody/>
</mujoco>
