<study name="seed000_growth" scene="../spacecraft_growth.xml" seed="2027">
  <description>
    Seed 000 put to the test on a genuine Bullet spacecraft whose inertia grows exactly in the
    seed's form H (1 - m exp(-eta t)) (fuel pumped outward with a first-order flow,
    scenes/spacecraft_growth.xml), under persistently exciting tracking, for m = 0, 0.08, 0.3
    and 0.6, 30 replicates (random initial attitude and rates, a random sine disturbance torque
    per body axis). The candidate is the switching adaptive law (sac); the baselines are the
    constant-gain adaptive law of Slotine and Li with sac's P (the seed's comparison), Slotine-Li
    with P tuned per replicate to sac's RMS tracking error (then: what does that error cost in
    torque?) and to sac's RMS torque (then: how well does it track?), and PD at sac's RMS torque.
      tvsim study scenes/studies/seed000_growth.xml --out runs/seed000_growth --jobs 2
    A reduced run (CI): --replicates 2 --set duration=12.
  </description>
  <!-- Each level: the pumped mass per outer tank (16.667 m kg) and the hub's inertia
       R diag((1 - m) (50, 42, 36) - 1.5) R^T, so that H(0) = (1 - m) H and H(inf) = H. At m = 0
       the pumps start after the run (a pump's target must be positive): nothing moves. -->
  <factor name="m" param="m">
    <level value="0">
      <set param="target" value="1"/>
      <set param="pump_start" value="1e6"/>
      <set param="hub_inertia" value="46.4143147 3.18073221 1.50676685 41.5298008 2.7148946 35.5558844"/>
    </level>
    <level value="0.08">
      <set param="target" value="1.33333333"/>
      <set param="pump_start" value="0"/>
      <set param="hub_inertia" value="42.5811696 2.92627363 1.38622551 38.0874167 2.49770303 32.5914137"/>
    </level>
    <level value="0.3">
      <set param="target" value="5"/>
      <set param="pump_start" value="0"/>
      <set param="hub_inertia" value="32.0400203 2.22651254 1.0547368 28.6208606 1.90042622 24.4391191"/>
    </level>
    <level value="0.6">
      <set param="target" value="10"/>
      <set param="pump_start" value="0"/>
      <set param="hub_inertia" value="17.6657259 1.27229288 0.602706742 15.7119203 1.08595784 13.3223538"/>
    </level>
  </factor>
  <replicates count="30" first="1"/>
  <uniform param="rpy0" low="-0.5 -0.5 -0.5" high="0.5 0.5 0.5"/>
  <uniform param="w0" low="-0.05 -0.05 -0.05" high="0.05 0.05 0.05"/>
  <uniform param="dist_ax" low="0" high="1"/>
  <uniform param="dist_ay" low="0" high="1"/>
  <uniform param="dist_az" low="0" high="1"/>
  <uniform param="dist_fx" low="0.02" high="0.15"/>
  <uniform param="dist_fy" low="0.02" high="0.15"/>
  <uniform param="dist_fz" low="0.02" high="0.15"/>
  <uniform param="dist_px" low="0" high="6.283185307179586"/>
  <uniform param="dist_py" low="0" high="6.283185307179586"/>
  <uniform param="dist_pz" low="0" high="6.283185307179586"/>

  <controller name="sac" role="candidate">
    <set param="controller" value="sac"/>
  </controller>
  <controller name="slotine_li_same_P">
    <set param="controller" value="adaptive_slotine_li"/>
  </controller>
  <controller name="slotine_li_same_error">
    <set param="controller" value="adaptive_slotine_li"/>
    <match param="P" metric="ctl.err_rms" low="10" high="1000" tolerance="0.01" max_iterations="20"/>
  </controller>
  <!-- the same RMS torque: how well does it track? The RMS torque over a run is U-shaped in P
       (the initial transient's torque falls as P rises, the feedback's then rises): of two gains
       with the same torque the higher one tracks better, and the match takes it (root="highest"). -->
  <controller name="slotine_li_same_torque">
    <set param="controller" value="adaptive_slotine_li"/>
    <match param="P" metric="ctl.tau_rms" low="10" high="1000" tolerance="0.01" max_iterations="20" root="highest"/>
  </controller>
  <controller name="pd_same_torque">
    <set param="controller" value="pd_attitude"/>
    <match param="P" metric="ctl.tau_rms" low="10" high="1000" tolerance="0.01" max_iterations="20" root="highest"/>
  </controller>

  <metric name="ctl.err_rms" better="lower"/>
  <metric name="ctl.err_peak" better="lower"/>
  <metric name="ctl.tau_rms" better="lower"/>
  <metric name="ctl.tau_peak" better="lower"/>
  <metric name="ctl.tau_tv_rate" better="lower"/>
  <metric name="ctl.kappa_s_to_P_s" better="none"/>  <!-- descriptive: sac's extra feedback -->
  <metric name="ctl.kappa_active" better="none"/>
  <statistics confidence="0.95" method="t"/>
</study>
