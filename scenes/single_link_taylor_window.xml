<tvsim title="Seed 001, section 5: the Taylor window spanning several control periods">
  <description>
    The seed's single link, eq. (21) (single_link_taylor.xml), with the Taylor-series adaptive
    law of eqs. (25)-(28), p = r = 2, controlled every 1 ms, and an estimation window T that
    spans several control periods. With T = period the local time s = t - t0 is 0 at every
    update, so the k1 s qr_ddot term and lhat1's adaptation vanish and the law is a re-based
    first-order one; with T = 5, 10, 20 periods the estimates are lines in s over the window,
    as the seed intends, and the robustness term must cover the larger residues.
      tvsim run scenes/single_link_taylor_window.xml --set T=0.01
      tvsim compare --table taylor-window        (T = 1, 5, 10, 20 periods, both plants)
  </description>
  <param name="T" value="0.005" unit="s" doc="estimation window (a whole number of control periods here)"/>
  <param name="period" value="0.001" unit="s" doc="control period (zero-order hold)"/>
  <param name="plant" value="analytic" doc="analytic (eq. 21, RK4) | bullet (sliding mass on Bullet, RK4)"/>

  <!-- Both plants step at 0.1 ms (10 steps per control period). -->
  <physics dt="0.0001" duration="5" plant="${plant}" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="1.5" w_I="12.566370614359172"
            d0="120" w_d="9.42477796076938" fv="0.01" fc="3"/>
  <!-- The Bullet twin (plant=bullet): a link turning about z (gravity along the axis, so no
       gravity torque) with a 2 kg slider on a radial prismatic joint that is not actuated;
       <prescribed_motion> drives it along r(t) = sqrt((I(t) - I_rest) / m), so that the
       inertia about the axis is I_rest + m r^2 = 3 + 1.5 sin(4 pi t) kg m^2 for real
       (r from 0.5 to 1.32 m). I_rest = 0.999 (link) + 0.001 (slider about its COM) = 1.0.
       A point mass moving radially gives exactly d(I qd)/dt = tau: eq. (21). Joint 1 has
       the seed's friction, and d(t) is a joint torque load. -->
  <multibody name="link_bt" base="fixed">
    <link name="arm" parent="base">
      <joint name="joint1" type="revolute" axis="0 0 1" viscous="0.01" coulomb="3"/>
      <inertial mass="1" com="0 0 0" diag="0.6 0.6 0.999"/>
      <visual type="box" size="1.5 0.05 0.05" pos="0.75 0 0"/>
    </link>
    <link name="slider" parent="arm">
      <joint name="r" type="prismatic" axis="1 0 0" actuated="false"/>
      <inertial mass="2" com="0 0 0" diag="0.001 0.001 0.001"/>
      <visual type="sphere" radius="0.06" rgba="0.9 0.5 0.2 1"/>
      <prescribed_motion name="slide" path="inertia" I0="3" I1="1.5" w_I="12.566370614359172" I_rest="1.0"/>
    </link>
    <joint_dynamics/>
  </multibody>
  <load name="d" type="joint_torque" body="link_bt" link="arm">
    <sine offset="0" amplitude="120" frequency="1.5" phase="0"/>
  </load>

  <!-- Gains as in single_link_taylor.xml (Kv = 100, Lambda = 20, gamma = 100 1e4,
       gamma_d = 3e4 3e6, the same boxes), so that only T differs. The robustness term
       follows T through the bounds of section 3 of the seed (taylor_adaptive.h):
       cp = sup |Iddot| = 1.5 (4 pi)^2 = 236.9 kg m^2/s^2 and cd = sup |dddot| = 120 (3 pi)^2
       = 10658 N m/s^2 give K1 = cp T^2 / 2, K2 = cp T, K3 = cd T^2 / 2: at T = 1 ms
       U = 1.2e-4 |qr_ddot| + 0.12 |qd + qr_dot| + 0.0053, at T = 20 ms
       U = 0.047 |qr_ddot| + 2.4 |qd + qr_dot| + 2.1 (N m). -->
  <controller name="ctl" type="taylor_adaptive" period="${period}"
              model="single_link" fv="0.01" fc="3" Kv="100" Lambda="20"
              p="2" r="2" T="${T}" gamma="100 1e4" gamma_d="3e4 3e6"
              khat0_rho="3" khat0_sigma="2" khat1_sigma="30" lhat0_sigma="200" lhat1_sigma="2000"
              proj_q="4" proj_eps="0.1" cp="236.87" cd="10658"
              amplitude="0.5" frequency="0.5" transient="0.5"/>

  <log decimation="10" channels="link* ctl.*"/>
  <plot name="tracking_error" title="Tracking error" channels="ctl.e1" ylabel="rad"/>
  <plot name="control_effort" title="Control effort" channels="ctl.tau1" ylabel="N m"/>
  <plot name="inertia_estimate" title="I(t) and its estimate" channels="link*.I ctl.Ihat" ylabel="kg m^2"/>
  <plot name="disturbance_estimate" title="d(t) and its estimate" channels="link*.d ctl.dhat" ylabel="N m"/>
  <plot name="robustness_term" title="Robustness gain U" channels="ctl.U" ylabel="N m"/>
</tvsim>
