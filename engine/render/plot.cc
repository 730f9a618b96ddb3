#include "engine/render/plot.h"

#include <algorithm>
#include <cstdio>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <plplot.h>

#include "engine/io/channel_table.h"
#include "engine/io/io_error.h"
#include "engine/io/log_reader.h"
#include "engine/io/run_files.h"

namespace tvsim {

namespace fs = std::filesystem;

namespace {

struct Log {
  std::string run;  // run dir name (legend)
  std::string dir;
  RunLog data;
};

struct Figure {
  std::string name, title, x = "time", ylabel;
  std::vector<std::string> channels;  // patterns
  std::vector<std::string> units;     // only the matched channels of these units (empty = all)
  int width = 1200, height = 800;
  bool declared = false;
  PlotOptions opt;
};

std::string run_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

std::optional<Range> json_range(const nlohmann::json& p, const char* key, const std::string& dir) {
  if (!p.contains(key) || p[key].is_null()) return std::nullopt;
  const auto& v = p[key];
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw std::invalid_argument("run '" + dir + "': manifest.json: plot '" +
                                (p.contains("name") && p["name"].is_string() ? p["name"].get<std::string>() : "") +
                                "': " + key + " must be two numbers");
  return Range{v[0].get<double>(), v[1].get<double>()};
}

// The figures manifest.json declares. The manifest is input anyone may have edited: a
// value of the wrong type, a size out of range or a name that is not a plain file name
// (it names the PNG written) is refused, naming the run and the plot.
std::vector<Figure> declared_figures(const std::string& dir) {
  std::vector<Figure> out;
  const fs::path path = fs::path(dir) / "manifest.json";
  if (!fs::exists(path)) return out;
  std::string why;
  const auto parsed = read_run_json(path.string(), &why);
  if (!parsed) throw std::invalid_argument("run '" + dir + "': manifest.json: " + why);
  const nlohmann::json& j = *parsed;
  if (!j.is_object() || !j.contains("plots") || !j["plots"].is_array()) return out;
  for (const auto& p : j["plots"]) {
    Figure f;
    f.declared = true;
    if (!p.is_object()) throw std::invalid_argument("run '" + dir + "': manifest.json: a plot entry is not an object");
    try {
      f.name = p.value("name", "");
      f.title = p.value("title", f.name);
      f.x = p.value("x", "time");
      f.ylabel = p.value("ylabel", "");
      f.width = p.value("width", 1200);
      f.height = p.value("height", 800);
      f.opt.ylog = p.value("yscale", "linear") == "log";
      if (p.contains("labels")) for (const auto& l : p["labels"]) f.opt.labels.push_back(l.get<std::string>());
      if (p.contains("units")) for (const auto& u : p["units"]) f.units.push_back(u.get<std::string>());
      if (p.contains("channels")) for (const auto& c : p["channels"]) f.channels.push_back(c.get<std::string>());
    } catch (const nlohmann::json::exception& e) {
      throw std::invalid_argument("run '" + dir + "': manifest.json: a plot entry is malformed: " + e.what());
    }
    f.opt.xlim = json_range(p, "xlim", dir);
    f.opt.ylim = json_range(p, "ylim", dir);
    f.opt.window = json_range(p, "window", dir);
    if (f.name.empty()) throw std::invalid_argument("run '" + dir + "': manifest.json: a plot without a name");
    if (!plain_file_name(f.name) || f.name[0] == '.')
      throw std::invalid_argument("run '" + dir + "': manifest.json: plot name '" + f.name +
                                  "' is not a plain file name (it names the PNG written)");
    if (f.width < 16 || f.height < 16 || f.width > 10000 || f.height > 10000)
      throw std::invalid_argument("run '" + dir + "': manifest.json: plot '" + f.name + "': size " +
                                  std::to_string(f.width) + " x " + std::to_string(f.height) +
                                  " px is not in 16 to 10000 px");
    out.push_back(f);
  }
  return out;
}

// Figures a control engineer looks at first come first.
int priority(const std::string& prefix) {
  std::string s = prefix;
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const auto has = [&](const char* w) { return s.find(w) != std::string::npos; };
  if (has("err")) return 0;
  if (has("rate") || has(".w") || has("qd") || has("omega")) return 1;
  if (has("tau") || has("torque") || has("force") || has("thrust")) return 2;
  if (has("hat") || has("est")) return 3;
  if (has("inertia") || has("mass") || has(".h")) return 4;
  if (has(".v") || has("lyap")) return 5;
  return 6;
}

std::string file_stem(std::string s) {
  std::replace_if(s.begin(), s.end(), [](char c) { return !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'); }, '_');
  return s;
}

std::vector<Figure> default_figures(const RunLog& log) {
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> groups;
  std::vector<std::pair<std::string, std::string>> order;
  for (std::size_t i = 1; i < log.names.size(); ++i) {
    const std::string& n = log.names[i];
    if (n == "time") continue;
    const auto dot = n.rfind('.');
    const std::pair<std::string, std::string> key{dot == std::string::npos ? n : n.substr(0, dot), log.units[i]};
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(n);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return priority(a.first) < priority(b.first); });
  std::vector<Figure> out;
  std::set<std::string> used;
  constexpr std::size_t kMaxCurves = 12, kMaxFigures = 60;
  for (const auto& key : order) {
    const auto& chans = groups[key];
    for (std::size_t start = 0; start < chans.size() && out.size() < kMaxFigures; start += kMaxCurves) {
      Figure f;
      std::string stem = file_stem(chans.size() == 1 ? chans[0] : key.first);
      if (start > 0) stem += "_" + std::to_string(start / kMaxCurves + 1);
      while (used.count(stem)) stem += "_";
      used.insert(stem);
      f.name = stem;
      f.title = chans.size() == 1 ? chans[0] : key.first;
      f.channels.assign(chans.begin() + long(start), chans.begin() + long(std::min(chans.size(), start + kMaxCurves)));
      out.push_back(f);
    }
  }
  return out;
}

// PLplot treats '#' as its escape character; the rest (UTF-8 included) goes to cairo.
std::string pl_text(const std::string& s) {
  std::string out;
  for (char c : s) { out += c; if (c == '#') out += '#'; }
  return out;
}

// A linear axis whose labels PLplot would write with a separate multiplier ("(x10^-3)",
// put at the axis's top end, where the figure's title is) is drawn in units of 10^e
// instead: e a multiple of 3 for values under 1e-2 or from 1e4 on, else 0.
int axis_exponent(double y0, double y1) {
  const double m = std::max(std::abs(y0), std::abs(y1));
  if (!(m > 0.0) || !std::isfinite(m) || (m >= 1e-2 && m < 1e4)) return 0;
  return 3 * int(std::floor(std::log10(m) / 3.0));
}

// The axis label in PLplot's text, with the power of ten of axis_exponent in its unit:
// "error [rad]" at e = -3 is "error [10^-3 rad]", a label without a unit gets "[10^-3]".
std::string axis_label(const std::string& label, int e) {
  const std::string t = pl_text(label);
  if (e == 0) return t;
  const std::string power = fmt::format("10#u{}#d", e);
  const auto lb = t.rfind('[');
  if (lb != std::string::npos && t.back() == ']') return t.substr(0, lb + 1) + power + " " + t.substr(lb + 1);
  return t + " [" + power + "]";
}

struct Curve {
  std::string channel;                 // full channel name
  std::string description;             // from the log's sidecar ("" when unknown)
  std::vector<double> x, y;            // decimated for drawing
  std::vector<double> rx, ry;          // the samples in the window (for the identity check)
  std::string label;
  std::string same_as;                 // label of an identical curve drawn earlier
  bool covered = false;                // a later curve is identical: drawn wide, as a halo around it
  int color = 0, style = 1, run = 0;
};

struct Panel {
  std::string unit;
  std::vector<Curve> curves;
};

// Keeps, per horizontal bucket, the samples with the smallest and largest value, so a
// decimated curve still shows every spike (a chattering torque stays visible).
void decimate(const std::vector<double>& x, const std::vector<double>& y, std::size_t buckets, Curve& c) {
  const std::size_t n = x.size();
  if (n <= 2 * buckets) { c.x = x; c.y = y; return; }
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t i0 = b * n / buckets, i1 = (b + 1) * n / buckets;
    std::size_t lo = i0, hi = i0;
    for (std::size_t i = i0; i < i1; ++i) {
      if (!std::isfinite(y[i])) { lo = hi = i; break; }
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    for (std::size_t i : {std::min(lo, hi), std::max(lo, hi)}) { c.x.push_back(x[i]); c.y.push_back(y[i]); }
  }
}

const int kPalette[][3] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189},
                           {140, 86, 75}, {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};
constexpr int kPaletteSize = 10, kFirstColor = 3;

// PLplot keeps global state per stream; figures are drawn one at a time.
std::mutex& pl_lock() {
  static std::mutex m;
  return m;
}

void begin_page(const std::string& tmp, int width, int height) {
  PLINT stream = 0;
  plmkstrm(&stream);
  plsdev("pngcairo");
  plsfnam(tmp.c_str());
  plspage(0, 0, width, height, 0, 0);
  plscolbg(255, 255, 255);
  plscmap0n(kFirstColor + kPaletteSize);
  plscol0(0, 255, 255, 255);
  plscol0(1, 0, 0, 0);
  plscol0(2, 215, 215, 215);
  for (int i = 0; i < kPaletteSize; ++i) plscol0(kFirstColor + i, kPalette[i][0], kPalette[i][1], kPalette[i][2]);
  plinit();
  pladv(0);
}

void end_page(const std::string& tmp, const std::string& path) {
  plend1();
  // PLplot reports no write error: a file that is not a whole PNG (a full disk) is one. No
  // temporary is left behind.
  std::error_code ec;
  const auto size = fs::file_size(tmp, ec);
  std::ifstream in(tmp, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  if (ec || size < 8 || std::string(sig, 8) != "\x89PNG\r\n\x1a\n") {
    fs::remove(tmp, ec);
    throw IoError("cannot write '" + path + "' (a full disk?)");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove(tmp, ec2);
    throw IoError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
  }
}

// Draws x/y as connected lines broken at non-finite samples.
void draw_line(const std::vector<double>& x, const std::vector<double>& y) {
  std::size_t i = 0;
  while (i < x.size()) {
    while (i < x.size() && !(std::isfinite(x[i]) && std::isfinite(y[i]))) ++i;
    std::size_t j = i;
    while (j < x.size() && std::isfinite(x[j]) && std::isfinite(y[j])) ++j;
    if (j > i + 1) plline(PLINT(j - i), x.data() + i, y.data() + i);
    i = j;
  }
}

void nice_range(double& lo, double& hi, bool log) {
  if (!(lo <= hi)) { lo = log ? 0 : -1; hi = log ? 1 : 1; return; }
  const double span = hi - lo;
  if (span > 1e-12 * std::max(1.0, std::abs(hi))) {
    lo -= 0.05 * span;
    hi += 0.05 * span;
  } else {
    const double pad = log ? 0.5 : std::max(1e-3, 0.05 * std::abs(hi));
    lo -= pad;
    hi += pad;
  }
}

// Two curves are the same when every sample agrees to 1e-12 of the panel's range.
bool same_samples(const Curve& a, const Curve& b, double range) {
  if (a.ry.size() != b.ry.size() || a.rx.size() != b.rx.size()) return false;
  const double tol = 1e-12 * std::max(range, 1e-300);
  for (std::size_t i = 0; i < a.ry.size(); ++i) {
    if (a.rx[i] != b.rx[i]) return false;
    const bool fa = std::isfinite(a.ry[i]), fb = std::isfinite(b.ry[i]);
    if (fa != fb) return false;
    if (fa && std::abs(a.ry[i] - b.ry[i]) > tol) return false;
  }
  return true;
}

// Linear axis ticks: a step of 1, 2 or 5 times a power of ten, about six intervals, and
// labels written by tvsim with the decimals the step needs, so PLplot never writes a
// floating multiplier ("(x10^-2)"): the only power of ten an axis shows is the one in its
// label's unit (axis_exponent, axis_label).
double tick_step(double lo, double hi, double intervals = 6.0) {
  const double raw = (hi - lo) / intervals;
  if (!(raw > 0.0) || !std::isfinite(raw)) return 1.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / mag;
  return (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0) * mag;
}

struct TickLabels {
  double step = 1.0;
  int decimals = 0;
  std::map<double, std::string> written;  // value -> label (PLplot may ask twice)
};

std::string tick_text(double v, const TickLabels& t) {
  if (std::abs(v) < 1e-6 * t.step) v = 0.0;  // no "-0.00"
  return fmt::format("{:.{}f}", v, t.decimals);
}

void label_tick(PLINT axis, PLFLT value, char* label, PLINT length, PLPointer data) {
  (void)axis;
  auto* t = static_cast<TickLabels*>(data);
  const std::string s = tick_text(value, *t);
  t->written[value] = s;
  std::snprintf(label, std::size_t(std::max<PLINT>(length, 1)), "%s", s.c_str());
}

struct LegendRows {
  std::vector<PLINT> opts, colors, styles, text_colors, symbol_numbers, symbol_colors;
  std::vector<PLFLT> widths, symbol_scales;
  std::vector<std::string> labels, symbols;
  std::vector<const char*> texts, syms;
};

LegendRows legend_rows(const Panel& p) {
  LegendRows L;
  const std::size_t n = p.curves.size();
  L.opts.resize(n);
  L.colors.resize(n);
  L.styles.resize(n);
  L.text_colors.assign(n, 1);
  L.symbol_numbers.assign(n, 3);
  L.symbol_colors.resize(n);
  L.widths.assign(n, 1.6);
  L.symbol_scales.assign(n, 1.0);
  L.labels.resize(n);
  L.symbols.assign(n, "#(850)");  // a circle
  L.texts.resize(n);
  L.syms.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Curve& c = p.curves[i];
    L.opts[i] = PL_LEGEND_LINE | (c.same_as.empty() ? 0 : PL_LEGEND_SYMBOL);
    L.widths[i] = c.covered ? 5.0 : 1.6;
    L.colors[i] = L.symbol_colors[i] = c.color;
    L.styles[i] = c.style;
    L.labels[i] = pl_text(c.label + (c.same_as.empty() ? "" : "  (= " + c.same_as + ")"));
    L.texts[i] = L.labels[i].c_str();
    L.syms[i] = L.symbols[i].c_str();
  }
  return L;
}

constexpr double kLegendLine = 0.05;  // [viewport width] the legend's line samples
constexpr double kLegendGap = 0.02;   // [viewport width] between the plot's frame and the legend

// Draws a panel's legend right of the viewport; returns its width [viewport width].
double draw_legend(const Panel& p, double text_scale) {
  LegendRows L = legend_rows(p);
  PLFLT lw = 0, lh = 0;
  pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 1.0 + kLegendGap, 0.0,
           kLegendLine, 0, 1, 1, 0, 0, PLINT(L.texts.size()), L.opts.data(), 0.8, text_scale, 1.6, 0.0,
           L.text_colors.data(), L.texts.data(), nullptr, nullptr, nullptr, nullptr, L.colors.data(), L.styles.data(),
           L.widths.data(), L.symbol_colors.data(), L.symbol_scales.data(), L.symbol_numbers.data(), L.syms.data());
  return lw;
}

// A PLplot stream on a page of the figure's size that is thrown away (/dev/null), for
// measuring text as PLplot lays it out with cairo's font metrics; the stream that was
// current comes back when it ends.
class MeasuringPage {
 public:
  MeasuringPage(int width, int height, double char_scale) {
    plgstrm(&previous_);
    PLINT stream = 0;
    plmkstrm(&stream);
    plsdev("pngcairo");
    plsfnam("/dev/null");
    plspage(0, 0, width, height, 0, 0);
    plinit();
    pladv(0);
    plvpor(0.0, 1.0, 0.0, 1.0);
    plwind(0.0, 1.0, 0.0, 1.0);
    plschr(0, char_scale);
  }
  ~MeasuringPage() {
    plend1();
    plsstrm(previous_);
  }
  MeasuringPage(const MeasuringPage&) = delete;
  MeasuringPage& operator=(const MeasuringPage&) = delete;

 private:
  PLINT previous_ = 0;
};

// The widest legend's width without its line samples [page width], as PLplot lays it out
// with cairo's font metrics: measured on a page of the figure's size that is thrown away.
double legend_text_width(const std::vector<Panel>& panels, int width, int height, double char_scale,
                         double text_scale) {
  const MeasuringPage page(width, height, char_scale);
  double w = 0.0;
  for (const auto& p : panels)
    if (!p.curves.empty()) w = std::max(w, draw_legend(p, text_scale) - kLegendLine);
  return std::max(0.0, w);
}

// The widest of `texts` [page width] and the character height [page width], as PLplot
// lays text out with cairo's font metrics at `char_scale`: measured, like the legends, on
// a page of the figure's size that is thrown away.
void text_metrics(const std::vector<std::string>& texts, int width, int height, double char_scale, double& widest,
                  double& char_height) {
  const MeasuringPage page(width, height, char_scale);
  PLFLT def = 0, ht = 0, xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  plgchr(&def, &ht);
  plgspa(&xmin, &xmax, &ymin, &ymax);
  char_height = xmax > xmin ? ht / (xmax - xmin) : 0.02;
  Panel p;
  for (const auto& t : texts) {
    Curve c;
    c.label = t;
    p.curves.push_back(c);
  }
  // The legend's width less its line samples: the widest text and the legend's padding
  // (about a character height: more than the text, a safe measure of it).
  widest = p.curves.empty() ? 0.0 : std::max(0.0, draw_legend(p, 1.0) - kLegendLine);
}

// Replaces every " (<run name>)" in s by " (run <k>)".
void shorten_runs(std::string& s, const std::vector<std::string>& runs) {
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const std::string from = " (" + runs[k] + ")", to = " (run " + std::to_string(k + 1) + ")";
    for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  }
}

void draw_figure(const std::string& path, const std::string& title, std::vector<Panel>& panels,
                 const std::vector<std::string>& ylabels, const std::string& xlabel, const PlotOptions& opt, int width,
                 int height, FigureDrawn* drawn, const std::vector<std::string>& runs) {
  double x0 = INFINITY, x1 = -INFINITY;
  for (const auto& p : panels)
    for (const auto& c : p.curves)
      for (double x : c.x) if (std::isfinite(x)) { x0 = std::min(x0, x); x1 = std::max(x1, x); }
  if (!(x0 <= x1)) { x0 = 0; x1 = 1; }
  if (x1 - x0 < 1e-300) { x0 -= 0.5; x1 += 0.5; }
  if (opt.xlim) { x0 = (*opt.xlim)[0]; x1 = (*opt.xlim)[1]; }

  const std::string tmp = path + ".tmp.png";
  std::lock_guard<std::mutex> lk(pl_lock());
  const std::size_t np = std::max<std::size_t>(1, panels.size());
  const double char_scale = np > 2 ? 0.85 : 1.0;
  // Each panel's y range, power of ten and ticks, before the layout: the left margin holds
  // the widest tick label and, beyond it, the axis label (its superscript too).
  struct Axis {
    double y0 = 0, y1 = 1;
    int e = 0;
    TickLabels ticks;
  };
  std::vector<Axis> axes(panels.size());
  std::vector<std::string> tick_texts;
  for (std::size_t k = 0; k < panels.size(); ++k) {
    Panel& p = panels[k];
    Axis& a = axes[k];
    double y0 = INFINITY, y1 = -INFINITY;
    for (auto& c : p.curves) {
      if (opt.ylog) for (double& y : c.y) y = y != 0 ? std::log10(std::abs(y)) : NAN;  // magnitudes
      for (std::size_t i = 0; i < c.y.size(); ++i) {
        if (!std::isfinite(c.y[i]) || !std::isfinite(c.x[i]) || c.x[i] < x0 || c.x[i] > x1) continue;
        y0 = std::min(y0, c.y[i]);
        y1 = std::max(y1, c.y[i]);
      }
    }
    nice_range(y0, y1, opt.ylog);
    if (opt.ylim) {
      y0 = (*opt.ylim)[0];
      y1 = (*opt.ylim)[1];
      if (opt.ylog) { y0 = y0 > 0 ? std::log10(y0) : y1 > 0 ? std::log10(y1) - 6 : 0; y1 = y1 > 0 ? std::log10(y1) : y0 + 1; }
    }
    a.e = opt.ylog ? 0 : axis_exponent(y0, y1);
    if (a.e != 0) {
      const double sc = std::pow(10.0, -a.e);
      y0 *= sc, y1 *= sc;
      for (auto& c : p.curves) for (double& y : c.y) y *= sc;
    }
    a.y0 = y0, a.y1 = y1;
    // Stacked panels are short: fewer ticks, so that their labels do not run together.
    a.ticks.step = opt.ylog ? 0.0 : tick_step(y0, y1, np > 2 ? 3.0 : np > 1 ? 4.0 : 6.0);
    if (!opt.ylog) {
      a.ticks.decimals = std::max(0, int(-std::floor(std::log10(a.ticks.step) + 1e-9)));
      for (double v = std::ceil(y0 / a.ticks.step - 1e-9) * a.ticks.step; v <= y1 + 1e-9 * a.ticks.step; v += a.ticks.step)
        tick_texts.push_back(tick_text(v, a.ticks));
    } else {
      for (double v = std::ceil(y0); v <= y1; v += 1.0) tick_texts.push_back(fmt::format("10{}", int(v)));
    }
  }
  // At least the room of "-0.00": figures of ordinary values keep one frame.
  tick_texts.push_back("-0.00");
  double tick_w = 0, ch = 0.02;  // [page width]
  text_metrics(tick_texts, width, height, char_scale, tick_w, ch);
  // PLplot writes the y tick labels 0.5 character heights left of the frame; the axis
  // label's baseline goes beyond the widest of them (and the measure's padding), and its
  // glyphs (a superscript reaches 1.6 character heights) end a margin short of the page's
  // edge.
  const double ylabel_disp = 0.5 + tick_w / std::max(ch, 1e-6) + 0.3;
  const double margin = 0.01;
  const double left = std::max(0.10, margin + (ylabel_disp + 1.7) * ch);
  // Runs whose names are too long for the legend (overlays of several runs) are named
  // "run 1", "run 2" there, with a key under the figure: "run 1: <name>".
  double right = 0.73, text_scale = 0.7;
  const auto fit = [&] {
    for (double ts : {0.7, 0.62, 0.55}) {
      text_scale = ts;
      const double wt = legend_text_width(panels, width, height, char_scale, ts);
      right = std::min(0.73, left + (1.0 - margin - left - wt) / (1.0 + kLegendGap + kLegendLine));
      if (right >= 0.5) return true;
    }
    return false;
  };
  std::vector<std::string> key;
  if (!fit() && runs.size() > 1) {
    for (auto& p : panels)
      for (auto& c : p.curves) {
        shorten_runs(c.label, runs);
        shorten_runs(c.same_as, runs);
      }
    for (std::size_t k = 0; k < runs.size(); ++k) key.push_back("run " + std::to_string(k + 1) + ": " + runs[k]);
    // (drawn with its line style's name)
    fit();
  }
  right = std::max(right, 0.5);
  begin_page(tmp, width, height);
  const double line_h = 0.03 * char_scale * 800.0 / std::max(height, 100);  // [page height] a line of the key
  const double top = np > 1 ? 0.86 : 0.875, bottom = 0.125 + line_h * double(key.size()), gap = np > 1 ? 0.095 : 0.0;
  const double h = (top - bottom - gap * double(np - 1)) / double(np);
  plschr(0, char_scale);
  if (drawn) {
    drawn->title = title;
    drawn->xlabel = xlabel;
    drawn->run_key = key;
  }
  for (std::size_t k = 0; k < panels.size(); ++k) {
    Panel& p = panels[k];
    const double y0 = axes[k].y0, y1 = axes[k].y1;
    const int e = axes[k].e;
    const std::string ylabel = axis_label(ylabels[k], e);
    const double vtop = top - double(k) * (h + gap), vbot = vtop - h;
    plvpor(left, right, vbot, vtop);
    plwind(x0, x1, y0, y1);
    TickLabels ticks = axes[k].ticks;
    ticks.written.clear();
    const std::string ylog = opt.ylog ? "l" : "o";
    if (!opt.ylog) plslabelfunc(label_tick, &ticks);
    plcol0(2);
    plwidth(0.5);
    plbox("g", 0, 0, ("g" + ylog).c_str(), ticks.step, 0);
    plcol0(1);
    plwidth(1.0);
    const bool last = k + 1 == panels.size();
    plbox(last ? "bcnst" : "bcst", 0, 0, ("bcnstv" + ylog).c_str(), ticks.step, 0);
    plslabelfunc(nullptr, nullptr);
    if (panels.size() == 1) {
      plmtex("l", ylabel_disp, 0.5, 0.5, ylabel.c_str());
    } else {
      // Stacked panels are too short for a long axis label: the quantity goes above the
      // panel, the unit on the axis.
      const auto lb = ylabel.rfind(" [");
      plmtex("t", 1.2, 0.0, 0.0, ylabel.c_str());
      plmtex("l", ylabel_disp, 0.5, 0.5, (lb == std::string::npos ? std::string() : ylabel.substr(lb + 1)).c_str());
    }
    if (k == 0) plmtex("t", panels.size() > 1 ? 3.0 : 2.4, 0.5, 0.5, pl_text(title).c_str());
    if (last) plmtex("b", 3.2, 0.5, 0.5, pl_text(xlabel).c_str());
    if (last)
      for (std::size_t i = 0; i < key.size(); ++i) {
        // The key's lines start at the page's left margin, one line style per run.
        static const char* kStyles[] = {"solid", "short dashes", "long dashes", "long dashes, short gaps"};
        const std::size_t st = i % 8;
        const std::string style = st < 4 ? kStyles[st] : "line pattern " + std::to_string(st + 1);
        plmtex("b", 5.0 + 1.4 * double(i), -left / (right - left) + 0.01, 0.0, pl_text(key[i] + "  (" + style + ")").c_str());
      }
    // Clip to the panel (axis limits may cut curves).
    for (const auto& c : p.curves) {
      plcol0(c.color);
      pllsty(c.style);
      plwidth(c.covered ? 5.0 : 1.6);
      draw_line(c.x, c.y);
      if (!c.same_as.empty()) {
        // Markers every ~40th of the width, offset per curve so two of them do not overlap.
        std::vector<double> mx, my;
        const double step = (x1 - x0) / 40.0;
        double next = x0 + step * 0.5 * double(1 + c.run % 2);
        for (std::size_t i = 0; i < c.x.size(); ++i) {
          if (c.x[i] >= next && std::isfinite(c.y[i])) {
            mx.push_back(c.x[i]);
            my.push_back(c.y[i]);
            next += step;
          }
        }
        pllsty(1);
        plssym(0, 0.55);
        if (!mx.empty()) plpoin(PLINT(mx.size()), mx.data(), my.data(), 4);
      }
    }
    pllsty(1);
    PanelDrawn pd;
    pd.ylabel = ylabel;
    pd.unit = p.unit;
    pd.frame_left = left, pd.frame_right = right, pd.frame_bottom = vbot, pd.frame_top = vtop;
    for (const auto& c : p.curves) pd.channels.push_back(c.channel);
    pd.exponent = e;
    for (const auto& [v, s] : ticks.written) pd.yticks.push_back(s);
    if (!p.curves.empty()) {
      const double lw = draw_legend(p, text_scale);
      pd.legend_left = left + (1.0 + kLegendGap) * (right - left);
      pd.legend_right = pd.legend_left + lw * (right - left);
      for (const auto& t : legend_rows(p).labels) pd.legend.push_back(t);
    }
    if (drawn) drawn->panels.push_back(std::move(pd));
  }
  end_page(tmp, path);
}

// What the channels of a panel measure, from their descriptions: the description they
// share, or the part before ", " that they share ("attitude error, ... x (body axes)" and
// "..., y ..." -> "attitude error"), without a trailing "(...)"; "" when they differ.
std::string common_quantity(const std::vector<std::string>& descriptions) {
  if (descriptions.empty()) return "";
  std::string q;
  for (std::size_t i = 0; i < descriptions.size(); ++i) {
    std::string d = descriptions[i];
    if (d.empty()) return "";
    if (descriptions.size() > 1 || d.find(", ") != std::string::npos) {
      const bool all_same = std::all_of(descriptions.begin(), descriptions.end(), [&](const std::string& x) { return x == d; });
      if (!all_same) {
        const auto comma = d.find(", ");
        if (comma == std::string::npos) return "";
        d = d.substr(0, comma);
      }
    }
    if (i == 0) q = d;
    else if (d != q) return "";
  }
  const auto paren = q.find(" (");
  if (paren != std::string::npos) q = q.substr(0, paren);
  return q;
}

// The longest common dotted prefix of names ("ctl.err.x", "ctl.err.y" -> "ctl.err").
std::string common_prefix(const std::vector<std::string>& names) {
  if (names.empty()) return "";
  std::string p = names[0];
  for (const auto& n : names) {
    std::size_t i = 0;
    while (i < p.size() && i < n.size() && p[i] == n[i]) ++i;
    p = p.substr(0, i);
  }
  if (names.size() == 1) return names[0];
  const auto dot = p.rfind('.');
  return dot == std::string::npos ? "" : p.substr(0, dot);
}

}  // namespace

std::vector<std::string> plot_runs(const std::vector<std::string>& run_dirs, const PlotRequest& req,
                                   std::vector<FigureDrawn>* drawn) {
  if (run_dirs.empty()) throw std::invalid_argument("plot: no run directory given");
  if (req.format != "png") throw std::invalid_argument("plot: format '" + req.format + "' is not supported (png only)");
  if (req.width < 0 || req.height < 0 || req.width > 10000 || req.height > 10000)
    throw std::invalid_argument("plot: size must be 0 (the figure's own) or up to 10000 px");
  for (const auto* r : {&req.xlim, &req.ylim, &req.window})
    if (*r && !((**r)[0] < (**r)[1])) throw std::invalid_argument("plot: a range must be two numbers, low < high");
  std::vector<Log> logs;
  for (const auto& d : run_dirs) logs.push_back({run_name(d), d, read_run_log(d)});
  std::vector<Figure> figures;
  if (!req.channels.empty()) {
    Figure f;
    f.declared = true;
    f.name = file_stem(req.name);
    f.title = req.title.empty() ? req.name : req.title;
    f.channels = req.channels;
    figures.push_back(f);
  } else {
    figures = declared_figures(run_dirs[0]);
    if (figures.empty()) figures = default_figures(logs[0].data);
  }
  if (!req.only.empty()) {
    std::vector<Figure> kept;
    for (const auto& f : figures)
      if (std::find(req.only.begin(), req.only.end(), f.name) != req.only.end()) kept.push_back(f);
    for (const auto& n : req.only)
      if (std::none_of(figures.begin(), figures.end(), [&](const Figure& f) { return f.name == n; }))
        throw std::invalid_argument("plot: no figure named '" + n + "' in run '" + run_dirs[0] + "'");
    figures = kept;
  }
  const fs::path out_dir = req.out_dir.empty() ? fs::path(run_dirs[0]) / "plots" : fs::path(req.out_dir);
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error("cannot create '" + out_dir.string() + "': " + ec.message());

  std::vector<std::string> written;
  for (Figure f : figures) {
    if (req.ylog) f.opt.ylog = *req.ylog;
    if (req.xlim) f.opt.xlim = req.xlim;
    if (req.ylim) f.opt.ylim = req.ylim;
    if (req.window) f.opt.window = req.window;
    std::vector<Panel> panels;
    std::map<std::string, int> channel_color;
    int color = 0, curve_index = 0;
    for (std::size_t r = 0; r < logs.size(); ++r) {
      const RunLog& log = logs[r].data;
      const int xc = log.column(f.x);
      if (xc < 0) throw std::invalid_argument("plot '" + f.name + "': x channel '" + f.x + "' is not in the log of run '" + logs[r].dir + "'");
      const int tc = log.column("time");
      std::vector<bool> taken(log.names.size(), false);  // a channel two patterns match is drawn once
      for (const auto& pat : f.channels) {
        bool any = false;
        for (std::size_t c = 0; c < log.names.size(); ++c) {
          if (int(c) == xc || !glob_match(pat, log.names[c])) continue;
          if (!f.units.empty() && std::find(f.units.begin(), f.units.end(), log.units[c]) == f.units.end()) continue;
          any = true;
          if (taken[c]) continue;
          taken[c] = true;
          Curve cv;
          cv.channel = log.names[c];
          cv.description = c < log.descriptions.size() ? log.descriptions[c] : "";
          cv.run = int(r);
          const auto& xs = log.cols[std::size_t(xc)];
          const auto& ys = log.cols[c];
          for (std::size_t i = 0; i < xs.size(); ++i) {
            if (f.opt.window && tc >= 0) {
              const double t = log.cols[std::size_t(tc)][i];
              if (t < (*f.opt.window)[0] || t > (*f.opt.window)[1]) continue;
            }
            cv.rx.push_back(xs[i]);
            cv.ry.push_back(ys[i]);
          }
          decimate(cv.rx, cv.ry, 2000, cv);
          auto it = channel_color.find(cv.channel);
          if (it == channel_color.end()) it = channel_color.emplace(cv.channel, color++).first;
          // One colour per channel, one line style per run.
          cv.color = kFirstColor + it->second % kPaletteSize;
          cv.style = 1 + int(r % 8);
          if (std::size_t(curve_index) < f.opt.labels.size() && !f.opt.labels[std::size_t(curve_index)].empty())
            cv.label = f.opt.labels[std::size_t(curve_index)];
          ++curve_index;
          const std::string& unit = log.units[c];
          auto p = std::find_if(panels.begin(), panels.end(), [&](const Panel& q) { return q.unit == unit; });
          if (p == panels.end()) {
            panels.push_back({unit, {}});
            p = panels.end() - 1;
          }
          p->curves.push_back(std::move(cv));
        }
        if (!any) {
          if (!f.declared) continue;  // default figures skip what another run lacks
          throw std::invalid_argument("plot '" + f.name + "': channel '" + pat + "' is not in the log of run '" + logs[r].dir + "'" +
                                      (f.units.empty() ? std::string() : " in the plot's units"));
        }
      }
    }
    // Labels: the y axis names what a panel's channels share, the legend the rest.
    std::vector<std::string> ylabels;
    for (auto& p : panels) {
      std::vector<std::string> names;
      for (const auto& c : p.curves) if (std::find(names.begin(), names.end(), c.channel) == names.end()) names.push_back(c.channel);
      std::vector<std::string> descriptions;
      for (const auto& c : p.curves) descriptions.push_back(c.description);
      const std::string quantity = common_quantity(descriptions);
      const std::string prefix = common_prefix(names);
      const std::string what = quantity.empty() ? prefix : quantity;
      // A scene's ylabel that is only the panel's unit ("rad") is its unit: the label then
      // has the one form "quantity [unit]" (and "[10^-3 rad]" when scaled).
      const bool label_is_unit = panels.size() == 1 && !f.ylabel.empty() && f.ylabel == p.unit;
      std::string yl = panels.size() == 1 && !f.ylabel.empty() && !label_is_unit ? f.ylabel
                       : f.opt.ylog && !what.empty()              ? "|" + what + "|"
                                                                  : what;
      if (panels.size() > 1 || f.ylabel.empty() || label_is_unit)
        yl += (yl.empty() ? "" : " ") + (p.unit.empty() ? std::string("(no unit)") : "[" + p.unit + "]");
      ylabels.push_back(yl);
      for (auto& c : p.curves) {
        if (c.label.empty()) {
          // The part after the shared prefix; the whole name when they share none.
          std::string rest = names.size() > 1 && !prefix.empty() && c.channel.size() > prefix.size() + 1
                                 ? c.channel.substr(prefix.size() + 1)
                                 : c.channel;
          c.label = rest + (logs.size() > 1 ? " (" + logs[std::size_t(c.run)].run + ")" : "");
        }
      }
      // Curves that would hide behind an earlier one.
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& c : p.curves)
        for (double y : c.ry) if (std::isfinite(y)) { lo = std::min(lo, y); hi = std::max(hi, y); }
      const double range = hi >= lo ? std::max(hi - lo, std::max(std::abs(hi), std::abs(lo))) : 1.0;
      for (std::size_t i = 1; i < p.curves.size(); ++i)
        for (std::size_t j = 0; j < i; ++j)
          if (same_samples(p.curves[i], p.curves[j], range)) {
            p.curves[i].same_as = p.curves[j].label;
            p.curves[j].covered = true;
            if (p.curves[i].style == p.curves[j].style) p.curves[i].style = p.curves[j].style == 2 ? 3 : 2;
            break;
          }
    }
    const int xi = logs[0].data.column(f.x);
    const std::string xunit = logs[0].data.units[std::size_t(xi)];
    const std::string xlabel = f.x + (xunit.empty() ? "" : " [" + xunit + "]");
    const int w = req.width > 0 ? req.width : f.width, h = req.height > 0 ? req.height : f.height;
    const std::string path = (out_dir / (f.name + ".png")).string();
    FigureDrawn fd;
    fd.file = path;
    std::vector<std::string> run_names;
    for (const auto& l : logs) run_names.push_back(l.run);
    draw_figure(path, f.title, panels, ylabels, xlabel, f.opt, w, h, &fd, run_names);
    if (drawn) drawn->push_back(std::move(fd));
    note_written_into_run(path);  // a plot written into a run directory is one of its files
    written.push_back(path);
  }
  return written;
}

void plot_spread(const std::string& path, const std::string& title, const std::string& xlabel,
                 const std::string& ylabel, const std::vector<SpreadSeries>& series, bool xlog, int width, int height) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  const auto X = [&](double x) { return xlog ? (x > 0 ? std::log10(x) : NAN) : x; };
  struct Stat { double x, mean, sd; };
  std::vector<std::vector<Stat>> stats;
  for (const auto& s : series) {
    std::map<double, std::vector<double>> by_x;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(X(s.x[i]))) continue;
      by_x[s.x[i]].push_back(s.y[i]);
      x0 = std::min(x0, X(s.x[i])); x1 = std::max(x1, X(s.x[i]));
      y0 = std::min(y0, s.y[i]); y1 = std::max(y1, s.y[i]);
    }
    std::vector<Stat> st;
    for (const auto& [x, ys] : by_x) {
      double m = 0, v = 0;
      for (double y : ys) m += y;
      m /= double(ys.size());
      for (double y : ys) v += (y - m) * (y - m);
      const double sd = ys.size() > 1 ? std::sqrt(v / double(ys.size() - 1)) : 0.0;
      st.push_back({X(x), m, sd});
      y0 = std::min(y0, m - sd); y1 = std::max(y1, m + sd);
    }
    stats.push_back(std::move(st));
  }
  if (!(x0 <= x1)) { x0 = 0; x1 = 1; }
  const double xs = x1 - x0 > 1e-300 ? 0.06 * (x1 - x0) : 0.5;
  x0 -= xs; x1 += xs;
  nice_range(y0, y1, false);

  const std::string tmp = path + ".tmp.png";
  std::lock_guard<std::mutex> lk(pl_lock());
  begin_page(tmp, width, height);
  const bool legend = series.size() > 1 || (!series.empty() && !series[0].label.empty());
  plvpor(0.13, legend ? 0.74 : 0.95, 0.14, 0.90);
  plwind(x0, x1, y0, y1);
  plcol0(2);
  plwidth(0.5);
  plbox(xlog ? "gl" : "g", 0, 0, "g", 0, 0);
  plcol0(1);
  plwidth(1.0);
  plbox(xlog ? "bcnstl" : "bcnst", 0, 0, "bcnstv", 0, 0);
  pllab(pl_text(xlabel).c_str(), pl_text(ylabel).c_str(), pl_text(title).c_str());
  const double jitter = (x1 - x0) * 0.006;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const int col = kFirstColor + int(k % kPaletteSize);
    plcol0(col);
    // Every case: a small open circle, offset a little per series so the series stay apart.
    const double off = (double(k) - 0.5 * double(series.size() - 1)) * jitter * 3;
    std::vector<double> px, py;
    for (std::size_t i = 0; i < series[k].x.size(); ++i) {
      if (!std::isfinite(series[k].y[i]) || !std::isfinite(X(series[k].x[i]))) continue;
      px.push_back(X(series[k].x[i]) + off);
      py.push_back(series[k].y[i]);
    }
    plssym(0, 0.7);
    if (!px.empty()) plpoin(PLINT(px.size()), px.data(), py.data(), 4);
    // Mean +- sd: a line through the means and error bars.
    std::vector<double> mx, my, lo, hi;
    for (const auto& s : stats[k]) {
      mx.push_back(s.x + off);
      my.push_back(s.mean);
      lo.push_back(s.mean - s.sd);
      hi.push_back(s.mean + s.sd);
    }
    plwidth(2.0);
    if (mx.size() > 1) plline(PLINT(mx.size()), mx.data(), my.data());
    if (!mx.empty()) {
      plerry(PLINT(mx.size()), mx.data(), lo.data(), hi.data());
      plssym(0, 1.4);
      plpoin(PLINT(mx.size()), mx.data(), my.data(), 17);
    }
  }
  if (legend) {
    const std::size_t n = series.size();
    std::vector<PLINT> opts(n, PL_LEGEND_LINE | PL_LEGEND_SYMBOL), colors(n), styles(n, 1), text_colors(n, 1),
        symbol_numbers(n, 1);
    std::vector<PLFLT> widths(n, 2.0), symbol_scales(n, 1.2);
    std::vector<std::string> labels(n), symbols(n, "#(851)");
    std::vector<const char*> texts(n), syms(n);
    for (std::size_t i = 0; i < n; ++i) {
      colors[i] = kFirstColor + int(i % kPaletteSize);
      labels[i] = pl_text(series[i].label);
      texts[i] = labels[i].c_str();
      syms[i] = symbols[i].c_str();
    }
    PLFLT lw = 0, lh = 0;
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 1.02, 0.0, 0.05, 0, 1, 1, 0, 0,
             PLINT(n), opts.data(), 0.8, 0.7, 1.6, 0.0, text_colors.data(), texts.data(), nullptr, nullptr, nullptr, nullptr,
             colors.data(), styles.data(), widths.data(), colors.data(), symbol_scales.data(), symbol_numbers.data(),
             syms.data());
  }
  end_page(tmp, path);
}

void plot_intervals(const std::string& path, const std::string& title, const std::string& xlabel,
                    const std::string& ylabel, const std::vector<IntervalSeries>& series, int width, int height) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0.0, y1 = 0.0;  // y = 0 is always in view
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.x[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      for (double v : {i < s.lo.size() ? s.lo[i] : NAN, i < s.hi.size() ? s.hi[i] : NAN, i < s.mid.size() ? s.mid[i] : NAN})
        if (std::isfinite(v)) y0 = std::min(y0, v), y1 = std::max(y1, v);
    }
    for (std::size_t i = 0; i < s.px.size() && i < s.py.size(); ++i)
      if (std::isfinite(s.px[i]) && std::isfinite(s.py[i])) y0 = std::min(y0, s.py[i]), y1 = std::max(y1, s.py[i]);
  }
  if (!(x0 <= x1)) x0 = 0, x1 = 1;
  const double xs = x1 - x0 > 1e-300 ? 0.08 * (x1 - x0) : 0.5;
  x0 -= xs;
  x1 += xs;
  nice_range(y0, y1, false);
  const std::string tmp = path + ".tmp.png";
  std::lock_guard<std::mutex> lk(pl_lock());
  begin_page(tmp, width, height);
  const bool legend = series.size() > 1 || (!series.empty() && !series[0].label.empty());
  plvpor(0.13, legend ? 0.70 : 0.95, 0.14, 0.90);
  plwind(x0, x1, y0, y1);
  plcol0(2);
  plwidth(0.5);
  plbox("g", 0, 0, "g", 0, 0);
  plcol0(1);
  plwidth(1.0);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab(pl_text(xlabel).c_str(), pl_text(ylabel).c_str(), pl_text(title).c_str());
  // No difference: y = 0.
  plwidth(1.5);
  pllsty(2);
  const PLFLT zx[2] = {x0, x1}, zy[2] = {0.0, 0.0};
  plline(2, zx, zy);
  pllsty(1);
  const double step = (x1 - x0) * 0.012;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    plcol0(kFirstColor + int(k % kPaletteSize));
    const double off = (double(k) - 0.5 * double(series.size() - 1)) * step;
    std::vector<double> px, py;
    for (std::size_t i = 0; i < s.px.size() && i < s.py.size(); ++i)
      if (std::isfinite(s.px[i]) && std::isfinite(s.py[i])) px.push_back(s.px[i] + off), py.push_back(s.py[i]);
    plwidth(0.8);
    plssym(0, 0.6);
    if (!px.empty()) plpoin(PLINT(px.size()), px.data(), py.data(), 4);
    std::vector<double> mx, my, lo, hi;
    for (std::size_t i = 0; i < s.x.size() && i < s.mid.size() && i < s.lo.size() && i < s.hi.size(); ++i)
      if (std::isfinite(s.x[i]) && std::isfinite(s.mid[i]) && std::isfinite(s.lo[i]) && std::isfinite(s.hi[i]))
        mx.push_back(s.x[i] + off), my.push_back(s.mid[i]), lo.push_back(s.lo[i]), hi.push_back(s.hi[i]);
    plwidth(2.0);
    if (mx.size() > 1) plline(PLINT(mx.size()), mx.data(), my.data());
    if (!mx.empty()) {
      plerry(PLINT(mx.size()), mx.data(), lo.data(), hi.data());
      plssym(0, 1.4);
      plpoin(PLINT(mx.size()), mx.data(), my.data(), 17);
    }
  }
  if (legend) {
    const std::size_t n = series.size();
    std::vector<PLINT> opts(n, PL_LEGEND_LINE | PL_LEGEND_SYMBOL), colors(n), styles(n, 1), text_colors(n, 1),
        symbol_numbers(n, 1);
    std::vector<PLFLT> widths(n, 2.0), symbol_scales(n, 1.2);
    std::vector<std::string> labels(n), symbols(n, "#(851)");
    std::vector<const char*> texts(n), syms(n);
    for (std::size_t i = 0; i < n; ++i) {
      colors[i] = kFirstColor + int(i % kPaletteSize);
      labels[i] = pl_text(series[i].label);
      texts[i] = labels[i].c_str();
      syms[i] = symbols[i].c_str();
    }
    PLFLT lw = 0, lh = 0;
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 1.02, 0.0, 0.05, 0, 1, 1, 0, 0,
             PLINT(n), opts.data(), 0.8, 0.7, 1.6, 0.0, text_colors.data(), texts.data(), nullptr, nullptr, nullptr, nullptr,
             colors.data(), styles.data(), widths.data(), colors.data(), symbol_scales.data(), symbol_numbers.data(),
             syms.data());
  }
  end_page(tmp, path);
}

}  // namespace tvsim
