// What a person and a tool open after a run: log.csv with plain column names and its
// sidecar, log.h5 equal to log.csv, the log rate rule, the HTML report and plot options.
#include <cmath>
#include <cstring>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/io/hdf5_log.h"
#include "engine/io/log_reader.h"
#include "tests/e2e/cli_helpers.h"

namespace fs = std::filesystem;
using namespace tvsim::testing;
using ::testing::HasSubstr;

namespace {

// One run of the outputs fixture shared by the tests here (frames, both log formats).
const fs::path& outputs_run() {
  static const fs::path d = [] {
    auto dir = fresh_dir("outputs_run");
    auto r = run_tvsim("run " + fixture("scenes/outputs.xml") + " --quiet --out " + dir.string(), "outputs_run");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return dir;
  }();
  return d;
}

TEST(Outputs, Hdf5LogReadsBackEqualToTheCsvLog) {
  const fs::path& d = outputs_run();
  ASSERT_TRUE(fs::exists(d / "log.csv"));
  ASSERT_TRUE(fs::exists(d / "log.h5"));
  const tvsim::RunLog csv = tvsim::read_csv_log((d / "log.csv").string());
  const tvsim::Hdf5Columns h5 = tvsim::read_hdf5_log((d / "log.h5").string());
  ASSERT_EQ(h5.names, csv.names) << "same columns in the same order";
  EXPECT_EQ(h5.units, csv.units) << "HDF5 attributes and the CSV sidecar agree";
  EXPECT_EQ(h5.descriptions, csv.descriptions);
  ASSERT_GT(csv.cols[0].size(), 50u);
  for (std::size_t c = 0; c < csv.names.size(); ++c) {
    ASSERT_EQ(h5.values[c].size(), csv.cols[c].size()) << csv.names[c];
    for (std::size_t i = 0; i < csv.cols[c].size(); ++i)
      ASSERT_EQ(h5.values[c][i], csv.cols[c][i]) << csv.names[c] << " row " << i << ": not bit for bit";
  }
  EXPECT_EQ(csv.units[0], "s");
  EXPECT_EQ(csv.units[std::size_t(csv.column("ctl.e1"))], "rad");
  EXPECT_EQ(csv.units[std::size_t(csv.column("ctl.tau1"))], "N m");
  // The manifest names the sidecar and both files.
  auto manifest = nlohmann::json::parse(read_file(d / "manifest.json"));
  EXPECT_EQ(manifest["log"]["columns"], "log_columns.json");
  EXPECT_EQ(manifest["log"]["files"], nlohmann::json::array({"log.csv", "log.h5"}));
}

TEST(Outputs, H5dumpReadsTheDatasetsWithUnitsChunked) {
  const fs::path& d = outputs_run();
  auto out = fresh_dir("h5dump");
  const std::string cmd = "h5dump -p -d /ctl.e1 " + (d / "log.h5").string() + " >" + (out / "o").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(out / "o");
  const std::string o = read_file(out / "o");
  EXPECT_THAT(o, HasSubstr("DATASET \"/ctl.e1\""));
  EXPECT_THAT(o, HasSubstr("H5T_IEEE_F64LE"));
  EXPECT_THAT(o, HasSubstr("CHUNKED"));
  // Uncompressed: raw data reaches the file as written (what a killed run leaves is readable).
  EXPECT_THAT(o, HasSubstr("FILTERS {\n      NONE"));
  EXPECT_THAT(o, HasSubstr("\"unit\""));
  EXPECT_THAT(o, HasSubstr("\"rad\""));
}

TEST(Outputs, LogAt30HzOnAMillisecondStepTakesTheNearestSteps) {
  const tvsim::RunLog csv = tvsim::read_csv_log((outputs_run() / "log.csv").string());
  const auto& t = csv.cols[0];
  // 2 s at 30 Hz: samples 0..60 at n / 30 s, each at the step nearest to it.
  ASSERT_EQ(t.size(), 61u);
  for (std::size_t n = 0; n < t.size(); ++n) EXPECT_LE(std::abs(t[n] - double(n) / 30.0), 0.0005 + 1e-12) << n;
  EXPECT_EQ(t.back(), 2.0);
  auto summary = nlohmann::json::parse(read_file(outputs_run() / "summary.json"));
  EXPECT_NEAR(summary["log"]["rate"].get<double>(), 30.0, 1e-9);
  EXPECT_EQ(summary["log"]["rows"], 61);
}

TEST(Outputs, ReportIsOneSelfContainedPageWithSummaryMetricsPlotsFramesAndManifest) {
  const fs::path& d = outputs_run();
  auto r = run_tvsim("report " + d.string(), "report");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("report.html"));
  const std::string page = read_file(d / "report.html");
  EXPECT_THAT(page, HasSubstr("<!doctype html>"));
  EXPECT_THAT(page, HasSubstr("Pendulum under PD"));
  EXPECT_THAT(page, HasSubstr("badge done"));
  EXPECT_THAT(page, HasSubstr("ctl.e1_rms"));
  EXPECT_THAT(page, HasSubstr("<td>rad</td>"));       // metrics carry their units
  EXPECT_THAT(page, HasSubstr("t = 0.25 s"));         // the frame strip
  EXPECT_THAT(page, HasSubstr("kp"));                 // the parameters
  EXPECT_THAT(page, HasSubstr("bullet"));             // versions
  EXPECT_THAT(page, HasSubstr("&lt;controller"));     // the scene file, escaped
  // Self-contained: every src and href is a data: URI.
  std::size_t images = 0;
  for (const char* attr : {"src=\"", "href=\""}) {
    for (std::size_t p = page.find(attr); p != std::string::npos; p = page.find(attr, p + 1)) {
      EXPECT_EQ(page.compare(p + std::strlen(attr), 5, "data:"), 0) << page.substr(p, 60);
      images += page.compare(p, 26, "src=\"data:image/png;base64") == 0;
    }
  }
  EXPECT_GE(images, 2u + 8u);  // two plots and a strip of eight frames
  // Two runs side by side: one table of metrics, both labels.
  auto two = fresh_dir("report_two") / "both.html";
  auto r2 = run_tvsim("report " + d.string() + " " + d.string() + " --out " + two.string(), "report2");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const std::string both = read_file(two);
  EXPECT_THAT(both, HasSubstr("Comparison of 2 runs"));
  EXPECT_THAT(both, HasSubstr("runs overlaid"));
  // Not a run directory: a clear error.
  auto bad = run_tvsim("report " + fresh_dir("empty").string(), "report_bad");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("not a run directory"));
}

TEST(Outputs, PlotsAndReportsReadARunThatKeptOnlyItsHdf5Log) {
  auto d = fresh_dir("h5_only");
  for (const char* f : {"log.h5", "manifest.json", "summary.json"}) fs::copy_file(outputs_run() / f, d / f);
  auto r = run_tvsim("plot " + d.string(), "h5_plot");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(d / "plots/tracking.png"));
  EXPECT_TRUE(fs::exists(d / "plots/error_log.png"));
}

TEST(Outputs, ALogRateAboveTheStepRateIsRefusedByCheckAndRun) {
  auto d = fresh_dir("fast_log");
  std::ofstream(d / "fast.xml") << R"(<tvsim>
  <physics dt="0.01" duration="0.1"/>
  <multibody name="arm" base="fixed">
    <link name="l1"><joint name="q1" type="revolute"/><inertial mass="1" diag="0.1 0.1 0.1"/></link>
  </multibody>
  <log rate="200"/>
</tvsim>)";
  for (const char* cmd : {"check ", "run --quiet --out "}) {
    const std::string extra = std::string(cmd).find("run") == 0 ? (d / "out").string() + " " : "";
    auto r = run_tvsim(std::string(cmd) + extra + (d / "fast.xml").string(), "fast");
    EXPECT_EQ(r.exit_code, 2) << cmd << r.err;
    EXPECT_THAT(r.err, HasSubstr("fast.xml:6: error: <log>: log rate 200 Hz is above the step rate")) << cmd;
  }
}

TEST(Outputs, PlotCommandTakesAxisOptionsAndAChannelList) {
  const fs::path& d = outputs_run();
  auto out = fresh_dir("plot_opts");
  auto r = run_tvsim("plot " + d.string() + " --out " + out.string() +
                     " --channels 'ctl.*' --title 'Errors' --yscale log --window 0.5 2 --ylim 1e-6 1", "plot_opts");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "channels.png"));
  auto bad = run_tvsim("plot " + d.string() + " --out " + out.string() + " --xlim 2 1", "plot_bad");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_THAT(bad.err, HasSubstr("low < high"));
}

}  // namespace
