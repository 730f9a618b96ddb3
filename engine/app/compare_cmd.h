// `tvsim compare`: the manipulator laws on the seed-001 plants, as markdown tables:
//   --table seed001 (default): every manipulator controller on every seed-001 plant;
//   --table taylor-window: the Taylor window T over 1, 5, 10, 20 control periods;
//   --table friction: link 1's friction known, adapted (seed eq. 27) or ignored.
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
// Runs what the parsed subcommand `cmd` (from add_compare_command) asks for.
int run_compare_command(const CLI::App& cmd);

}  // namespace tvsim
