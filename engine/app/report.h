// HTML reports: one self-contained page (styles and images inline, no script, nothing
// fetched) that a person opens after a run or a campaign.
//
//   tvsim report RUNDIR [RUNDIR...] [--out FILE]   summary, metrics with units, status and
//       events, the plots, the video or a strip of frames, the manifest (scene, parameters,
//       versions); several runs side by side, with their metrics in one table and overlaid plots.
//   tvsim sweep ... writes DIR/report.html: the results table and, for each metric, a plot
//       against each swept parameter with the spread over seeds (mean +- sd and every case).
#pragma once

#include "tvsim/export.h"
#include <string>
#include <vector>

namespace tvsim {

struct ReportOptions {
  std::string out;            // the page; "" = RUNDIR/report.html (one run) or ./report.html
  int max_frames = 8;         // frames in the strip
  long max_embed_bytes = 24L << 20;  // a video larger than this is linked, not embedded
};

// Writes the page and returns its path. std::invalid_argument when a directory is not a
// run directory (no summary.json and no manifest.json).
TVSIM_API std::string write_run_report(const std::vector<std::string>& run_dirs, const ReportOptions& opt = {});

// DIR/report.html of a campaign directory (results.json, sweep.json); returns its path.
TVSIM_API std::string write_campaign_report(const std::string& campaign_dir, const ReportOptions& opt = {});

// DIR/report.html of a study directory (study.json, engine/campaign/study.h), with its figures
// written to DIR/plots/: per metric, the paired difference candidate - baseline against the
// (first) factor, mean and confidence interval per baseline with every replicate's difference,
// and each controller's values (mean and confidence interval of the mean); the comparisons table
// with the verdicts, and the matching of the baselines' gains. Returns the page's path.
std::string write_study_report(const std::string& study_dir, const ReportOptions& opt = {});

// Helpers (tested on their own).
std::string base64(const std::string& bytes);

}  // namespace tvsim
