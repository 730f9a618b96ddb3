// Studies: fair comparisons of controllers. A study file (scenes/studies/README.md) names a base
// scene, the controllers under test (each a set of the scene's parameters; one of them the
// candidate), the factors (scene parameters whose levels are crossed, e.g. the inertia variation
// m), replicates (scene seeds, and random initial conditions and disturbances drawn once per
// replicate, so that every controller and every level meets the same ones: the comparison is
// paired), a matching rule for a baseline's gain (bisection on one parameter until a metric, e.g.
// the RMS torque, equals the candidate's on the same replicate within a tolerance), and the
// metrics to compare.
//
// A study runs as rounds of campaigns (engine/campaign/campaign.h): round 0 runs every controller
// that is not matched, and the two ends of each matching bracket; each later round runs the next
// point of every matching that has not converged. Round k is written as a sweep file with explicit
// <case>s, DIR/rounds/<k>.xml, and run into DIR/rounds/<k>/ like any sweep (locally, or on Slurm
// with `tvsim sweep DIR/rounds/<k>.xml --emit slurm`); what a round runs depends only on the
// earlier rounds' results, so a study resumes where it stopped and gives the same tables wherever
// it ran. When nothing is left to run, the results are gathered (analyse_study) into
//   DIR/study.json         every controller's final run per level and replicate, the matched values
//   DIR/comparisons.csv    per level, baseline and metric: n, means, mean paired difference,
//                          its confidence interval, p-value and the verdict
//   DIR/matching.csv       per level, replicate and matched baseline: the candidate's metric, the
//                          matched one, their relative difference, the gain and the iterations
//   DIR/comparisons.md     the same table in markdown
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/campaign/campaign.h"
#include "engine/campaign/paired_stats.h"
#include "engine/campaign/sweep.h"

namespace tvsim {

using ParamSets = std::vector<std::pair<std::string, std::string>>;

struct StudyLevel {
  std::string value;  // the factor's value at this level (its label in the tables)
  ParamSets sets;     // what the level passes to the scene (param=value, then its own <set>s)
  SourceLoc loc;
};

struct StudyFactor {
  std::string name;   // column name (default: the parameter)
  std::string param;  // the scene parameter set to each level's value ("" = levels only set their <set>s)
  std::vector<StudyLevel> levels;
  SourceLoc loc;
};

// Bisection on a parameter: the baseline's `param` is tuned, per level and replicate, until its
// `metric` equals the target controller's on the same replicate within `tolerance` (relative).
// The search brackets the root between `low` and `high` (widened by `widen` up to `max_widen`
// times when it is not bracketed), in log(param) when scale = log (the default; needs low > 0),
// with Illinois false-position steps (a bracketing method that keeps the root between its ends,
// as bisection does, and converges faster; a step that would not shrink the bracket by a quarter
// is replaced by a bisection step).
struct StudyMatch {
  std::string param;
  std::string metric;
  std::string target;      // the controller matched (default: the candidate)
  double low = 0.0, high = 0.0;
  double tolerance = 0.01;
  int max_iterations = 40;
  double widen = 4.0;
  int max_widen = 4;
  bool log_scale = true;
  bool highest_root = false;  // of several sign changes, the one at the highest value (root="highest")
  SourceLoc loc;
};

struct StudyController {
  std::string name;
  ParamSets sets;
  bool candidate = false;
  std::optional<StudyMatch> match;
  SourceLoc loc;
};

struct StudyMetric {
  std::string name;  // a summary metric of the runs (e.g. ctl.err_rms)
  bool lower_is_better = true;
  bool judged = true;  // better="none": compared and shown, without a verdict (a descriptive metric)
  SourceLoc loc;
};

struct StudySpec {
  std::string file, name, scene, description;
  SourceLoc scene_loc;
  std::uint64_t seed = 0;              // dispersion streams of the replicates
  ParamSets sets;                      // the same override in every run
  std::vector<SourceLoc> set_locs;
  std::vector<StudyFactor> factors;
  std::vector<std::uint64_t> replicate_seeds;  // one scene seed per replicate
  std::vector<Dispersion> dispersions;         // drawn per replicate
  std::vector<StudyController> controllers;
  std::vector<StudyMetric> metrics;
  PairedOptions stats;                 // confidence, method, resamples (direction per metric)
  std::string text_hash;

  const StudyController& candidate() const;
  long level_count() const;            // product of the factors' level counts (1 without factors)
  long replicates() const { return long(replicate_seeds.size()); }
};

// Overrides from the command line (for a reduced run: fewer replicates, a shorter horizon).
struct StudyOverrides {
  long replicates = 0;  // > 0: the first N replicates only
  ParamSets sets;       // added to (or replacing) the study's <set>s
};

StudySpec load_study(const std::string& path, const StudyOverrides& ov = {});
StudySpec parse_study_string(const std::string& xml, const std::string& virtual_path, const StudyOverrides& ov = {});

// The parameters of level `l` (0 <= l < level_count, the first factor varying slowest) and their
// factor values (one per factor, for the tables).
ParamSets level_sets(const StudySpec& s, long l);
std::vector<std::string> level_values(const StudySpec& s, long l);
// The drawn dispersions of replicate r (the same for every controller and level).
ParamSets replicate_sets(const StudySpec& s, long r);

// One evaluation a round runs.
struct StudyRun {
  long level = 0, replicate = 0;
  int controller = 0;                  // index into StudySpec::controllers
  std::optional<double> matched_value; // the matched parameter's value (matched controllers)
};

struct StudyRunResult {
  std::string status = "pending";      // the case's status (done, failed, ...)
  std::string reason;
  nlohmann::json metrics = nlohmann::json::object();  // name -> value (null when absent)
};

// The state of a study after the rounds run so far (a pure function of the spec and the
// rounds' results): the next round's runs, and, when nothing is left, every final result.
struct StudyPlan {
  int rounds_done = 0;
  std::vector<StudyRun> next;          // empty: the study is complete
  nlohmann::json state;                // final runs and matching states (study.json's "runs")
};

// Reads DIR/rounds/<k>/results.json for the rounds that exist and plans the next round.
StudyPlan plan_study(const StudySpec& s, const std::string& out_dir);

// Writes the sweep file of round k (explicit cases) and returns its path.
std::string write_round(const StudySpec& s, const std::string& out_dir, int k, const std::vector<StudyRun>& runs);

struct StudyReport {
  int rounds = 0;
  long runs = 0, failed = 0;
  bool complete = false;
  bool stopped = false;       // a signal or an I/O failure stopped it
  std::string message;        // why it stopped, when it did
};

// Runs the study locally: rounds until none is left (resuming finished ones), then writes the
// tables (analyse_study). Stops on SIGINT/SIGTERM like a campaign.
StudyReport run_study(const StudySpec& s, const CampaignOptions& opt, const ControllerRegistry* builtins);

// Slurm: writes the next round's sweep file and its job array script (emit_slurm) and returns the
// script's path, or "" when the study is complete (the tables are then written).
std::string emit_study_round_slurm(const StudySpec& s, const CampaignOptions& opt, const SlurmOptions& slurm,
                                   const ControllerRegistry* builtins);

// The comparisons of a complete study.
struct StudyComparison {
  long level = 0;
  std::vector<std::string> level_values;
  std::string baseline, metric, unit;
  bool lower_is_better = true;
  bool judged = true;
  PairedComparison stats;
};

struct StudyMatchRow {
  long level = 0, replicate = 0;
  std::string baseline;
  std::string status;      // matched | unmatched (reason)
  double target = 0.0, achieved = 0.0, value = 0.0;
  int iterations = 0;
};

struct StudyAnalysis {
  std::vector<StudyComparison> comparisons;
  std::vector<StudyMatchRow> matching;
  // values[level][controller][metric] over the replicates (NaN where a run failed or was unmatched)
  std::vector<std::vector<std::vector<std::vector<double>>>> values;
  std::vector<std::string> units;  // per metric
};

// Gathers a complete study's results (std::runtime_error when rounds are missing) and writes
// DIR/study.json, comparisons.csv, comparisons.md and matching.csv.
StudyAnalysis analyse_study(const StudySpec& s, const std::string& out_dir);

// The markdown table of the comparisons (what comparisons.md holds).
std::string comparisons_markdown(const StudySpec& s, const StudyAnalysis& a);

}  // namespace tvsim
