// `tvsim compare`: every manipulator controller on every seed-001 plant, one table.
// Runs each (plant, controller) pair in memory (no files): the plant comes from a scene
// (scenes/single_link_*.xml, twolink_experiment.xml, pouring_outflow.xml, with --set
// plant=analytic|bullet), the controller from a preset (the scenes' own controllers where
// a scene has one, else the gains documented in compare_cmd.cc), and prints the tracking
// metrics of controllers/basic/tracking.h as a markdown table.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tvsim {

CLI::App* add_compare_command(CLI::App& app);
int run_compare_command();

}  // namespace tvsim
