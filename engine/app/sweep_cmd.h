// `tvsim sweep`: campaigns of runs from a sweep file (engine/campaign), locally in worker
// processes or as a Slurm job array. Exit codes: 0 every case done, 1 some case failed,
// crashed, was interrupted or is still pending, 2 bad input, 3 the results could not be
// written (an I/O error; the message says where the cases' results are).
#pragma once

#include "tvsim/export.h"
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tvsim {

// The command's options, filled by the parser (owned by the caller, not a global).
struct SweepArgs {
  std::string file;
  std::string out;
  int jobs = 0;
  long case_index = -1;
  bool retry_failed = false;
  std::string keep = "none";
  std::string emit;
  bool collect = false;
  bool list = false;
  bool quiet = false;
  std::vector<std::string> allow_roots;
  std::vector<std::string> sets;  // --set name=value for every case
  long chunk = 1;
  std::string time = "00:30:00";
  int cpus = 1;
  std::string mem;  // "" = kDefaultSlurmMem, or measured with measure_mem (see emit_slurm)
  bool measure_mem = false;  // --measure-mem: run case 0 here (its plugins too) for at most kMeasureSeconds
  std::string partition;
  double timeout = 0.0;  // [s] --timeout per case (0 = the sweep file's, or none)
};

// The most worker processes `--jobs` takes.
constexpr int kMaxJobs = 1024;

struct SweepCommand {
  CLI::App* cmd = nullptr;
  std::unique_ptr<SweepArgs> args;  // stable address for the parser
};

// Adds the subcommand to the application.
SweepCommand add_sweep_command(CLI::App& app);
// Runs the parsed subcommand; argv is the whole command line (for manifests). May throw
// InputError (bad input) or IoError, which the caller reports.
TVSIM_API int run_sweep_command(const SweepArgs& args, const std::vector<std::string>& argv);

}  // namespace tvsim
