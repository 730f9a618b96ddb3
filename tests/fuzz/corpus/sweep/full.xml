<sweep name="full" scene="s.xml" seed="7">
  <description>every element</description>
  <set param="duration" value="5"/>
  <grid param="kp" values="100 200 400"/>
  <grid param="eta" from="0.1" to="1" count="4"/>
  <grid param="lam" from="1e-3" to="1" count="3" scale="log"/>
  <grid param="gravity" values="0 0 -9.81; 0 0 -1.62"/>
  <uniform param="I0" low="2.5" high="3.5"/>
  <uniform param="pos" low="0 0 0" high="1 1 1"/>
  <normal param="q0" mean="0" sd="0.1" low="-0.3" high="0.3"/>
  <loguniform param="fv" low="1e-3" high="1e-1"/>
  <inertia param="J" diag="10 12 15" moment_sd="0.05" angle_sd="0.1"/>
  <inertia param="K" inertia="2 0.1 0 3 0 4"/>
  <seeds count="8" first="1"/>
  <metrics names="ctl.e1_rms ctl.tau1_*"/>
</sweep>
