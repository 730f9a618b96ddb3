<study name="seed000_paper" scene="../paper_sac_study.xml" seed="2026">
  <description>
    Seed 000's claim on its own plant under persistently exciting tracking: does the switching adaptive law (sac)
    track better than the constant-gain adaptive law of Slotine and Li because it adapts to
    the growing inertia H (1 - m exp(-eta t)), or because it applies more feedback? The
    baselines: Slotine-Li with sac's constant gain P = 30 (the seed's comparison), Slotine-Li
    and PD with P tuned per replicate until their RMS torque equals sac's within 1 %. Four
    levels of the inertia variation m (0: constant inertia), 30 replicates, each with its own
    initial attitude and rates and a sinusoidal disturbance torque per axis.
      tvsim study scenes/studies/seed000_paper.xml --out runs/seed000_paper --jobs 2
  </description>
  <!-- A persistently exciting trajectory: two sines per axis, six frequencies. The seed's own,
       one sine per axis, is the scene's default: run the study with the command-line options
       set xd_amp="0.2 0.2 0.1", set xd_omega="0.5 0.3 0.4", set xd_phase="0 1 1.5707963267948966"
       (docs/results.md). -->
  <set param="xd_amp" value="0.12 0.1 0.09 0.08 0.07 0.08"/>
  <set param="xd_omega" value="0.13 0.19 0.23 0.41 0.53 0.57"/>
  <set param="xd_phase" value="0 0 0 0 0 0"/>
  <factor param="m" values="0 0.08 0.3 0.6"/>
  <replicates count="30" first="1"/>
  <!-- per replicate, the same for every controller and level -->
  <uniform param="x0" low="-0.3 -0.3 -0.3" high="0.3 0.3 0.3"/>
  <uniform param="w0" low="-0.05 -0.05 -0.05" high="0.05 0.05 0.05"/>
  <uniform param="dist_amp" low="0 0 0" high="0.5 0.5 0.5"/>
  <uniform param="dist_omega" low="0.1 0.1 0.1" high="1 1 1"/>
  <uniform param="dist_phase" low="0 0 0" high="6.283185307179586 6.283185307179586 6.283185307179586"/>

  <controller name="sac" role="candidate">
    <set param="controller" value="sac"/>
  </controller>
  <!-- the seed's comparison: the same constant gain P = 30 -->
  <controller name="slotine_li_P30">
    <set param="controller" value="adaptive_slotine_li"/>
  </controller>
  <!-- the same tracking error: what does it cost? -->
  <controller name="slotine_li_same_error">
    <set param="controller" value="adaptive_slotine_li"/>
    <match param="P" metric="ctl.err_rms" low="5" high="500" tolerance="0.01" max_iterations="20"/>
  </controller>
  <!-- the same RMS torque: how well does it track? The RMS torque over a run is U-shaped in P
       (the initial transient's torque falls as P rises, the feedback's then rises): of two gains
       with the same torque the higher one tracks better, and the match takes it (root="highest"). -->
  <controller name="slotine_li_same_torque">
    <set param="controller" value="adaptive_slotine_li"/>
    <match param="P" metric="ctl.tau_rms" low="5" high="500" tolerance="0.01" max_iterations="20" root="highest"/>
  </controller>
  <controller name="pd_same_torque">
    <set param="controller" value="pd_attitude"/>
    <match param="P" metric="ctl.tau_rms" low="5" high="500" tolerance="0.01" max_iterations="20" root="highest"/>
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
