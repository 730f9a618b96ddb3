// Bad values that reach a campaign's cases through --set overrides, and the load-time
// errors the scene tests (scene_*_test.cc, fixtures/malformed) do not cover because they
// are found when the simulation is built: an unknown controller type, an unknown
// controller or analytic-model parameter, a NaN or a non-positive inertia passed to a
// controller or model. Each is an InputError with the file and line of the element.
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controllers/builtin.h"
#include "tvsim/error.h"
#include "engine/scene/load.h"
#include "engine/sim/simulation.h"

using namespace tvsim;
using ::testing::HasSubstr;

namespace {

const std::string kScene = std::string(TVSIM_TEST_DIR) + "/fixtures/sweeps/single_link_pd.xml";

// 1-based line of the first line of the scene containing `needle`.
int line_of(const std::string& needle) {
  std::ifstream is(kScene);
  std::string l;
  for (int n = 1; std::getline(is, l); ++n)
    if (l.find(needle) != std::string::npos) return n;
  return -1;
}

// The error of loading the scene with overrides and building its simulation ("" if none).
std::string build_error(const std::map<std::string, std::string>& overrides, const std::string& text = "") {
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  LoadOptions opt;
  opt.overrides = overrides;
  try {
    SceneSpec spec = text.empty() ? load_scene(kScene, opt) : parse_scene_string(text, "inline.xml", opt);
    RunOptions ro;
    ro.quiet = true;
    Simulation sim(spec, ro, &reg);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string at(const std::string& element_line_needle, const std::string& element) {
  return kScene + ":" + std::to_string(line_of(element_line_needle)) + ": error: <" + element + ">";
}

TEST(LoadErrors, TheFixtureSceneBuilds) { EXPECT_EQ(build_error({}), ""); }

TEST(LoadErrors, UnknownControllerType) {
  std::string e = build_error({{"controller", "pid_typo"}});
  EXPECT_THAT(e, HasSubstr(at("<controller", "controller")));
  EXPECT_THAT(e, HasSubstr("unknown controller type 'pid_typo'"));
}

TEST(LoadErrors, NanGainReachesTheControllerAsAnError) {
  std::string e = build_error({{"kp", "nan"}});
  EXPECT_THAT(e, HasSubstr(at("<controller", "controller")));
  EXPECT_THAT(e, HasSubstr("Kp"));
}

TEST(LoadErrors, NonPositiveInertiaOfTheAnalyticModel) {
  std::string e = build_error({{"I0", "-3"}});
  EXPECT_THAT(e, HasSubstr(at("<analytic", "analytic")));
  EXPECT_THAT(e, HasSubstr("I0"));
  EXPECT_THAT(build_error({{"I0", "0"}}), HasSubstr(at("<analytic", "analytic")));
}

TEST(LoadErrors, NanInertiaOfTheAnalyticModel) {
  EXPECT_THAT(build_error({{"I0", "nan"}}), HasSubstr(at("<analytic", "analytic")));
}

const char* kInline = R"(<tvsim>
  <physics dt="0.001" duration="0.01" plant="analytic"/>
  <analytic model="single_link" name="arm" %A%/>
  <controller name="ctl" type="pd" body="arm"
              Kp="1" %C%/>
</tvsim>
)";

std::string inline_scene(const std::string& analytic, const std::string& controller) {
  std::string s = kInline;
  s.replace(s.find("%A%"), 3, analytic);
  s.replace(s.find("%C%"), 3, controller);
  return s;
}

TEST(LoadErrors, UnknownControllerParameterNamesItsLine) {
  std::string e = build_error({}, inline_scene("", "Kq=\"2\""));
  EXPECT_THAT(e, HasSubstr("inline.xml:5: error: <controller>"));
  EXPECT_THAT(e, HasSubstr("unknown parameter 'Kq'"));
}

TEST(LoadErrors, UnknownAnalyticModelParameterNamesItsLine) {
  std::string e = build_error({}, inline_scene("J0=\"3\"", ""));
  EXPECT_THAT(e, HasSubstr("inline.xml:3: error: <analytic>"));
  EXPECT_THAT(e, HasSubstr("J0"));
}

TEST(LoadErrors, UnknownAnalyticModel) {
  std::string t = inline_scene("", "");
  t.replace(t.find("single_link"), 11, "single_lnk");
  std::string e = build_error({}, t);
  EXPECT_THAT(e, HasSubstr("inline.xml:3: error: <analytic>"));
  EXPECT_THAT(e, HasSubstr("single_lnk"));
}

TEST(LoadErrors, ControlPeriodNotAMultipleOfTheStepViaOverride) {
  std::string t = inline_scene("", "period=\"${p}\"");
  t.insert(t.find("  <physics"), "  <param name=\"p\" value=\"0.002\"/>\n");
  EXPECT_EQ(build_error({}, t), "");
  std::string e = build_error({{"p", "0.0015"}}, t);
  EXPECT_THAT(e, HasSubstr("inline.xml:6: error: <controller>: attribute 'period'"));  // the attribute's line
  EXPECT_THAT(e, HasSubstr("multiple"));
}

}  // namespace
