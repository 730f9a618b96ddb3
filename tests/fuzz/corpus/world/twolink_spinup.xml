<tvsim title="Seed 001 two-link arm: link 2 spun up by 4 N m">
  <param name="plant" value="analytic" doc="analytic (Bullet version planned)"/>
  <param name="u2" value="4" unit="N m" doc="constant torque on joint 2"/>
  <physics dt="0.001" duration="10" plant="${plant}"/>
  <analytic model="two_link" name="arm" p1="3.4" p2="0.4" p3="0.3" fv="0 0.2" fc="0 0" u2="${u2}"/>
  <controller name="hold" type="pd" period="0.002" joints="1" Kp="2000" Kd="200" transient="3"/>
  <log decimation="2" channels="arm.* hold.*"/>
  <plot name="rates" title="Joint rates" channels="arm.qd1 arm.qd2" ylabel="rad/s"/>
  <plot name="link1_inertia" title="I(t) seen by link 1 (eq. 34)" channels="arm.link1.I" ylabel="kg m^2"/>
  <plot name="link1_disturbance" title="d(t) seen by link 1 (eq. 35)" channels="arm.link1.d" ylabel="N m"/>
  <plot name="energy" title="Kinetic energy" channels="arm.E" ylabel="J"/>
</tvsim>
