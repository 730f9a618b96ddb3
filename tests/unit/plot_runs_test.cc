// Plots of run directories: files exist, decode as PNG with the size asked; missing
// channels are clear errors; default figures; overlaid runs.
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "engine/render/plot.h"
#include "engine/render/png_io.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

std::string make_run(const std::string& name, double k, const std::string& manifest) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_plot_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream log(d / "log.csv");
  log << "time[s],sc.err.x[rad],sc.err.y[rad],sc.tau.x[N m],ctrl.V[J]\n";
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.01 * i;
    log << t << "," << 0.3 * std::exp(-k * t) << "," << -0.1 * std::exp(-k * t) << "," << std::sin(20 * t) << ","
        << (i == 200 ? std::nan("") : std::exp(-k * t)) << "\n";
  }
  if (!manifest.empty()) std::ofstream(d / "manifest.json") << manifest;
  return d.string();
}

const char* kManifest = R"json({"plots": [
  {"name": "errors", "title": "Tracking error", "channels": ["sc.err.*"], "x": "time", "ylabel": "error [rad]", "width": 640, "height": 360},
  {"name": "lyapunov", "title": "V(t)", "channels": ["ctrl.V"], "x": "time", "ylabel": "", "width": 500, "height": 400}]})json";

TEST(PlotRuns, DeclaredFiguresAreWrittenAsPngOfTheSizeAsked) {
  const std::string run = make_run("declared", 1.0, kManifest);
  const auto files = plot_runs({run});
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], run + "/plots/errors.png");
  const PngImage a = read_png(files[0]);
  EXPECT_EQ(a.width, 640);
  EXPECT_EQ(a.height, 360);
  const PngImage b = read_png(files[1]);
  EXPECT_EQ(b.width, 500);
  EXPECT_EQ(b.height, 400);
  // Not a blank page: some pixels are neither white nor black (the coloured curves).
  long coloured = 0;
  for (std::size_t i = 0; i + 2 < a.data.size(); i += std::size_t(a.channels))
    coloured += (a.data[i] != a.data[i + 1] || a.data[i + 1] != a.data[i + 2]) ? 1 : 0;
  EXPECT_GT(coloured, 200);
  // A size override applies to every figure.
  PlotRequest req;
  req.width = 320;
  req.height = 200;
  req.out_dir = run + "/small";
  for (const auto& f : plot_runs({run}, req)) {
    const PngImage s = read_png(f);
    EXPECT_EQ(s.width, 320);
    EXPECT_EQ(s.height, 200);
  }
}

TEST(PlotRuns, ChannelMissingFromARunIsAnErrorNamingChannelAndRun) {
  const std::string run = make_run("missing", 1.0, R"({"plots": [{"name": "q", "channels": ["arm.q.*"]}]})");
  try {
    plot_runs({run});
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("arm.q.*"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(run), std::string::npos) << e.what();
  }
  EXPECT_THROW(plot_runs({run + "/nonexistent"}), std::invalid_argument);
}

TEST(PlotRuns, DefaultFiguresGroupByPrefixAndUnitAndRunsOverlay) {
  const std::string a = make_run("baseline", 1.0, "");
  const std::string b = make_run("adaptive", 2.0, "");
  const auto files = plot_runs({a, b});
  ASSERT_EQ(files.size(), 3u);  // sc.err [rad], sc.tau.x [N m], ctrl.V [J]
  EXPECT_EQ(files[0], a + "/plots/sc_err.png");  // tracking errors first
  for (const auto& f : files) {
    const PngImage img = read_png(f);
    EXPECT_EQ(img.width, 1200);
    EXPECT_EQ(img.height, 800);
  }
}

}  // namespace
}  // namespace tvsim
