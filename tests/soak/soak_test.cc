// Soak: a long run (2.5 million steps of the analytic single link under PD) whose resident
// memory stays flat and whose outputs are complete.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "controllers/builtin.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"
#include "tests/read_file.h"

namespace fs = std::filesystem;
using // gcc says __SANITIZE_ADDRESS__, clang __has_feature(address_sanitizer).
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TVSIM_CLANG_ASAN 1
#endif
#endif
#ifndef TVSIM_CLANG_ASAN
#define TVSIM_CLANG_ASAN 0
#endif

namespace tvsim;

namespace {

// Resident set size [bytes] from /proc/self/statm (second field, in pages).
long resident_bytes() {
  std::ifstream is("/proc/self/statm");
  long size = 0, resident = 0;
  is >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

using tvsim::testing::read_file;

TEST(Soak, MillionsOfStepsWithFlatMemoryAndCompleteOutput) {
  const std::string scene = std::string(TVSIM_TEST_DIR) + "/fixtures/soak/single_link_long.xml";
  SceneSpec spec = load_scene(scene);
  const double dt = spec.physics.dt;
  const long n = std::lround(spec.physics.duration / dt);
  ASSERT_GE(n, 2'000'000);
  auto out = fs::temp_directory_path() / ("tvsim_soak_" + std::to_string(::getpid()));
  fs::remove_all(out);
  RunOptions opt;
  opt.out_dir = out.string();
  opt.quiet = true;
  opt.frames = false;
  ControllerRegistry builtins;
  register_builtin_controllers(builtins);
  Simulation sim(spec, opt, &builtins);
  // Resident memory every 50 000 steps (50 s simulated), 50 samples over the run.
  std::vector<long> rss;
  sim.bus().subscribe("rss", Phase::PostStep, 50.0, [&rss](const StepInfo&) { rss.push_back(resident_bytes()); });
  RunResult r = sim.run();
  ASSERT_EQ(r.status, RunStatus::Done) << r.reason;
  EXPECT_EQ(r.steps, n);
  EXPECT_NEAR(r.time, spec.physics.duration, 1e-9 * spec.physics.duration);
  ASSERT_GE(rss.size(), 40u);

  // Flat: after the first tenth of the run (allocator and page warm-up), resident memory
  // moves by less than 1 MiB. A leak of one byte per step would add 2.25 MB over the
  // remaining 2.25 million steps, so it could not pass.
  const size_t warm = rss.size() / 10;
  auto [lo, hi] = std::minmax_element(rss.begin() + long(warm), rss.end());
#if defined(__SANITIZE_ADDRESS__) || TVSIM_CLANG_ASAN
  // AddressSanitizer keeps freed blocks in a quarantine (256 MB by default) so that it can
  // catch use after free: resident memory then grows by design and says nothing about
  // tvsim. The flatness claim is checked in the normal build; here only the output is.
  std::printf("soak: resident memory not checked under AddressSanitizer (quarantine)\n");
  (void)lo;
  (void)hi;
#else
  EXPECT_LT(*hi - *lo, 1L << 20) << "resident memory grew from " << *lo << " to " << *hi << " bytes";
#endif
  std::printf("soak: %ld steps in %.2f s (%.0f steps/s), resident %ld -> %ld kB\n", r.steps, r.wall_time,
              r.wall_time > 0 ? double(r.steps) / r.wall_time : 0.0, rss[warm] / 1024, rss.back() / 1024);

  // Complete output: the log holds every 10 000th step from t = 0 to the end, each row whole.
  std::string log = read_file(out / "log.csv");
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.back(), '\n');
  const long rows = long(std::count(log.begin(), log.end(), '\n')) - 1;
  EXPECT_EQ(rows, n / spec.log.decimation + 1);
  size_t last = log.rfind('\n', log.size() - 2);
  EXPECT_NEAR(std::stod(log.substr(last + 1)), spec.physics.duration, 1e-9 * spec.physics.duration);
  auto summary = nlohmann::json::parse(read_file(out / "summary.json"));
  EXPECT_EQ(summary["status"], "done");
  EXPECT_EQ(summary["steps"], n);
  EXPECT_EQ(summary["log"]["rows"], rows);
  EXPECT_TRUE(summary["metrics"].contains("ctl.e1_rms"));
  fs::remove_all(out);
}

}  // namespace
