<tvsim title="Spacecraft whose inertia grows by moving fuel outward: H(t) = H (1 - m exp(-eta t))">
  <description>
    Seed 000's time-varying inertia made genuine: 12 kg of hydrazine is pumped from a central
    tank into six outer tanks with first-order pumps (mdot = eta (target - m_B), eta = 0.2 1/s).
    The outer tanks sit at +-0.572 m on x, +-0.468 m on y and +-0.660 m on z, chosen so that
    every diagonal entry of the composite inertia about the COM grows by the same fraction:
    H(t) = H_inf (1 - m exp(-eta t)) with m = 0.08. The tanks use the constant-volume
    sphere model (inertia linear in the fuel mass), the central tank and the outer ones have
    the same radius, so the fuel's own sphere inertia is the same at t = 0 and at t = inf and
    the symmetric layout keeps the COM at the hub's centre; hence the composite inertia is
    exactly affine in exp(-eta t). The pump "px" fits H(t) = H_inf (1 - m exp(-eta t)) by
    least squares to the logged composite inertia (trace and each diagonal entry) and
    publishes px.fit.*.m, .eta, .Hinf, .rel_rms in summary.json.
    The controller (pd_attitude by default, or sac) tracks seed 000's Gibbs trajectory from
    seed 000's initial attitude (Gibbs vector 0.3 -0.2 0.1) through three thruster couples
    with a per-axis torque limit (no minimum impulse, no fuel drawn, so the fuel's motion is
    the only time variation). The problem is scenes/paper_sac.xml scaled to this craft:
    its inertia is 1.889 times the paper's (trace 98.2 against 52 kg m^2), and P, Gamma, the
    initial estimate (half of H_inf) and the torque limit are scaled by the same factor, so
    that on the paper's idealised plant the closed loop would be the same; what differs is
    the plant itself (Hdot w is present, as it must be, and the fuel moves for real).
      tvsim run scenes/spacecraft_transfer.xml --set controller=sac
  </description>

  <param name="controller" value="pd_attitude" doc="pd_attitude | sac | adaptive_slotine_li | computed_torque_attitude"/>
  <param name="eta" value="0.2" unit="1/s" doc="pump rate constant (seed 000: eta = 0.2)"/>

  <physics dt="0.01" duration="60" gravity="0 0 0" integrator="rk4" seed="3"/>

  <multibody name="sc" base="floating">
    <base pos="0 0 0" quat="0.936585811581694 0.280975743474508 -0.187317162316339 0.093658581158169" angular_velocity="0 0 0">
      <!-- Dry hub: 150 kg, inertia about its COM with small products of inertia. -->
      <inertial mass="150" com="0 0 0" inertia="30 0.4 -0.3 35 0.5 25"/>
      <!-- The tanks and their fuel are drawn from the <tank> elements. -->
      <visual type="mesh" file="../assets/meshes/spacecraft_bus.obj"/>
    </base>
    <!-- Hydrazine, 1021 kg/m^3; each tank holds 17.5 kg. -->
    <tank name="c"  radius="0.16" density="1021" fill_mass="12" model="constant_volume_sphere"/>
    <tank name="px" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0.5722085 0 0"/>
    <tank name="mx" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="-0.5722085 0 0"/>
    <tank name="py" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 0.4676825 0"/>
    <tank name="my" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 -0.4676825 0"/>
    <tank name="pz" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 0 0.6603925"/>
    <tank name="mz" radius="0.16" density="1021" fill_mass="0" model="constant_volume_sphere" pos="0 0 -0.6603925"/>
    <pump name="pump_px" from="c" to="px" law="first_order" eta="${eta}" target="2" fit="true"/>
    <pump name="pump_mx" from="c" to="mx" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_py" from="c" to="py" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_my" from="c" to="my" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_pz" from="c" to="pz" law="first_order" eta="${eta}" target="2"/>
    <pump name="pump_mz" from="c" to="mz" law="first_order" eta="${eta}" target="2"/>
    <thruster_couples name="rcs" torque_limit="18.9"/>
    <sensor name="gyro" type="rate" noise="1e-4" bias="0 0 0" period="0.1"/>
  </multibody>

  <!-- Gains of scenes/paper_sac.xml scaled by the inertia ratio 1.889: Lambda = 1 (a rate,
       not scaled), P = 30 x 1.889 = 56.7 N m s, Gamma = 200 x 1.889 = 378, ahat0 = H_inf / 2
       (H_inf from the pump's fit: 32.74 38.18 27.31 on the diagonal, the hub's products),
       torque limit 10 x 1.889 = 18.9 N m. The control period is 10 ms (1 ms in the paper's
       scene). Metrics after the 10 s transient. -->
  <controller name="ctl" type="${controller}" body="sc" period="0.01"
              Lambda="1" P="56.7" Gamma="378" ahat0="16.37 0.2 -0.15 19.09 0.25 13.655"
              law="sat" phi="0.01" representation="gibbs" transient="10"
              xd_offset="0 0 0" xd_amp="0.2 0.2 0.1" xd_omega="0.5 0.3 0.4" xd_phase="0 1 1.5707963267948966"/>

  <log decimation="10" channels="sc.* ctl.*"/>
  <!-- The outside view, and an inside view with the bus hidden: the fuel moving from the
       central tank into the six outer ones. -->
  <camera name="main" mode="follow" body="sc" track="com" fit="0.8" eye="3 -3 2" width="640" height="480" period="0.5"/>
  <camera name="inside" mode="follow" body="sc" track="com" eye="1.4 -1.6 1.0" width="640" height="480" period="0.5">
    <overlay name="hide" value="sc"/>
    <overlay name="fuel" value="true"/>
  </camera>
  <plot name="inertia" title="Composite inertia about the COM (body axes)" channels="sc.I.xx sc.I.yy sc.I.zz"/>
  <plot name="tanks" title="Fuel in the tanks" channels="sc.c.mass sc.px.mass sc.py.mass sc.pz.mass"/>
  <plot name="momentum" title="Angular momentum about the COM (world)" channels="sc.L.*"/>
  <plot name="tracking" title="Attitude error" channels="ctl.err.*"/>
</tvsim>
