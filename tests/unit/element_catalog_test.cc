// The element catalog (engine/spec/element_catalog.h) against the code that builds and
// logs elements: the kinds it declares are the kinds the effector factories build, and
// every channel a world declares for a shipped scene is one the catalog declares, with its
// unit and meaning.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <cctype>
#include <set>
#include <sstream>

#include "engine/io/channel_table.h"
#include "engine/physics/effector.h"
#include "engine/scene/element_kinds.h"
#include "engine/scene/load.h"
#include "controllers/builtin.h"
#include "engine/sim/build_world.h"
#include "engine/sim/simulation.h"
#include "engine/spec/element_catalog.h"
#include "engine/spec/spec.h"

namespace tvsim {
namespace {

TEST(ElementCatalog, NamesTheKindsTheFactoriesBuild) {
  std::set<std::string> catalog_top, catalog_contact, registry, contact;
  for (const ElementKind& k : element_catalog()) {
    SCOPED_TRACE(k.name);
    if (!k.parent.empty()) {
      // A child kind is built by its parent: its parent exists and lists it.
      const ElementKind* p = find_element_kind(k.parent);
      ASSERT_NE(p, nullptr);
      EXPECT_NE(std::find(p->children.begin(), p->children.end(), k.name), p->children.end());
      EXPECT_EQ(effector_registry().count(k.name), 0u);
      continue;
    }
    (k.contact ? catalog_contact : catalog_top).insert(k.name);
    if (k.contact) {
      ASSERT_NE(k.params->find(k.rigid_bodies), nullptr) << "a contact kind names its count parameter";
      EXPECT_EQ(k.params->find(k.rigid_bodies)->type, ParamType::Integer);
    }
  }
  for (const auto& [name, f] : effector_registry()) registry.insert(name);
  for (const auto& [name, f] : contact_effector_registry()) contact.insert(name);
  EXPECT_EQ(catalog_top, registry);
  EXPECT_EQ(catalog_contact, contact);
  // The scene reader accepts exactly the top-level kinds (no <payload> or <container> that
  // the world would then refuse).
  std::set<std::string> reader(element_kinds().begin(), element_kinds().end());
  std::set<std::string> top = catalog_top;
  top.insert(catalog_contact.begin(), catalog_contact.end());
  EXPECT_EQ(reader, top);
  EXPECT_FALSE(is_element_kind("payload"));
  EXPECT_FALSE(is_element_kind("container"));
  EXPECT_FALSE(is_element_kind("slosh"));  // only inside a <tank>
}

TEST(ElementCatalog, EveryKindIsDocumented) {
  for (const ElementKind& k : element_catalog()) {
    SCOPED_TRACE(k.name);
    EXPECT_FALSE(k.summary.empty());
    ASSERT_NE(k.params, nullptr);
    EXPECT_EQ(k.params->summary(), k.summary);
    for (const ChannelDecl& c : k.channels) {
      SCOPED_TRACE(c.key);
      EXPECT_FALSE(c.pattern.empty());
      EXPECT_GT(c.description.size(), 3u);
      if (c.key.find("<c>") != std::string::npos) {
        EXPECT_NE(c.pattern.find("<c>"), std::string::npos);
      }
      if (c.pattern.find("<c>") != std::string::npos) {
        EXPECT_FALSE(c.components.empty());
      }
      EXPECT_EQ(&k.channel(c.key), &c);
    }
    for (const ReadoutDecl& r : k.readouts) EXPECT_NO_THROW(k.channel(r.channel)) << r.overlay;
    for (const DrawableDecl& d : k.drawables) EXPECT_FALSE(d.description.empty());
  }
  EXPECT_THROW(element_kind("tank").channel("no_such_channel"), std::logic_error);
  EXPECT_THROW(element_kind("payload"), std::logic_error);
}

// The catalog's declarations that could name a channel: a channel's name and unit.
struct Match {
  const ElementKind* kind;
  const ChannelDecl* decl;
};
std::vector<Match> matches(const Channel& c) {
  std::vector<Match> out;
  std::vector<const ElementKind*> kinds{&body_channels()};
  for (const ElementKind& k : element_catalog()) kinds.push_back(&k);
  for (const ElementKind* k : kinds)
    for (const ChannelDecl& d : k->channels)
      if (glob_match(channel_pattern_glob(d.pattern), c.name) && (c.unit == d.unit || c.unit == d.linear_unit))
        out.push_back({k, &d});
  return out;
}

TEST(ElementCatalog, EveryChannelOfEveryShippedSceneIsDeclared) {
  int n = 0, scenes = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::string(TVSIM_SOURCE_DIR) + "/scenes")) {
    if (f.path().extension() != ".xml") continue;
    SCOPED_TRACE(f.path().filename().string());
    SceneSpec spec = load_scene(f.path().string(), LoadOptions{});
    if (spec.bodies.empty()) continue;
    spec.physics.plant = PlantKind::Bullet;
    ++scenes;
    std::unique_ptr<World> world = build_world(spec);
    ChannelTable table;
    world->declare_channels(table);
    for (const Channel& c : table.all()) {
      SCOPED_TRACE(c.name);
      const auto m = matches(c);
      EXPECT_FALSE(m.empty()) << "no catalog pattern for '" << c.name << "' [" << c.unit << "]";
      // The meaning is the catalog's, with the component filled in.
      bool same = false;
      for (const Match& x : m) {
        std::vector<std::string> comps{""};
        std::istringstream words(x.decl->components);
        for (std::string w; words >> w;) comps.push_back(w);
        for (size_t i = 0; i < c.name.size(); ++i)  // numbered components ("1..n"): the name's numbers
          if (std::isdigit(static_cast<unsigned char>(c.name[i])) && (i == 0 || !std::isdigit(static_cast<unsigned char>(c.name[i - 1]))))
            comps.push_back(c.name.substr(i, c.name.find_first_not_of("0123456789", i) - i));
        for (const auto& comp : comps) same = same || c.description == x.decl->describe(comp);
      }
      EXPECT_TRUE(same) << "'" << c.name << "' is described as '" << c.description << "'";
      ++n;
    }
  }
  EXPECT_GT(scenes, 8);
  EXPECT_GT(n, 300);
}

// Every log channel of every shipped scene, the controllers' too, has a meaning (which goes
// to log_columns.json and log.h5): declared by its source, no name conventions guessed.
TEST(ElementCatalog, EveryChannelOfAShippedRunHasAMeaning) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(std::string(TVSIM_SOURCE_DIR) + "/scenes")) {
    if (f.path().extension() != ".xml") continue;
    SCOPED_TRACE(f.path().filename().string());
    const SceneSpec spec = load_scene(f.path().string(), LoadOptions{});
    RunOptions o;
    o.quiet = true;
    o.frames = false;
    Simulation sim(spec, o, &reg);
    for (const Channel& c : sim.channels().all()) {
      EXPECT_GT(c.description.size(), 3u) << c.name;
      ++n;
    }
  }
  EXPECT_GT(n, 400);
}

}  // namespace
}  // namespace tvsim
