<tvsim title="Seed 000: switching adaptive attitude control of a spacecraft with time-varying inertia">
  <description>
    The seed's simulation (section 4) on its own plant (docs/math.md section 2): a rigid spacecraft
    with H1(t) = H (1 - m exp(-eta t)), eta = 0.2, m = 0.08, the Hdot w term neglected as in
    the seed, tracking a Gibbs-vector trajectory with the switching adaptive control of
    eqs. (15), (26), (30) (saturated switching law). The same scene runs the baselines:
      tvsim run scenes/paper_sac.xml --set controller=adaptive_slotine_li
      tvsim run scenes/paper_sac.xml --set controller=pd_attitude
      tvsim run scenes/paper_sac.xml --set controller=computed_torque_attitude   (oracle)
      tvsim run scenes/paper_sac.xml --set law=sign                              (eq. 29)
  </description>

  <param name="controller" value="sac" doc="sac | adaptive_slotine_li | pd_attitude | computed_torque_attitude"/>
  <param name="law" value="sat" doc="switching law: sign (eq. 29) or sat (eq. 30, the seed's figures)"/>
  <param name="Lambda" value="1" unit="1/s" doc="s = xt_dot + Lambda xt"/>
  <param name="P" value="30" unit="N m s" doc="constant part of kD (and the whole gain of the baselines)"/>
  <param name="Gamma" value="200" doc="adaptation gain, ahat_dot = -Gamma Y^T s"/>
  <param name="m" value="0.08" doc="H1(0) = (1 - m) H"/>
  <param name="torque_limit" value="10" unit="N m" doc="per-axis saturation of the thruster couples"/>

  <physics dt="0.001" duration="60" plant="analytic"/>

  <!-- What the seed prints (the OCR of its table is garbled): eta = 0.2, m = 0.08 and,
       probably, Lambda = 20 I. What tvsim chooses (docs/math.md section 3):
       H = [[20, 1.2, 0.9], [1.2, 17, 1.4], [0.9, 1.4, 15]] kg m^2 (a small-spacecraft size,
         full tensor so that all six regressor columns matter);
       x(0) = (0.3, -0.2, 0.1) (Gibbs vector), w(0) = 0; against x_d(0) that is a 0.91 rad
         initial attitude error.
       torque_limit = 10 N m per axis: three thruster couples. With these gains the SAC
         command stays below it (peak 9.2 N m measured), so the limit never binds for SAC;
         the constant-gain baseline peaks at 11.2 N m and is clipped. -->
  <analytic model="spacecraft_paper" name="sc" H="20 1.2 0.9 17 1.4 15" m="${m}" eta="0.2"
            x0="0.3 -0.2 0.1" w0="0 0 0" hdot_term="false" torque_limit="${torque_limit}"/>

  <!-- Gains:
       Lambda = 1 rather than the seed's probable 20: with a 0.91 rad initial error, the
         sliding surface s = 0 asks for xt_dot = -Lambda xt, i.e. body rates of ~2 Lambda |xt|
         (~18 rad/s at Lambda = 20), which needs torques of order 1e3-1e4 N m (measured:
         1e4 N m peaks, and the Gibbs vector passes near its singularity at pi). Lambda = 1
         keeps the slew within what 10 N m thruster couples deliver.
       P = 30 N m s: near x = 0, J^-1 = 2 I and H* = J^-T H J^-1 ~ 4 H ~ 70 kg m^2, so the
         s-loop decays at P / H* ~ 0.4 1/s, and the initial command J^T (Y ahat - P s) is
         about 0.5 x 30 x 0.45 ~ 7 N m.
       Gamma = 200: the parameter error converges on a time scale of tens of seconds for this
         x_d (its accelerations are ~0.1 rad/s^2, a weak excitation); Gamma = 1000 converges
         faster but the early transient (large s) throws the estimates about and the torque
         peaks at 30-40 N m; Gamma = 100 is too slow to beat the constant-gain law.
       ahat(0) = a / 2 (docs/math.md): H11 H12 H13 H22 H23 H33 = 10 0.6 0.45 8.5 0.7 7.5.
       phi = 0.01 W: boundary width of sat(sigma / phi); sigma = s^T Y ahat is ~1e-2..1 W in
         the transient, so the smoothing acts only near sigma = 0, where the sign law chatters.
       x_d(t) = (0.2 sin(0.5 t), 0.2 sin(0.3 t + 1), 0.1 cos(0.4 t)) (docs/math.md's example).
       transient = 10 s: metrics (RMS and peak error) are taken after it. -->
  <controller name="ctl" type="${controller}" body="sc" period="0.001"
              Lambda="${Lambda}" P="${P}" Gamma="${Gamma}" ahat0="10 0.6 0.45 8.5 0.7 7.5"
              law="${law}" phi="0.01" representation="gibbs" transient="10"
              xd_offset="0 0 0" xd_amp="0.2 0.2 0.1" xd_omega="0.5 0.3 0.4" xd_phase="0 1 1.5707963267948966"/>

  <log decimation="10" channels="sc.* ctl.*"/>

  <!-- The seed's figures 3-10 (ctl.err.* is the rotation vector of the attitude error,
       body relative to desired: roll, pitch, yaw for small errors), then torque and gain. -->
  <plot name="fig3_roll_error" title="Roll tracking error" channels="ctl.err.x" ylabel="rad"/>
  <plot name="fig4_pitch_error" title="Pitch tracking error" channels="ctl.err.y" ylabel="rad"/>
  <plot name="fig5_yaw_error" title="Yaw tracking error" channels="ctl.err.z" ylabel="rad"/>
  <plot name="fig6_roll_rate_error" title="Roll rate tracking error" channels="ctl.rate_err.x" ylabel="rad/s"/>
  <plot name="fig7_pitch_rate_error" title="Pitch rate tracking error" channels="ctl.rate_err.y" ylabel="rad/s"/>
  <plot name="fig8_yaw_rate_error" title="Yaw rate tracking error" channels="ctl.rate_err.z" ylabel="rad/s"/>
  <plot name="fig9_parameter_errors_diagonal" title="Adaptation errors, H11 H22 H33"
        channels="ctl.aerr.H11 ctl.aerr.H22 ctl.aerr.H33" ylabel="kg m^2"/>
  <plot name="fig10_parameter_errors_products" title="Adaptation errors, H12 H13 H23"
        channels="ctl.aerr.H12 ctl.aerr.H13 ctl.aerr.H23" ylabel="kg m^2"/>
  <plot name="torque" title="Control torque (body axes)" channels="ctl.tau.*" ylabel="N m"/>
  <plot name="gain" title="Switching gain kappa (kD = P + kappa I)" channels="ctl.kappa" ylabel="N m s"/>
  <plot name="lyapunov" title="Lyapunov function V" channels="ctl.V" ylabel="J"/>
  <plot name="inertia_factor" title="v(t) = 1 - m exp(-eta t)" channels="sc.v"/>
</tvsim>
