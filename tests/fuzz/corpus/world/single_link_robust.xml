<tvsim title="Seed 001, section 5: single link with time-varying inertia, robust switching law">
  <param name="Kv" value="100" unit="N m s/rad" doc="velocity-error gain, shared with single_link_taylor.xml"/>
  <param name="Lambda" value="20" unit="1/s" doc="ev = e_dot + Lambda e"/>
  <param name="period" value="0.001" unit="s" doc="control period (zero-order hold)"/>
  <param name="plant" value="analytic" doc="analytic (eq. 21, RK4) | bullet (sliding mass on Bullet, RK4)"/>
  <physics dt="0.0001" duration="5" plant="${plant}" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="1.5" w_I="12.566370614359172"
            d0="120" w_d="9.42477796076938" fv="0.01" fc="3"/>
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
  <controller name="ctl" type="robust_switching" period="${period}"
              Ihat="3" fv="0.01" fc="3" Kv="${Kv}" Lambda="${Lambda}"
              Us_qrdd="1.5" Us_qd="18.8" Us_const="120"
              amplitude="0.5" frequency="0.5" transient="0.5"/>
  <log decimation="10" channels="link* ctl.*"/>
  <plot name="fig1_position_velocity" title="Angular position and velocity" channels="link*.q* link*.qd*"/>
  <plot name="fig1_tracking_error" title="Tracking error" channels="ctl.e1" ylabel="rad"/>
  <plot name="fig2_inertia" title="Time-varying moment of inertia" channels="link*.I" ylabel="kg m^2"/>
  <plot name="fig2_disturbance" title="Time-varying disturbance" channels="link*.d" ylabel="N m"/>
  <plot name="fig3_control_effort" title="Control effort (robust law)" channels="ctl.tau1" ylabel="N m"/>
</tvsim>
