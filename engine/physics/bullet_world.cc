#include "engine/physics/bullet_world.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <LinearMath/btScalar.h>

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

#include "tvsim/error.h"
#include "engine/physics/bt_convert.h"
#include "engine/physics/bullet_plant.h"
#include "engine/physics/bullet_version.h"
#include "engine/physics/effector.h"
#include "engine/physics/effectors/effectors.h"
#include "engine/physics/effectors/particles.h"
#include "engine/core/integrators.h"
#include "engine/physics/joint_events.h"
#include "engine/physics/joint_stops.h"
#include "engine/spec/element_catalog.h"

namespace tvsim {

namespace {
// The scene with every element's parameters checked against the catalog (a scene built in
// code has not been through the reader, which does it for a file).
SceneSpec declared_elements(SceneSpec s) {
  for (ElementSpec& e : s.elements) declare_element(e);
  return s;
}

// The first collision object that moves: a <collision> of a base or link, or an element
// that adds rigid bodies (a contact kind of the element catalog: <particles>).
// Without one nothing in the scene can touch anything: a <ground> or a static <collision>
// is then only drawn, and the scene needs no contact.
const SourceLoc* moving_collider(const SceneSpec& spec, std::string* what) {
  for (const auto& b : spec.bodies) {
    if (!b.base_collisions.empty()) {
      if (what) *what = "<collision> of body '" + b.name + "'";
      return &b.base_collisions.front().loc;
    }
    for (const auto& l : b.links)
      if (!l.collisions.empty()) {
        if (what) *what = "<collision> of link '" + l.name + "'";
        return &l.collisions.front().loc;
      }
  }
  for (const auto& e : spec.elements) {
    const ElementKind* k = find_element_kind(e.kind);
    if (k && k->contact) {  // it adds rigid bodies to the dynamics world (<particles>)
      if (what) *what = "<" + e.kind + ">";
      return &e.loc;
    }
  }
  return nullptr;
}

std::string where(const SourceLoc& l) { return l.known() ? fmt::format("{}:{}", l.file, l.line) : std::string("scene"); }

// "the <ground> at scene.xml:7" (and how many other static shapes), "" when there is none.
std::string statics_text(const SceneSpec& spec) {
  if (spec.statics.empty()) return "";
  const GeometrySpec& g = spec.statics.front();
  std::string s = fmt::format("the {} at {}", g.kind == GeometrySpec::Kind::Plane ? "<ground>" : "static <collision>",
                              where(g.loc));
  if (spec.statics.size() > 1) s += fmt::format(" (and {} more static shapes)", spec.statics.size() - 1);
  return s;
}

const char* integrator_name(Integrator i) {
  switch (i) {
    case Integrator::Auto: return "auto";
    case Integrator::Rk4: return "rk4";
    case Integrator::Dopri5: return "dopri5";
    case Integrator::Bullet: return "bullet";
  }
  return "?";
}

}  // namespace

Integrator resolve_integrator(const SceneSpec& spec) {
  if (spec.physics.integrator != Integrator::Auto) return spec.physics.integrator;
  return moving_collider(spec, nullptr) ? Integrator::Bullet : Integrator::Rk4;
}

namespace {

btTransform to_bt(const Pose& p) { return btTransform(tvsim::to_bt(p.q.normalized()), tvsim::to_bt(p.p)); }

std::unique_ptr<btCollisionShape> make_shape(const GeometrySpec& g) {
  switch (g.kind) {
    case GeometrySpec::Kind::Box: return std::make_unique<btBoxShape>(tvsim::to_bt(Vec3(0.5 * g.size)));
    case GeometrySpec::Kind::Sphere: return std::make_unique<btSphereShape>(g.radius);
    case GeometrySpec::Kind::Cylinder:
      return std::make_unique<btCylinderShapeZ>(btVector3(g.radius, g.radius, 0.5 * g.length));
    case GeometrySpec::Kind::Capsule: return std::make_unique<btCapsuleShapeZ>(g.radius, g.length);
    case GeometrySpec::Kind::Plane: return std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
    case GeometrySpec::Kind::Mesh:
      if (g.mesh_data && !g.mesh_data->vertices.empty()) {
        // An MJCF model's mesh: MuJoCo collides meshes as their convex hull, and so does this
        auto hull = std::make_unique<btConvexHullShape>();
        for (const Vec3& v : g.mesh_data->vertices) hull->addPoint(tvsim::to_bt(Vec3(v.cwiseProduct(g.scale))), false);
        // Bullet grows a hull by its margin (0.04 m by default), outside its points: 1 mm
        hull->setMargin(1e-3);
        hull->recalcLocalAabb();
        return hull;
      }
      throw InputError(g.loc, "collision", "mesh collision geometry is not supported yet (use primitives)");
  }
  return nullptr;
}

// Bullet's collision world grows every active object's bounding box by the global
// gContactBreakingThreshold (0.02 m) before the broadphase sees it. This world grows the
// boxes by PhysicsSpec::broadphase_margin instead (the same 0.02 m by default, and then
// the same boxes as Bullet's). (btDbvtBroadphase fattens its leaves by a further 0.05 m:
// for 8 mm particles packed in a box nearly every pair overlaps whatever this margin is.) The narrowphase
// keeps contact points only closer than the manifold's breaking distance (0.02 m times
// the smaller shape's size: 0.16 mm for an 8 mm sphere), so contacts are unchanged as long
// as the margin exceeds that plus what two objects approach in one step.
class DynamicsWorld final : public btMultiBodyDynamicsWorld {
 public:
  // `capacity`: how many objects the broadphase can hold (0: unbounded); `extent`: the
  // half-width of the cube a sweep-and-prune broadphase sorts in (0: unbounded).
  DynamicsWorld(btDispatcher* d, btBroadphaseInterface* b, btMultiBodyConstraintSolver* s, btCollisionConfiguration* c,
                double margin, long capacity, double extent)
      : btMultiBodyDynamicsWorld(d, b, s, c), margin_(margin), capacity_(capacity), extent_(extent) {}

  // A sweep-and-prune broadphase has a fixed number of handles and no check of its own
  // in a release build: refuse the object that would overflow it.
  void addCollisionObject(btCollisionObject* o, int group, int mask) override {
    if (capacity_ > 0 && getNumCollisionObjects() >= capacity_)
      throw std::logic_error(fmt::format("the sweep broadphase was sized for {} objects; one more was added", capacity_));
    btMultiBodyDynamicsWorld::addCollisionObject(o, group, mask);
  }

  // Whether a moving object's box has reached past the sweep broadphase's cube: its box
  // is then clamped to the cube's faces (pairs stay correct, more of them reach the
  // narrowphase). Read and cleared by the world, which reports it once.
  bool take_left_extent() { return std::exchange(left_extent_, false); }

  void updateAabbs() override {
    const btVector3 grow(margin_, margin_, margin_);
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      if (!(m_forceUpdateAllAabbs || o->isActive())) continue;
      btVector3 lo, hi;
      o->getCollisionShape()->getAabb(o->getWorldTransform(), lo, hi);
      lo -= grow;
      hi += grow;
      // As Bullet does: a moving rigid body's box also covers its interpolation transform.
      if (getDispatchInfo().m_useContinuous && o->getInternalType() == btCollisionObject::CO_RIGID_BODY &&
          !o->isStaticOrKinematicObject()) {
        btVector3 lo2, hi2;
        o->getCollisionShape()->getAabb(o->getInterpolationWorldTransform(), lo2, hi2);
        lo.setMin(lo2 - grow);
        hi.setMax(hi2 + grow);
      }
      if (extent_ > 0 && !o->isStaticObject() &&
          (std::min({lo.x(), lo.y(), lo.z()}) < -extent_ || std::max({hi.x(), hi.y(), hi.z()}) > extent_))
        left_extent_ = true;
      if (o->isStaticObject() || (hi - lo).length2() < btScalar(1e12)) {
        m_broadphasePairCache->setAabb(o->getBroadphaseHandle(), lo, hi, m_dispatcher1);
      } else {
        o->setActivationState(DISABLE_SIMULATION);  // Bullet's own answer to an overflowing box
      }
    }
  }

 private:
  double margin_;
  long capacity_;
  double extent_;
  bool left_extent_ = false;
};

// Every collision object a scene can add: a collider per link and base, the statics, the
// particles; and the sweep broadphase's own sentinel handle.
long collision_object_bound(const SceneSpec& spec) {
  long n = 2 + long(spec.statics.size());
  for (const auto& b : spec.bodies) n += 1 + long(b.links.size());
  for (const auto& e : spec.elements) {
    const ElementKind* k = find_element_kind(e.kind);
    if (k && k->contact) n += std::max(0L, e.params.integer(k->rigid_bodies));
  }
  return n;
}

std::unique_ptr<btBroadphaseInterface> make_broadphase(const PhysicsSpec& ph, long capacity) {
  if (ph.broadphase == Broadphase::Tree) return std::make_unique<btDbvtBroadphase>();
  const btScalar e = ph.broadphase_extent;
  // Exact boxes (no fattening), 32-bit quantisation of the cube: 2e/2^32 per step
  // (0.47 um at the default 1 km); no ray-cast accelerator (tvsim casts no rays).
  return std::make_unique<bt32BitAxisSweep3>(btVector3(-e, -e, -e), btVector3(e, e, e), (unsigned int)(capacity), nullptr,
                                             true);
}

class BulletWorld final : public World, private OdeSystem {
 public:
  explicit BulletWorld(const SceneSpec& scene)
      : spec_(expand_slosh_links(declared_elements(scene))), integrator_(resolve_integrator(spec_)) {
    const SceneSpec& spec = spec_;  // with the links that effectors declare (slosh modes)
    config_ = std::make_unique<btDefaultCollisionConfiguration>();
    dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
    const bool sweep = spec.physics.broadphase == Broadphase::Sweep;
    const long capacity = sweep ? collision_object_bound(spec) : 0;
    broadphase_ = make_broadphase(spec.physics, capacity);
    solver_ = std::make_unique<btMultiBodyConstraintSolver>();
    world_ = std::make_unique<DynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), config_.get(),
                                             spec.physics.broadphase_margin, sweep ? capacity - 1 : 0,
                                             sweep ? spec.physics.broadphase_extent : 0.0);
    world_->getSolverInfo().m_numIterations = spec.physics.solver_iterations;
    world_->setGravity(tvsim::to_bt(spec.physics.gravity));

    for (const auto& b : spec.bodies) {
      for (const auto& o : plants_)
        if (o->name() == b.name) throw InputError(b.loc, "multibody", "duplicate body name '" + b.name + "'");
      plants_.push_back(std::make_unique<BulletPlant>(b, spec.physics));
      plants_.back()->set_clock(&clock_);
      world_->addMultiBody(plants_.back()->multibody());
    }
    if (integrator_ == Integrator::Bullet) {
      build_colliders();
      for (auto& p : plants_) p->make_stop_constraints(constraints_);
      for (auto& c : constraints_) world_->addMultiBodyConstraint(c.get());
      add_stop_colliders();
    } else {
      check_no_contact();
    }
    for (const auto& ld : spec.loads) add_load(ld);
    for (const auto& el : spec.elements) add_element(el);

    clamp_reported_.assign(plants_.size(), false);
    if (scene.physics.integrator == Integrator::Auto && integrator_ == Integrator::Bullet) {
      const std::string note = fmt::format("integrator=\"auto\" runs Bullet's first-order stepping (semi-implicit Euler) "
                                           "because of {}; tvsim's rk4 and dopri5 have no contact", contact_reason());
      std::fprintf(stderr, "%s: note: %s\n", contact_reason_loc().c_str(), note.c_str());
      pending_events_.push_back(contact_reason_loc() + ": " + note);
    }
    stepper_reason_ = explain_stepper();
    n_ = 0;
    for (auto& p : plants_) { offsets_.push_back(n_); n_ += p->state_size(); }
    // The world's one state vector: every plant's state lives in its part of it from now
    // on, so the integrators advance the plants' own states (no copies in and out).
    y_.assign(size_t(n_), 0.0);
    for (size_t i = 0; i < plants_.size(); ++i) plants_[i]->bind_state(y_.data() + offsets_[i]);
    if (integrator_ == Integrator::Rk4) rk4_ = std::make_unique<Rk4>(n_);
    if (integrator_ == Integrator::Dopri5) dopri_ = std::make_unique<Dopri5>(n_, spec.physics.rtol, spec.physics.atol);
    if (integrator_ != Integrator::Bullet) {
      std::vector<EventPlant> sp;
      for (size_t i = 0; i < plants_.size(); ++i) sp.push_back({plants_[i].get(), offsets_[i]});
      events_ = std::make_unique<JointEventStepper>(std::move(sp), n_);
    }
    for (auto& p : plants_) p->finish_step(0.0, 0.0);
  }

  ~BulletWorld() override {
    for (auto& c : constraints_) world_->removeMultiBodyConstraint(c.get());
    for (auto& c : colliders_) world_->removeCollisionObject(c.get());
    for (auto& o : statics_) world_->removeCollisionObject(o.get());
    for (auto& p : plants_) world_->removeMultiBody(p->multibody());
  }

  void step(double dt) override {
    const double t = clock_.time();
    switch (integrator_) {
      case Integrator::Bullet:
        for (auto& p : plants_) {
          p->stop_impacts_for_bullet_step(t, dt);
          p->add_loads_for_bullet_step(t);
        }
        world_->stepSimulation(dt, 0, dt);
        for (auto& p : plants_) { p->read_back_after_bullet_step(); p->euler_effector_states(dt); }
        check_velocity_clamp(t + dt);
        if (world_->take_left_extent() && !extent_reported_) {
          extent_reported_ = true;
          pending_events_.push_back(fmt::format(
              "{}: an object left the sweep broadphase's cube (broadphase_extent = {} m) by t = {} s; its box is clamped "
              "to the cube (contacts stay correct, the broadphase passes more pairs)",
              spec_.physics.loc.known() ? fmt::format("{}:{}", spec_.physics.loc.file, spec_.physics.loc.line) : std::string("scene"),
              spec_.physics.broadphase_extent, t + dt));
        }
        break;
      case Integrator::Dopri5:
        for (auto& p : plants_)
          if (p->masses_changed()) dopri_->reset();  // FSAL's f(t, y) was for the old masses
        if (events_->active()) {
          events_->step(t, dt, y_.data(), [this](double ts, double h, double* y) {
            dopri_->reset();  // each trial starts from a state of its own
            dopri_->advance(*this, ts, h, y);
          });
        } else {
          dopri_->advance(*this, t, dt, y_.data());
        }
        unpack();
        break;
      default:
        if (events_->active())
          events_->step(t, dt, y_.data(), [this](double ts, double h, double* y) { rk4_->step(*this, ts, h, y); });
        else
          rk4_->step(*this, t, dt, y_.data());
        unpack();
        break;
    }
    clock_.advance(dt);
    const double t1 = clock_.time();
    for (auto& p : plants_) {
      p->finish_step(t1, dt);
      p->check_actuator_limits(t1, dt);
    }
  }

  double time() const override { return clock_.time(); }
  long steps() const override { return clock_.steps(); }

  // Reaching Bullet's coordinate-velocity clamp hides a divergence: an event (once per
  // body), or a failure when the scene asks for it.
  void check_velocity_clamp(double t) {
    for (size_t i = 0; i < plants_.size(); ++i) {
      if (clamp_reported_[i] || !plants_[i]->at_velocity_clamp()) continue;
      const std::string what = plants_[i]->velocity_at_clamp();
      if (what.empty()) continue;
      const std::string msg = fmt::format("{} reached Bullet's coordinate-velocity clamp (max_coordinate_velocity = {}) at t = {} s",
                                          what, spec_.physics.max_coordinate_velocity, t);
      if (spec_.physics.velocity_clamp_fails) throw RunError(msg + " (on_velocity_clamp=\"fail\")");
      clamp_reported_[i] = true;
      pending_events_.push_back(msg);
    }
  }

  std::vector<Plant*> plants() override {
    std::vector<Plant*> out;
    for (auto& p : plants_) out.push_back(p.get());
    return out;
  }

  void declare_channels(Channels& channels) override {
    for (auto& p : plants_) p->declare_channels(channels);
  }

  std::string check_finite() const override {
    for (auto& p : plants_) {
      std::string s = p->check_finite();
      if (!s.empty()) return s;
    }
    return {};
  }

  void link_poses(std::vector<LinkPose>& out) const override {
    for (auto& p : plants_) p->link_poses(out);
  }

  void drawables(Drawables& out) override {
    World::drawables(out);
    for (auto& p : plants_) p->drawables(out);
  }

  bool state_ok() const override {
    for (auto& p : plants_)
      if (!p->state_ok()) return false;
    return true;
  }

  bool has_events() const override {
    if (!pending_events_.empty()) return true;
    for (auto& p : plants_)
      if (p->has_events()) return true;
    return false;
  }

  std::vector<std::string> take_events() override {
    if (!has_events()) return {};
    std::vector<std::string> out = std::move(pending_events_);
    pending_events_.clear();
    for (auto& p : plants_) for (auto& e : p->take_events()) out.push_back(std::move(e));
    return out;
  }

  void finish(Metrics& metrics) override {
    for (auto& p : plants_) {
      p->finish(metrics);
      for (size_t e = 0; e < p->effectors().size(); ++e) p->effectors()[e]->finish(metrics, p->effector_state(e));
    }
  }

  int state_size() const override { return n_; }
  void get_state(double* y) const override { std::copy(y_.begin(), y_.end(), y); }
  void set_state(const double* y) override {
    std::copy(y, y + n_, y_.begin());
    unpack();
    if (dopri_) dopri_->reset();  // FSAL's f(t, y) was for the old state
  }
  // bullet_plant.h's layout: the base's COM position and the attitude of its principal
  // axes (Bullet's frame, not the scene's base frame), joint positions, the base's COM
  // velocity and angular velocity (world axes), joint rates, effector states.
  std::vector<std::string> state_names() const override {
    std::vector<std::string> out;
    out.reserve(size_t(n_));
    for (size_t i = 0; i < plants_.size(); ++i) {
      const PlantModel& m = plants_[i]->model();
      const std::string& b = m.name;
      const size_t first = out.size();
      auto joint = [&](const PlantLink& l) { return b + "." + (l.joint.empty() ? l.name : l.joint); };
      if (m.floating)
        for (const char* c : {"base.com.x", "base.com.y", "base.com.z", "base.q_principal.w", "base.q_principal.x",
                              "base.q_principal.y", "base.q_principal.z"})
          out.push_back(b + "." + c);
      for (const auto& l : m.links) {
        if (l.nqv == 1) out.push_back(joint(l) + ".q");
        if (l.nqv == 4) for (const char* c : {".q.w", ".q.x", ".q.y", ".q.z"}) out.push_back(joint(l) + c);
      }
      if (m.floating)
        for (const char* c : {"base.v_com.x", "base.v_com.y", "base.v_com.z", "base.w_world.x", "base.w_world.y",
                              "base.w_world.z"})
          out.push_back(b + "." + c);
      for (const auto& l : m.links) {
        if (l.ndof == 1) out.push_back(joint(l) + ".qd");
        if (l.ndof == 3) for (const char* c : {".w.x", ".w.y", ".w.z"}) out.push_back(joint(l) + c);
      }
      for (size_t e = 0; e < m.effector_offset.size(); ++e) {
        const int end = e + 1 < m.effector_offset.size() ? m.effector_offset[e + 1] : m.ne;
        const std::string kind = e < m.effector_elements.size() ? m.effector_elements[e].second : "effector";
        for (int k = m.effector_offset[e]; k < end; ++k)
          out.push_back(fmt::format("{}.{}{}[{}]", b, kind, e, k - m.effector_offset[e]));
      }
      // What the names above do not cover (a layout this list does not know yet) by index.
      out.resize(first + size_t(m.state_size()));
      for (size_t k = first; k < out.size(); ++k)
        if (out[k].empty()) out[k] = fmt::format("{}.y[{}]", b, k - first);
    }
    out.resize(size_t(n_));
    return out;
  }

  std::string stepper_description() const override {
    const std::string v = bullet_version();
    switch (integrator_) {
      case Integrator::Bullet:
        return fmt::format("bullet {} stepSimulation (semi-implicit Euler), dt={}", v, spec_.physics.dt);
      case Integrator::Dopri5:
        return fmt::format("dopri5 (rtol={}, atol={}) over Bullet {} forward dynamics, output every dt={}",
                           spec_.physics.rtol, spec_.physics.atol, v, spec_.physics.dt);
      default: return fmt::format("rk4 over Bullet {} forward dynamics, dt={}", v, spec_.physics.dt);
    }
  }

 private:
  int size() const override { return n_; }
  void derivative(double t, const double* y, double* dy) override {
    for (size_t i = 0; i < plants_.size(); ++i) plants_[i]->derivative(t, y + offsets_[i], dy + offsets_[i]);
  }
  void normalize(double* y) override {
    for (size_t i = 0; i < plants_.size(); ++i) plants_[i]->normalize(y + offsets_[i]);
  }
  // The integrator changed the plants' states in place: their caches are stale.
  void unpack() {
    for (size_t i = 0; i < plants_.size(); ++i) plants_[i]->set_state(y_.data() + offsets_[i]);
  }

  BulletPlant& plant_for(const std::string& body, const SourceLoc& loc, const std::string& element) {
    if (body.empty() && plants_.size() == 1) return *plants_.front();
    for (auto& p : plants_) if (p->name() == body) return *p;
    throw InputError(loc, element, body.empty() ? "must name a body (the scene has several)"
                                                : "no body named '" + body + "'");
  }

  void add_load(const LoadSpec& ld) {
    BulletPlant& p = plant_for(ld.body, ld.loc, "load");
    BulletPlant::Load L{ld.kind, ld.frame, -1, ld.point, ld.f};
    L.link = p.link_index(ld.link);
    if (L.link == -2) throw InputError(ld.loc, "load", "body '" + p.name() + "' has no link '" + ld.link + "'");
    const int want = ld.kind == LoadSpec::Kind::JointTorque ? 1 : 3;
    if (ld.f.size() != want)
      throw InputError(ld.f.loc.known() ? ld.f.loc : ld.loc, "load",
                       fmt::format("expected {} components, got {}", want, ld.f.size()));
    if (ld.f.kind == TimeFunction::Kind::Table && ld.f.values.empty())
      throw InputError(ld.loc, "load", "table must have at least one row");
    if (ld.kind == LoadSpec::Kind::JointTorque) {
      if (L.link < 0) throw InputError(ld.loc, "load", "a joint torque needs the joint's link");
      const JointType jt = p.spec().links[size_t(L.link)].joint.type;
      if (jt != JointType::Revolute && jt != JointType::Prismatic)
        throw InputError(ld.loc, "load", "a joint torque needs a revolute or prismatic joint");
    }
    p.add_load(L);
  }

  void add_element(const ElementSpec& el) {
    const auto& reg = effector_registry();
    const auto& contact = contact_effector_registry();  // rigid bodies in this dynamics world
    auto it = reg.find(el.kind);
    auto ct = contact.find(el.kind);
    if (it == reg.end() && ct == contact.end())
      throw InputError(el.loc, el.kind, "unknown element kind '" + el.kind + "'");
    BulletPlant& p = plant_for(el.body, el.loc, el.kind);
    p.add_effector(it != reg.end() ? it->second(el, spec_, p) : ct->second(el, spec_, p, *world_), el.loc, el.kind);
  }

  // What needs contact: the first collision object that moves, and what it can touch.
  std::string contact_reason() const {
    std::string w;
    moving_collider(spec_, &w);
    const std::string st = statics_text(spec_);
    return st.empty() ? w : w + " and " + st;
  }
  std::string contact_reason_loc() const {
    const SourceLoc* l = moving_collider(spec_, nullptr);
    return l ? where(*l) : std::string("scene");
  }

  // Why the run steps as it does (the summary's and the manifest's stepper_reason).
  std::string explain_stepper() const {
    const std::string st = statics_text(spec_);
    const std::string drawn =
        st.empty() ? std::string()
                   : fmt::format("; no collision shape moves (no <collision> on a body, no <particles>), so {} touches "
                                 "nothing and is only drawn", st);
    if (spec_.physics.integrator != Integrator::Auto)
      return fmt::format("integrator=\"{}\" in <physics> at {}{}", integrator_name(spec_.physics.integrator),
                         where(spec_.physics.loc), integrator_ == Integrator::Bullet ? std::string() : drawn);
    if (integrator_ == Integrator::Bullet)
      return fmt::format("integrator=\"auto\": {} at {} needs contact, which only Bullet's stepping has",
                         contact_reason(), contact_reason_loc());
    return "integrator=\"auto\": " +
           (st.empty() ? std::string("the scene has no collision geometry, so rk4 (fixed step) over Bullet's forward dynamics")
                       : "rk4 (fixed step) over Bullet's forward dynamics" + drawn);
  }
  std::string stepper_reason() const override { return stepper_reason_; }

  void check_no_contact() {
    // Explicitly asked for rk4/dopri5 while something can touch: say so. Static shapes alone
    // (a <ground> under bodies without collision shapes) touch nothing and are only drawn.
    for (const auto& b : spec_.bodies) {
      if (!b.base_collisions.empty())
        throw InputError(b.base_collisions.front().loc, "collision", "collision geometry needs integrator=\"bullet\"");
      for (const auto& l : b.links)
        if (!l.collisions.empty())
          throw InputError(l.collisions.front().loc, "collision", "collision geometry needs integrator=\"bullet\"");
    }
  }

  // Bullet solves a multibody constraint only inside the simulation island of its link's
  // collider (and its path for unsplit islands drops multibody constraints). A limited
  // link without collision geometry gets a collider that collides with nothing (group and
  // mask 0), so that its stop has an island.
  void add_stop_colliders() {
    for (auto& p : plants_) {
      btMultiBody* mb = p->multibody();
      for (const auto& st : p->stops()) {
        if (mb->getLink(st.link).m_collider != nullptr) continue;
        shapes_.push_back(std::make_unique<btSphereShape>(1e-3));
        auto col = std::make_unique<btMultiBodyLinkCollider>(mb, st.link);
        col->setCollisionShape(shapes_.back().get());
        col->setWorldTransform(to_bt(p->link_pose(st.link) * p->bullet_frame_in_link(st.link)));
        world_->addCollisionObject(col.get(), 0, 0);
        mb->getLink(st.link).m_collider = col.get();
        colliders_.push_back(std::move(col));
      }
    }
  }

  void build_colliders() {
    for (auto& p : plants_) {
      btMultiBody* mb = p->multibody();
      const MultibodySpec& s = p->spec();
      for (int link = -1; link < p->num_links(); ++link) {
        const auto& geoms = link < 0 ? s.base_collisions : s.links[size_t(link)].collisions;
        if (geoms.empty()) continue;
        auto compound = std::make_unique<btCompoundShape>();
        const Pose B_T_L = p->bullet_frame_in_link(link).inverse();
        for (const auto& g : geoms) {
          shapes_.push_back(make_shape(g));
          compound->addChildShape(to_bt(B_T_L * g.origin), shapes_.back().get());
        }
        auto col = std::make_unique<btMultiBodyLinkCollider>(mb, link);
        col->setCollisionShape(compound.get());
        const Pose X = p->link_pose(link) * p->bullet_frame_in_link(link);
        col->setWorldTransform(to_bt(X));
        col->setFriction(0.5);
        const bool fixed = link < 0 && !p->floating_base();
        world_->addCollisionObject(col.get(), fixed ? int(btBroadphaseProxy::StaticFilter) : int(btBroadphaseProxy::DefaultFilter),
                                   fixed ? int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter)
                                         : int(btBroadphaseProxy::AllFilter));
        if (link < 0) mb->setBaseCollider(col.get());
        else mb->getLink(link).m_collider = col.get();
        shapes_.push_back(std::move(compound));
        colliders_.push_back(std::move(col));
      }
    }
    for (const auto& g : spec_.statics) {
      shapes_.push_back(make_shape(g));
      auto obj = std::make_unique<btCollisionObject>();
      obj->setCollisionShape(shapes_.back().get());
      obj->setWorldTransform(to_bt(g.origin));
      obj->setFriction(0.5);
      world_->addCollisionObject(obj.get(), int(btBroadphaseProxy::StaticFilter),
                                 int(btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter));
      statics_.push_back(std::move(obj));
    }
  }

  const SceneSpec spec_;  // a copy: the world may outlive the parsed scene
  Integrator integrator_;
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<DynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btCollisionObject>> statics_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;  // joint stops (Bullet stepping)
  std::unique_ptr<JointEventStepper> events_;                         // joint stops and friction (rk4, dopri5)
  std::vector<char> clamp_reported_;  // per plant (char: no bit packing to unpack per step)
  bool extent_reported_ = false;
  std::vector<std::string> pending_events_;
  std::string stepper_reason_;  // why the run steps as it does (explain_stepper)
  std::vector<std::unique_ptr<BulletPlant>> plants_;
  std::vector<int> offsets_;
  int n_ = 0;
  std::vector<double> y_;
  std::unique_ptr<Rk4> rk4_;
  std::unique_ptr<Dopri5> dopri_;
  StepClock clock_;  // the world's one clock; the plants read it
};

}  // namespace

std::unique_ptr<World> make_bullet_world(const SceneSpec& spec) { return std::make_unique<BulletWorld>(spec); }

}  // namespace tvsim
