// Figures of logged runs: `tvsim plot RUNDIR [RUNDIR2 ...]` (PLplot, cairo PNG driver).
#pragma once

#include <string>
#include <vector>

namespace tvsim {

struct PlotRequest {
  int width = 0, height = 0;   // [px] override every figure's size; 0 = the figure's own (default 1200x800)
  std::string out_dir;         // "" = <first run>/plots
  std::string format = "png";  // only "png"
  std::vector<std::string> only;  // figure names to make; empty = all
};

// Reads each RUNDIR/log.csv (header "time[s],name[unit],...", one row per sample) and
// RUNDIR/manifest.json ("plots": [{name, title, channels: [glob...], x, ylabel, width,
// height}], may be absent or empty) and writes <out_dir>/<name>.png. With several runs the
// figures of the first run's declarations overlay every run (legend: channel and run dir
// name; one line style per run). Without declared plots: default figures grouped by
// channel prefix and unit, those a control engineer looks at first ordered first
// (tracking errors, rates, torques, estimates against truth, inertia, V).
// A channel or pattern that matches nothing in a run: std::invalid_argument naming the
// channel and the run. Returns the written files.
std::vector<std::string> plot_runs(const std::vector<std::string>& run_dirs, const PlotRequest& req = {});

}  // namespace tvsim
