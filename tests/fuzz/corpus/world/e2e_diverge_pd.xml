<tvsim title="A PD loop whose gain makes RK4 diverge within a few steps, before the tracking transient ends">
  <physics dt="0.001" duration="1" gravity="0 0 -9.81" integrator="rk4"/>
  <multibody name="pendulum" base="fixed">
    <base pos="0 0 1"/>
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="0.5"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.0833333333333333 0.0833333333333333 1e-4"/>
    </link>
  </multibody>
  <controller name="ctl" type="pd" body="pendulum" period="0.001" Kp="1e12" Kd="0"
              amplitude="0.1" frequency="1" transient="0.5"/>
  <log decimation="1" channels="*"/>
</tvsim>
