<sweep name="paper_sac_m_gamma" scene="../paper_sac.xml">
  <description>Seed 000's SAC on its analytic plant: the inertia-variation depth m against
    the adaptation gain Gamma, 3 x 3 cases (the plant has no noise: one run per point).
      tvsim sweep scenes/sweeps/paper_sac_m_gamma.xml --out runs/paper_sac_m_gamma</description>
  <grid param="m" values="0.04 0.08 0.16"/>
  <grid param="Gamma" values="100 200 400"/>
</sweep>
