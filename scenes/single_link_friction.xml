<tvsim title="Seed 001: can the Taylor law's regressor identify the friction? (single link, eq. 27)">
  <description>
    The seed's single link, eq. (21), with the Taylor-series adaptive law estimating the
    friction coefficients as constant parameters (the seed's eq. 27: phi = (I, fv, fc), true
    fv = 0.01 N m s, fc = 3 N m), to measure whether the run can tell them apart from the
    other estimates. The controller publishes the condition number of the (normalised) Gram
    matrix of its regressor over the run, ctl.gram_cond, the same without the friction
    columns, ctl.gram_cond_no_friction, and the variance inflation factors ctl.fvhat_vif,
    ctl.fchat_vif (docs/math.md section 5). By default the inertia is constant and there is
    no disturbance (I1 = d0 = 0), the most favourable case; I1 = 1.5 and d0 = 120 give the
    seed's plant.
      tvsim run scenes/single_link_friction.xml
      tvsim compare --table friction-identifiability     (regressors p, r and excitations)
  </description>
  <param name="I1" value="0" unit="kg m^2" doc="inertia variation: I(t) = 3 + I1 sin(4 pi t)"/>
  <param name="d0" value="0" unit="N m" doc="disturbance amplitude: d(t) = d0 sin(3 pi t)"/>
  <param name="amplitude" value="0.5" unit="rad" doc="q_d = offset + amplitude sin(2 pi frequency t)"/>
  <param name="frequency" value="0.5" unit="Hz"/>
  <param name="offset" value="0" unit="rad"/>
  <param name="duration" value="20" unit="s"/>

  <physics dt="0.0001" duration="${duration}" plant="analytic" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="${I1}" w_I="12.566370614359172"
            d0="${d0}" w_d="9.42477796076938" fv="0.01" fc="3"/>

  <!-- The gains of single_link_taylor.xml, and for the friction entries those of
       twolink_experiment_friction.xml: initial estimates 0, boxes fv in 0 +- 1, fc in 0 +- 10,
       gains 1000 (fv: its column qd is 0.9 correlated with fc's sgn(qr_dot), so the slow direction of the pair needs it) and 1000 (fc). U: the seed's eq. (28). -->
  <controller name="ctl" type="taylor_adaptive" period="0.001"
              model="single_link" friction="adapted" Kv="100" Lambda="20"
              p="2" r="2" T="0.002" gamma_d="3e4 3e6"
              khat0="3 0 0" khat0_gamma="100 1000 1000" khat1_gamma="1e4 0 0"
              khat0_rho="3 0 0" khat0_sigma="2 1 10" khat1_sigma="30" lhat0_sigma="200" lhat1_sigma="2000"
              K1="0.002" K2="1.9" K3="0.085" robustness="eq28"
              offset="${offset}" amplitude="${amplitude}" frequency="${frequency}" transient="2"/>

  <log decimation="100" channels="link* ctl.*"/>
  <plot name="friction_estimates" title="Friction estimates (true fv = 0.01, fc = 3)" channels="ctl.fvhat ctl.fchat"/>
  <plot name="gram_cond" title="Condition number of the regressor's Gram matrix" channels="ctl.gram_cond" yscale="log"/>
</tvsim>
