// Plots that read at a glance, checked on the pixels: one panel per unit, identical
// curves both visible, a log axis that makes an exponential a straight line, a time
// window, and UTF-8 text drawn with a real font (not as '?').
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "engine/render/plot.h"
#include "engine/render/png_io.h"

namespace tvsim {
namespace {

namespace fs = std::filesystem;

// A run directory with log.csv (plain names), log_columns.json and a manifest declaring `plots`.
std::string make_run(const std::string& name, const std::vector<std::pair<std::string, std::string>>& cols,
                     const std::function<std::vector<double>(double)>& row, const std::string& plots) {
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_figs_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream log(d / "log.csv");
  std::string side = R"({"columns": [{"name": "time", "unit": "s", "description": ""})";
  log << "time";
  for (const auto& [n, u] : cols) {
    log << "," << n;
    side += R"(, {"name": ")" + n + R"(", "unit": ")" + u + R"(", "description": ""})";
  }
  log << "\n";
  log.precision(17);
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.01 * i;
    log << t;
    for (double v : row(t)) log << "," << v;
    log << "\n";
  }
  std::ofstream(d / "log_columns.json") << side << "]}";
  std::ofstream(d / "manifest.json") << R"({"plots": [)" << plots << "]}";
  return d.string();
}

const unsigned char kBlue[3] = {31, 119, 180}, kOrange[3] = {255, 127, 14};

bool is(const PngImage& im, int x, int y, const unsigned char c[3]) {
  const auto* p = &im.data[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
  return std::abs(p[0] - c[0]) <= 12 && std::abs(p[1] - c[1]) <= 12 && std::abs(p[2] - c[2]) <= 12;
}

// Pixels of colour c in the plot area (left of the legend column).
long count(const PngImage& im, const unsigned char c[3], int y0 = 0, int y1 = -1) {
  if (y1 < 0) y1 = im.height;
  long n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < int(0.74 * im.width); ++x) n += is(im, x, y, c);
  return n;
}

TEST(PlotFigures, ChannelsOfTwoUnitsGoToTwoPanels) {
  const std::string run = make_run("units", {{"a.err", "rad"}, {"a.tau", "N m"}},
                                   [](double t) { return std::vector<double>{std::sin(t), 100 * std::cos(t)}; },
                                   R"({"name": "mix", "title": "mixed", "channels": ["a.*"], "width": 800, "height": 600})");
  const PngImage im = read_png(plot_runs({run}).at(0));
  // The rad curve (first colour) only in the upper half, the N m curve (second) only in the lower.
  const int mid = im.height / 2;
  EXPECT_GT(count(im, kBlue, 0, mid), 300);
  EXPECT_EQ(count(im, kBlue, mid, im.height), 0);
  EXPECT_GT(count(im, kOrange, mid, im.height), 300);
  EXPECT_EQ(count(im, kOrange, 0, mid), 0);
}

TEST(PlotFigures, AnIdenticalCurveDoesNotHideTheOneBeneathIt) {
  const std::string run = make_run("same", {{"t1.mass", "kg"}, {"t2.mass", "kg"}},
                                   [](double t) { return std::vector<double>{15 - t, 15 - t}; },
                                   R"({"name": "fuel", "channels": ["t1.mass", "t2.mass"], "width": 800, "height": 500})");
  const PngImage im = read_png(plot_runs({run}).at(0));
  // The second curve is dashed with markers: the first one shows through its gaps.
  EXPECT_GT(count(im, kBlue), 150) << "the first curve is hidden";
  EXPECT_GT(count(im, kOrange), 150);
}

// Mean pixel row of colour c per pixel column, over the columns where it is drawn.
std::vector<std::pair<double, double>> trace(const PngImage& im, const unsigned char c[3]) {
  std::vector<std::pair<double, double>> out;
  for (int x = 0; x < int(0.74 * im.width); ++x) {
    double s = 0;
    int n = 0;
    for (int y = 0; y < im.height; ++y) if (is(im, x, y, c)) { s += y; ++n; }
    if (n) out.push_back({double(x), s / n});
  }
  return out;
}

// Largest distance [px] of the trace from its least-squares line.
double line_residual(const std::vector<std::pair<double, double>>& p) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (auto [x, y] : p) { sx += x; sy += y; sxx += x * x; sxy += x * y; }
  const double n = double(p.size()), b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n;
  double worst = 0;
  for (auto [x, y] : p) worst = std::max(worst, std::abs(y - (a + b * x)));
  return worst;
}

TEST(PlotFigures, LogScaleDrawsAnExponentialAsAStraightLine) {
  const auto decay = [](double t) { return std::vector<double>{std::pow(10.0, -t)}; };  // 1 .. 1e-4
  const std::string lin = make_run("lin", {{"e.angle", "rad"}}, decay, R"({"name": "e", "channels": ["e.angle"], "width": 800, "height": 500})");
  const std::string log = make_run("log", {{"e.angle", "rad"}}, decay,
                                   R"({"name": "e", "channels": ["e.angle"], "yscale": "log", "width": 800, "height": 500})");
  const auto tl = trace(read_png(plot_runs({log}).at(0)), kBlue);
  const auto tn = trace(read_png(plot_runs({lin}).at(0)), kBlue);
  ASSERT_GT(tl.size(), 300u);
  ASSERT_GT(tn.size(), 300u);
  EXPECT_LT(line_residual(tl), 3.0) << "log axis: 10^-t is a line";
  EXPECT_GT(line_residual(tn), 40.0) << "linear axis: it is not";
}

TEST(PlotFigures, TimeWindowShowsOnlyThoseSamples) {
  const auto wave = [](double t) { return std::vector<double>{std::sin(2 * M_PI * t)}; };
  // In [0, 0.25] s the sine only rises: the traced curve climbs (rows fall) across the width.
  const std::string run = make_run("window", {{"s.y", "m"}}, wave,
                                   R"({"name": "w", "channels": ["s.y"], "window": [0, 0.25], "width": 800, "height": 500})");
  const auto tr = trace(read_png(plot_runs({run}).at(0)), kBlue);
  ASSERT_GT(tr.size(), 300u);
  for (std::size_t i = 8; i < tr.size(); ++i) EXPECT_LE(tr[i].second, tr[i - 8].second + 1.0) << "at column " << tr[i].first;
  // And the command line's window replaces the figure's own: the whole 4 s oscillates.
  PlotRequest req;
  req.window = Range{0, 4};
  req.out_dir = run + "/all";
  const auto all = trace(read_png(plot_runs({run}, req).at(0)), kBlue);
  bool falls = false;
  for (std::size_t i = 8; i < all.size(); ++i) falls = falls || all[i].second > all[i - 8].second + 5.0;
  EXPECT_TRUE(falls);
}

// Values of 1e-3 or 1e5 rad are drawn in units of 10^-3 or 10^3 rad (the power in the
// axis label): no multiplier of PLplot's above the axis, where it ran into the title,
// and the curve exactly where the same curve of values near 1 is.
TEST(PlotFigures, SmallAndLargeValuesCarryTheirPowerOfTenInTheLabel) {
  auto figure = [](const std::string& name, double scale) {
    const std::string run = make_run(name, {{"a.err", "rad"}},
                                     [scale](double t) { return std::vector<double>{scale * std::sin(t)}; },
                                     R"({"name": "p", "title": " ", "channels": ["a.err"], "width": 800, "height": 500})");
    return read_png(plot_runs({run}).at(0));
  };
  // Dark pixels above the plot box's top, left of the box (where PLplot puts the
  // multiplier, in the title's rows); the box starts at 10 % of the width.
  auto ink_above_box = [](const PngImage& im) {
    long n = 0;
    for (int y = 0; y < int(0.12 * im.height); ++y)
      for (int x = 0; x < int(0.09 * im.width); ++x) {
        const auto* p = &im.data[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
        n += p[0] + p[1] + p[2] < 3 * 128;
      }
    return n;
  };
  const PngImage one = figure("unit", 4.0), small = figure("milli", 4e-3), large = figure("kilo", 4e5);
  EXPECT_EQ(ink_above_box(one), 0);
  EXPECT_EQ(ink_above_box(small), 0) << "a multiplier above the axis";
  EXPECT_EQ(ink_above_box(large), 0) << "a multiplier above the axis";
  const auto t1 = trace(one, kBlue), ts = trace(small, kBlue), tl = trace(large, kBlue);
  ASSERT_GT(t1.size(), 300u);
  ASSERT_EQ(ts.size(), t1.size());
  ASSERT_EQ(tl.size(), t1.size());
  for (std::size_t i = 0; i < t1.size(); ++i) {
    EXPECT_NEAR(ts[i].second, t1[i].second, 0.5) << "column " << t1[i].first;
    EXPECT_NEAR(tl[i].second, t1[i].second, 0.5) << "column " << t1[i].first;
  }
}

// Values of a few hundredths (below axis_exponent's threshold) with the scene's own y label:
// PLplot wrote "(x10^-2)" above the axis for them, a second way to show a power of ten
// beside the label's "[10^-3 rad]". The tick labels are plain decimals of the values.
TEST(PlotFigures, HundredthsGetPlainTickLabelsAndNoFloatingMultiplier) {
  for (double amp : {0.04, 0.012}) {
    const std::string name = amp == 0.04 ? "hundredths" : "hundredths2";
    const std::string run = make_run(name, {{"a.err", "rad"}}, [amp](double t) { return std::vector<double>{amp * std::sin(t)}; },
                                     R"({"name": "p", "title": " ", "ylabel": "angle [rad]", "channels": ["a.err"], "width": 800, "height": 500})");
    std::vector<FigureDrawn> drawn;
    const PngImage im = read_png(plot_runs({run}, {}, &drawn).at(0));
    long ink = 0;
    for (int y = 0; y < int(0.12 * im.height); ++y)
      for (int x = 0; x < int(0.09 * im.width); ++x) {
        const auto* p = &im.data[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
        ink += p[0] + p[1] + p[2] < 3 * 128;
      }
    EXPECT_EQ(ink, 0) << "a multiplier above the axis at amplitude " << amp;
    ASSERT_EQ(drawn.size(), 1u);
    ASSERT_EQ(drawn[0].panels.size(), 1u);
    const PanelDrawn& p = drawn[0].panels[0];
    EXPECT_EQ(p.ylabel, "angle [rad]");
    EXPECT_EQ(p.exponent, 0);
    // The ticks read back as numbers that span the data (+-amp) in 4 to 10 equal steps.
    ASSERT_GE(p.yticks.size(), 4u);
    ASSERT_LE(p.yticks.size(), 11u);
    std::vector<double> v;
    for (const auto& t : p.yticks) {
      std::size_t used = 0;
      v.push_back(std::stod(t, &used));
      EXPECT_EQ(used, t.size()) << t;
      EXPECT_EQ(t.find('x'), std::string::npos) << t;
    }
    const double step = v[1] - v[0];
    for (std::size_t i = 2; i < v.size(); ++i) EXPECT_NEAR(v[i] - v[i - 1], step, 1e-9);
    EXPECT_LE(v.front() - step, -amp + 1e-12);
    EXPECT_GE(v.back() + step, amp - 1e-12);
    EXPECT_GE(v.front(), -1.05 * amp - step);
    EXPECT_LE(v.back(), 1.05 * amp + step);
  }
}

// A scene's ylabel that is only the unit ("rad", as the shipped scenes write it) gets the
// same form as a label made from the channels: "quantity [10^-3 rad]", not "rad [10^-3]".
TEST(PlotFigures, AUnitAsTheSceneLabelTakesThePowerOfTenInsideItsBrackets) {
  const std::string run = make_run("unitlabel", {{"ctl.e1", "rad"}, {"ctl.e2", "rad"}},
                                   [](double t) { return std::vector<double>{4e-3 * std::sin(t), 2e-3 * std::cos(t)}; },
                                   R"({"name": "p", "title": "Tracking error", "ylabel": "rad", "channels": ["ctl.e*"], "width": 800, "height": 500})");
  std::vector<FigureDrawn> drawn;
  plot_runs({run}, {}, &drawn);
  ASSERT_EQ(drawn.size(), 1u);
  const PanelDrawn& p = drawn[0].panels.at(0);
  EXPECT_EQ(p.exponent, -3);
  EXPECT_EQ(p.ylabel, "ctl [10#u-3#d rad]");
  EXPECT_EQ(p.legend, (std::vector<std::string>{"e1", "e2"}));
}

// Legends read back from what was drawn: channels without a common prefix keep their
// whole names (they lost their first character: "rm.q1", "tl.e1").
TEST(PlotFigures, LegendsOfChannelsWithoutACommonPrefixKeepTheirWholeNames) {
  const std::string run = make_run("noprefix", {{"arm.q1", "rad"}, {"ctl.e1", "rad"}, {"arm.link1.I", "kg m^2"}, {"ctl.Ihat", "kg m^2"}},
                                   [](double t) { return std::vector<double>{std::sin(t), 0.5 * std::cos(t), 2 + t, 2 - t}; },
                                   R"({"name": "x", "channels": ["arm.q1"], "width": 800, "height": 500})");
  PlotRequest req;
  req.channels = {"arm.q1", "ctl.e1", "arm.link1.I", "ctl.Ihat"};
  std::vector<FigureDrawn> drawn;
  plot_runs({run}, req, &drawn);
  ASSERT_EQ(drawn.size(), 1u);
  ASSERT_EQ(drawn[0].panels.size(), 2u);
  EXPECT_EQ(drawn[0].panels[0].legend, (std::vector<std::string>{"arm.q1", "ctl.e1"}));
  EXPECT_EQ(drawn[0].panels[1].legend, (std::vector<std::string>{"arm.link1.I", "ctl.Ihat"}));
  // A shared prefix still goes to the axis, the rest to the legend.
  const std::string shared = make_run("prefix", {{"arm.q1", "rad"}, {"arm.q2", "rad"}},
                                      [](double t) { return std::vector<double>{std::sin(t), std::cos(t)}; },
                                      R"({"name": "q", "channels": ["arm.q*"], "width": 800, "height": 500})");
  drawn.clear();
  plot_runs({shared}, {}, &drawn);
  ASSERT_EQ(drawn.size(), 1u);
  EXPECT_EQ(drawn[0].panels.at(0).legend, (std::vector<std::string>{"q1", "q2"}));
  EXPECT_EQ(drawn[0].panels.at(0).ylabel, "arm [rad]");
}

// A plot's `units` keeps, of the channels its patterns match, those of these units
// ("Joint angles" from arm*.q* without the rates arm.qd*); a channel two patterns match
// is drawn once; a pattern that matches nothing in those units is an error.
TEST(PlotFigures, UnitsKeepTheirChannelsAndAChannelIsDrawnOnce) {
  const std::string run = make_run("units", {{"arm.q1", "rad"}, {"arm.q2", "rad"}, {"arm.qd1", "rad/s"}, {"arm.qd2", "rad/s"}},
                                   [](double t) { return std::vector<double>{std::sin(t), std::cos(t), std::cos(t), -std::sin(t)}; },
                                   R"({"name": "angles", "channels": ["arm.q*"], "units": ["rad"], "width": 800, "height": 500},
                                      {"name": "both", "channels": ["arm.q*", "arm.qd*"], "width": 800, "height": 500})");
  std::vector<FigureDrawn> drawn;
  plot_runs({run}, {}, &drawn);
  ASSERT_EQ(drawn.size(), 2u);
  ASSERT_EQ(drawn[0].panels.size(), 1u);
  EXPECT_EQ(drawn[0].panels[0].unit, "rad");
  EXPECT_EQ(drawn[0].panels[0].channels, (std::vector<std::string>{"arm.q1", "arm.q2"}));
  ASSERT_EQ(drawn[1].panels.size(), 2u);
  EXPECT_EQ(drawn[1].panels[1].unit, "rad/s");
  EXPECT_EQ(drawn[1].panels[1].channels, (std::vector<std::string>{"arm.qd1", "arm.qd2"}));
  const std::string none = make_run("units_none", {{"arm.q1", "rad"}}, [](double t) { return std::vector<double>{t}; },
                                    R"({"name": "p", "channels": ["arm.q*"], "units": ["m"], "width": 800, "height": 500})");
  EXPECT_THROW(plot_runs({none}), std::invalid_argument);
}

// Nothing a figure writes touches the page's edge or a panel's frame, and labels keep
// clear of each other, at three page sizes: the y axis label (with the power of ten's
// superscript, "[10^-6 rad]") left of the widest tick label, a stacked panel's quantity
// above its frame, the x label below the x tick labels. Where the frames are is read
// from the figure's layout data; what is drawn, from its pixels.
TEST(PlotFigures, LabelsKeepClearOfTheFramesTheTickLabelsAndThePageEdge) {
  const auto row = [](double t) { return std::vector<double>{4e-6 * std::sin(t), -0.07 * t, 120 + 30 * std::sin(t), -4.0 * std::sin(t)}; };
  const std::vector<std::pair<std::string, std::string>> cols = {{"ctl.e1", "rad"}, {"arm.joint2.qd", "rad/s"}, {"arm.joint1.tau", "N m"}, {"ctl.e2", "rad"}};
  for (const auto& wh : {std::pair{1200, 800}, std::pair{800, 500}, std::pair{640, 400}}) {
    const int w = wh.first, h = wh.second;  // named variables: clang 14 lambdas cannot capture structured bindings
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    const std::string sz = R"(, "width": )" + std::to_string(w) + R"(, "height": )" + std::to_string(h) + "}";
    // One panel with the exponent; two stacked panels; one panel with and without a label.
    const std::string run = make_run("clear" + size, cols, row,
                                     R"({"name": "one", "title": "Tracking error", "channels": ["ctl.e1"])" + sz +
                                         R"(, {"name": "two", "title": "Joint rate and torque", "channels": ["arm.*"])" + sz +
                                         R"(, {"name": "lab", "title": "Tracking error", "ylabel": "tracking error [rad]", "channels": ["ctl.e2"])" + sz +
                                         R"(, {"name": "lab_bare", "title": "Tracking error", "ylabel": " ", "channels": ["ctl.e2"])" + sz);
    std::vector<FigureDrawn> drawn;
    const auto files = plot_runs({run}, {}, &drawn);
    ASSERT_EQ(files.size(), 4u);
    const PngImage one = read_png(files[0]), two = read_png(files[1]), lab = read_png(files[2]), bare = read_png(files[3]);
    const auto dark = [](const PngImage& im, int x, int y) {
      const auto* p = &im.data[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
      return p[0] + p[1] + p[2] < 3 * 160;
    };
    for (const PngImage* im : {&one, &two, &lab}) {
      long edge = 0;
      for (int y = 0; y < im->height; ++y)
        for (int x = 0; x < im->width; ++x)
          edge += (x < 3 || y < 3 || x >= im->width - 3 || y >= im->height - 3) && dark(*im, x, y);
      EXPECT_EQ(edge, 0) << size << ": ink on the page's edge";
    }
    ASSERT_EQ(drawn[0].panels.size(), 1u);
    ASSERT_EQ(drawn[1].panels.size(), 2u);
    EXPECT_NE(drawn[0].panels[0].ylabel.find("10#u-6#d"), std::string::npos) << drawn[0].panels[0].ylabel;
    const auto X = [&](double f) { return int(std::lround(f * w)); };
    const auto Y = [&](double f) { return int(std::lround((1.0 - f) * h)); };  // page fraction (y up) -> row
    // The y label ends 4 px or more left of the widest tick label (the same figure with a
    // blank label shows where the tick labels begin).
    const PanelDrawn& p1 = drawn[2].panels.at(0);
    EXPECT_EQ(drawn[3].panels.at(0).frame_left, p1.frame_left);
    int ticks_from = X(p1.frame_left);
    for (int y = Y(p1.frame_top); y < Y(p1.frame_bottom); ++y)
      for (int x = 0; x < X(p1.frame_left) - 1; ++x)
        if (dark(bare, x, y)) ticks_from = std::min(ticks_from, x);
    int label_to = -1;
    for (int y = Y(p1.frame_top); y < Y(p1.frame_bottom); ++y)
      for (int x = 0; x < ticks_from; ++x)
        if (dark(lab, x, y)) label_to = std::max(label_to, x);
    ASSERT_GE(label_to, 0) << size << ": no y label (tick labels from x = " << ticks_from << ", frame at x = " << X(p1.frame_left) << ")";
    EXPECT_LE(label_to, ticks_from - 4) << size << ": the y label touches the tick labels";
    // The rows just above a stacked panel's frame (its quantity's descenders) are clear.
    for (const PanelDrawn& p : drawn[1].panels) {
      long ink = 0;
      for (int y = Y(p.frame_top) - 3; y < Y(p.frame_top) - 1; ++y)
        for (int x = X(p.frame_left) + 2; x < X(p.frame_right) - 2; ++x) ink += dark(two, x, y);
      EXPECT_EQ(ink, 0) << size << ": the label above panel '" << p.ylabel << "' touches its frame";
    }
    // Below the last frame: the x tick labels, a gap of 3 rows or more, the x label.
    const PanelDrawn& last = drawn[1].panels.back();
    std::vector<bool> inked;
    for (int y = Y(last.frame_bottom) + 2; y < h; ++y) {
      bool any = false;
      for (int x = X(last.frame_left); x < X(last.frame_right); ++x) any = any || dark(two, x, y);
      inked.push_back(any);
    }
    std::vector<std::pair<int, int>> runs;  // [first, last] inked rows
    for (int i = 0; i < int(inked.size()); ++i)
      if (inked[std::size_t(i)]) {
        if (runs.empty() || runs.back().second != i - 1) runs.push_back({i, i});
        else runs.back().second = i;
      }
    ASSERT_GE(runs.size(), 2u) << size << ": the x label runs into the x tick labels";
    EXPECT_GE(runs[1].first - runs[0].second - 1, 3) << size << ": the x label is too close to the tick labels";
  }
}

// Two runs overlaid (a two-run report): every legend line names its run, and the legend
// box ends inside the page however long the run directories' names are.
TEST(PlotFigures, LegendsOfOverlaidRunsWithLongNamesFitOnThePage) {
  const auto row = [](double t) { return std::vector<double>{std::sin(t), std::cos(t), 0.3 * t}; };
  const std::vector<std::pair<std::string, std::string>> cols = {{"arm.q1", "rad"}, {"arm.q2", "rad"}, {"ctl.tau1", "N m"}};
  const std::string plots = R"({"name": "q", "channels": ["arm.q*", "ctl.tau1"], "width": 1200, "height": 800})";
  const std::string a = make_run("pouring_outflow_taylor_controller_2026-12-25T09-00-00", cols, row, plots);
  const std::string b = make_run("pouring_outflow_robust_controller_2026-12-25T09-05-00", cols, row, plots);
  for (int width : {1200, 800}) {
    PlotRequest req;
    req.width = width;
    req.height = 500;
    req.out_dir = a + "/w" + std::to_string(width);
    std::vector<FigureDrawn> drawn;
    const PngImage im = read_png(plot_runs({a, b}, req, &drawn).at(0));
    ASSERT_EQ(drawn.size(), 1u);
    ASSERT_EQ(drawn[0].panels.size(), 2u);
    // Names this long do not fit beside the plot: the legends say "run 1", "run 2" and
    // the key under the figure names them.
    EXPECT_EQ(drawn[0].run_key, (std::vector<std::string>{"run 1: pouring_outflow_taylor_controller_2026-12-25T09-00-00",
                                                          "run 2: pouring_outflow_robust_controller_2026-12-25T09-05-00"}));
    for (const auto& p : drawn[0].panels) {
      ASSERT_FALSE(p.legend.empty());
      for (const auto& l : p.legend)
        EXPECT_TRUE(l.find("(run 1)") != std::string::npos || l.find("(run 2)") != std::string::npos) << l;
      EXPECT_GT(p.legend_left, 0.45) << "the legend covers the plot";
      EXPECT_LE(p.legend_right, 0.995) << "the legend is cut at the right edge (width " << width << " px)";
    }
    // And on the pixels (PLplot's own measure of its legend is a little short with cairo's
    // fonts): the legends' frames and text leave the page's last columns white.
    long ink = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = im.width - 6; x < im.width; ++x) {
        const auto* p = &im.data[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
        ink += p[0] + p[1] + p[2] < 3 * 240;
      }
    EXPECT_EQ(ink, 0) << "width " << width;
  }
  // Short run names stay in the legend.
  const std::string c = make_run("base", cols, row, plots), d = make_run("adaptive", cols, row, plots);
  std::vector<FigureDrawn> drawn;
  plot_runs({c, d}, {}, &drawn);
  ASSERT_EQ(drawn.size(), 1u);
  EXPECT_TRUE(drawn[0].run_key.empty());
  EXPECT_EQ(drawn[0].panels.at(0).legend.at(0), "q1 (base)");
  EXPECT_LE(drawn[0].panels.at(0).legend_right, 0.995);
}

// The ink of a figure's title band: how many pixels are dark.
std::vector<bool> title_ink(const std::string& title) {
  const std::string run = make_run("title", {{"a.b", "rad"}}, [](double t) { return std::vector<double>{t}; },
                                   R"({"name": "t", "title": ")" + title + R"(", "channels": ["a.b"], "width": 600, "height": 400})");
  const PngImage im = read_png(plot_runs({run}).at(0));
  std::vector<bool> ink;
  for (int y = 0; y < int(0.07 * im.height); ++y)
    for (int x = 0; x < im.width; ++x) {
      const auto* p = &im.data[(std::size_t(y) * std::size_t(im.width) + std::size_t(x)) * std::size_t(im.channels)];
      ink.push_back(p[0] + p[1] + p[2] < 3 * 128);
    }
  return ink;
}

TEST(PlotFigures, Utf8TextIsDrawnWithItsOwnGlyphs) {
  const auto greek = title_ink("ωθΔ"), question = title_ink("???"), blank = title_ink(" ");
  long g = 0, differ = 0;
  for (std::size_t i = 0; i < greek.size(); ++i) { g += greek[i]; differ += greek[i] != question[i]; }
  EXPECT_GT(g, 30) << "the Greek letters left no ink";
  EXPECT_GT(differ, 30) << "the Greek letters were drawn as '?'";
  long b = 0;
  for (bool x : blank) b += x;
  EXPECT_EQ(b, 0);
}

}  // namespace
}  // namespace tvsim
