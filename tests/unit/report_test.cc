// The HTML report's pieces: base64 (RFC 4648's test vectors), escaping, and a campaign
// page built from a results table: one plot per metric and swept parameter.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/app/report.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using tvsim::testing::read_file;

TEST(Report, Base64MatchesRfc4648) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(Report, CampaignPagePlotsEveryMetricAgainstEverySweptParameter) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_report_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  nlohmann::json rows = nlohmann::json::array();
  long i = 0;
  for (const char* kp : {"100", "400", "1600"})
    for (const char* eta : {"0.05", "0.2"})
      for (int seed = 0; seed < 3; ++seed, ++i)
        rows.push_back({{"case", i}, {"seed", seed}, {"params", {{"kp", kp}, {"eta", eta}}}, {"status", i == 4 ? "failed" : "done"},
                        {"reason", i == 4 ? "non-finite <state>" : ""}, {"steps", 10}, {"simulated_time", 1.0},
                        {"metrics", {{"e_rms", 0.01 / std::stod(kp) + 1e-5 * seed}, {"tau_peak", nullptr}}}});
  nlohmann::json table = {{"sweep", "demo"}, {"scene", "x.xml"}, {"cases", i}, {"parameters", {"kp", "eta"}},
                          {"metrics", {{{"name", "e_rms"}, {"unit", "rad"}}, {{"name", "tau_peak"}, {"unit", "N m"}}}},
                          {"rows", rows}};
  std::ofstream(d / "results.json") << table.dump();
  const std::string page_path = write_campaign_report(d.string());
  EXPECT_EQ(page_path, (d / "report.html").string());
  const std::string page = read_file(page_path);
  // e_rms against kp and against eta; tau_peak has no numbers, so no plot.
  std::size_t images = 0;
  for (std::size_t p = page.find("<img"); p != std::string::npos; p = page.find("<img", p + 1)) ++images;
  EXPECT_EQ(images, 2u);
  EXPECT_THAT(page, HasSubstr("e_rms against kp"));
  EXPECT_THAT(page, HasSubstr("e_rms against eta"));
  EXPECT_THAT(page, HasSubstr("[rad]"));
  EXPECT_THAT(page, HasSubstr("badge failed"));
  EXPECT_THAT(page, HasSubstr("non-finite &lt;state&gt;"));  // escaped
  EXPECT_FALSE(fs::exists(d / "report_plots")) << "temporary plots are removed";
  EXPECT_THROW(write_campaign_report((d / "nothing").string()), std::invalid_argument);
  EXPECT_THROW(write_run_report({(d / "nothing").string()}), std::invalid_argument);
}

// The report's header names what was run: each run's controllers (manifest.json's
// "controllers"), for one run and for a comparison.
TEST(Report, HeaderNamesTheControllers) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_report_ctl_" + std::to_string(::getpid()));
  fs::remove_all(d);
  for (const char* type : {"sac", "pd_attitude"}) {
    fs::create_directories(d / type);
    std::ofstream(d / type / "summary.json") << R"({"status": "done", "metrics": {}})";
    std::ofstream(d / type / "manifest.json")
        << R"({"format": 1, "scene": "x.xml", "scene_hash": "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef", "controllers": [{"name": "ctl", "type": ")"
        << type << R"(", "body": "sc", "period": 0.01}], "outputs": {"files": []}})";
  }
  const std::string one = read_file(write_run_report({(d / "sac").string()}));
  const auto header = [](const std::string& page) { return page.substr(page.find("<header>"), page.find("</header>") - page.find("<header>")); };
  EXPECT_THAT(header(one), HasSubstr("ctl: <b>sac</b> on sc"));
  ReportOptions opt;
  opt.out = (d / "both.html").string();
  const std::string both = read_file(write_run_report({(d / "sac").string(), (d / "pd_attitude").string()}, opt));
  EXPECT_THAT(header(both), HasSubstr("ctl: <b>sac</b> on sc"));
  EXPECT_THAT(header(both), HasSubstr("ctl: <b>pd_attitude</b> on sc"));
  EXPECT_THAT(both, HasSubstr("<code class=\"hash\">0123456789abcdef"));
}

}  // namespace
}  // namespace tvsim
