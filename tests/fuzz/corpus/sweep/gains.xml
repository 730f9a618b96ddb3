<sweep name="gains" scene="single_link_pd.xml" seed="7">
  <description>2 gains x 2 seeds, the mean inertia dispersed uniformly: 4 cases.</description>
  <grid param="kp" values="100 400"/>
  <uniform param="I0" low="2.5" high="3.5"/>
  <seeds count="2"/>
  <metrics names="ctl.e1_rms ctl.tau1_peak"/>
</sweep>
