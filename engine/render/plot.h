// Figures of logged runs: `tvsim plot RUNDIR [RUNDIR2 ...]` (PLplot, cairo PNG driver).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace tvsim {

using Range = std::array<double, 2>;

// Options of one figure (the scene's <plot> attributes; scenes/README.md).
struct PlotOptions {
  bool ylog = false;               // logarithmic y axes of the magnitudes |y| (zeros are left out)
  std::optional<Range> xlim;       // x axis limits [x unit]
  std::optional<Range> ylim;       // y axis limits (every panel) [y unit]
  std::optional<Range> window;     // [s] only the samples with time in [t0, t1]
  std::vector<std::string> labels; // legend labels, one per curve in order ("" = automatic)
};

struct PlotRequest {
  int width = 0, height = 0;   // [px] override every figure's size; 0 = the figure's own (default 1200x800)
  std::string out_dir;         // "" = <first run>/plots
  std::string format = "png";  // only "png"
  std::vector<std::string> only;  // figure names to make; empty = all
  // Command-line options: they replace the figures' own for every figure made.
  std::optional<bool> ylog;
  std::optional<Range> xlim, ylim, window;
  // An ad-hoc figure of these channel patterns instead of the declared ones.
  std::vector<std::string> channels;
  std::string name = "channels", title;  // of the ad-hoc figure
};

// What a figure shows, as drawn: its text and where its legends lie on the page, so a
// figure can be checked (and read by tools) without looking at its pixels.
struct PanelDrawn {
  std::string ylabel;                   // the y axis label (PLplot text: "#u" / "#d" raise and lower)
  std::string unit;                     // the unit of every channel in the panel (log_columns.json's)
  std::vector<std::string> channels;    // the channels drawn, in order (one per curve and run)
  int exponent = 0;                     // the power of ten the axis is drawn in (its label's unit says so)
  std::vector<std::string> legend;      // the legend's lines, in order
  std::vector<std::string> yticks;      // the y axis's tick labels, bottom to top ("" on a log axis)
  double legend_left = 0, legend_right = 0;  // the legend box's horizontal extent [page width fraction]
  // The panel's frame [page width and height fractions, y up from the page's bottom].
  double frame_left = 0, frame_right = 0, frame_bottom = 0, frame_top = 0;
};
struct FigureDrawn {
  std::string file, title, xlabel;
  // Overlaid runs whose names do not fit in the legends are "run 1", "run 2" there and
  // named in this key under the figure ("run 1: <run dir name>  (solid)"); else empty.
  std::vector<std::string> run_key;
  std::vector<PanelDrawn> panels;
};

// Reads each run's log (engine/io/log_reader.h: log.csv or log.h5, units from
// log_columns.json) and RUNDIR/manifest.json ("plots": [{name, title, channels: [glob...],
// x, ylabel, width, height, yscale, xlim, ylim, window, labels, units}], may be absent) and writes
// <out_dir>/<name>.png.
//
// A figure has one panel per unit: channels of different units are never drawn against
// one axis; the panels share the x axis. Axis labels come from the channels' names and
// units: the y axis names what the panel's channels have in common ("ctl.err [rad]"), the
// legend the rest ("x", "angle"). A curve identical to one drawn before it in the panel
// (same samples to 1e-12 of the panel's range) is drawn thin, dashed and with markers
// over the earlier one, which is drawn wide (a halo), and its legend says "= <other>": both
// stay visible.
//
// With several runs the figures of the first run's declarations overlay every run
// (legend: channel and run dir name; one line style per run). Without declared plots:
// default figures grouped by channel prefix and unit, those a control engineer looks at
// first ordered first (tracking errors, rates, torques, estimates, inertia, V).
// A channel or pattern that matches nothing in a run: std::invalid_argument naming the
// channel and the run. Returns the written files.
// With `drawn`, what each figure written shows is appended to it.
std::vector<std::string> plot_runs(const std::vector<std::string>& run_dirs, const PlotRequest& req = {},
                                   std::vector<FigureDrawn>* drawn = nullptr);

// A metric against a swept parameter (campaign reports): every case as a point, and per
// distinct x the mean with a bar of +- one standard deviation over the cases (the seeds)
// there, one colour per series (another swept parameter's value).
struct SpreadSeries {
  std::string label;
  std::vector<double> x, y;  // one point per case
};
void plot_spread(const std::string& path, const std::string& title, const std::string& xlabel,
                 const std::string& ylabel, const std::vector<SpreadSeries>& series, bool xlog, int width = 800,
                 int height = 500);

// Intervals against a factor (study reports): per series and x a point estimate with its
// interval [lo, hi] (e.g. a mean paired difference and its confidence interval), optionally
// the individual values as small circles, and a dashed line at y = 0 (no difference).
struct IntervalSeries {
  std::string label;
  std::vector<double> x, mid, lo, hi;  // one entry per x
  std::vector<double> px, py;          // individual values (may be empty)
};
void plot_intervals(const std::string& path, const std::string& title, const std::string& xlabel,
                    const std::string& ylabel, const std::vector<IntervalSeries>& series, int width = 800,
                    int height = 500);

}  // namespace tvsim
