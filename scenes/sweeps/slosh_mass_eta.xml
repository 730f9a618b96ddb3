<sweep name="slosh_mass_eta" scene="../spacecraft_slosh.xml" seed="1">
  <description>Issue 6's campaign on the sloshing spacecraft: SAC (gains of the scene) reading
    the noisy star tracker and gyro, over three fills of the two tanks (8, 15, 25 kg each:
    pendulum slosh masses 2.4, 4.5, 7.5 kg, and the derived spring mode with them) x two rate
    constants of the pumps into the central tank (eta = 0.05, 0.2 1/s: the 4 kg move with time
    constant 10 s, i.e. still moving at the burn's start, or 2.5 s) x 8 seeds of the sensor
    noise: 48 cases.
      tvsim sweep scenes/sweeps/slosh_mass_eta.xml --out runs/slosh_mass_eta --jobs 2</description>
  <set param="controller" value="sac"/>
  <set param="attitude_sensor" value="star"/>
  <set param="rate_sensor" value="gyro"/>
  <grid param="fill" values="8 15 25"/>
  <grid param="eta" values="0.05 0.2"/>
  <seeds count="8"/>
  <metrics names="ctl.err_rms ctl.err_peak ctl.err_final ctl.tau_peak ctl.tau_rms ctl.aerr_final ctl.aerr_final_rel"/>
</sweep>
