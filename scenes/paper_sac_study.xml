<tvsim title="Seed 000's plant for controlled comparisons: initial conditions, disturbance and gains as parameters">
  <description>
    The plant of scenes/paper_sac.xml (seed 000, section 2: H1(t) = H (1 - m exp(-eta t)), the
    Hdot w term neglected as in the seed) with everything a comparison varies exposed as a
    parameter: the controller and its gain P, the inertia variation m, the initial attitude
    x0 (Gibbs vector) and rates w0, a disturbance torque per body axis
    d_i = dist_amp_i sin(dist_omega_i t + dist_phase_i), and the desired trajectory. The
    studies in scenes/studies/ draw x0, w0 and the disturbance per replicate and tune the
    baselines' P to the candidate's torque.
      tvsim run scenes/paper_sac_study.xml --set controller=adaptive_slotine_li --set P=45
      tvsim study scenes/studies/seed000_paper.xml --out runs/seed000_paper
  </description>

  <param name="controller" value="sac" doc="sac | adaptive_slotine_li | pd_attitude | computed_torque_attitude"/>
  <param name="law" value="sat" doc="sac's switching law: sign (eq. 29) or sat (boundary layer, docs/math.md section 3)"/>
  <param name="Lambda" value="1" unit="1/s" doc="s = xt_dot + Lambda xt"/>
  <param name="P" value="30" unit="N m s" doc="constant part of kD (the whole gain of the baselines)"/>
  <param name="Gamma" value="200" doc="adaptation gain, ahat_dot = -Gamma Y^T s"/>
  <param name="m" value="0.08" doc="H1(0) = (1 - m) H"/>
  <param name="eta" value="0.2" unit="1/s" doc="rate of the inertia's growth"/>
  <param name="x0" value="0.3 -0.2 0.1" doc="initial attitude, Gibbs vector"/>
  <param name="w0" value="0 0 0" unit="rad/s" doc="initial body rates"/>
  <param name="dist_amp" value="0 0 0" unit="N m" doc="disturbance amplitude per body axis"/>
  <param name="dist_omega" value="0.5 0.5 0.5" unit="rad/s" doc="disturbance frequency per axis"/>
  <param name="dist_phase" value="0 0 0" unit="rad" doc="disturbance phase per axis"/>
  <param name="xd_amp" value="0.2 0.2 0.1" doc="desired trajectory: amplitudes (3 per sine term: x y z)"/>
  <param name="xd_omega" value="0.5 0.3 0.4" unit="rad/s" doc="desired trajectory: frequencies (3 per term)"/>
  <param name="xd_phase" value="0 1 1.5707963267948966" unit="rad" doc="desired trajectory: phases (3 per term)"/>
  <param name="period" value="0.01" unit="s" doc="control period"/>
  <param name="dt" value="0.005" unit="s" doc="integration step (RK4)"/>
  <param name="duration" value="60" unit="s"/>
  <param name="transient" value="10" unit="s" doc="metrics are taken after it"/>

  <!-- dt = 5 ms with RK4 and control every 10 ms (as the Bullet spacecraft scenes): the
       attitude dynamics are slow (closed-loop rates below 2 1/s), and the runs of a study are
       many. No torque limit: a study compares the laws at a matched torque budget instead
       (paper_sac.xml's 10 N m couples clip the constant-gain law). -->
  <physics dt="${dt}" duration="${duration}" plant="analytic"/>
  <analytic model="spacecraft_paper" name="sc" H="20 1.2 0.9 17 1.4 15" m="${m}" eta="${eta}"
            x0="${x0}" w0="${w0}" hdot_term="false"
            dist_amp="${dist_amp}" dist_omega="${dist_omega}" dist_phase="${dist_phase}"/>

  <!-- The gains of paper_sac.xml (why: there), ahat(0) = H / 2. -->
  <controller name="ctl" type="${controller}" body="sc" period="${period}"
              Lambda="${Lambda}" P="${P}" Gamma="${Gamma}" ahat0="10 0.6 0.45 8.5 0.7 7.5"
              law="${law}" phi="0.01" representation="gibbs" transient="${transient}"
              xd_offset="0 0 0" xd_amp="${xd_amp}" xd_omega="${xd_omega}" xd_phase="${xd_phase}"/>

  <log decimation="10" channels="sc.* ctl.*"/>
  <plot name="tracking" title="Attitude error" channels="ctl.err.*" ylabel="rad"/>
  <plot name="torque" title="Control torque (body axes)" channels="ctl.tau.*" ylabel="N m"/>
  <plot name="gain" title="Switching gain kappa (kD = P + kappa I)" channels="ctl.kappa" ylabel="N m s"/>
</tvsim>
