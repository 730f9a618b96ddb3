<tvsim title="Pouring arm with a payload of real particles">
  <description>
    The arm of scenes/pouring_outflow.xml with an open box at the tip of link 2 (inner
    0.1 x 0.1 x 0.12 m, walls of collision boxes on link 2) filled with 200 spheres of
    8 mm radius (2.1 g each, 0.43 kg in all). The same pour (tilt up to 1.5 rad and back,
    10 s); the spheres spill under gravity and contact, integrated by Bullet's own stepping
    (semi-implicit Euler with its contact solver: the only stepper with contact). The
    payload is what is measured inside the box (arm_bt.water.mass); the arm feels the
    particles through contact only, so the controller (computed torque on the dry arm's
    truth, which has no contact forces) sees the payload as a disturbance.
      tvsim run scenes/pouring_particles.xml
  </description>
  <param name="count" value="200" doc="number of particles"/>

  <!-- Sweep and prune with 2 mm boxes: the spheres packed 0.4 mm apart make the default
       bounding-volume tree (boxes fattened by 7 cm) pass ~20,000 pairs per step to the
       narrowphase, of which ~600 touch. Same contacts, 3x less time per step; the spilled
       mass stays within the spread that a 1e-9 rad change of the start gives
       (tests/bench/README.md). -->
  <physics dt="0.001" duration="10" integrator="bullet" broadphase="sweep" broadphase_margin="0.002"/>
  <ground height="0"/>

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
      <!-- The box: bottom and four walls, 1 cm thick, around the inner 0.1 x 0.1 x 0.12 m. -->
      <collision type="box" size="0.12 0.12 0.01" pos="0.5 0 -0.005"/>
      <collision type="box" size="0.01 0.12 0.13" pos="0.555 0 0.06"/>
      <collision type="box" size="0.01 0.12 0.13" pos="0.445 0 0.06"/>
      <collision type="box" size="0.1 0.01 0.13" pos="0.5 0.055 0.06"/>
      <collision type="box" size="0.1 0.01 0.13" pos="0.5 -0.055 0.06"/>
      <visual type="box" size="0.12 0.12 0.01" pos="0.5 0 -0.005" rgba="0.8 0.8 0.9 1"/>
      <particles name="water" count="${count}" radius="0.008" density="1000" pos="0.5 0 0" size="0.1 0.1 0.12"/>
    </link>
  </multibody>

  <controller name="ctl" type="computed_torque" period="0.002" Kp="400" Kd="40"
              offset="0.7853981633974483 -1.5353981633974483" amplitude="0 0.75" frequency="0.1"
              phase="0 1.5707963267948966" transient="1"/>

  <!-- The arm moves in the x-z plane: look at it from -y, wide enough for the box, the
       particles falling out of it and the ground where they land. The box's walls are
       collision shapes without visuals (drawn muted and translucent, so the particles
       inside show); the particles are drawn where Bullet has them. -->
  <camera name="side" mode="fixed" eye="0.6 -2.7 0.9" target="0.6 0 0.86" width="640" height="480" period="0.1">
    <overlay name="time" value="true"/>
    <overlay name="particles" value="true"/>
    <overlay name="payload" value="true"/>
  </camera>
  <log decimation="10" channels="arm_bt.* ctl.*"/>
  <plot name="payload" title="Particles inside the box" channels="arm_bt.water.mass" ylabel="kg"/>
  <plot name="tracking" title="Tracking error" channels="ctl.e*" ylabel="rad"/>
  <plot name="torques" title="Joint torques" channels="ctl.tau*" ylabel="N m"/>
</tvsim>
