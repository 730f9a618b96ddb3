// SceneSpec: everything a scene file says, as plain data. Parsing never touches Bullet and
// building never touches XML; a test can fill a SceneSpec in code. Every element keeps
// the file and line it came from, so errors found while building still name the line.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tvsim/source.h"
#include "tvsim/types.h"
#include "tvsim/params.h"

namespace tvsim {

// ---------------------------------------------------------------- physics
enum class Integrator {
  Auto,    // Rk4 for scenes without contact, Bullet's own step with contact
  Rk4,     // tvsim's classical RK4 over Bullet's forward dynamics (fixed step dt)
  Dopri5,  // tvsim's adaptive Dormand-Prince 5(4) over Bullet's forward dynamics, output every dt
  Bullet,  // btMultiBodyDynamicsWorld::stepSimulation(dt, 0): semi-implicit Euler, contact
};
enum class PlantKind { Bullet, Analytic };
// Bullet stepping's broadphase: a bounding-volume tree (btDbvtBroadphase, Bullet's default,
// unbounded) or sweep and prune over a cube of half-width broadphase_extent
// (bt32BitAxisSweep3: exact boxes, fastest for many small objects close together).
enum class Broadphase { Tree, Sweep };

struct PhysicsSpec {
  double dt = 1e-3;                          // [s] physics step
  double duration = 1.0;                     // [s] simulated time
  Vec3 gravity{0.0, 0.0, -9.81};             // [m/s^2] world frame (z up)
  std::uint64_t seed = 0;
  Integrator integrator = Integrator::Auto;
  double rtol = 1e-10, atol = 1e-12;         // Dopri5 tolerances
  double max_coordinate_velocity = 1e4;      // [rad/s or m/s] Bullet's per-coordinate clamp
  bool velocity_clamp_fails = false;         // reaching the clamp fails the run (else an event)
  double broadphase_margin = 0.02;           // [m] growth of bounding boxes for the broadphase (Bullet stepping)
  Broadphase broadphase = Broadphase::Tree;   // Bullet stepping
  double broadphase_extent = 1000.0;         // [m] Sweep: half-width of the cube about the origin it sorts in
  int solver_iterations = 10;                // contact solver iterations per step (Bullet stepping)
  PlantKind plant = PlantKind::Bullet;
  SourceLoc loc;
};

// ---------------------------------------------------------------- geometry
// A triangle mesh given by its vertices instead of a file (an MJCF model's compiled mesh).
struct MeshData {
  std::vector<Vec3> vertices;              // [m] in the geometry's frame
  std::vector<std::array<int, 3>> faces;   // vertex indices, counter-clockwise seen from outside
};

struct GeometrySpec {
  enum class Kind { Box, Sphere, Cylinder, Capsule, Mesh, Plane };
  Kind kind = Kind::Box;
  Vec3 size = Vec3::Ones();        // Box: full extents [m]
  double radius = 0.1;             // Sphere, Cylinder, Capsule [m]
  double length = 0.2;             // Cylinder, Capsule: along the local z axis [m]
  std::string mesh;                // Mesh: absolute path, resolved against the scene file
  std::shared_ptr<const MeshData> mesh_data;  // Mesh: the triangles themselves (then mesh names where they came from)
  Vec3 scale = Vec3::Ones();       // Mesh scale
  Pose origin;                     // in the owning link's frame
  Vec4 rgba{0.7, 0.7, 0.7, 1.0};   // colour; a mesh's own material colours win unless set
  bool rgba_set = false;
  bool convex_hull = false;        // Mesh used as a collision shape: its convex hull
  SourceLoc loc;
};

// ---------------------------------------------------------------- multibody trees
struct InertialSpec {
  double mass = 1.0;                  // [kg]
  Vec3 com = Vec3::Zero();            // [m] in the link frame
  Mat3 inertia = Mat3::Identity();    // [kg m^2] about com, link-frame axes; full symmetric
  SourceLoc loc;
};

enum class JointType { Revolute, Prismatic, Spherical, Fixed };

struct JointSpec {
  std::string name;
  JointType type = JointType::Revolute;
  // The link frame in its parent's frame at q = 0 (the joint sits at the link frame origin).
  Pose origin;
  Vec3 axis{0.0, 0.0, 1.0};           // unit axis in the link frame (revolute, prismatic)
  bool limited = false;
  double lower = 0.0, upper = 0.0;    // [rad or m] position stops when limited
  double restitution = 0.0;           // coefficient of restitution at a stop, in [0, 1]
  double viscous = 0.0;               // [N m s/rad or N s/m] damping
  double coulomb = 0.0;               // [N m or N] dry friction (MJCF frictionloss)
  double stiffness = 0.0;             // [N m/rad or N/m] joint spring: tau = -stiffness (q - spring_ref)
  double spring_ref = 0.0;            // [rad or m]
  double armature = 0.0;              // [kg m^2 or kg] added joint-space inertia (rotor inertia)
  double effort_limit = 0.0;          // [N m or N] |commanded torque| clipped to it; 0 = none
  double velocity_limit = 0.0;        // [rad/s or m/s] actuator velocity limit; 0 = none
  double q0 = 0.0, qd0 = 0.0;         // initial position and rate
  Quat q0_spherical = Quat::Identity();
  Vec3 w0_spherical = Vec3::Zero();   // [rad/s] in the link frame
  bool actuated = true;               // appears in Plant::q() and takes controller torques
  SourceLoc loc;
};

struct LinkSpec {
  std::string name;
  int parent = -1;                    // index into MultibodySpec::links, -1 = the base
  JointSpec joint;
  InertialSpec inertial;
  std::vector<GeometrySpec> visuals;
  std::vector<GeometrySpec> collisions;
  SourceLoc loc;
};

// The most joint degrees of freedom a multibody may have (the scene reader refuses more):
// Bullet keeps a dense dofs x dofs matrix of scratch per multibody (8 dofs^2 bytes).
inline constexpr long kMaxJointDofs = 4096;

struct MultibodySpec {
  std::string name;
  bool fixed_base = true;
  InertialSpec base_inertial;
  Pose base_pose;                      // world_T_base
  Vec3 base_linear_velocity = Vec3::Zero();   // [m/s] world frame
  Vec3 base_angular_velocity = Vec3::Zero();  // [rad/s] body frame
  std::vector<GeometrySpec> base_visuals;
  std::vector<GeometrySpec> base_collisions;
  std::vector<LinkSpec> links;         // parents come before children
  std::string source;                  // the model file it was imported from (URDF, MJCF), "" = the scene
  SourceLoc loc;

  long joint_dofs() const {  // the links' joint degrees of freedom (revolute, prismatic 1; spherical 3; fixed 0)
    long n = 0;
    for (const auto& l : links) n += l.joint.type == JointType::Spherical ? 3 : l.joint.type == JointType::Fixed ? 0 : 1;
    return n;
  }

  int link_index(const std::string& link) const {  // -1 = base, -2 = not found
    if (link.empty() || link == "base") return -1;
    for (size_t i = 0; i < links.size(); ++i) if (links[i].name == link) return int(i);
    return -2;
  }
};

// ---------------------------------------------------------------- time functions
// A vector-valued function of time: constant, sine, or a table (linear interpolation,
// held constant outside the table).
struct TimeFunction {
  enum class Kind { Constant, Sine, Table };
  Kind kind = Kind::Constant;
  VecX offset;                 // Constant value, or Sine offset
  VecX amplitude;              // Sine: offset + amplitude sin(2 pi f t + phase)
  double frequency = 0.0;      // [Hz]
  double phase = 0.0;          // [rad]
  std::vector<double> times;   // Table [s], strictly increasing
  std::vector<VecX> values;    // Table rows
  SourceLoc loc;

  int size() const;
  VecX eval(double t) const;
};

// ---------------------------------------------------------------- loads
struct LoadSpec {
  enum class Kind { Force, Torque, JointTorque };
  enum class Frame { World, Body };
  std::string name;
  Kind kind = Kind::Torque;
  std::string body;            // multibody name
  std::string link;            // link name, "" = base (Force, Torque); joint's link for JointTorque
  Frame frame = Frame::World;  // axes of the force or torque vector
  Vec3 point = Vec3::Zero();   // Force: application point in the link frame [m]
  TimeFunction f;              // [N], [N m]; size 3, or 1 for JointTorque
  SourceLoc loc;
};

// ---------------------------------------------------------------- controllers, plugins
struct ControllerSpec {
  std::string name;
  std::string type;            // registry name, e.g. "pd", "sac"
  std::string body;            // the plant it controls ("" = the first)
  double period = 0.0;         // [s]; 0 = every physics step
  ParamMap params;             // typed parameters, each with its line
  SourceLoc loc;
};

struct PluginSpec {
  std::string path;            // absolute path of the shared library
  SourceLoc loc;
};

// ---------------------------------------------------------------- outputs
struct LogSpec {
  std::vector<std::string> channels{"*"};  // glob patterns ('*', '?') over channel names
  long decimation = 1;                     // log every n-th step
  double rate = 0.0;                       // [Hz] > 0: sample at this rate instead (engine/io/log_schedule.h)
  std::vector<std::string> formats{"csv"}; // "csv" (log.csv) and/or "hdf5" (log.h5)
  SourceLoc loc;
};

struct CameraSpec {
  enum class Mode { Fixed, LookAt, Follow };
  std::string name;
  Mode mode = Mode::Fixed;
  int width = 640, height = 480;          // [px]
  double period = 0.05;                   // [s] simulated time between frames
  double fovy = 0.785398163397448;        // [rad] vertical field of view
  Vec3 eye{3.0, -3.0, 2.0};               // [m] Fixed/LookAt: world; Follow: offset from target
  Vec3 target = Vec3::Zero();             // [m] Fixed: world point looked at
  Vec3 up{0.0, 0.0, 1.0};
  std::string body, link;                 // LookAt/Follow target
  enum class Track { Origin, Com };
  Track track = Track::Origin;            // LookAt/Follow: the link's origin or the body's centre of mass
  double fit = 0.0;                       // > 0: the subject's bounding sphere kept at this fraction of the
                                          // image height (follow: by distance along `eye`; look_at: by zoom)
  Vec4 background{0.12, 0.13, 0.16, 1.0};
  bool depth = false, segmentation = false;
  bool video = false;                     // also encode frames to video.mp4 (ffmpeg)
  ParamMap overlays;                      // overlay options (time, trails, arrows)
  SourceLoc loc;
};

struct PlotSpec {
  std::string name;                       // output file stem, plots/<name>.png
  std::string title;
  std::vector<std::string> channels;      // y channels (glob patterns allowed)
  std::string x = "time";                 // x channel
  std::string ylabel;                     // defaults to the channels' common name and unit
  int width = 1200, height = 800;
  bool ylog = false;                      // yscale="log"
  std::vector<double> xlim, ylim, window; // empty or {low, high}; window [s] selects samples by time
  std::vector<std::string> labels;        // legend labels, one per curve
  std::vector<std::string> units;         // only the matched channels of these units (empty = all)
  SourceLoc loc;
};

// ---------------------------------------------------------------- everything else
// Elements that physics effectors, sensors and actuators interpret (tanks, slosh modes,
// thrusters, pumps, payloads, particles, sensors, ...). The reader keeps their attributes
// and <param> children as a ParamMap; the builder of each kind reads and validates them.
struct ElementSpec {
  std::string kind;            // element name, e.g. "tank", "thruster"
  std::string name;
  std::string body, link;
  ParamMap params;
  std::vector<ElementSpec> children;
  SourceLoc loc;
};

struct AnalyticSpec {
  std::string model;           // e.g. "two_link", "rigid_body", "single_link", "spacecraft_paper"
  std::string name = "plant";  // the plant's name as controllers and channels see it
  ParamMap params;
  SourceLoc loc;
};

struct SceneParam {
  std::string name, value;
  std::string unit, doc;       // as declared (documentation only)
  SourceLoc loc;               // where it was declared
  bool overridden = false;     // set by --set on the command line
};

// ---------------------------------------------------------------- imported models
// A model file that multibodies were imported from (URDF, MJCF; engine/import): what the
// importer read and everything it could not represent, each with the model file's line.
struct ImportWarningSpec {
  std::string code;            // a stable name, e.g. "transmission", "tendon", "mimic"
  std::string element;         // the model file's element, e.g. "joint"
  std::string message;
  SourceLoc loc;               // in the model file (or a file it includes)
};

struct ImportSpec {
  std::string format;                  // "urdf" or "mjcf"
  std::string file;                    // the model file
  std::vector<std::string> bodies;     // the multibodies made from it
  std::vector<std::string> base_links; // per body, the model's link (MJCF: body) that is its base
  std::vector<std::string> files;      // every file read: the model, its includes, meshes
  std::vector<std::string> file_hashes; // hex SHA-256 of the bytes the importer read, per file
                                        // (empty: the scene reader hashes them, e.g. a URDF's meshes)
  std::vector<ImportWarningSpec> warnings;
  SourceLoc loc;                       // the scene element that imported it ("" for a bare model)
};

struct SceneSpec {
  std::string file;                          // the top-level scene file
  std::vector<std::string> files;            // it and every included file, in load order
  std::vector<std::string> file_hashes;      // hex SHA-256 of each file's bytes, same order
  std::string title, description;
  std::map<std::string, SceneParam> params;  // resolved ${name} values
  PhysicsSpec physics;
  std::vector<MultibodySpec> bodies;
  std::vector<GeometrySpec> statics;         // static collision geometry in the world (ground), drawn too
  std::vector<GeometrySpec> static_visuals;  // static geometry that is drawn and never collides (an MJCF world's)
  std::optional<AnalyticSpec> analytic;      // the analytic plant, when physics.plant == Analytic
  std::vector<LoadSpec> loads;
  std::vector<ControllerSpec> controllers;
  std::vector<PluginSpec> plugins;
  LogSpec log;
  std::vector<CameraSpec> cameras;
  std::vector<PlotSpec> plots;
  std::vector<ElementSpec> elements;
  // Canonical directories the scene's files may come from (LoadOptions::allowed_roots);
  // empty = any. Mesh side files (a glTF's buffers, an OBJ's materials) are held to them.
  std::vector<std::string> allowed_roots;
  std::vector<ImportSpec> imports;           // models imported into bodies (their files are in files too)

  const MultibodySpec* body(const std::string& name) const {
    for (const auto& b : bodies) if (b.name == name) return &b;
    return nullptr;
  }
};

}  // namespace tvsim
