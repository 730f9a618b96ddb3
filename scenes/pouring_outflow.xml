<tvsim title="Pouring arm: two links in a vertical plane, a container that drains by Torricelli's law">
  <description>
    A two-link arm in the vertical x-z plane (gravity -z, joint axes -y so that q turns x
    towards z) carries a cylindrical container (R = 5 cm, H = 20 cm, 12 cm of water,
    0.94 kg) at the tip of link 2. Starting with link 1 at 45 degrees and link 2
    horizontal (container upright), link 2 tilts the container by up to 1.5 rad and brings
    it back: q2_d = -pi/4 - 0.75 + 0.75 cos(2 pi 0.1 t), q1_d = pi/4. Water leaves through a
    spout of 4 cm^2 at the rim when the rim's lowest point drops below the free surface
    (Torricelli, Cd = 0.6; engine/analytic/pouring_arm.h states the law), from about 58
    degrees of tilt on; link 2's mass, centre of mass and inertia follow the fill at every
    step. plant=analytic integrates the twin "pouring_arm" (the same law, closed-form
    M, C, g); plant=bullet the same arm on Bullet with an outflow effector.
      tvsim run scenes/pouring_outflow.xml --set plant=bullet
  </description>
  <param name="plant" value="bullet" doc="bullet | analytic"/>
  <param name="spout" value="4e-4" unit="m^2" doc="spout area"/>
  <param name="h0" value="0.12" unit="m" doc="initial fill height"/>

  <physics dt="0.0005" duration="10" plant="${plant}" integrator="rk4"/>

  <analytic model="pouring_arm" name="arm" m1="4" l1="0.6" lc1="0.3" I1="0.12"
            m2="2" lc2="0.25" I2="0.04" xc="0.5" zc="0" R="0.05" H="0.2"
            spout_area="${spout}" Cd="0.6" rho="1000" h0="${h0}"
            fv="0.05 0.05" fc="0 0" q0="0.7853981633974483 -0.7853981633974483"/>

  <multibody name="arm_bt" base="fixed">
    <!-- The arm stands on a pedestal (a visual of the fixed base: nothing collides with it). -->
    <base pos="0 0 1">
      <visual type="box" size="0.16 0.16 0.94" pos="0 0 -0.53" rgba="0.45 0.45 0.5 1"/>
      <visual type="cylinder" radius="0.05" length="0.1" pos="0 0 0" rpy="1.5707963267948966 0 0" rgba="0.3 0.3 0.35 1"/>
    </base>
    <link name="l1" parent="base">
      <joint name="joint1" type="revolute" axis="0 -1 0" viscous="0.05" q0="0.7853981633974483"/>
      <inertial mass="4" com="0.3 0 0" diag="0.01 0.12 0.12"/>
      <visual type="box" size="0.6 0.05 0.05" pos="0.3 0 0"/>
    </link>
    <link name="l2" parent="l1">
      <joint name="joint2" type="revolute" axis="0 -1 0" pos="0.6 0 0" viscous="0.05" q0="-0.7853981633974483"/>
      <inertial mass="2" com="0.25 0 0" diag="0.005 0.04 0.04"/>
      <visual type="box" size="0.5 0.04 0.04" pos="0.25 0 0" rgba="0.3 0.5 0.9 1"/>
      <!-- The cup and its liquid are drawn from the outflow element (its level and, while it
           pours, the stream). -->
      <outflow name="pour" R="0.05" H="0.2" spout_area="${spout}" Cd="0.6" rho="1000" h0="${h0}"
               pos="0.5 0 0" axis="0 0 1"/>
    </link>
    <joint_dynamics/>
  </multibody>

  <!-- Computed torque with the true model (the plant's M and bias, which include the
       current payload): Kp = 400 1/s^2, Kd = 40 1/s (critically damped, 20 rad/s). -->
  <controller name="ctl" type="computed_torque" period="0.002" Kp="400" Kd="40"
              offset="0.7853981633974483 -1.5353981633974483" amplitude="0 0.75" frequency="0.1"
              phase="0 1.5707963267948966" transient="1"/>

  <!-- The arm moves in the x-z plane: look at it from -y, the whole arm on its pedestal,
       the cup and the stream it pours down to the floor. The floor is visual only: nothing
       here collides with it, so the arm keeps tvsim's RK4 stepping. -->
  <ground height="0"/>
  <camera name="side" mode="fixed" eye="0.6 -2.7 0.9" target="0.6 0 0.86" width="640" height="480" period="0.1">
    <overlay name="time" value="true"/>
    <overlay name="payload" value="true"/>
  </camera>
  <log decimation="10" channels="arm* ctl.*"/>
  <plot name="payload" title="Liquid in the container" channels="arm*.pour.mass" ylabel="kg"/>
  <!-- arm.q1, arm.q2 (plant=analytic) or arm_bt.joint1.q, arm_bt.joint2.q (plant=bullet):
       the glob also matches the rates (qd), which units leaves out. -->
  <plot name="joints" title="Joint angles" channels="arm*.q*" units="rad" ylabel="rad"/>
  <plot name="tracking" title="Tracking error" channels="ctl.e*" ylabel="rad"/>
  <plot name="torques" title="Joint torques" channels="ctl.tau*" ylabel="N m"/>
</tvsim>
