<tvsim title="Soak: the analytic single link under PD for a long time">
  <description>Millions of steps of a cheap plant: the soak test checks that resident
    memory stays flat and that the log and summary are complete.</description>
  <param name="duration" value="2500" unit="s" doc="simulated time"/>
  <physics dt="0.001" duration="${duration}" integrator="rk4" plant="analytic" seed="1"/>
  <analytic model="single_link" name="arm" I0="3" I1="1" d0="20"/>
  <controller name="ctl" type="pd" body="arm" period="0.002" Kp="400" Kd="40"
              amplitude="0.5" frequency="1" transient="0.1"/>
  <log decimation="10000" channels="*"/>
</tvsim>
