<tvsim title="Torque-free rigid body: analytic and Bullet twins (the test kit's tests)">
  <description>
    A rigid body with principal moments 2, 3, 4 kg m^2 spinning about all three axes, no
    gravity and no torque: its angular momentum in world axes and its kinetic energy stay
    constant, and the analytic model (Euler's equations) and the Bullet floating base
    integrate the same motion. The controller is a placeholder the tests replace.
  </description>
  <param name="plant" value="analytic" doc="analytic | bullet"/>
  <param name="w0" value="0.3 1 0.1" unit="rad/s" doc="initial body rates"/>
  <physics dt="0.001" duration="2" gravity="0 0 0" plant="${plant}" integrator="rk4"/>
  <analytic model="rigid_body" name="body" inertia="2 0 0 3 0 4" w0="${w0}"/>
  <multibody name="body_bt" base="floating">
    <base angular_velocity="${w0}">
      <inertial mass="1" diag="2 3 4"/>
    </base>
  </multibody>
  <controller name="ctl" type="constant_torque" tau="0"/>
  <log decimation="10" channels="body*"/>
</tvsim>
