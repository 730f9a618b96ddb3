// Sweep files: a campaign of runs of one base scene over grids and random dispersions of
// its ${parameters} and over seeds. The format is documented in scenes/sweeps/README.md.
// Errors read "file:line: error: <element>: what", as for scenes.
//
// Case numbering: the cases are the Cartesian product grid_1 x grid_2 x ... x seeds, the
// first grid varying slowest and the seeds fastest; case i is always the same point. The
// random dispersions of case i are drawn from streams derived from (sweep seed, i) and the
// parameter's name, so case i never depends on the other cases nor on the order or count of
// the other dispersions.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tvsim/source.h"
#include "tvsim/types.h"

namespace tvsim {

namespace xml {
class Element;
}

struct SweepGrid {
  std::string param;
  std::vector<std::string> values;  // the text each case passes as --set param=value
  SourceLoc loc;
};

enum class DispersionKind { Uniform, Normal, LogUniform, Inertia };

struct Dispersion {
  DispersionKind kind = DispersionKind::Uniform;
  std::string param;
  // Per component (a vector parameter has several): uniform and loguniform [a, b) = [low,
  // high); normal: a = mean, b = standard deviation, optionally truncated to [lo, hi] by
  // redrawing.
  std::vector<double> a, b;
  std::vector<double> lo, hi;  // normal truncation bounds (empty = none)
  // Inertia: the nominal tensor [kg m^2] about the centre of mass, the relative standard
  // deviation of its principal moments and the standard deviation [rad] of the rotation
  // angle of its principal axes (about a uniformly random axis).
  Mat3 inertia = Mat3::Identity();
  double moment_sd = 0.0, angle_sd = 0.0;
  SourceLoc loc;
};

constexpr double kMaxCaseTimeout = 1e7;  // [s] the largest per-case timeout (about 115 days)
struct SweepCase {
  long index = 0;
  std::optional<std::uint64_t> seed;  // absent: the scene's own seed
  std::vector<std::pair<std::string, std::string>> params;  // grids then dispersions, file order (or a <case>'s <set>s)
};

struct SweepSpec {
  std::string file;        // the sweep file
  std::string name;        // <sweep name>, default the file's stem
  std::string scene;       // the base scene's path, resolved against the sweep's directory
  SourceLoc scene_loc;
  std::uint64_t seed = 0;  // the sweep's own seed (dispersion streams)
  double timeout = 0.0;    // [s] <sweep timeout>: a case running longer fails (reason "timeout"); 0 = none
  SourceLoc timeout_loc;
  std::vector<std::uint64_t> seeds;  // the scene seeds; empty = the scene's own seed, one run per point
  SourceLoc seeds_loc;
  std::vector<SweepGrid> grids;
  std::vector<Dispersion> dispersions;
  std::vector<std::pair<std::string, std::string>> sets;  // <set>: the same override in every case
  std::vector<SourceLoc> set_locs;                         // where each <set> is
  // <case> elements: an explicit list of cases (each its own parameters and seed) instead of
  // grids, dispersions and seeds; a study's rounds are written this way (engine/campaign/study.h).
  std::vector<SweepCase> cases;
  std::vector<std::string> metrics;  // glob patterns of summary metrics to collect (default "*")
  SourceLoc metrics_loc;
  std::string text_hash;   // hex SHA-256 of the sweep file's bytes
};

// The largest campaign a sweep file may describe (a guard against typos such as count="1e9").
constexpr long kMaxSweepCases = 10'000'000;

// Reads a sweep file (the base scene is not read here: see campaign.h).
SweepSpec load_sweep(const std::string& path);
// The same from text; the scene path is resolved against virtual_path's directory. Never
// crashes on any input (used by the fuzzer): bad input is an InputError.
SweepSpec parse_sweep_string(const std::string& xml, const std::string& virtual_path);

long case_count(const SweepSpec& s);
// Case i (0 <= i < case_count): its grid values, drawn dispersions and seed.
SweepCase expand_case(const SweepSpec& s, long i);
// The parameter columns of the results table, in case order.
std::vector<std::string> parameter_columns(const SweepSpec& s);

// One draw of the inertia dispersion: principal moments m_k (1 + moment_sd n_k) redrawn until
// they are positive and satisfy the triangle inequality, principal axes rotated by an angle
// ~ N(0, angle_sd) about a uniformly random axis. The result is symmetric positive definite.
Mat3 draw_inertia(const Mat3& nominal, double moment_sd, double angle_sd, std::uint64_t stream);

// The sweep reader's elements for other readers of the same conventions (studies): a
// <uniform>, <normal>, <loguniform> or <inertia> element, and a <seeds> element.
Dispersion parse_dispersion_element(const xml::Element& e, const std::string& file);
std::vector<std::uint64_t> parse_seeds_element(const xml::Element& e, const std::string& file);
// The drawn value of dispersion d for case i of a sweep seeded with `seed` (the text that
// --set passes), as expand_case draws it.
std::string draw_dispersion(std::uint64_t seed, const Dispersion& d, long i);

// Shortest text that reads back as the same double ("0.1", "1e-06").
std::string format_number(double v);

}  // namespace tvsim
