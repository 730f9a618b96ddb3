#include "engine/spec/element_catalog.h"

#include <stdexcept>

#include "engine/spec/spec.h"

namespace tvsim {

namespace {

using T = ParamType;

std::shared_ptr<const ParamDecls> decls(ParamDecls d) { return std::make_shared<const ParamDecls>(std::move(d)); }

ElementKind tank() {
  ElementKind k;
  k.name = "tank";
  k.summary = "a propellant tank on a link of a floating multibody: rigid fuel whose mass, centre of mass and "
              "inertia follow the fill, and slosh modes as links of their own";
  k.default_name = "";
  k.name_note = "thrusters, couples and pumps name it";
  k.link_rule = "the link the tank sits on (default: the base)";
  k.children = {"slosh"};
  k.params = decls(
      ParamDecls(k.summary)
          .choice("shape", {"sphere", "cylinder"}, "sphere", "sphere, or cylinder (axis along the tank frame's z)")
          .required("radius", T::Number, "m", "inner radius, > 0")
          .optional("length", T::Number, "m", "", "inner length of a cylinder, > 0 (required for cylinders, only for them)")
          .required("density", T::Number, "kg/m^3", "fuel density, > 0 (hydrazine: 1021)")
          .optional("fill_mass", T::Number, "kg", "", "initial fuel mass, >= 0 (give fill_mass or fill_fraction)")
          .optional("fill_fraction", T::Number, "1", "",
                    "initial fuel mass as a fraction of density x volume, in [0, 1] (or fill_mass)")
          .optional("pos", T::Numbers, "m", "0 0 0", "origin of the tank frame T in the link frame (the tank's centre)")
          .count(3)
          .optional("quat", T::Numbers, "1", "", "orientation of T in the link frame, w x y z (none: identity; or rpy)")
          .count(4)
          .optional("rpy", T::Numbers, "rad", "", "orientation of T as roll pitch yaw about x, y, z (or quat)")
          .count(3)
          .choice("model", {"constant_volume_sphere", "constant_density_sphere", "uniform_burn_cylinder"},
                  "(constant_density_sphere for a sphere, uniform_burn_cylinder for a cylinder)",
                  "rigid-fuel law: the fuel fills the sphere (density falls), a sphere of fuel at constant "
                  "density, or fills the cylinder (density falls)")
          .optional("settle_axis", T::Numbers, "1", "0 0 -1",
                    "T axes: where the liquid settles (against the thrust); pendulum bobs hang along it")
          .count(3)
          .optional("min_accel", T::Number, "m/s^2", "1e-4",
                    "floor of the acceleration that derived slosh parameters use, > 0")
          .optional("accel0", T::Number, "m/s^2", "0",
                    "acceleration assumed until the first step has measured one, >= 0 (0: what the loads "
                    "acting at t = 0 give the craft's centre of mass, gravity aside: thrusters, the scene's "
                    "loads, what the controllers command then; not contacts)")
          .choice("exhaust", {"proportional", "losses"}, "proportional",
                  "where burnt fuel leaves from: every part (rigid fuel, each slosh mass) in proportion to its "
                  "mass, or first what each slosh mass loses as the fill falls, the rest from the rigid fuel; "
                  "each with the velocity of the liquid it came from"));
  k.channels = {
      {"mass", "<body>.<name>.mass", "kg", "fuel mass in the tank (rigid part and slosh masses)", "", "", ""},
      {"burnt", "<body>.<name>.burnt", "kg", "fuel burnt so far (left the craft through thrusters)", "", "", ""},
  };
  k.drawables = {{"containers", "<body>.<name>",
                  "the tank as a translucent shell and its fuel as a liquid whose volume is the fill (mass / "
                  "capacity), settled along settle_axis"}};
  k.readouts = {{"fuel", "fuel <name>", "mass", " kg", "{:.2f}"}};
  return k;
}

ElementKind slosh() {
  ElementKind k;
  k.name = "slosh";
  k.parent = "tank";
  k.summary = "a slosh mode of its tank's fuel: a pendulum (spherical joint) or a spring-mass (prismatic joint), "
              "a link <tank>_<name> of the tank's body whose mass is taken from the fuel";
  k.default_name = "";
  k.name_note = "the mode's link is <tank>_<name>";
  k.link_rule = "the tank's";
  k.params = decls(
      ParamDecls(k.summary)
          .choice("type", {"pendulum", "spring"}, "", "pendulum (spherical joint) or spring (prismatic joint)")
          .optional("pos", T::Numbers, "m", "0 0 0", "T frame: the pendulum's pivot, or the spring mass's rest position")
          .count(3)
          .optional("mass_fraction", T::Number, "1", "", "slosh mass / fuel mass, in (0, 1) (required unless derived)")
          .optional("length", T::Number, "m", "",
                    "pendulum length, bob at length along settle_axis, > 0 (required for a pendulum unless derived)")
          .optional("stiffness", T::Number, "N/m", "",
                    "spring stiffness at the initial slosh mass (a spring takes stiffness or frequency)")
          .optional("frequency", T::Number, "rad/s", "", "spring natural frequency on a fixed hub (or stiffness)")
          .optional("axis", T::Numbers, "1", "1 0 0", "T frame: the spring's direction (lateral to the thrust)")
          .count(3)
          .optional("damping", T::Number, "N s/m or N m s/rad", "0",
                    "at the initial fill: spring [N s/m], pendulum [N m s/rad] (on the swing only, an internal "
                    "torque pair); kept as damping / mass while the fuel drains")
          .optional("damping_ratio", T::Number, "1", "", "springs: c = 2 zeta m omega instead of damping")
          .optional("derived", T::Boolean, "", "false",
                    "cylinder tanks: mass, length and frequency from the fill and the acceleration (NASA SP-106)")
          .optional("q0", T::Number, "m", "0", "spring: initial displacement")
          .optional("qd0", T::Number, "m/s", "0", "spring: initial rate")
          .optional("angle0", T::Numbers, "rad", "0 0 0", "pendulum: initial rotation vector, T axes")
          .count(3)
          .optional("w0", T::Numbers, "rad/s", "0 0 0", "pendulum: initial angular velocity, T axes")
          .count(3));
  k.channels = {
      {"mass", "<body>.<tank>.<name>.mass", "kg", "slosh mode mass", "", "", ""},
      {"k", "<body>.<tank>.<name>.k", "N/m", "slosh spring stiffness", "", "", "type=\"spring\""},
      {"length", "<body>.<tank>.<name>.length", "m", "slosh pendulum length", "", "", "type=\"pendulum\""},
      {"omega_fixed_hub", "<body>.<tank>.<name>.omega_fixed_hub", "rad/s",
       "slosh mode frequency on a hub held fixed: sqrt(k / m), or sqrt(a / L / 1.004) for a pendulum "
       "(a the acceleration that is not gravity; the bob's own inertia 0.004 m L^2)", "", "", ""},
      {"omega_coupled", "<body>.<tank>.<name>.omega_coupled", "rad/s",
       "slosh mode frequency with the rest of the craft free (a pendulum's lower one)", "", "", ""},
      {"omega_coupled_2", "<body>.<tank>.<name>.omega_coupled_2", "rad/s",
       "a slosh pendulum's higher coupled frequency (its second swing direction)", "", "", "type=\"pendulum\""},
  };
  k.drawables = {{"masses", "<body>.<tank>.<name>",
                  "the mode's mass as a sphere (of that mass at the fuel's density) at the bob or the spring mass, "
                  "with a line from the pivot or the spring's rest point"}};
  return k;
}

ElementKind thruster() {
  ElementKind k;
  k.name = "thruster";
  k.summary = "a thruster on a link: a force along direction at pos, on/off by a schedule, its mass flow "
              "mdot = throttle thrust / (isp g0) drawn from the named tanks";
  k.default_name = "";
  k.link_rule = "the link it pushes (default: the base)";
  k.params = decls(
      ParamDecls(k.summary)
          .optional("pos", T::Numbers, "m", "0 0 0", "the point of application, link frame")
          .count(3)
          .required("direction", T::Numbers, "1", "the force's direction, link frame (normalised; not zero)")
          .count(3)
          .required("thrust", T::Number, "N", "thrust at throttle 1, > 0")
          .required("isp", T::Number, "s", "specific impulse, > 0")
          .required("tanks", T::String, "", "the names of the tanks it draws from (declared before it), space-separated")
          .optional("throttle", T::Number, "1", "1", "throttle while the schedule is on, in [0, 1]")
          .optional("schedule", T::Numbers, "s", "",
                    "pairs of on and off times, strictly increasing (none: always on); each step's throttle is the "
                    "fraction of the step the schedule is on"));
  k.channels = {
      {"throttle", "<body>.<name>.throttle", "", "throttle (fraction of the step the engine is on)", "", "", ""},
      {"thrust", "<body>.<name>.thrust", "N", "thrust", "", "", ""},
      {"mdot", "<body>.<name>.mdot", "kg/s", "propellant mass flow", "", "", ""},
  };
  k.drawables = {{"plumes", "<body>.<name>", "while it fires: a plume from the nozzle along the exhaust"}};
  return k;
}

ElementKind thruster_couples() {
  ElementKind k;
  k.name = "thruster_couples";
  k.summary = "three thruster couples along the body axes (seed 000's actuator): the controller's base torque "
              "limited per axis, a minimum impulse bit, fuel drawn from tanks";
  k.default_name = "couples";
  k.link_rule = "the base";
  k.params = decls(
      ParamDecls(k.summary)
          .optional("torque_limit", T::Numbers, "N m", "(unlimited)", "per-axis limit of |tau|, > 0: 1 or 3 numbers")
          .optional("min_impulse", T::Numbers, "N m s", "0",
                    "a command whose impulse over one period is below this is not delivered: 1 or 3 numbers, >= 0")
          .optional("period", T::Number, "s", "(dt)", "the control period the minimum impulse is taken over, > 0")
          .optional("tanks", T::String, "", "", "the tanks it draws from, space-separated (none: no fuel is used)")
          .optional("isp", T::Number, "s", "", "specific impulse, > 0 (required with tanks)")
          .optional("arm", T::Numbers, "m", "1",
                    "per axis, the distance between a couple's two thrusters: 1 or 3 numbers, > 0 (with tanks)"));
  k.channels = {
      {"mdot", "<body>.<name>.mdot", "kg/s", "propellant mass flow of the couples", "", "", "with tanks"},
  };
  k.drawables = {{"plumes", "<body>.<name>.<axis><side>",
                  "per axis, two plumes at +-arm/2 along the next axis firing along the one after, throttle = "
                  "delivered torque / limit"}};
  return k;
}

ElementKind torque_actuator() {
  ElementKind k;
  k.name = "torque_actuator";
  k.summary = "a pure body torque (the paper's idealised actuator): the controller's base torque, optionally "
              "limited per axis";
  k.default_name = "torque";
  k.link_rule = "the base";
  k.params = decls(ParamDecls(k.summary)
                       .optional("limit", T::Numbers, "N m", "(unlimited)", "per-axis limit of |tau|, > 0: 1 or 3 numbers"));
  return k;
}

ElementKind pump() {
  ElementKind k;
  k.name = "pump";
  k.summary = "moves fuel between two tanks of one craft (the mass stays in the craft: momentum is kept)";
  k.default_name = "";
  k.link_rule = "-";
  k.params = decls(
      ParamDecls(k.summary)
          .required("from", T::String, "", "the tank it empties (declared before the pump)")
          .required("to", T::String, "", "the tank it fills (declared before the pump; not from)")
          .choice("law", {"constant", "first_order"}, "first_order",
                  "constant: mdot = rate; first_order: mdot = eta (target - m_to), never negative")
          .optional("rate", T::Number, "kg/s", "", "law=constant: the flow, > 0 (required)")
          .optional("eta", T::Number, "1/s", "", "law=first_order: the inverse time constant, > 0 (required)")
          .optional("target", T::Number, "kg", "(m_from + m_to at the start)",
                    "law=first_order: the mass the filled tank tends to, > 0; must fit in it")
          .optional("start", T::Number, "s", "0", "time the pump starts, >= 0")
          .optional("fit", T::Boolean, "", "false",
                    "fit H(t) = Hinf (1 - m exp(-eta t)) to the composite inertia after the run (metrics "
                    "<pump>.fit.{trace,xx,yy,zz}.{m,eta,Hinf,rel_rms})"));
  k.channels = {{"mdot", "<body>.<name>.mdot", "kg/s", "pumped mass flow from `from` to `to`", "", "", ""}};
  return k;
}

ElementKind sensor() {
  ElementKind k;
  k.name = "sensor";
  k.summary = "a measurement: the base's attitude or body rate with noise and bias (type attitude, rate), or "
              "joint encoders that quantise the joint positions a controller reads (type encoder)";
  k.default_name = "";
  k.name_note = "an encoder's defaults to encoder";
  k.link_rule = "the base (attitude, rate); - (encoder)";
  k.params = decls(
      ParamDecls(k.summary)
          .choice("type", {"attitude", "rate", "encoder"}, "",
                  "attitude: q_meas = q (x) exp((bias + n) / 2); rate: w_meas = w_B + bias + n; encoder: "
                  "q_meas = round(q / c) c")
          .optional("noise", T::Number, "rad or rad/s", "0",
                    "attitude, rate: standard deviation of n ~ N(0, noise^2) per axis (seeded), >= 0")
          .optional("bias", T::Numbers, "rad or rad/s", "0 0 0", "attitude, rate: constant bias, body axes")
          .count(3)
          .optional("period", T::Number, "s", "(dt)", "attitude, rate: sample period (held in between), > 0")
          .optional("counts", T::Integer, "1", "",
                    "encoder: counts per revolution, c = 2 pi / counts (0: exact; required with revolute joints)")
          .optional("resolution", T::Number, "m", "", "encoder: c of prismatic joints, > 0 (required with them)")
          .optional("joints", T::Numbers, "1", "(all actuated joints)", "encoder: 1-based numbers of the joints it reads"));
  k.channels = {
      {"q<c>", "<body>.<name>.q<c>", "", "measured base attitude quaternion, component <c>", "w x y z", "",
       "type=\"attitude\""},
      {"w<c>", "<body>.<name>.w<c>", "rad/s", "measured base angular velocity, <c> (body axes)", "x y z", "",
       "type=\"rate\""},
      {"joint_q<c>", "<body>.<name>.q<c>", "rad", "joint <c>'s position as the encoder reports it", "1..n", "m",
       "type=\"encoder\""},
  };
  return k;
}

ElementKind outflow() {
  ElementKind k;
  k.name = "outflow";
  k.summary = "a cylindrical container on a link whose liquid leaves through a spout at the rim by Torricelli's "
              "law, driven by the fill and the tilt; the link's mass properties follow the liquid";
  k.default_name = "outflow";
  k.link_rule = "required: the container's link";
  k.params = decls(
      ParamDecls(k.summary)
          .optional("R", T::Number, "m", "0.05", "inner radius, > 0")
          .optional("H", T::Number, "m", "0.2", "height, > 0")
          .optional("spout_area", T::Number, "m^2", "0.0001", "spout opening at the rim, > 0")
          .optional("Cd", T::Number, "1", "0.6", "discharge coefficient, > 0")
          .optional("rho", T::Number, "kg/m^3", "1000", "liquid density, > 0")
          .optional("h0", T::Number, "m", "(H / 2)", "initial fill height, 0 <= h0 <= H")
          .optional("pos", T::Numbers, "m", "0 0 0", "centre of the container's bottom, link frame")
          .count(3)
          .optional("axis", T::Numbers, "1", "0 0 1", "the container's axis towards the open top, link frame (not zero)")
          .count(3));
  k.channels = {
      {"mass", "<body>.<name>.mass", "kg", "liquid mass in the container", "", "", ""},
      {"h", "<body>.<name>.h", "m", "fill height", "", "", ""},
      {"head", "<body>.<name>.head", "m", "liquid head above the spout", "", "", ""},
      {"flow", "<body>.<name>.flow", "m^3/s", "volume flow out of the spout", "", "", ""},
  };
  k.drawables = {
      {"containers", "<body>.<name>", "the cup (open at the top) and its liquid with a horizontal free surface"},
      {"streams", "<body>.<name>",
       "while it pours, the jet from the rim's lowest point, falling freely, radius from continuity"},
  };
  k.readouts = {{"payload", "payload", "mass", " kg", "{:.3f}"}};
  return k;
}

ElementKind particles() {
  ElementKind k;
  k.name = "particles";
  k.summary = "a payload of rigid spheres in a container on a link (its <collision> walls), spilling under "
              "gravity and contact (Bullet stepping); the payload is what stays inside";
  k.default_name = "particles";
  k.link_rule = "required: the container's link";
  k.contact = true;
  k.rigid_bodies = "count";
  k.params = decls(
      ParamDecls(k.summary)
          .optional("count", T::Integer, "1", "200", "number of spheres, 1 to 100000 (at most what the lattice holds)")
          .optional("radius", T::Number, "m", "0.008", "sphere radius, > 0")
          .optional("density", T::Number, "kg/m^3", "1000", "sphere density, > 0")
          .optional("pos", T::Numbers, "m", "0 0 0", "bottom centre of the container's inner region, link frame")
          .count(3)
          .required("size", T::Numbers, "m", "inner size of the region (a box, link axes); each > the diameter")
          .count(3)
          .optional("friction", T::Number, "1", "0.3",
                    "friction coefficient, >= 0 (Bullet multiplies the two bodies': walls and ground have 0.5)")
          .optional("restitution", T::Number, "1", "0", "restitution, >= 0")
          .optional("rolling_resistance", T::Number, "1", "1",
                    "rolling resistance of a spilled particle (fallen below the container), >= 0: the rolling and "
                    "spinning torque of a contact is at most this x radius x the normal force (Bullet multiplies it "
                    "by the other surface's friction: 0.5 on the ground); until then the particles roll freely")
          .optional("sleep", T::Boolean, "", "false",
                    "particles slower than sleep_speed and sleep_rate for 2 s stop being integrated until touched")
          .optional("sleep_speed", T::Number, "m/s", "0.01", "sleep threshold of the speed, > 0 (only with sleep)")
          .optional("sleep_rate", T::Number, "rad/s", "1", "sleep threshold of the angular rate, > 0 (only with sleep)"));
  k.channels = {
      {"inside", "<body>.<name>.inside", "", "particles inside the container", "", "", ""},
      {"mass", "<body>.<name>.mass", "kg", "mass of the particles inside the container", "", "", ""},
      {"asleep", "<body>.<name>.asleep", "", "particles sleeping", "", "", ""},
  };
  k.drawables = {{"spheres", "<body>.<name>", "every particle as a sphere of its radius where Bullet has it"}};
  k.readouts = {{"particles", "<name> in the container", "inside", " / <count>", "{:.0f}"},
                {"payload", "payload", "mass", " kg", "{:.3f}"}};
  return k;
}

ElementKind prescribed_motion() {
  ElementKind k;
  k.name = "prescribed_motion";
  k.summary = "drives a prismatic joint (actuated=\"false\", a leaf link) along a path r(t) with the force its "
              "own equation of motion asks for, plus a drift correction";
  k.default_name = "prescribed";
  k.link_rule = "required: the slider's link";
  k.params = decls(
      ParamDecls(k.summary)
          .choice("path", {"sine", "inertia"}, "",
                  "sine: r = offset + amplitude sin(2 pi frequency t + phase); inertia: r = sqrt((I(t) - I_rest) / m) "
                  "so that the inertia about the axis is I(t) = I0 + I1 sin(w_I t + I_phase)")
          .optional("offset", T::Number, "m", "0", "path=sine: offset")
          .optional("amplitude", T::Number, "m", "0", "path=sine: amplitude")
          .optional("frequency", T::Number, "Hz", "0", "path=sine: frequency, >= 0")
          .optional("phase", T::Number, "rad", "0", "path=sine: phase")
          .optional("I0", T::Number, "kg m^2", "", "path=inertia: mean inertia, > 0 (required)")
          .optional("I1", T::Number, "kg m^2", "0", "path=inertia: amplitude of I(t)")
          .optional("w_I", T::Number, "rad/s", "0", "path=inertia: angular frequency of I(t)")
          .optional("I_phase", T::Number, "rad", "0", "path=inertia: phase of I(t)")
          .optional("I_rest", T::Number, "kg m^2", "0",
                    "path=inertia: everything else's inertia about the axis, >= 0; I0 - |I1| - I_rest > 0")
          .optional("kp", T::Number, "1/s^2", "4e4", "drift correction's position gain, >= 0")
          .optional("kd", T::Number, "1/s", "400", "drift correction's rate gain, >= 0"));
  k.channels = {
      {"r_des", "<body>.<name>.r_des", "m", "the path's position r_des(t)", "", "", ""},
      {"r_err", "<body>.<name>.r_err", "m", "the joint's position less the path's", "", "", ""},
      {"F", "<body>.<name>.F", "N", "the force that drives the joint", "", "", ""},
  };
  return k;
}

ElementKind joint_dynamics() {
  ElementKind k;
  k.name = "joint_dynamics";
  k.summary = "logs, for every actuated joint k, the effective inertia and the disturbance it sees: "
              "I_k qdd_k = tau_k - friction_k + d_k with the other joints' held torques";
  k.default_name = "joint_dynamics";
  k.link_rule = "-";
  k.params = decls(ParamDecls(k.summary));
  k.channels = {
      {"I", "<body>.link<c>.I", "kg m^2", "effective inertia joint <c> sees", "1..n", "kg", ""},
      {"d", "<body>.link<c>.d", "N m", "disturbance joint <c> sees (other joints' held torques, gravity, coupling)",
       "1..n", "N", ""},
  };
  return k;
}

ElementKind multibody() {
  ElementKind k;
  k.name = "multibody";
  k.summary = "the channels every <multibody> declares: its joints, its base, its composite mass properties, "
              "momentum and energy";
  k.params = decls(ParamDecls(k.summary));
  k.channels = {
      {"q", "<body>.<joint>.q", "rad", "joint position", "", "m", "1-dof joints"},
      {"qd", "<body>.<joint>.qd", "rad/s", "joint velocity", "", "m/s", "1-dof joints"},
      {"tau", "<body>.<joint>.tau", "N m", "joint torque delivered (the command after the effort limit)", "", "N",
       "actuated 1-dof joints"},
      {"joint_q<c>", "<body>.<joint>.q<c>", "", "joint rotation quaternion (link frame), component <c>", "w x y z",
       "", "spherical joints"},
      {"joint_w<c>", "<body>.<joint>.w<c>", "rad/s", "joint angular velocity, <c> (link frame)", "x y z", "",
       "spherical joints"},
      {"base.<c>", "<body>.base.<c>", "m", "base position, <c> (world)", "x y z", "", "floating base"},
      {"base.q<c>", "<body>.base.q<c>", "", "base attitude quaternion world_R_base, component <c>", "w x y z", "",
       "floating base"},
      {"base.v<c>", "<body>.base.v<c>", "m/s", "base velocity, <c> (world)", "x y z", "", "floating base"},
      {"base.w<c>", "<body>.base.w<c>", "rad/s", "base angular velocity, <c> (body axes)", "x y z", "", "floating base"},
      {"base.tau_<c>", "<body>.base.tau_<c>", "N m", "torque delivered on the base, <c> (body axes)", "x y z", "",
       "floating base"},
      {"mass", "<body>.mass", "kg", "total mass", "", "", ""},
      {"com.<c>", "<body>.com.<c>", "m", "centre of mass, <c> (world)", "x y z", "", ""},
      {"I.<c>", "<body>.I.<c>", "kg m^2", "composite inertia about the centre of mass, <c> (body axes)",
       "xx yy zz xy xz yz", "", ""},
      {"L.<c>", "<body>.L.<c>", "kg m^2/s", "angular momentum about the centre of mass, <c> (world)", "x y z", "", ""},
      {"energy", "<body>.energy", "J", "mechanical energy (kinetic, gravity and springs)", "", "", ""},
  };
  return k;
}

std::string replace_all(std::string s, std::string_view from, std::string_view to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
  return s;
}

ElementKind reaction_wheels() {
  ElementKind k;
  k.name = "reaction_wheels";
  k.summary = "a set of reaction wheels on a link of a floating multibody (balanced or simple-jitter wheels) and "
              "the attitude actuator that allocates a controller's base torque to them";
  k.default_name = "";
  k.link_rule = "the link the wheels sit on (default: the base)";
  k.children = {"wheel"};
  k.params = decls(
      ParamDecls(k.summary)
          .optional("allocate", T::Boolean, "", "true",
                    "take the controllers' base torque: u = -G^+ (tau_c + w x h_w), clipped per wheel")
          .optional("gyro_compensation", T::Boolean, "", "true",
                    "add w x h_w to the command, so that the hub sees the commanded torque as a rigid body would"));
  k.channels = {
      {"h.<c>", "<body>.<name>.h.<c>", "N m s", "the wheels' spin momentum sum h_i g_i, <c> (base axes)", "x y z", "", ""},
  };
  return k;
}

ElementKind wheel() {
  ElementKind k;
  k.name = "wheel";
  k.parent = "reaction_wheels";
  k.summary = "one reaction wheel of its set: a rotor spinning about an axis fixed in the link, driven by a motor";
  k.default_name = "";
  k.link_rule = "the set's";
  k.params = decls(
      ParamDecls(k.summary)
          .required("axis", T::Numbers, "1", "spin axis g, link frame (normalised; not zero)")
          .count(3)
          .optional("pos", T::Numbers, "m", "0 0 0", "the wheel's centre, link frame")
          .count(3)
          .required("mass", T::Number, "kg", "rotor mass, >= 0 (carried by the link at pos)")
          .required("spin_inertia", T::Number, "kg m^2", "Js, about the spin axis, > 0")
          .optional("transverse_inertia", T::Number, "kg m^2", "(Js / 2)",
                    "Jt, about an axis across g through the centre, >= 0 (a massless wheel needs it given)")
          .optional("max_torque", T::Number, "N m", "0", "motor torque limit, >= 0 (0: none)")
          .optional("max_speed", T::Number, "rad/s", "0",
                    "speed limit relative to the link, >= 0 (0: none); no torque that spins it faster")
          .optional("viscous", T::Number, "N m s/rad", "0", "viscous friction coefficient, >= 0")
          .optional("coulomb", T::Number, "N m", "0", "Coulomb friction torque, >= 0")
          .optional("coulomb_linear_below", T::Number, "rad/s", "0.001",
                    "below this speed the Coulomb friction is linear in the speed, > 0")
          .optional("static_imbalance", T::Number, "kg m", "0", "Us, simple jitter's static imbalance, >= 0")
          .optional("dynamic_imbalance", T::Number, "kg m^2", "0", "Ud, simple jitter's dynamic imbalance, >= 0")
          .optional("dynamic_phase", T::Number, "rad", "0", "angle of the dynamic imbalance after the static one")
          .optional("speed0", T::Number, "rad/s", "0", "initial speed relative to the link (|speed0| <= max_speed)")
          .optional("theta0", T::Number, "rad", "0", "initial wheel angle (with an imbalance)"));
  k.channels = {
      {"speed", "<body>.<set>.<name>.speed", "rad/s", "wheel speed relative to the link", "", "", ""},
      {"h", "<body>.<set>.<name>.h", "N m s", "spin momentum about the wheel's axis", "", "", ""},
      {"torque", "<body>.<set>.<name>.torque", "N m", "motor torque applied over the step", "", "", ""},
      {"friction", "<body>.<set>.<name>.friction", "N m", "friction torque (at the last stage evaluated)", "", "", ""},
  };
  return k;
}

ElementKind imu() {
  ElementKind k;
  k.name = "imu";
  k.summary = "an inertial measurement unit on a link: a rate gyro (angle random walk, bias instability, rate "
              "random walk) and an accelerometer (velocity random walk, bias walk), each at its own rate";
  k.default_name = "";
  k.link_rule = "the link it is fixed to (default: the base)";
  k.params = decls(
      ParamDecls(k.summary)
          .optional("pos", T::Numbers, "m", "0 0 0", "the sensor point, link frame")
          .count(3)
          .optional("quat", T::Numbers, "1", "1 0 0 0", "sensor frame in the link frame, w x y z (unit; or rpy)")
          .count(4)
          .optional("rpy", T::Numbers, "rad", "0 0 0", "sensor frame in the link frame, roll pitch yaw (or quat)")
          .count(3)
          .optional("gyro_rate", T::Number, "Hz", "(1 / dt)", "gyro sample rate, > 0, at most 1 / dt")
          .optional("accel_rate", T::Number, "Hz", "(1 / dt)", "accelerometer sample rate, > 0, at most 1 / dt")
          .optional("gyro_arw", T::Number, "rad/s^(1/2)", "0", "angle random walk N, >= 0")
          .optional("gyro_bias_instability", T::Number, "rad/s", "0",
                    "bias instability: the Allan deviation's minimum of a first-order Gauss-Markov bias, >= 0")
          .optional("gyro_bias_time", T::Number, "s", "100", "the Gauss-Markov bias's correlation time Tc, > 0")
          .optional("gyro_rrw", T::Number, "rad/s^(3/2)", "0", "rate random walk K, >= 0")
          .optional("gyro_bias", T::Numbers, "rad/s", "0 0 0", "constant turn-on bias, sensor axes")
          .count(3)
          .optional("accel_noise", T::Number, "m/s^(3/2)", "0", "velocity random walk, >= 0")
          .optional("accel_bias", T::Numbers, "m/s^2", "0 0 0", "constant bias, sensor axes")
          .count(3)
          .optional("accel_bias_walk", T::Number, "m/s^(5/2)", "0", "bias random walk, >= 0"));
  k.channels = {
      {"gyro.<c>", "<body>.<name>.gyro.<c>", "rad/s", "measured angular velocity, <c> (sensor axes)", "x y z", "", ""},
      {"accel.<c>", "<body>.<name>.accel.<c>", "m/s^2", "measured specific force, <c> (sensor axes)", "x y z", "", ""},
  };
  return k;
}

ElementKind rcs() {
  ElementKind k;
  k.name = "rcs";
  k.summary = "commanded on/off thrusters on the base of a floating multibody (a reaction control system), fired by "
              "pulse-width modulation of a torque, with momentum dumping of the craft's reaction wheels";
  k.default_name = "";
  k.link_rule = "the base";
  k.children = {"jet"};
  k.params = decls(
      ParamDecls(k.summary)
          .required("period", T::Number, "s", "the firing window, >= dt")
          .optional("min_impulse", T::Number, "N s", "0", "minimum impulse bit: a shorter firing does not happen, >= 0")
          .optional("remainder", T::Boolean, "", "false", "carry an on-time below the minimum impulse to the next window")
          .optional("command", T::Boolean, "", "true",
                    "take the controllers' base torque (false: only dump the wheels' momentum)")
          .optional("dump_gain", T::Number, "1/s", "0", "momentum dumping: tau_dump = -dump_gain h_w, >= 0")
          .optional("dump_start", T::Number, "N m s", "0", "dumping starts when |h_w| exceeds this, >= 0")
          .optional("dump_stop", T::Number, "N m s", "0", "and stops when |h_w| falls below this, <= dump_start")
          .optional("force_scale", T::Number, "m", "1", "the weight of net force against torque error in the allocation, > 0")
          .required("isp", T::Number, "s", "specific impulse, > 0")
          .required("tanks", T::String, "", "the tanks the jets draw from, space-separated"));
  k.channels = {
      {"tau.<c>", "<body>.<name>.tau.<c>", "N m", "mean torque delivered over the window, <c> (base axes)", "x y z", "", ""},
      {"dumping", "<body>.<name>.dumping", "", "1 while dumping the wheels' momentum, else 0", "", "", ""},
  };
  return k;
}

ElementKind jet() {
  ElementKind k;
  k.name = "jet";
  k.parent = "rcs";
  k.summary = "one thruster of its RCS: a force of constant magnitude along a fixed direction at a point of the base, "
              "on or off";
  k.default_name = "";
  k.link_rule = "the set's";
  k.params = decls(ParamDecls(k.summary)
                       .required("pos", T::Numbers, "m", "point of application, base frame")
                       .count(3)
                       .required("direction", T::Numbers, "1", "direction of the force, base frame (normalised; not zero)")
                       .count(3)
                       .required("thrust", T::Number, "N", "thrust when on, > 0"));
  k.channels = {
      {"throttle", "<body>.<set>.<name>.throttle", "", "fraction of the step the jet is on", "", "", ""},
  };
  return k;
}

}  // namespace

std::string ChannelDecl::describe(std::string_view component) const {
  return replace_all(description, "<c>", component);
}

std::string ElementKind::name_rule() const {
  std::string s = default_name.empty() ? "required" : "default " + default_name;
  return name_note.empty() ? s : s + " (" + name_note + ")";
}

const ChannelDecl& ElementKind::channel(std::string_view key) const {
  for (const auto& c : channels)
    if (c.key == key) return c;
  throw std::logic_error("element kind '" + name + "' declares no channel '" + std::string(key) +
                         "' (engine/spec/element_catalog.cc)");
}

const std::vector<ElementKind>& element_catalog() {
  static const std::vector<ElementKind> kinds{
      tank(),    slosh(),   thruster(), thruster_couples(), torque_actuator(),   pump(),
      sensor(),  reaction_wheels(), wheel(), rcs(), jet(), imu(), outflow(), particles(), prescribed_motion(),
      joint_dynamics(),
  };
  return kinds;
}

const ElementKind* find_element_kind(std::string_view name) {
  for (const auto& k : element_catalog())
    if (k.name == name) return &k;
  return nullptr;
}

const ElementKind& element_kind(std::string_view name) {
  if (const ElementKind* k = find_element_kind(name)) return *k;
  throw std::logic_error("no element kind '" + std::string(name) + "' in the catalog (engine/spec/element_catalog.cc)");
}

std::vector<std::string> element_kind_names() {
  std::vector<std::string> out;
  for (const auto& k : element_catalog()) out.push_back(k.name);
  return out;
}

const ElementKind& body_channels() {
  static const ElementKind k = multibody();
  return k;
}

void declare_element(ElementSpec& el) {
  if (const ElementKind* k = find_element_kind(el.kind))
    if (!el.params.declarations()) el.params.declare(k->params);
  for (ElementSpec& c : el.children) declare_element(c);
}

std::string channel_pattern_glob(std::string_view pattern) {
  std::string out;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '<') {
      const size_t close = pattern.find('>', i);
      if (close != std::string_view::npos) {
        out += '*';
        i = close;
        continue;
      }
    }
    out += pattern[i];
  }
  return out;
}

}  // namespace tvsim
