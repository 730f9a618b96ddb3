// `tvsim compare`: every manipulator controller on every seed-001 plant, one table.
// Runs each (plant, controller) pair in memory (no files): the plant comes from a scene
// (scenes/single_link_*.xml, twolink_experiment.xml, pouring_outflow.xml, with --set
// plant=analytic|bullet), the controller from a preset (the scenes' own controllers where
// a scene has one, else the gains documented in compare_cmd.cc), and prints the tracking
// metrics of controllers/basic/tracking.h as a markdown table.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tvsim {

// The command's options, filled by the parser (owned by the caller, not a global).
struct CompareOptions {
  std::string root;                  // repository root (scenes/)
  std::vector<std::string> plants;   // filter: single_link, twolink, pouring
  std::vector<std::string> controllers;
  double duration = 0.0;             // 0 = the scenes' own
  std::string out;                   // also write the table here
};

struct CompareCommand {
  CLI::App* cmd = nullptr;
  std::unique_ptr<CompareOptions> options;  // stable address for the parser
};

CompareCommand add_compare_command(CLI::App& app);
int run_compare_command(const CompareOptions& options);

}  // namespace tvsim
