// `tvsim sweep`: campaigns of runs from a sweep file (engine/campaign), locally in worker
// processes or as a Slurm job array. Exit codes: 0 every case done, 1 some case failed,
// crashed, was interrupted or is still pending, 2 bad input.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace tvsim {

// Adds the subcommand to the application and returns it (options live in this module).
CLI::App* add_sweep_command(CLI::App& app);
// Runs the parsed subcommand; argv is the whole command line (for manifests). May throw
// InputError (bad input), which the caller reports.
int run_sweep_command(const std::vector<std::string>& argv);

}  // namespace tvsim
