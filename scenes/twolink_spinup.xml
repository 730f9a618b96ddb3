<tvsim title="Seed 001 two-link arm: link 2 spun up by 4 N m">
  <description>
    The horizontal direct-drive arm of seed 001, section 6 (eqs. 29-31): p1 = 3.4, p2 = 0.4,
    p3 = 0.3 kg m^2. Link 2 is driven by a constant 4 N m against viscous friction 0.2 N m s,
    which spins it up towards about 20 rad/s; link 1 is held at q1 = 0 by a joint PD. The
    plant logs the inertia I(t) and the disturbance d(t) that link 1 sees (eqs. 34-35):
    I varies between 2.775 and 3.0 kg m^2 at twice link 2's turning rate.
  </description>
  <!-- `plant` selects the plant: "analytic" (this file's <analytic> arm, RK4) for now; the
       Bullet multibody version of the same arm is planned behind the same switch. -->
  <param name="plant" value="analytic" doc="analytic (Bullet version planned)"/>
  <param name="u2" value="4" unit="N m" doc="constant torque on joint 2"/>

  <physics dt="0.001" duration="10" plant="${plant}"/>
  <!-- u2 is applied by the plant itself (a constant joint torque), so the controller below
       drives joint 1 only and writes zero on joint 2. -->
  <analytic model="two_link" name="arm" p1="3.4" p2="0.4" p3="0.3" fv="0 0.2" fc="0 0" u2="${u2}"/>

  <!-- PD on joint 1: Kp = 2000 N m/rad, Kd = 200 N m s/rad (natural frequency
       sqrt(2000/2.9) = 26 rad/s, damping 1.3 with I ~ 2.9 kg m^2) keeps link 1 within a few
       hundredths of a radian against a disturbance of up to ~120 N m. -->
  <controller name="hold" type="pd" period="0.002" joints="1" Kp="2000" Kd="200" transient="3"/>

  <log decimation="2" channels="arm.* hold.*"/>

  <plot name="rates" title="Joint rates" channels="arm.qd1 arm.qd2" ylabel="rad/s"/>
  <plot name="link1_inertia" title="I(t) seen by link 1 (eq. 34)" channels="arm.link1.I" ylabel="kg m^2"/>
  <plot name="link1_disturbance" title="d(t) seen by link 1 (eq. 35)" channels="arm.link1.d" ylabel="N m"/>
  <plot name="energy" title="Kinetic energy" channels="arm.E" ylabel="J"/>
</tvsim>
