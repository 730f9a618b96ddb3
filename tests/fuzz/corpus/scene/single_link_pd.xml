<tvsim title="Single link (analytic) under joint PD: the campaign tests' base scene">
  <description>Seed 001's single link with time-varying inertia and disturbance, tracking
    q_d = 0.5 sin(2 pi t) under PD. Cheap (an ODE with two states), so campaigns of it
    run in a fraction of a second per case. Very large gains make the sampled loop
    unstable, which the tests use as a diverging case.</description>
  <param name="kp" value="400" unit="N m/rad" doc="proportional gain"/>
  <param name="kd" value="40" unit="N m s/rad" doc="derivative gain"/>
  <param name="I0" value="3" unit="kg m^2" doc="mean inertia"/>
  <param name="d0" value="20" unit="N m" doc="disturbance amplitude"/>
  <param name="duration" value="0.5" unit="s" doc="simulated time"/>
  <param name="controller" value="pd" doc="controller type"/>
  <physics dt="0.001" duration="${duration}" integrator="rk4" plant="analytic" seed="3"/>
  <analytic model="single_link" name="arm" I0="${I0}" I1="1" d0="${d0}"/>
  <controller name="ctl" type="${controller}" body="arm" period="0.002" Kp="${kp}" Kd="${kd}"
              amplitude="0.5" frequency="1" transient="0.1"/>
  <log decimation="10" channels="*"/>
</tvsim>
