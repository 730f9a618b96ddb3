<sweep name="bad_param" scene="single_link_pd.xml">
  <grid param="kp" values="1 2"/>
  <normal param="stiffness" mean="1" sd="0.1"/>
</sweep>
