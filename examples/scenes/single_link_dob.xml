<tvsim title="Single link with time-varying inertia, disturbance-observer controller (plugin)">
  <description>
    Seed 001's single link (tvsim's scenes/single_link_taylor.xml: I(t) = 3 + 1.5 sin(4 pi t)
    kg m^2, d(t) = 120 sin(3 pi t) N m, friction) tracking q_d = 0.5 sin(pi t) rad with the
    example plugin's "dob" controller. Run it with the plugin's path:
      tvsim run single_link_dob.xml --set plugin=$PWD/build/libdob_controller.so --allow-root build
  </description>
  <param name="plugin" value="libdob_controller.so" doc="path of the plugin library"/>
  <param name="plant" value="analytic" doc="analytic (eq. 21, RK4) | bullet (sliding mass on Bullet, RK4)"/>
  <plugin library="${plugin}"/>

  <physics dt="0.0001" duration="2" plant="${plant}" integrator="rk4"/>
  <analytic model="single_link" name="link" I0="3" I1="1.5" w_I="12.566370614359172"
            d0="120" w_d="9.42477796076938" fv="0.01" fc="3"/>
  <multibody name="link_bt" base="fixed">
    <link name="arm" parent="base">
      <joint name="joint1" type="revolute" axis="0 0 1" viscous="0.01" coulomb="3"/>
      <inertial mass="1" com="0 0 0" diag="0.6 0.6 0.999"/>
    </link>
    <link name="slider" parent="arm">
      <joint name="r" type="prismatic" axis="1 0 0" actuated="false"/>
      <inertial mass="2" com="0 0 0" diag="0.001 0.001 0.001"/>
      <prescribed_motion name="slide" path="inertia" I0="3" I1="1.5" w_I="12.566370614359172" I_rest="1.0"/>
    </link>
    <joint_dynamics/>
  </multibody>
  <load name="d" type="joint_torque" body="link_bt" link="arm">
    <sine offset="0" amplitude="120" frequency="1.5" phase="0"/>
  </load>

  <controller name="ctl" type="dob" period="0.001" I0="3" L="200" Kp="2000" Kd="100"
              amplitude="0.5" frequency="0.5" transient="0.5"/>
  <log decimation="10" channels="link* ctl.*"/>
  <plot name="tracking_error" title="Tracking error" channels="ctl.e1" ylabel="rad"/>
  <plot name="disturbance_estimate" title="Lumped disturbance estimate" channels="ctl.what link*.d" ylabel="N m"/>
</tvsim>
