<tvsim title="Seed 000: switching adaptive attitude control of a spacecraft with time-varying inertia">
  <param name="controller" value="sac" doc="sac | adaptive_slotine_li | pd_attitude | computed_torque_attitude"/>
  <param name="law" value="sat" doc="switching law: sign (eq. 29) or sat (eq. 30, the seed's figures)"/>
  <param name="Lambda" value="1" unit="1/s" doc="s = xt_dot + Lambda xt"/>
  <param name="P" value="30" unit="N m s" doc="constant part of kD (and the whole gain of the baselines)"/>
  <param name="Gamma" value="200" doc="adaptation gain, ahat_dot = -Gamma Y^T s"/>
  <param name="m" value="0.08" doc="H1(0) = (1 - m) H"/>
  <param name="torque_limit" value="10" unit="N m" doc="per-axis saturation of the thruster couples"/>
  <physics dt="0.001" duration="60" plant="analytic"/>
  <analytic model="spacecraft_paper" name="sc" H="20 1.2 0.9 17 1.4 15" m="${m}" eta="0.2"
            x0="0.3 -0.2 0.1" w0="0 0 0" hdot_term="false" torque_limit="${torque_limit}"/>
  <controller name="ctl" type="${controller}" body="sc" period="0.001"
              Lambda="${Lambda}" P="${P}" Gamma="${Gamma}" ahat0="10 0.6 0.45 8.5 0.7 7.5"
              law="${law}" phi="0.01" representation="gibbs" transient="10"
              xd_offset="0 0 0" xd_amp="0.2 0.2 0.1" xd_omega="0.5 0.3 0.4" xd_phase="0 1 1.5707963267948966"/>
  <log decimation="10" channels="sc.* ctl.*"/>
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
