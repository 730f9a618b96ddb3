// `tvsim study`: fair comparisons of controllers from a study file (engine/campaign/study.h,
// scenes/studies/README.md), run as rounds of campaigns locally or on Slurm. Exit codes: 0 the
// study is complete (its tables and report written), 1 some run failed or the study was stopped
// before its end, 2 bad input, 3 an I/O error.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tvsim {

struct StudyArgs {
  std::string file;
  std::string out;
  int jobs = 0;
  bool quiet = false;
  long replicates = 0;              // > 0: the first N replicates only (a reduced study)
  std::vector<std::string> sets;    // name=value: scene parameters set in every run
  std::vector<std::string> allow_roots;
  std::string emit;                 // slurm: the next round as a job array
  bool report = false;              // only (re)write the tables and the report of a complete study
  long chunk = 1;
  std::string time = "00:30:00";
  int cpus = 1;
  std::string mem;
  std::string partition;
};

struct StudyCommand {
  CLI::App* cmd = nullptr;
  std::unique_ptr<StudyArgs> args;
};

StudyCommand add_study_command(CLI::App& app);
int run_study_command(const StudyArgs& args, const std::vector<std::string>& argv);

}  // namespace tvsim
