// One test per malformed scene in tests/fixtures/malformed: each must fail to load with an
// InputError whose message starts with the exact "file:line: error: <element>: " of the
// mistake (the included file's own name and line when the mistake is in an included file).
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/scene/load.h"

namespace tvsim {
namespace {

struct Malformed {
  const char* fixture;   // tests/fixtures/malformed/<fixture>.xml
  const char* file;      // the file the error names (an included file for some)
  int line;
  const char* element;
  const char* detail;    // a phrase of the explanation
};

std::ostream& operator<<(std::ostream& os, const Malformed& m) { return os << m.fixture; }

const std::string kDir = std::string(TVSIM_TEST_DIR) + "/fixtures/malformed";

const Malformed kCases[] = {
    {"mass_zero", "mass_zero", 6, "inertial", "mass must be > 0"},
    {"mass_negative", "mass_negative", 6, "inertial", "mass must be > 0"},
    {"inertia_not_positive_definite", "inertia_not_positive_definite", 6, "inertial", "not positive definite"},
    {"inertia_triangle_inequality", "inertia_triangle_inequality", 6, "inertial", "triangle inequality"},
    {"inertia_not_symmetric", "inertia_not_symmetric", 6, "inertial", "not symmetric"},
    {"dt_zero", "dt_zero", 2, "physics", "attribute 'dt'"},
    {"dt_negative", "dt_negative", 2, "physics", "attribute 'dt'"},
    {"duration_zero", "duration_zero", 2, "physics", "attribute 'duration'"},
    {"period_not_multiple", "period_not_multiple", 9, "controller", "not a positive integer multiple"},
    {"period_below_dt", "period_below_dt", 9, "controller", "not a positive integer multiple"},
    {"nan_in_vector", "nan_in_vector", 6, "inertial", "attribute 'com'"},
    {"inf_number", "inf_number", 6, "inertial", "expected a finite number"},
    {"overflow_number", "overflow_number", 2, "physics", "expected a finite number"},
    {"trailing_garbage", "trailing_garbage", 6, "inertial", "got '3x'"},
    {"vector_wrong_count", "vector_wrong_count", 5, "joint", "expected 3 numbers"},
    {"axis_zero", "axis_zero", 5, "joint", "zero length"},
    {"unknown_integrator", "unknown_integrator", 2, "physics", "unknown value 'rk45'"},
    {"unknown_plant", "unknown_plant", 2, "physics", "unknown value 'mujoco'"},
    {"unknown_joint_type", "unknown_joint_type", 5, "joint", "unknown value 'hinge'"},
    {"unknown_geometry_type", "unknown_geometry_type", 7, "visual", "unknown value 'cube'"},
    {"attribute_not_for_type", "attribute_not_for_type", 7, "visual", "does not apply to type 'box'"},
    {"unknown_attribute", "unknown_attribute", 5, "joint", "unknown attribute 'damping'"},
    {"unknown_element", "unknown_element", 7, "visul", "unknown element inside <link>"},
    {"unknown_top_element", "unknown_top_element", 9, "contoller", "unknown element inside <tvsim>"},
    {"xml_syntax", "xml_syntax", 7, "xml", "malformed XML"},
    {"wrong_root", "wrong_root", 1, "scene", "root element must be <tvsim>"},
    {"unresolved_param", "unresolved_param", 6, "inertial", "unresolved ${link_mass}"},
    {"param_used_before_declared", "param_used_before_declared", 6, "inertial", "unresolved ${m}"},
    {"param_declared_twice", "param_declared_twice", 10, "param", "declared twice"},
    {"param_value_not_number", "param_value_not_number", 7, "inertial", "from '${m}'"},
    {"duplicate_body", "duplicate_body", 9, "multibody", "a second body named 'arm'"},
    {"duplicate_link", "duplicate_link", 8, "link", "a second link named 'l1'"},
    {"duplicate_joint", "duplicate_joint", 9, "joint", "a second joint named 'q1'"},
    {"duplicate_controller", "duplicate_controller", 10, "controller", "a second controller named 'ctl'"},
    {"parent_unknown", "parent_unknown", 4, "link", "which is not a link"},
    {"parent_declared_later", "parent_declared_later", 4, "link", "declared later"},
    {"mesh_missing", "mesh_missing", 7, "visual", "does not exist"},
    {"mesh_outside_root", "mesh_outside_root", 7, "visual", "outside the allowed roots"},
    {"include_missing", "include_missing", 9, "include", "does not exist"},
    {"include_outside_root", "include_outside_root", 9, "include", "outside the allowed roots"},
    {"include_cycle", "include_cycle_b", 3, "include", "include cycle"},
    {"include_error", "include_error_part", 6, "inertial", "mass must be > 0"},
    {"table_not_increasing", "table_not_increasing", 13, "row", "strictly increasing"},
    {"table_row_size", "table_row_size", 12, "row", "expected 3 numbers"},
    {"load_without_function", "load_without_function", 9, "load", "missing the load"},
    {"load_unknown_body", "load_unknown_body", 9, "load", "no body named 'rm'"},
    {"load_unknown_link", "load_unknown_link", 9, "load", "no link named 'l9'"},
    {"quat_and_rpy", "quat_and_rpy", 5, "joint", "either quat or rpy"},
    {"quat_not_unit", "quat_not_unit", 5, "joint", "unit quaternion"},
    {"limit_without_upper", "limit_without_upper", 5, "joint", "both lower and upper"},
    {"link_without_joint", "link_without_joint", 4, "link", "has no <joint>"},
    {"floating_without_inertial", "floating_without_inertial", 3, "multibody", "floating base"},
    {"analytic_plant_without_model", "analytic_plant_without_model", 2, "physics", "needs an <analytic"},
    {"controller_missing_type", "controller_missing_type", 9, "controller", "missing attribute 'type'"},
    {"camera_unknown_mode", "camera_unknown_mode", 9, "camera", "unknown value 'orbit'"},
    {"log_bad_decimation", "log_bad_decimation", 9, "log", "expected an integer"},
    {"log_rate_and_decimation", "log_rate_and_decimation", 9, "log", "not both"},
    {"log_unknown_format", "log_unknown_format", 9, "log", "unknown log format 'parquet'"},
    {"plot_bad_range", "plot_bad_range", 9, "plot", "expected low < high"},
    {"plot_log_ylim", "plot_log_ylim", 9, "plot", "a log scale needs ylim > 0"},
    {"second_physics", "second_physics", 9, "physics", "a second <physics>"},
    {"effector_unknown_child", "effector_unknown_child", 10, "slosh_mode", "unknown element inside <tank>"},
    // Element kinds and their parameters come from the element catalog: the reader refuses
    // what the world would refuse at start-up (<payload> and <container> were accepted
    // here and refused by the world; unknown parameters only when the effector was built).
    {"element_removed_payload", "element_removed_payload", 8, "payload", "unknown element inside <tvsim>"},
    {"element_removed_container", "element_removed_container", 8, "container", "unknown element inside <tvsim>"},
    {"element_unknown_parameter", "element_unknown_parameter", 9, "tank", "unknown parameter 'capacity'"},
    {"element_parameter_not_integer", "element_parameter_not_integer", 8, "particles",
     "parameter 'count': expected an integer"},
    {"element_child_not_taken", "element_child_not_taken", 9, "thruster", "unknown element inside <thruster_couples>"},
    {"element_child_at_top", "element_child_at_top", 8, "slosh", "unknown element inside <tvsim>"},
    {"element_missing_required", "element_missing_required", 8, "thruster", "parameter 'direction' missing"},
    {"unexpected_text", "unexpected_text", 2, "physics", "unexpected text"},
    // A run must take at least one step (dt above the duration, dt = 1e308, a duration of
    // 1e-300 s all gave 0-step runs reported as done).
    {"duration_below_dt", "duration_below_dt", 2, "physics", "would take no whole step"},
    {"dt_huge", "dt_huge", 2, "physics", "would take no whole step"},
    {"duration_tiny", "duration_tiny", 2, "physics", "would take no whole step"},
    // An empty scene names its root element's line (its error had no file:line).
    {"empty_scene", "empty_scene", 1, "tvsim", "nothing to simulate"},
    // A Latin-1 file (not UTF-8) is refused at the line of its first bad byte.
    {"latin1_text", "latin1_text", 1, "xml", "invalid UTF-8 (byte 0xE9)"},
    // The renderer takes 16 to 8192 px a side; the scene reader allowed up to 16384.
    {"camera_too_large", "camera_too_large", 10, "camera", "16 to 8192 px"},
};

class MalformedScene : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedScene, FailsWithFileLineAndElement) {
  const Malformed& m = GetParam();
  LoadOptions opt;
  opt.allowed_roots = {kDir};  // the fixtures' own directory, as the CLI would pass it
  std::string path = kDir + "/" + m.fixture + ".xml";
  std::string prefix = kDir + "/" + m.file + ".xml:" + std::to_string(m.line) + ": error: <" + m.element + ">: ";
  try {
    load_scene(path, opt);
    FAIL() << path << " loaded without an error";
  } catch (const InputError& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.substr(0, prefix.size()), prefix) << msg;
    EXPECT_NE(msg.find(m.detail), std::string::npos) << "expected '" << m.detail << "' in: " << msg;
    EXPECT_EQ(e.where().line, m.line);
    EXPECT_EQ(e.element(), m.element);
  }
}

INSTANTIATE_TEST_SUITE_P(Fixtures, MalformedScene, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Malformed>& info) { return std::string(info.param.fixture); });

// Every file in the folder is malformed on its own (tvsim check exits 2 on each), and
// every fixture but the two included helpers has its case above.
TEST(MalformedScene, EveryFixtureFailsOnItsOwnAndHasACase) {
  std::set<std::string> cased{"include_cycle_b", "include_error_part"};
  for (const auto& m : kCases) cased.insert(m.fixture);
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    if (entry.path().extension() != ".xml") continue;
    ++n;
    std::string stem = entry.path().stem().string();
    EXPECT_EQ(cased.count(stem), 1u) << stem << ".xml has no test case";
    LoadOptions opt;
    opt.allowed_roots = {kDir};
    EXPECT_THROW(load_scene(entry.path().string(), opt), InputError) << stem;
  }
  EXPECT_EQ(size_t(n), cased.size());
}

}  // namespace
}  // namespace tvsim
