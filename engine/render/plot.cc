#include "engine/render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <plplot.h>

namespace tvsim {

namespace fs = std::filesystem;

namespace {

struct Log {
  std::string run;                   // run dir name (legend)
  std::string dir;
  std::vector<std::string> names, units;
  std::vector<std::vector<double>> cols;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) if (names[i] == name) return int(i);
    return -1;
  }
};

struct Figure {
  std::string name, title, x = "time", ylabel;
  std::vector<std::string> channels;  // patterns
  int width = 1200, height = 800;
  bool declared = false;
};

bool glob(const char* p, const char* s) {
  if (*p == 0) return *s == 0;
  if (*p == '*') return glob(p + 1, s) || (*s && glob(p, s + 1));
  if (*s && (*p == '?' || *p == *s)) return glob(p + 1, s + 1);
  return false;
}

std::string run_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

Log read_log(const std::string& dir) {
  Log log;
  log.dir = dir;
  log.run = run_name(dir);
  const std::string path = (fs::path(dir) / "log.csv").string();
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("run '" + dir + "': cannot read " + path);
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument("run '" + dir + "': " + path + " is empty");
  std::stringstream hs(line);
  for (std::string cell; std::getline(hs, cell, ',');) {
    if (!cell.empty() && cell.back() == '\r') cell.pop_back();
    const auto lb = cell.find('[');
    std::string name = cell.substr(0, lb), unit;
    if (lb != std::string::npos) {
      const auto rb = cell.find(']', lb);
      unit = cell.substr(lb + 1, rb == std::string::npos ? std::string::npos : rb - lb - 1);
    }
    log.names.push_back(name);
    log.units.push_back(unit);
  }
  log.cols.resize(log.names.size());
  long row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const char* p = line.c_str();
    for (std::size_t c = 0; c < log.cols.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      log.cols[c].push_back(end == p ? std::nan("") : v);
      p = end;
      while (*p && *p != ',') ++p;
      if (*p == ',') ++p;
    }
  }
  if (log.names.empty() || log.cols[0].empty()) throw std::invalid_argument("run '" + dir + "': " + path + " has no samples");
  return log;
}

std::vector<Figure> declared_figures(const std::string& dir) {
  std::vector<Figure> out;
  const fs::path path = fs::path(dir) / "manifest.json";
  if (!fs::exists(path)) return out;
  std::ifstream in(path);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw std::invalid_argument("run '" + dir + "': manifest.json: " + e.what());
  }
  if (!j.contains("plots") || !j["plots"].is_array()) return out;
  for (const auto& p : j["plots"]) {
    Figure f;
    f.declared = true;
    f.name = p.value("name", "");
    f.title = p.value("title", f.name);
    f.x = p.value("x", "time");
    f.ylabel = p.value("ylabel", "");
    f.width = p.value("width", 1200);
    f.height = p.value("height", 800);
    if (p.contains("channels")) for (const auto& c : p["channels"]) f.channels.push_back(c.get<std::string>());
    if (f.name.empty()) throw std::invalid_argument("run '" + dir + "': manifest.json: a plot without a name");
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

std::vector<Figure> default_figures(const Log& log) {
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
      std::string stem = key.first;
      std::replace_if(stem.begin(), stem.end(), [](char c) { return !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'); }, '_');
      if (chans.size() == 1) {
        stem = chans[0];
        std::replace_if(stem.begin(), stem.end(), [](char c) { return !(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'); }, '_');
      }
      if (start > 0) stem += "_" + std::to_string(start / kMaxCurves + 1);
      while (used.count(stem)) stem += "_";
      used.insert(stem);
      f.name = stem;
      f.title = (chans.size() == 1 ? chans[0] : key.first) + (key.second.empty() ? "" : " [" + key.second + "]");
      f.channels.assign(chans.begin() + long(start), chans.begin() + long(std::min(chans.size(), start + kMaxCurves)));
      out.push_back(f);
    }
  }
  return out;
}

// PLplot treats '#' as its escape character.
std::string pl_text(const std::string& s) {
  std::string out;
  for (char c : s) { out += c; if (c == '#') out += '#'; }
  return out;
}

struct Curve {
  std::vector<double> x, y;
  std::string label;
  int color = 0, style = 1;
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

void draw_figure(const std::string& path, const Figure& f, const std::vector<Curve>& curves, const std::string& xlabel,
                 const std::string& ylabel, int width, int height) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& c : curves) {
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      if (!std::isfinite(c.x[i]) || !std::isfinite(c.y[i])) continue;
      x0 = std::min(x0, c.x[i]); x1 = std::max(x1, c.x[i]);
      y0 = std::min(y0, c.y[i]); y1 = std::max(y1, c.y[i]);
    }
  }
  if (!(x0 <= x1)) { x0 = 0; x1 = 1; }
  if (!(y0 <= y1)) { y0 = -1; y1 = 1; }
  if (x1 - x0 < 1e-300) { x0 -= 0.5; x1 += 0.5; }
  const double pad = y1 - y0 > 1e-12 * std::max(1.0, std::abs(y1)) ? 0.05 * (y1 - y0) : std::max(1e-3, 0.05 * std::abs(y1));
  y0 -= pad; y1 += pad;

  const std::string tmp = path + ".tmp.png";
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
  const bool legend = !curves.empty();
  plvpor(0.11, legend ? 0.74 : 0.95, 0.11, 0.90);
  plwind(x0, x1, y0, y1);
  plcol0(2);
  plwidth(0.5);
  plbox("g", 0, 0, "g", 0, 0);
  plcol0(1);
  plwidth(1.0);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab(pl_text(xlabel).c_str(), pl_text(ylabel).c_str(), pl_text(f.title).c_str());
  for (const auto& c : curves) {
    plcol0(c.color);
    pllsty(c.style);
    plwidth(1.6);
    // Lines break at non-finite samples.
    std::size_t i = 0;
    while (i < c.x.size()) {
      while (i < c.x.size() && !(std::isfinite(c.x[i]) && std::isfinite(c.y[i]))) ++i;
      std::size_t j = i;
      while (j < c.x.size() && std::isfinite(c.x[j]) && std::isfinite(c.y[j])) ++j;
      if (j > i + 1) plline(PLINT(j - i), c.x.data() + i, c.y.data() + i);
      i = j;
    }
  }
  pllsty(1);
  if (legend) {
    const std::size_t n = curves.size();
    std::vector<PLINT> opts(n, PL_LEGEND_LINE), colors(n), styles(n), text_colors(n, 1);
    std::vector<PLFLT> widths(n, 1.6);
    std::vector<std::string> labels(n);
    std::vector<const char*> texts(n);
    for (std::size_t k = 0; k < n; ++k) {
      colors[k] = curves[k].color;
      styles[k] = curves[k].style;
      labels[k] = pl_text(curves[k].label);
      texts[k] = labels[k].c_str();
    }
    PLFLT lw = 0, lh = 0;
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT,
             1.02, 0.0, 0.05, 0, 1, 1, 0, 0, PLINT(n), opts.data(), 0.8, 0.7, 1.6, 0.0, text_colors.data(), texts.data(),
             nullptr, nullptr, nullptr, nullptr, colors.data(), styles.data(), widths.data(), nullptr, nullptr, nullptr, nullptr);
  }
  plend1();
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

}  // namespace

std::vector<std::string> plot_runs(const std::vector<std::string>& run_dirs, const PlotRequest& req) {
  if (run_dirs.empty()) throw std::invalid_argument("plot: no run directory given");
  if (req.format != "png") throw std::invalid_argument("plot: format '" + req.format + "' is not supported (png only)");
  if (req.width < 0 || req.height < 0 || req.width > 10000 || req.height > 10000)
    throw std::invalid_argument("plot: size must be 0 (the figure's own) or up to 10000 px");
  std::vector<Log> logs;
  for (const auto& d : run_dirs) logs.push_back(read_log(d));
  std::vector<Figure> figures = declared_figures(run_dirs[0]);
  if (figures.empty()) figures = default_figures(logs[0]);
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
  for (const auto& f : figures) {
    std::vector<Curve> curves;
    std::vector<std::string> units;
    int color = 0;
    std::map<std::string, int> channel_color;
    for (std::size_t r = 0; r < logs.size(); ++r) {
      const Log& log = logs[r];
      const int xc = log.column(f.x);
      if (xc < 0) throw std::invalid_argument("plot '" + f.name + "': x channel '" + f.x + "' is not in the log of run '" + log.dir + "'");
      for (const auto& pat : f.channels) {
        bool any = false;
        for (std::size_t c = 0; c < log.names.size(); ++c) {
          if (int(c) == xc || !glob(pat.c_str(), log.names[c].c_str())) continue;
          any = true;
          Curve cv;
          decimate(log.cols[std::size_t(xc)], log.cols[c], 2000, cv);
          auto it = channel_color.find(log.names[c]);
          if (it == channel_color.end()) it = channel_color.emplace(log.names[c], color++).first;
          // One colour per channel, one line style per run.
          cv.color = kFirstColor + it->second % kPaletteSize;
          cv.style = 1 + int(r % 8);
          cv.label = log.names[c] + (logs.size() > 1 ? " (" + log.run + ")" : "");
          if (std::find(units.begin(), units.end(), log.units[c]) == units.end() && !log.units[c].empty()) units.push_back(log.units[c]);
          curves.push_back(std::move(cv));
        }
        if (!any) {
          if (!f.declared) continue;  // default figures skip what another run lacks
          throw std::invalid_argument("plot '" + f.name + "': channel '" + pat + "' is not in the log of run '" + log.dir + "'");
        }
      }
    }
    std::string ylabel = f.ylabel;
    if (ylabel.empty()) {
      for (std::size_t i = 0; i < units.size(); ++i) ylabel += (i ? ", " : "") + units[i];
      if (!ylabel.empty()) ylabel = "[" + ylabel + "]";
    }
    const int xi = logs[0].column(f.x);
    const std::string xunit = logs[0].units[std::size_t(xi)];
    const std::string xlabel = f.x + (xunit.empty() ? "" : " [" + xunit + "]");
    const int w = req.width > 0 ? req.width : f.width, h = req.height > 0 ? req.height : f.height;
    const std::string path = (out_dir / (f.name + ".png")).string();
    draw_figure(path, f, curves, xlabel, ylabel, w, h);
    written.push_back(path);
  }
  return written;
}

}  // namespace tvsim
