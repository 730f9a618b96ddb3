// The run loop in parts (Simulation::begin, advance, end), the log tap and the world's
// state vector: what the Python package steps and records, here under the C++ suite (and
// so under the sanitizers, which the Python package is not built with).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "controllers/builtin.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"

namespace tvsim {
namespace {

using ::testing::HasSubstr;

// A pendulum under the built-in PD at every other step, logged every third step: the
// schedules do not line up, so a pause between advance() calls falls anywhere.
const char* kScene = R"(<tvsim>
  <param name="q0" value="0.5"/>
  <physics dt="0.001" duration="0.2" integrator="rk4"/>
  <multibody name="p" base="fixed">
    <link name="rod" parent="base">
      <joint name="q" type="revolute" axis="0 1 0" q0="${q0}"/>
      <inertial mass="1" com="0 0 -0.5" diag="0.08 0.08 1e-4"/>
    </link>
  </multibody>
  <controller name="ctl" type="pd" period="0.002" Kp="20" Kd="2" amplitude="0.1" frequency="2" transient="0"/>
  <log decimation="3" channels="*"/>
</tvsim>)";

struct Rows {
  std::vector<double> t;
  std::vector<std::vector<double>> rows;
};

RunOptions tapped(Rows& out) {
  RunOptions opt;
  opt.quiet = true;
  opt.log_tap = [&out](double t, const std::vector<double>& row) {
    out.t.push_back(t);
    out.rows.push_back(row);
  };
  return opt;
}

ControllerRegistry builtins() {
  ControllerRegistry r;
  register_builtin_controllers(r);
  return r;
}

TEST(RunInParts, AdvancingInPiecesIsTheSameRunAsRun) {
  const ControllerRegistry reg = builtins();
  SceneSpec spec = parse_scene_string(kScene, "parts.xml");
  Rows whole, parts;
  RunResult a;
  {
    Simulation sim(spec, tapped(whole), &reg);
    a = sim.run();
  }
  Simulation sim(spec, tapped(parts), &reg);
  sim.begin();
  long taken = 0;
  for (long n : {1L, 2L, 7L, 0L, 13L, 1L, 50L}) {
    taken += sim.advance(n);
    EXPECT_EQ(sim.step_index(), taken);
    EXPECT_EQ(sim.time(), double(taken) * 0.001);
    EXPECT_FALSE(sim.ended());
  }
  EXPECT_EQ(sim.advance(1000), 200 - taken);  // stops at the run's end
  EXPECT_TRUE(sim.ended());
  EXPECT_EQ(sim.advance(10), 0);
  const RunResult b = sim.end();
  EXPECT_EQ(a.status, RunStatus::Done);
  EXPECT_EQ(b.status, RunStatus::Done);
  EXPECT_EQ(a.steps, 200);
  EXPECT_EQ(b.steps, 200);
  // Every row the log sampled (t = 0, 3 ms, ..., 198 ms and the last state at 200 ms).
  ASSERT_EQ(whole.t.size(), 68u);
  EXPECT_EQ(whole.t.back(), 0.2);
  EXPECT_EQ(whole.t, parts.t);
  EXPECT_EQ(whole.rows, parts.rows);  // bit for bit
  EXPECT_EQ(a.summary["metrics"], b.summary["metrics"]);
  EXPECT_EQ(sim.logged_channels().size(), whole.rows.front().size());
}

TEST(RunInParts, EndingEarlyIsAnInterruptedRunWithTheLastStateLogged) {
  const ControllerRegistry reg = builtins();
  SceneSpec spec = parse_scene_string(kScene, "parts.xml");
  Rows rows;
  Simulation sim(spec, tapped(rows), &reg);
  sim.begin();
  EXPECT_EQ(sim.advance(10), 10);
  const RunResult r = sim.end();
  EXPECT_EQ(r.status, RunStatus::Interrupted);
  EXPECT_THAT(r.reason, HasSubstr("stopped by the caller at t = 0.01 s (step 10 of 200)"));
  EXPECT_EQ(r.steps, 10);
  EXPECT_EQ(rows.t.back(), 0.01);  // the step reached, though not on the log's schedule
  EXPECT_THROW(sim.end(), std::logic_error);
}

TEST(RunInParts, WritingTheStateBetweenStepsIsStartingFromIt) {
  const ControllerRegistry reg = builtins();
  LoadOptions lo;
  lo.overrides = {{"q0", "0.3"}};
  SceneSpec from_03 = parse_scene_string(kScene, "parts.xml", lo);
  Rows ref, written;
  {
    Simulation sim(from_03, tapped(ref), &reg);
    sim.run();
  }
  SceneSpec spec = parse_scene_string(kScene, "parts.xml");
  Simulation sim(spec, tapped(written), &reg);
  World& w = sim.world();
  ASSERT_EQ(w.state_size(), 2);
  EXPECT_EQ(w.state_names(), (std::vector<std::string>{"p.q.q", "p.q.qd"}));
  std::vector<double> y(2);
  w.get_state(y.data());
  EXPECT_EQ(y[0], 0.5);
  y[0] = 0.3;
  w.set_state(y.data());
  EXPECT_EQ(w.plants().front()->q()[0], 0.3);  // the plant reads the new state
  sim.begin();
  while (!sim.ended()) sim.advance(17);
  sim.end();
  EXPECT_EQ(ref.rows, written.rows);
}

}  // namespace
}  // namespace tvsim

namespace tvsim {
namespace {

// Mid-run, under the adaptive integrator (whose first stage reuses the last step's
// derivative): a run that had reached another state and is given this one's goes on as
// this one does, bit for bit, so nothing computed from the state it had survives.
TEST(RunInParts, AStateWrittenMidRunDropsWhatTheIntegratorCarried) {
  const ControllerRegistry reg = builtins();
  std::string xml = kScene;
  xml.replace(xml.find("integrator=\"rk4\""), 16, "integrator=\"dopri5\"");
  LoadOptions lo;
  lo.overrides = {{"q0", "0.3"}};
  SceneSpec from_03 = parse_scene_string(xml, "parts.xml", lo);
  SceneSpec from_05 = parse_scene_string(xml, "parts.xml");
  Rows a_rows, b_rows;
  Simulation a(from_03, tapped(a_rows), &reg), b(from_05, tapped(b_rows), &reg);
  a.begin();
  b.begin();
  ASSERT_EQ(a.advance(60), 60);
  ASSERT_EQ(b.advance(60), 60);
  std::vector<double> ya(size_t(a.world().state_size())), yb(ya.size());
  a.world().get_state(ya.data());
  b.world().get_state(yb.data());
  ASSERT_NE(ya, yb);
  b.world().set_state(ya.data());
  a.advance(1000);
  b.advance(1000);
  a.end();
  b.end();
  // From the first sample after the write (t = 63 ms) on, the rows are a's.
  const size_t first = 21;
  ASSERT_EQ(a_rows.t[first], 0.063);
  ASSERT_EQ(a_rows.t.size(), b_rows.t.size());
  for (size_t i = first; i < a_rows.t.size(); ++i) EXPECT_EQ(a_rows.rows[i], b_rows.rows[i]) << "t = " << a_rows.t[i];
}

}  // namespace
}  // namespace tvsim
