<sweep name="spacecraft_slosh" scene="../spacecraft_slosh.xml" seed="1">
  <description>The slosh spacecraft's slew and burn under the PD baseline and SAC, for
    three burn lengths (how much hydrazine drains, and so how much the inertia and the
    slosh masses change), with the burn's start dispersed uniformly over 55..65 s, over 8
    seeds of the gyro and star-tracker noise: 48 cases.
      tvsim sweep scenes/sweeps/spacecraft_slosh.xml --out runs/spacecraft_slosh --jobs 2</description>
  <grid param="controller" values="pd_attitude sac"/>
  <grid param="burn_end" values="80 100 120"/>
  <uniform param="burn_start" low="55" high="65"/>
  <seeds count="8"/>
  <metrics names="ctl.err_rms ctl.err_peak ctl.err_final ctl.tau_peak ctl.tau_rms"/>
</sweep>
