// Running a campaign: the cases of a sweep, each in its own worker process (a crash or a
// diverged run is contained and recorded), resumable, with one results table.
//
// Layout of a campaign directory DIR:
//   DIR/sweep.json             what the campaign is (sweep hash, case count, columns); a rerun
//                              with a different sweep or scene is refused
//   DIR/cases/000012/          case 12's run directory: result.json (written last, atomically),
//                              summary.json, manifest.json, stderr.txt; log.csv and frames/
//                              only with --keep logs / frames
//   DIR/results.csv, results.json   one row per case: case, seed, parameters, status, reason,
//                              steps, simulated time, metrics (no wall time: the table of a
//                              campaign is the same wherever and however fast it ran)
//   DIR/timing.csv             case, wall time [s], host
//   DIR/sweep.sbatch           (--emit slurm) a Slurm job array over the cases
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/campaign/sweep.h"
#include "engine/io/frame_sink.h"
#include "engine/scene/load.h"
#include "tvsim/controller.h"

namespace tvsim {

enum class Keep { None, Logs, Frames };

struct CampaignOptions {
  std::string out_dir;
  int jobs = 1;                  // worker processes
  bool retry_failed = false;     // rerun cases recorded as failed or crashed
  Keep keep = Keep::None;
  bool quiet = false;            // no progress bar
  LoadOptions load;              // allowed roots for the base scene (overrides come from the cases)
  std::vector<std::string> command_line;
  FrameSinkFactory frame_sink;   // the renderer, for Keep::Frames
  double timeout = 0.0;          // [s] per case (--timeout), over the sweep file's; 0 = the sweep's (or none)
};

// A case that runs longer than its timeout gets SIGTERM, and SIGKILL kTimeoutGraceSeconds
// later; it is recorded failed with the reason "timeout: ...".
constexpr double kTimeoutGraceSeconds = 5.0;

// Case status in the table: done, failed (diverged, a controller's stop, bad parameters,
// or a metric the sweep collects has no value: the case measured nothing), crashed (the
// worker died), io_error (the case's outputs could not be written), interrupted, pending
// (not run yet).
struct CampaignReport {
  long total = 0, ran = 0, skipped = 0;
  long done = 0, failed = 0, crashed = 0, interrupted = 0, io_error = 0, pending = 0;
  double wall_time = 0.0;  // [s]
  bool stopped_by_signal = false;
  bool interrupted_scan = false;  // a signal came while the recorded results were read: nothing ran, no table
  std::string io_stop;      // an I/O failure that stopped the campaign launching cases ("" = none)
  std::string table_error;  // the results table could not be written: why, and how to gather it later
};

// Reads the base scene once (with the <set> overrides) and checks that every swept
// parameter is declared by it; errors name the sweep file's line.
void check_sweep_against_scene(const SweepSpec& s, const LoadOptions& load);

// Runs every case not already finished (see retry_failed), `jobs` at a time, and writes the
// results table. Stops launching cases on SIGINT/SIGTERM/SIGHUP (interrupt_signal()), lets
// the running ones write their interrupted state, and writes a consistent table. One
// campaign at a time in a directory (a lock); room for the table is reserved before the
// first case, and an I/O failure (a full disk) stops launching cases and is reported
// (io_stop, table_error), never lost.
CampaignReport run_campaign(const SweepSpec& s, const CampaignOptions& opt, const ControllerRegistry* builtins);

// Runs case i alone (in a worker process), whatever its recorded state. Does not write the
// table (tasks of a cluster job array run this concurrently); returns the case's result.
// Only case i is expanded, whatever the size of the sweep.
nlohmann::json run_single_case(const SweepSpec& s, long i, const CampaignOptions& opt,
                               const ControllerRegistry* builtins);

// Gathers every case's result.json into results.csv, results.json and timing.csv.
CampaignReport collect_results(const SweepSpec& s, const std::string& out_dir);

// Slurm's default MaxArraySize (slurm.conf): array indices 0 to 1000.
constexpr long kSlurmDefaultMaxArraySize = 1001;
constexpr const char* kDefaultSlurmMem = "1G";
constexpr double kMeasureSeconds = 60.0;  // [s] --measure-mem: case 0 is stopped after this

struct SlurmOptions {
  long chunk = 1;                // cases per array task
  std::string time = "00:30:00";
  int cpus = 1;
  std::string mem;               // "" = kDefaultSlurmMem, or measured (measure_mem)
  bool measure_mem = false;      // run case 0 here (scene code, plugins) for at most kMeasureSeconds: twice its peak
  std::string partition;         // "" = the cluster's default
  std::string tvsim_binary;      // absolute path of the tvsim executable
  std::string sweep_file;        // absolute path of the sweep file
  std::vector<std::string> extra_args;  // passed to every `tvsim sweep ... --case i` (e.g. --allow-root)
};

// Writes DIR/sweep.sbatch (and DIR/sweep.json) and returns the script's path. Every value
// written into the script is validated (time, memory, partition) or quoted (paths); a path
// with a newline or a double quote is refused. No scene code runs: without slurm.mem the
// memory request is kDefaultSlurmMem, unless measure_mem asks to run case 0 (with
// `builtins`, in a child process stopped after kMeasureSeconds).
std::string emit_slurm(const SweepSpec& s, const CampaignOptions& opt, const SlurmOptions& slurm,
                       const ControllerRegistry* builtins = nullptr);

// The directory of case i under out_dir ("DIR/cases/000012").
std::string case_dir(const std::string& out_dir, long i, long total);

}  // namespace tvsim
