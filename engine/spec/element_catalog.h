// The element catalog: every kind of effector, sensor and actuator element a scene may
// hold, declared once. For each kind: its parameters (name, type, unit, default, meaning:
// the ParamDecls the scene reader checks every element against), the log channels it
// declares (name pattern, unit, meaning), what frames draw of it, and the numbers a
// camera's overlay shows. The body's own channels (joints, base, composite mass
// properties) are declared the same way (body_channels()).
//
// Who reads it: the scene reader (which element names exist, their parameters, which
// children they take), the Bullet world (which kinds need contact), the effectors (their
// channels' units and meanings, through ElementKind::channel), the log (a channel's
// meaning in log_columns.json and log.h5), the frame recorder (overlay readouts), and
// `tvsim describe`, `tvsim list` and docs/parameters.md. A test holds the catalog and the
// effector factories (engine/physics/effectors/registry.cc) to the same kinds, and every
// channel a world declares to a pattern declared here.
//
// Adding a kind: one entry in element_catalog.cc, its factory in engine/physics/effectors
// and one line in registry.cc.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tvsim/params.h"

namespace tvsim {

// A log channel (or a family of them, one per component) an element declares.
struct ChannelDecl {
  std::string key;          // what the code asks for: "mass", "base.q<c>", "q<c>"
  std::string pattern;      // the full name: "<body>.<name>.mass"; <c> is a component
  std::string unit;         // SI; "" for a pure number (as the log's columns write it)
  std::string description;  // one line; <c> is replaced by the component
  std::string components;   // what <c> stands for, for the docs ("w x y z", "1..n"); "" = none
  std::string linear_unit;  // the unit on a prismatic joint, where it differs ("m" for "rad")
  std::string when;         // when the channel exists ("type=\"rate\""); "" = always

  // The description with <c> replaced by `component`.
  std::string describe(std::string_view component = {}) const;
  // `unit`, or `linear_unit` on a prismatic joint when there is one.
  const std::string& unit_for(bool prismatic) const { return prismatic && !linear_unit.empty() ? linear_unit : unit; }
};

// Something frames show of an element's state (engine/core/world.h, Drawables).
struct DrawableDecl {
  std::string what;         // the Drawables member: "containers", "spheres", "masses", "streams", "plumes"
  std::string name;         // its name pattern ("<body>.<name>")
  std::string description;  // how it is drawn
};

// A number a camera's overlay shows (<overlay name="payload" value="true"/>).
struct ReadoutDecl {
  std::string overlay;  // "payload", "fuel", "particles"
  std::string label;    // "<name> in the container"
  std::string channel;  // the key of one of the kind's channels
  std::string suffix;   // after the number: " kg", " / <count>" (<p> is parameter p's value)
  std::string format;   // fmt format of the number: "{:.3f}"
};

struct ElementKind {
  std::string name;     // the XML element: "tank"
  std::string summary;  // one line
  std::string parent;   // the kind this one is a child of ("tank" for "slosh"); "" = top level
  std::string default_name;  // the name of an element without name=; "" = name= is required
  std::string name_note;     // more on the name ("thrusters name it")
  std::string link_rule;   // the link= attribute: what it names
  std::shared_ptr<const ParamDecls> params;
  std::vector<ChannelDecl> channels;
  std::vector<DrawableDecl> drawables;
  std::vector<ReadoutDecl> readouts;
  std::vector<std::string> children;  // kinds it takes as child elements
  // Needs Bullet's stepping (it adds rigid bodies to the dynamics world): the world builds
  // it itself, not through the effector registry, and integrator="auto" picks Bullet.
  bool contact = false;
  // Contact kinds: the integer parameter that says how many rigid bodies it adds (the
  // sweep broadphase is sized for them).
  std::string rigid_bodies;

  // The channel the code declares under `key`; std::logic_error when the catalog has none
  // (the code and its declarations disagree: a programming error, like ParamDeclarationError).
  const ChannelDecl& channel(std::string_view key) const;
  // "required (...)" or "default <name> (...)", for the docs.
  std::string name_rule() const;
};

// Every element kind, top-level ones in the order the docs list them, children after
// their parents.
const std::vector<ElementKind>& element_catalog();
// The kind named `name`, or null.
const ElementKind* find_element_kind(std::string_view name);
// The kind named `name`; std::logic_error when there is none.
const ElementKind& element_kind(std::string_view name);
// The names of every kind (top-level and children), in catalog order.
std::vector<std::string> element_kind_names();

// The channels every <multibody> declares (kind name "multibody": no parameters here,
// see scenes/README.md for the body's own elements).
const ElementKind& body_channels();

struct ElementSpec;
// Checks the parameters of `el` and of its children against their kinds' declarations
// (ParamMap::declare: InputError at the line of a bad value) unless they carry
// declarations already (the scene reader declares them). Kinds the catalog does not know
// are left alone (the world refuses them).
void declare_element(ElementSpec& el);

// Glob of a channel pattern: every <...> placeholder becomes '*'.
std::string channel_pattern_glob(std::string_view pattern);

}  // namespace tvsim
