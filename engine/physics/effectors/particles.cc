#include "engine/physics/effectors/particles.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include <cmath>
#include <vector>

#include "tvsim/error.h"
#include "engine/physics/bt_convert.h"

namespace tvsim {

namespace {

constexpr long kDefaultParticles = 200, kMaxParticles = 100000;

class Particles final : public Effector {
 public:
  Particles(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant, btMultiBodyDynamicsWorld& world)
      : plant_(plant), world_(world) {
    const ParamMap& p = el.params;
    name_ = el.name.empty() ? "particles" : el.name;
    link_ = plant.link_index(el.link);
    if (link_ < -1) throw InputError(el.loc, "particles", "needs link= naming the container's link");
    const long count = particle_count(el);
    if (count < 1 || count > kMaxParticles) p.fail("count", "expected 1 to 100000 particles");
    radius_ = p.positive("radius", 0.008);
    const double density = p.positive("density", 1000.0);
    pos_ = p.vec3("pos", Vec3::Zero());
    size_ = p.vec3("size");
    if (!(size_.minCoeff() > 2.0 * radius_)) p.fail("size", "every inner dimension must exceed the particles' diameter");
    const double friction = p.non_negative("friction", 0.3), restitution = p.non_negative("restitution", 0.0);
    // Rolling resistance of a spilled particle (fallen below the container): Bullet limits the
    // rolling and spinning torque of a contact to (rolling friction) x (normal force), so
    // rolling_resistance c (dimensionless) is the torque arm c r, which Bullet combines with
    // the other surface's friction (x 0.5 on the ground): a drop that lands settles within
    // about v^2 / (2 (5/7) 0.5 c g) of where it lands instead of rolling away like a marble.
    // Until they fall below the container the particles roll freely: the pour is unchanged.
    rolling_ = p.non_negative("rolling_resistance", 1.0) * radius_;
    // Sleeping (off by default: tvsim's bodies never sleep): a particle whose speed and
    // angular rate stay below these for Bullet's deactivation time (2 s) is no longer
    // integrated until something touches it.
    const bool sleep = p.boolean("sleep", false);
    const double sleep_speed = p.positive("sleep_speed", 0.01), sleep_rate = p.positive("sleep_rate", 1.0);
    if (!sleep && (p.has("sleep_speed") || p.has("sleep_rate")))
      p.fail(p.has("sleep_speed") ? "sleep_speed" : "sleep_rate", "needs sleep=\"true\"");
    p.reject_unread();
    (void)spec;
    mass_ = density * 4.0 / 3.0 * M_PI * radius_ * radius_ * radius_;
    shape_ = std::make_unique<btSphereShape>(radius_);
    btVector3 inertia(0, 0, 0);
    shape_->calculateLocalInertia(mass_, inertia);
    // Lattice in the container, from the bottom up, a little apart so that none overlap.
    const double a = 2.05 * radius_;
    const int nx = int(std::floor((size_.x() - 2.0 * radius_) / a)) + 1;
    const int ny = int(std::floor((size_.y() - 2.0 * radius_) / a)) + 1;
    const int nz = int(std::floor((size_.z() - 2.0 * radius_) / a)) + 1;
    if (long(nx) * ny * nz < count)
      p.fail("count", "the container holds at most " + std::to_string(long(nx) * ny * nz) + " particles of this radius");
    const Pose X = plant.link_pose(link_);
    const double x0 = -0.5 * (nx - 1) * a, y0 = -0.5 * (ny - 1) * a;
    for (long i = 0; i < count; ++i) {
      const int iz = int(i / (nx * ny)), r = int(i % (nx * ny));
      const Vec3 local = pos_ + Vec3(x0 + (r % nx) * a, y0 + (r / nx) * a, radius_ * 1.01 + iz * a);
      btTransform tr;
      tr.setIdentity();
      tr.setOrigin(to_bt(X.apply(local)));
      btRigidBody::btRigidBodyConstructionInfo info(mass_, nullptr, shape_.get(), inertia);
      info.m_startWorldTransform = tr;
      info.m_friction = friction;
      info.m_restitution = restitution;
      auto body = std::make_unique<btRigidBody>(info);
      if (sleep) body->setSleepingThresholds(sleep_speed, sleep_rate);
      else body->setActivationState(DISABLE_DEACTIVATION);
      world_.addRigidBody(body.get());
      bodies_.push_back(std::move(body));
    }
    initial_ = count_inside();
  }

  ~Particles() override {
    for (auto& b : bodies_) world_.removeRigidBody(b.get());
  }

  const std::string& name() const override { return name_; }
  void apply(StageState&) override {}

  // Discrete state: how many particles are inside the container after the last step.
  int discrete_size() const override { return 1; }
  void initial_discrete(double* d) const override { d[0] = double(initial_); }
  void after_step(double, double, EffectorRun& run, StepChanges&) override { run.d[0] = double(count_inside(true)); }

  void declare_channels(Channels& ch, const std::function<EffectorState()>& now) override {
    const std::string b = plant_.name() + "." + name_ + ".";
    const ElementKind& K = element_kind("particles");
    add_channel(ch, K, "inside", b + "inside", [now] { return now().d[0]; });
    add_channel(ch, K, "mass", b + "mass", [this, now] { return mass_ * now().d[0]; });
    add_channel(ch, K, "asleep", b + "asleep", [this] { return double(asleep()); });
  }

  bool truth(std::string_view key, VecX& v, const EffectorState& st) const override {
    const double inside = st.d[0];
    if (key == "payload.mass" || key == name_ + ".mass") { v = VecX::Constant(1, mass_ * inside); return true; }
    if (key == name_ + ".inside") { v = VecX::Constant(1, inside); return true; }
    if (key == name_ + ".asleep") { v = VecX::Constant(1, double(asleep())); return true; }
    return false;
  }

  std::string check_finite(const double*) const override {
    for (const auto& b : bodies_)
      if (!std::isfinite(b->getWorldTransform().getOrigin().length2())) return "a particle's position is not finite";
    return {};
  }

  void drawables(Drawables& out, const EffectorState&) const override {
    Drawables::Spheres s;
    s.name = plant_.name() + "." + name_;
    s.radius = radius_;
    s.centers.reserve(bodies_.size());
    for (const auto& b : bodies_) s.centers.push_back(from_bt(b->getWorldTransform().getOrigin()));
    out.spheres.push_back(std::move(s));
  }

  void finish(Metrics& m, const EffectorState& st) override {
    m.set(name_ + ".inside_final", st.d[0], "");
    m.set(name_ + ".spilled", mass_ * (double(initial_) - st.d[0]), "kg");
  }

 private:
  long asleep() const {
    long n = 0;
    for (const auto& b : bodies_) n += b->getActivationState() == ISLAND_SLEEPING;
    return n;
  }

  // The particles inside the container region; with `set_rolling`, each one's rolling
  // resistance for the next step: rolling_ once it has fallen below the container (its
  // centre lower than the region's lowest corner by two radii), none before, so the
  // particles in the container, at its rim and in the stream leaving it are untouched.
  long count_inside(bool set_rolling = false) {
    const Pose X = plant_.link_pose(link_);
    const Mat3 Rt = X.q.toRotationMatrix().transpose();
    double floor_z = INFINITY;  // [m] world height of the region's lowest corner
    if (set_rolling)
      for (int k = 0; k < 8; ++k) {
        const Vec3 c = pos_ + Vec3((k & 1 ? 0.5 : -0.5) * size_.x(), (k & 2 ? 0.5 : -0.5) * size_.y(),
                                   k & 4 ? size_.z() : 0.0);
        floor_z = std::min(floor_z, X.apply(c).z());
      }
    long n = 0;
    for (const auto& b : bodies_) {
      const Vec3 w = from_bt(b->getWorldTransform().getOrigin());
      const Vec3 l = Rt * (w - X.p) - pos_;
      n += std::abs(l.x()) <= 0.5 * size_.x() && std::abs(l.y()) <= 0.5 * size_.y() && l.z() >= 0.0 &&
           l.z() <= size_.z();
      if (set_rolling) {
        const double r = w.z() < floor_z - 2.0 * radius_ ? rolling_ : 0.0;
        if (b->getRollingFriction() != r) {
          b->setRollingFriction(r);
          b->setSpinningFriction(r);
        }
      }
    }
    return n;
  }

  const PlantView& plant_;
  btMultiBodyDynamicsWorld& world_;
  std::string name_;
  int link_ = -1;
  double radius_ = 0.0, mass_ = 0.0;
  double rolling_ = 0.0;  // [m] Bullet's rolling friction of a spilled particle
  Vec3 pos_ = Vec3::Zero(), size_ = Vec3::Ones();
  std::unique_ptr<btSphereShape> shape_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  long initial_ = 0;  // particles inside at the start
};

}  // namespace

long particle_count(const ElementSpec& el) { return el.params.integer("count", kDefaultParticles); }

std::unique_ptr<Effector> make_particles(const ElementSpec& el, const SceneSpec& spec, PlantBuild& plant,
                                         btMultiBodyDynamicsWorld& world) {
  return std::make_unique<Particles>(el, spec, plant, world);
}

}  // namespace tvsim
