// The slosh modes' channels as a run's log_columns.json describes them: each with the
// meaning the element catalog gives it (engine/spec/element_catalog.cc, kind "slosh"), also
// for a mode named "s" (spacecraft_slosh.xml's spring), whose channels an earlier log writer
// described by name as a controller's sliding variable.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "controllers/builtin.h"
#include "engine/io/log_writer.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "engine/spec/element_catalog.h"

namespace tvsim {
namespace {

TEST(SloshChannels, LogColumnsDescribeTheModesAsTheCatalogDoes) {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  const SceneSpec spec = load_scene(std::string(TVSIM_SOURCE_DIR) + "/scenes/spacecraft_slosh.xml", LoadOptions{});
  RunOptions o;
  o.quiet = true;
  o.frames = false;
  Simulation sim(spec, o, &reg);
  std::vector<const Channel*> ptrs;
  for (const Channel& c : sim.channels().all()) ptrs.push_back(&c);
  const ElementKind& S = element_kind("slosh");
  int seen = 0;
  for (const LogColumn& col : log_columns(ptrs)) {
    for (const char* mode : {"sc.t1.p.", "sc.t2.s."})
      for (const char* key : {"mass", "omega_fixed_hub", "omega_coupled"})
        if (col.name == std::string(mode) + key) {
          EXPECT_EQ(col.description, S.channel(key).describe("")) << col.name;
          EXPECT_EQ(col.description.find("sliding"), std::string::npos) << col.name;
          ++seen;
        }
  }
  EXPECT_EQ(seen, 6);
}

}  // namespace
}  // namespace tvsim
