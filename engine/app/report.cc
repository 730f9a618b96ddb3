#include "engine/app/report.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/campaign/paired_stats.h"
#include "engine/io/json_file.h"
#include "engine/io/run_files.h"
#include "engine/render/plot.h"
#include "engine/scene/sha256.h"
#include "engine/sim/version.h"
#include "engine/xml/escape.h"

namespace tvsim {

namespace fs = std::filesystem;
using nlohmann::json;

std::string url_escape(const std::string& s) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
      out += char(c);
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = unsigned((unsigned char)in[i]) << 16 | unsigned((unsigned char)in[i + 1]) << 8 | (unsigned char)in[i + 2];
    out += k[v >> 18 & 63]; out += k[v >> 12 & 63]; out += k[v >> 6 & 63]; out += k[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = unsigned((unsigned char)in[i]) << 16;
    out += k[v >> 18 & 63]; out += k[v >> 12 & 63]; out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = unsigned((unsigned char)in[i]) << 16 | unsigned((unsigned char)in[i + 1]) << 8;
    out += k[v >> 18 & 63]; out += k[v >> 12 & 63]; out += k[v >> 6 & 63]; out += '=';
  }
  return out;
}

namespace {

const char* kStyle = R"css(
body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;margin:0;color:#1d2430;background:#f4f5f7;font-size:14px}
header{background:#1f2a3a;color:#fff;padding:18px 28px}
header h1{margin:0;font-size:22px;font-weight:600}
header p{margin:4px 0 0;color:#c8d0dc;font-size:13px}
main{padding:18px 28px}
section{background:#fff;border:1px solid #dde1e7;border-radius:6px;padding:14px 18px;margin:0 0 16px}
h2{font-size:17px;margin:0 0 10px}
h3{font-size:14px;margin:14px 0 6px;color:#394457}
table{border-collapse:collapse;font-size:13px}
th,td{border-bottom:1px solid #e6e9ee;padding:4px 10px;text-align:left;vertical-align:top}
th{background:#f0f2f5;font-weight:600}
td.num{text-align:right;font-variant-numeric:tabular-nums;font-family:"DejaVu Sans Mono",monospace}
.badge{display:inline-block;padding:2px 10px;border-radius:10px;font-weight:600;color:#fff;font-size:12px}
.done{background:#2e8b57}.failed,.crashed,.io_error{background:#c0392b}.interrupted,.pending,.running{background:#d68910}
.runs{display:grid;gap:16px}
.plots img{max-width:100%;height:auto;display:block;margin:0 0 10px;border:1px solid #eee}
.plots.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(520px,1fr));gap:10px}
.strip{display:flex;flex-wrap:wrap;gap:6px}
.strip figure{margin:0;font-size:11px;color:#555;text-align:center}
.strip img{height:150px;width:auto;display:block;border:1px solid #ccc}
video{max-width:100%}
code.hash,td code{overflow-wrap:anywhere;word-break:break-all}
.runs section{min-width:0}
.runs td{overflow-wrap:anywhere}
.runs th{white-space:nowrap}
pre{background:#f6f8fa;border:1px solid #e1e4e8;padding:10px;overflow:auto;font-size:12px;max-height:420px}
.muted{color:#6a7385}
ul.events{margin:0;padding-left:18px}
details summary{cursor:pointer;color:#394457;margin:8px 0}
)css";

// Everything below reads a run directory that anyone may have edited: values are taken
// only with the type they must have (a number field that holds a string shows "-"), every
// string is escaped for where it goes, and a file is read only when the manifest lists it
// and its real path is a regular file inside the run directory (engine/io/run_files.h).

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string img_tag(const fs::path& png, const std::string& alt, const std::string& extra = "") {
  return "<img alt=\"" + xml::escape(alt) + "\" " + extra + " src=\"data:image/png;base64," + base64(read_bytes(png)) + "\">";
}

json read_json_or_null(const fs::path& p) {
  auto j = read_run_json(p.string());
  return j ? *j : json();
}

// j[key] when j is an object that has it, else null.
const json& at(const json& j, const std::string& key) {
  static const json null;
  if (!j.is_object()) return null;
  const auto it = j.find(key);
  return it == j.end() ? null : *it;
}

// A string member, or "" when it is absent or not a string.
std::string str(const json& j, const std::string& key) {
  const json& v = at(j, key);
  return v.is_string() ? v.get<std::string>() : std::string();
}

// A number as text, from the parsed number only: anything else is "-". The result holds
// digits, '.', '-', '+' and 'e' only, so it is safe anywhere in the page.
std::string num(const json& v) {
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number_unsigned()) return std::to_string(v.get<unsigned long long>());
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d)) return "-";
    return fmt::format("{:.4g}", d);
  }
  return "-";
}

// Text for the page (escaped): a string as it is, a number as num(), anything else "-".
std::string text(const json& v) {
  if (v.is_string()) return xml::escape(v.get<std::string>());
  if (v.is_number()) return num(v);
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return "-";
}

double number_or(const json& v, double fallback) { return v.is_number() ? v.get<double>() : fallback; }

std::string status_badge(const std::string& s) {
  static const std::set<std::string> known{"done", "failed", "crashed", "io_error", "interrupted", "pending", "running"};
  const std::string cls = known.count(s) ? s : "unknown";
  return "<span class=\"badge " + cls + "\">" + xml::escape(s.empty() ? "unknown" : s) + "</span>";
}

std::string run_label(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

struct Run {
  std::string dir, label;
  json summary, manifest;
  RunOutputs outputs;  // what the manifest lists (the only files read)
  std::string file(const std::string& rel) const { return run_file(dir, outputs, rel); }
};

// name -> {value, unit}, sorted by name.
std::map<std::string, json> metrics_of(const Run& r) {
  std::map<std::string, json> m;
  if (at(r.summary, "metrics").is_object())
    for (const auto& [k, v] : at(r.summary, "metrics").items()) m[k] = v;
  return m;
}

std::string metric_value(const json& v) {
  if (!v.is_object()) return num(v);
  std::string s = num(at(v, "value"));
  if (at(v, "value").is_null() && at(v, "reason").is_string())
    s += " <span class=\"muted\">(" + text(at(v, "reason")) + ")</span>";
  return s;
}

std::string summary_table(const Run& r) {
  const json& s = r.summary;
  std::string h = "<table>";
  const auto row = [&](const std::string& k, const std::string& v) { h += "<tr><th>" + k + "</th><td>" + v + "</td></tr>"; };
  row("status", status_badge(str(s, "status")) + (str(s, "reason").empty() ? "" : " " + xml::escape(str(s, "reason"))));
  row("simulated time", num(at(s, "simulated_time")) + " s of " + num(at(s, "duration")) + " s");
  row("steps", num(at(s, "steps")));
  row("wall time", num(at(s, "wall_time")) + " s (" + num(at(s, "steps_per_second")) + " steps/s, " +
                       num(at(s, "realtime_factor")) + " x real time)");
  const json& l = at(s, "log");
  if (l.is_object()) {
    std::string files;
    if (at(l, "files").is_array()) {
      for (const auto& f : at(l, "files")) files += (files.empty() ? "" : ", ") + text(f);
    } else {
      files = xml::escape(str(l, "file"));
    }
    row("log", files + ": " + num(at(l, "rows")) + " rows at " + num(at(l, "rate")) + " Hz" +
                   (at(l, "columns").is_string() ? ", columns in " + text(at(l, "columns")) : ""));
  }
  const json& u = at(s, "unfinished");
  if (u.is_object()) row("note", xml::escape(str(u, "note")));
  return h + "</table>";
}

std::string metrics_table(const Run& r) {
  const auto m = metrics_of(r);
  if (m.empty()) return "<p class=\"muted\">no metrics</p>";
  std::string h = "<table><tr><th>metric</th><th>value</th><th>unit</th></tr>";
  for (const auto& [k, v] : m)
    h += "<tr><td>" + xml::escape(k) + "</td><td class=\"num\">" + metric_value(v) + "</td><td>" +
         xml::escape(str(v, "unit")) + "</td></tr>";
  return h + "</table>";
}

std::string events_list(const Run& r) {
  std::vector<std::string> ev;  // escaped
  if (at(r.summary, "events").is_array())
    for (const auto& e : at(r.summary, "events")) ev.push_back(text(e));
  if (at(at(r.summary, "frames"), "warnings").is_array())
    for (const auto& w : at(at(r.summary, "frames"), "warnings")) ev.push_back("frames: " + text(w));
  if (ev.empty()) return "<p class=\"muted\">no events</p>";
  std::string h = "<ul class=\"events\">";
  for (const auto& e : ev) h += "<li>" + e + "</li>";
  return h + "</ul>";
}

// The PNG files of `rel_dir` that the run lists (real paths), in name order.
std::vector<fs::path> listed_pngs(const Run& r, const std::string& rel_dir) {
  std::set<std::string> names;
  if (r.outputs.legacy) {  // a manifest of tvsim 0.1: the fixed names, checked one by one
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(r.dir) / rel_dir, ec)) names.insert(e.path().filename().string());
  } else {
    for (const auto& f : r.outputs.files)
      if (f.rfind(rel_dir + "/", 0) == 0 && f.find('/', rel_dir.size() + 1) == std::string::npos)
        names.insert(f.substr(rel_dir.size() + 1));
    if (std::find(r.outputs.frame_dirs.begin(), r.outputs.frame_dirs.end(), rel_dir) != r.outputs.frame_dirs.end()) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(fs::path(r.dir) / rel_dir, ec))
        if (frame_file_name(e.path().filename().string())) names.insert(e.path().filename().string());
    }
  }
  std::vector<fs::path> out;
  for (const auto& n : names) {
    if (fs::path(n).extension() != ".png") continue;
    const std::string real = r.file(rel_dir + "/" + n);
    if (!real.empty()) out.emplace_back(real);
  }
  return out;
}

// The run's plots in the order the manifest declares them (others after). A run without
// plots gets default figures, drawn beside the page (nothing is written into the run).
std::vector<fs::path> run_plots(const Run& r, const fs::path& scratch) {
  std::vector<fs::path> files = listed_pngs(r, "plots");
  if (files.empty() && (!r.file("log.csv").empty() || !r.file("log.h5").empty())) {
    try {
      PlotRequest req;
      req.out_dir = scratch.string();
      for (const auto& f : plot_runs({r.dir}, req)) files.emplace_back(f);
    } catch (const std::exception&) {
      return {};
    }
  }
  std::vector<fs::path> ordered;
  if (at(r.manifest, "plots").is_array())
    for (const auto& p : at(r.manifest, "plots")) {
      auto it = std::find_if(files.begin(), files.end(), [&](const fs::path& f) { return f.stem() == str(p, "name"); });
      if (it != files.end()) { ordered.push_back(*it); files.erase(it); }
    }
  for (auto& f : files) ordered.push_back(f);
  return ordered;
}

std::string plots_html(const std::vector<fs::path>& files, bool grid) {
  if (files.empty()) return "<p class=\"muted\">no plots</p>";
  std::string h = std::string("<div class=\"plots") + (grid ? " grid" : "") + "\">";
  for (const auto& f : files) h += img_tag(f, "plot " + f.stem().string(), "title=\"" + xml::escape(f.stem().string()) + "\"");
  return h + "</div>";
}

std::string frames_html(const Run& r, const ReportOptions& opt) {
  std::string h;
  const json& cams = at(at(r.summary, "frames"), "cameras");
  if (!cams.is_object()) return "";
  for (const auto& [cam, info] : cams.items()) {
    h += "<h3>camera " + xml::escape(cam) + "</h3>";
    // Frames only from a frame directory the manifest lists, the one of this camera.
    const std::string rel = "frames/" + cam;
    const double fps = number_or(at(info, "fps"), 0.0);
    if (at(info, "video").is_string()) {
      const std::string name = at(info, "video").get<std::string>();
      const std::string v = r.file(name);
      std::error_code ec;
      const auto size = v.empty() ? 0 : fs::file_size(v, ec);
      if (!v.empty() && !ec && long(size) <= opt.max_embed_bytes)
        h += "<video controls muted preload=\"metadata\" src=\"data:video/mp4;base64," + base64(read_bytes(v)) + "\"></video>";
      else if (!v.empty() && !ec)
        h += "<p>video: <a href=\"" + xml::escape(url_escape(name)) + "\">" + xml::escape(name) + "</a> (" +
             std::to_string(size >> 20) + " MiB, not embedded)</p>";
      else
        h += "<p class=\"muted\">video " + xml::escape(name) + ": not a file of this run</p>";
    }
    std::vector<fs::path> frames;
    if (plain_relative_path(rel))
      for (const auto& p : listed_pngs(r, rel)) {
        const std::string n = p.stem().string();
        if (!n.empty() && std::all_of(n.begin(), n.end(), [](unsigned char c) { return std::isdigit(c); }))
          frames.push_back(p);
      }
    if (frames.empty()) {
      h += "<p class=\"muted\">no frames kept</p>";
      continue;
    }
    const std::size_t n = std::min<std::size_t>(std::size_t(std::max(1, opt.max_frames)), frames.size());
    h += "<div class=\"strip\">";
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t k = n == 1 ? 0 : i * (frames.size() - 1) / (n - 1);
      const long index = std::stol(frames[k].stem().string());
      const std::string cap = fps > 0 ? fmt::format("t = {:g} s", double(index) / fps) : frames[k].stem().string();
      h += "<figure>" + img_tag(frames[k], cam + " " + cap) + "<figcaption>" + xml::escape(cap) + "</figcaption></figure>";
    }
    h += "</div><p class=\"muted\">" + std::to_string(n) + " of " + std::to_string(frames.size()) + " frames (" +
         xml::escape(rel) + ")</p>";
  }
  return h;
}

// "ctl: sac on sc" for each controller the manifest lists ("" without any; escaped).
std::string controllers_text(const Run& r) {
  std::string out;
  if (!at(r.manifest, "controllers").is_array()) return out;
  for (const auto& c : at(r.manifest, "controllers")) {
    const std::string name = str(c, "name"), type = str(c, "type"), body = str(c, "body");
    if (type.empty()) continue;
    out += (out.empty() ? "" : ", ") + xml::escape(name) + ": <b>" + xml::escape(type) + "</b>" +
           (body.empty() ? "" : " on " + xml::escape(body));
  }
  return out;
}

std::string manifest_html(const Run& r) {
  const json& m = r.manifest;
  if (!m.is_object()) return "<p class=\"muted\">no manifest.json</p>";
  std::string h = "<table>";
  const auto row = [&](const std::string& k, const std::string& v) { h += "<tr><th>" + k + "</th><td>" + v + "</td></tr>"; };
  row("scene", xml::escape(str(m, "scene")) + (str(m, "title").empty() ? "" : " (" + xml::escape(str(m, "title")) + ")"));
  if (!controllers_text(r).empty()) row("controllers", controllers_text(r));
  row("scene hash", "<code class=\"hash\">" + xml::escape(str(m, "scene_hash")) + "</code>");
  row("seed", num(at(m, "seed")));
  row("step", num(at(m, "dt")) + " s, " + text(at(m, "stepper")));
  std::string cl;
  if (at(m, "command_line").is_array())
    for (const auto& a : at(m, "command_line")) cl += (cl.empty() ? "" : " ") + text(a);
  row("command", "<code>" + cl + "</code>");
  if (at(m, "versions").is_object()) {
    std::string v;
    for (const auto& [k, x] : at(m, "versions").items()) v += (v.empty() ? "" : ", ") + xml::escape(k) + " " + text(x);
    row("versions", v);
  }
  h += "</table>";
  if (at(m, "parameters").is_object() && !at(m, "parameters").empty()) {
    h += "<h3>parameters</h3><table><tr><th>name</th><th>value</th><th></th></tr>";
    for (const auto& [k, p] : at(m, "parameters").items())
      h += "<tr><td>" + xml::escape(k) + "</td><td class=\"num\">" + text(at(p, "value")) + "</td><td>" +
           (at(p, "overridden") == json(true) ? "set on the command line" : "") + "</td></tr>";
    h += "</table>";
  }
  // The scene as it was run: the run directory's copy (scene/...), checked against the
  // SHA-256 the manifest records, never the file where it is now.
  if (at(m, "scene_copy").is_array()) {
    for (const auto& c : at(m, "scene_copy")) {
      const std::string rel = str(c, "copy"), real = r.file(rel);
      std::error_code ec;
      if (real.empty() || fs::file_size(real, ec) > (1u << 20)) continue;
      const std::string bytes = read_bytes(real);
      const bool same = sha256_hex(bytes) == str(c, "sha256");
      h += "<details><summary>" + std::string(same ? "scene file " : "scene file (its copy does not match the recorded "
                                                                  "SHA-256) ") +
           xml::escape(str(c, "file")) + " as run (" + xml::escape(rel) + ")</summary><pre>" + xml::escape(bytes) +
           "</pre></details>";
    }
  }
  return h;
}

std::string page(const std::string& title, const std::string& subtitle, const std::string& body) {
  // No script and nothing fetched: the policy says so to the browser too, so even a value
  // that escaped escaping could not run.
  return "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
         "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
         "media-src data:; style-src 'unsafe-inline'\">"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
         "<title>" + xml::escape(title) + "</title><link rel=\"icon\" href=\"data:,\"><style>" + kStyle +
         "</style></head><body><header><h1>" + xml::escape(title) + "</h1><p>" + subtitle + "</p></header><main>" + body +
         "</main></body></html>\n";
}

Run load_run(const std::string& dir) {
  Run r;
  r.dir = dir;
  r.label = run_label(dir);
  r.summary = read_json_or_null(fs::path(dir) / "summary.json");
  r.manifest = read_json_or_null(fs::path(dir) / "manifest.json");
  if (!r.summary.is_object() && !r.manifest.is_object())
    throw std::invalid_argument("report: '" + dir + "' is not a run directory (no summary.json or manifest.json)");
  if (!r.summary.is_object()) r.summary = json::object();
  if (!r.manifest.is_object()) r.manifest = json();
  r.outputs = run_outputs(r.manifest);
  return r;
}

// A private folder in the system's temporary directory for figures drawn for the page
// (never inside a run directory), removed with it.
struct Scratch {
  fs::path dir;
  Scratch() {
    std::string t = (fs::temp_directory_path() / "tvsim-report-XXXXXX").string();
    if (!::mkdtemp(t.data())) throw std::runtime_error("cannot create a temporary folder in " + fs::temp_directory_path().string());
    dir = t;
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
};

std::string generated_note(double seconds = -1) {
  std::string s = "tvsim " + tvsim_version();
  if (seconds >= 0) s += fmt::format(", {:.2f} s", seconds);
  return s;
}

}  // namespace

std::string write_run_report(const std::vector<std::string>& run_dirs, const ReportOptions& opt) {
  if (run_dirs.empty()) throw std::invalid_argument("report: no run directory given");
  std::vector<Run> runs;
  for (const auto& d : run_dirs) runs.push_back(load_run(d));
  const bool several = runs.size() > 1;
  const std::string out = !opt.out.empty() ? opt.out : several ? "report.html" : (fs::path(run_dirs[0]) / "report.html").string();
  std::string body;
  std::string title;
  Scratch scratch;
  if (!several) {
    const Run& r = runs[0];
    title = str(r.manifest, "title");
    if (title.empty()) title = r.label;
    body += "<section><h2>Summary</h2>" + summary_table(r) + "</section>";
    body += "<section><h2>Metrics</h2>" + metrics_table(r) + "</section>";
    body += "<section><h2>Status and events</h2>" + events_list(r) + "</section>";
    body += "<section><h2>Plots</h2>" + plots_html(run_plots(r, scratch.dir), true) + "</section>";
    const std::string fr = frames_html(r, opt);
    if (!fr.empty()) body += "<section><h2>Frames</h2>" + fr + "</section>";
    body += "<section><h2>Manifest</h2>" + manifest_html(r) + "</section>";
  } else {
    title = "Comparison of " + std::to_string(runs.size()) + " runs";
    // Metrics side by side.
    std::set<std::string> names;
    for (const auto& r : runs) for (const auto& [k, v] : metrics_of(r)) names.insert(k);
    std::string t = "<table><tr><th>metric</th><th>unit</th>";
    for (const auto& r : runs) t += "<th>" + xml::escape(r.label) + "</th>";
    t += "</tr><tr><td>status</td><td></td>";
    for (const auto& r : runs) t += "<td>" + status_badge(str(r.summary, "status")) + "</td>";
    t += "</tr>";
    for (const auto& n : names) {
      std::string unit;
      std::string cells;
      for (const auto& r : runs) {
        const auto m = metrics_of(r);
        auto it = m.find(n);
        if (it != m.end() && unit.empty()) unit = str(it->second, "unit");
        cells += "<td class=\"num\">" + (it == m.end() ? std::string("-") : metric_value(it->second)) + "</td>";
      }
      t += "<tr><td>" + xml::escape(n) + "</td><td>" + xml::escape(unit) + "</td>" + cells + "</tr>";
    }
    body += "<section><h2>Metrics</h2>" + t + "</table></section>";
    // Overlaid plots of every run (the first run's declarations).
    const fs::path tmp = scratch.dir / "overlay";
    std::vector<fs::path> overlay;
    try {
      PlotRequest req;
      req.out_dir = tmp.string();
      for (const auto& f : plot_runs(run_dirs, req)) overlay.emplace_back(f);
    } catch (const std::exception& e) {
      body += "<section><h2>Plots</h2><p class=\"muted\">" + xml::escape(e.what()) + "</p></section>";
    }
    if (!overlay.empty()) body += "<section><h2>Plots (runs overlaid: one line style per run)</h2>" + plots_html(overlay, true) + "</section>";
    std::string cols = "<div class=\"runs\" style=\"grid-template-columns:repeat(" + std::to_string(runs.size()) + ",minmax(0,1fr))\">";
    for (const auto& r : runs) {
      cols += "<section><h2>" + xml::escape(r.label) + "</h2>" + summary_table(r) + "<h3>events</h3>" + events_list(r) +
              frames_html(r, opt) + "<h3>manifest</h3>" + manifest_html(r) + "</section>";
    }
    body += cols + "</div>";
  }
  std::string sub;
  // The header names what was run: each run's controllers, then where it is.
  for (const auto& r : runs) {
    const std::string c = controllers_text(r);
    sub += (sub.empty() ? "" : " &middot; ") + (c.empty() ? "" : c + " &middot; ") + xml::escape(r.dir);
  }
  sub += " &middot; " + xml::escape(generated_note());
  if (!fs::path(out).parent_path().empty()) fs::create_directories(fs::path(out).parent_path());
  write_text_file(out, page(title, sub, body));
  note_written_into_run(out);  // a report written into a run directory is one of its files
  return out;
}

std::string write_campaign_report(const std::string& dir, const ReportOptions& opt) {
  const json table = read_json_or_null(fs::path(dir) / "results.json");
  if (!table.is_object()) throw std::invalid_argument("report: '" + dir + "' has no results.json (run or collect the sweep first)");
  const std::string out = opt.out.empty() ? (fs::path(dir) / "report.html").string() : opt.out;
  std::vector<std::string> params;
  if (at(table, "parameters").is_array())
    for (const auto& p : at(table, "parameters"))
      if (p.is_string()) params.push_back(p.get<std::string>());
  std::vector<std::pair<std::string, std::string>> metrics;  // name, unit
  if (at(table, "metrics").is_array())
    for (const auto& m : at(table, "metrics"))
      if (!str(m, "name").empty()) metrics.push_back({str(m, "name"), str(m, "unit")});
  json rows = json::array();
  if (at(table, "rows").is_array())
    for (const auto& r : at(table, "rows"))
      if (r.is_object()) rows.push_back(r);

  // Status counts.
  std::map<std::string, int> counts;
  for (const auto& r : rows) ++counts[str(r, "status")];
  std::string body = "<section><h2>Campaign</h2><table>";
  body += "<tr><th>sweep</th><td>" + xml::escape(str(table, "sweep")) + "</td></tr>";
  body += "<tr><th>scene</th><td>" + xml::escape(str(table, "scene")) + "</td></tr>";
  body += "<tr><th>cases</th><td>" + num(at(table, "cases")) + ": ";
  for (const auto& [s, n] : counts) body += status_badge(s) + " " + std::to_string(n) + " &nbsp;";
  std::string ps;
  for (const auto& p : params) ps += (ps.empty() ? "" : ", ") + xml::escape(p);
  body += "</td></tr><tr><th>swept</th><td>" + (ps.empty() ? std::string("-") : ps) + "</td></tr></table></section>";

  // Numeric values of every parameter, per row (NaN when not a single number).
  const auto param_value = [&](const json& r, const std::string& p) {
    const std::string v = str(at(r, "params"), p);
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    return end && end != v.c_str() && *end == 0 ? d : std::nan("");
  };
  const auto metric_num = [&](const json& r, const std::string& m) {
    const json& v = at(at(r, "metrics"), m);
    return v.is_number() ? v.get<double>() : std::nan("");
  };
  std::map<std::string, std::set<double>> distinct;
  for (const auto& p : params)
    for (const auto& r : rows) if (double v = param_value(r, p); std::isfinite(v)) distinct[p].insert(v);

  // Plots: each metric against each numeric parameter; one series per value of another
  // parameter with few values (a grid), the spread over the cases that share x (the seeds).
  Scratch scratch;
  const fs::path tmp = scratch.dir;
  std::string plots;
  int figure = 0;
  constexpr int kMaxFigures = 200;  // a table that asks for more gets the first ones (and says so)
  bool capped = false;
  for (const auto& [m, unit] : metrics) {
    std::string row_html;
    for (const auto& p : params) {
      if (distinct[p].size() < 2) continue;
      if (figure >= kMaxFigures) {
        capped = true;
        break;
      }
      std::string group;  // the parameter that splits the series
      for (const auto& q : params)
        // a grid (values repeat over the cases), not a dispersion (a value per case)
        if (q != p && distinct[q].size() >= 2 && distinct[q].size() <= 6 && 2 * distinct[q].size() <= rows.size()) {
          group = q;
          break;
        }
      std::map<double, SpreadSeries> series;
      for (const auto& r : rows) {
        if (str(r, "status") != "done") continue;
        const double g = group.empty() ? 0.0 : param_value(r, group);
        auto& s = series[g];
        if (s.label.empty() && !group.empty()) s.label = fmt::format("{} = {:g}", group, g);
        s.x.push_back(param_value(r, p));
        s.y.push_back(metric_num(r, m));
      }
      std::vector<SpreadSeries> list;
      bool any = false;
      for (auto& [g, s] : series) {
        for (std::size_t k = 0; k < s.y.size(); ++k) any = any || (std::isfinite(s.y[k]) && std::isfinite(s.x[k]));
        list.push_back(std::move(s));
      }
      if (!any) continue;  // a metric with no value in any case (null): nothing to draw
      bool xlog = false;
      if (distinct[p].size() >= 3 && *distinct[p].begin() > 0 && *distinct[p].rbegin() / *distinct[p].begin() > 50) xlog = true;
      const fs::path png = tmp / fmt::format("m{:03d}.png", figure++);
      plot_spread(png.string(), m + " against " + p, p, m + (unit.empty() ? "" : " [" + unit + "]"), list, xlog, 760, 460);
      row_html += img_tag(png, m + " against " + p);
    }
    if (!row_html.empty()) plots += "<h3>" + xml::escape(m) + (unit.empty() ? "" : " [" + xml::escape(unit) + "]") + "</h3><div class=\"plots grid\">" + row_html + "</div>";
  }
  if (!plots.empty())
    body += "<section><h2>Metrics against the swept parameters</h2><p class=\"muted\">Every case is a small circle; "
            "the filled square and its bar are the mean and +- one standard deviation over the cases with that value "
            "(the seeds and the dispersed parameters).</p>" + plots +
            (capped ? fmt::format("<p class=\"muted\">only the first {} figures are drawn</p>", kMaxFigures) : "") +
            "</section>";

  // The results table.
  std::string t = "<table><tr><th>case</th><th>seed</th>";
  for (const auto& p : params) t += "<th>" + xml::escape(p) + "</th>";
  t += "<th>status</th>";
  for (const auto& [m, unit] : metrics) t += "<th>" + xml::escape(m) + (unit.empty() ? "" : "<br><span class=\"muted\">[" + xml::escape(unit) + "]</span>") + "</th>";
  t += "</tr>";
  for (const auto& r : rows) {
    t += "<tr><td class=\"num\">" + num(at(r, "case")) + "</td><td class=\"num\">" + num(at(r, "seed")) + "</td>";
    for (const auto& p : params) t += "<td class=\"num\">" + xml::escape(str(at(r, "params"), p)) + "</td>";
    const std::string st = str(r, "status");
    t += "<td>" + status_badge(st) + (str(r, "reason").empty() ? "" : " <span class=\"muted\">" + xml::escape(str(r, "reason")) + "</span>") + "</td>";
    for (const auto& [m, unit] : metrics) t += "<td class=\"num\">" + num(at(at(r, "metrics"), m)) + "</td>";
    t += "</tr>";
  }
  body += "<section><h2>Results</h2>" + t + "</table><p class=\"muted\">Also in results.csv and results.json.</p></section>";
  write_text_file(out, page("Campaign " + str(table, "sweep"), xml::escape(dir) + " &middot; " + xml::escape(generated_note()), body));
  return out;
}

namespace {

// The x position of a level: the first factor's value when it is a number, else the level's index.
double level_x(const json& level_values, const json& factors, long index) {
  if (!factors.empty()) {
    const std::string v = level_values.value(factors[0].value("name", ""), "");
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (end && end != v.c_str() && *end == 0) return d;
  }
  return double(index);
}

// Mean and the half-width of its Student t interval at the confidence level (the spread of
// one controller's values over the replicates, for the figures).
std::array<double, 2> mean_ci(const std::vector<double>& v, double confidence) {
  std::vector<double> x;
  for (double d : v) if (std::isfinite(d)) x.push_back(d);
  if (x.empty()) return {NAN, NAN};
  double m = 0;
  for (double d : x) m += d;
  m /= double(x.size());
  if (x.size() < 2) return {m, 0.0};
  double ss = 0;
  for (double d : x) ss += (d - m) * (d - m);
  const double n = double(x.size());
  return {m, student_t_quantile(0.5 * (1 + confidence), n - 1) * std::sqrt(ss / (n - 1)) / std::sqrt(n)};
}

}  // namespace

std::string write_study_report(const std::string& dir, const ReportOptions& opt) {
  const json st = read_json_or_null(fs::path(dir) / "study.json");
  if (!st.is_object() || !st.contains("comparisons"))
    throw std::invalid_argument("report: '" + dir + "' has no study.json (run the study to the end first)");
  const std::string out = opt.out.empty() ? (fs::path(dir) / "report.html").string() : opt.out;
  const json factors = st.value("factors", json::array());
  const json ctls = st.value("controllers", json::array());
  const json metrics = st.value("metrics", json::array());
  const json comps = st.value("comparisons", json::array());
  const json runs = st.value("runs", json::array());
  const double conf = st["statistics"].value("confidence", 0.95);
  std::string candidate;
  for (const auto& c : ctls) if (c.value("candidate", false)) candidate = c.value("name", "");
  const std::string xlabel = factors.empty() ? std::string("level") : factors[0].value("name", "level");
  const fs::path plots = fs::path(dir) / "plots";
  fs::create_directories(plots);

  // The level of each run, by index: the comparisons carry the level values.
  std::map<long, json> level_of;  // level index -> {factor: value}
  {
    std::map<std::string, long> seen;
    for (const auto& c : comps) {
      const std::string k = c["level"].dump();
      if (!seen.count(k)) seen[k] = long(seen.size());
    }
    for (const auto& [k, i] : seen) level_of[i] = json::parse(k);
  }
  // Level index from the runs' order (study.json lists level by level).
  std::string figs;
  int fig = 0;
  for (const auto& m : metrics) {
    const std::string name = m.value("name", ""), unit = m.value("unit", "");
    const std::string yu = unit.empty() ? "" : " [" + unit + "]";
    // (1) Paired differences: per baseline, mean and CI per level, and each replicate's difference.
    std::vector<IntervalSeries> diff;
    std::map<std::string, size_t> bi;
    long li = -1;
    std::string last_level;
    for (const auto& c : comps) {
      if (c.value("metric", "") != name) continue;
      const std::string lk = c["level"].dump();
      if (lk != last_level) ++li, last_level = lk;
      const std::string b = c.value("baseline", "");
      if (!bi.count(b)) bi[b] = diff.size(), diff.push_back({b, {}, {}, {}, {}, {}, {}});
      auto& s = diff[bi[b]];
      const double x = level_x(c["level"], factors, li);
      s.x.push_back(x);
      s.mid.push_back(c["mean_difference"].is_number() ? c["mean_difference"].get<double>() : NAN);
      s.lo.push_back(c["ci"][0].is_number() ? c["ci"][0].get<double>() : NAN);
      s.hi.push_back(c["ci"][1].is_number() ? c["ci"][1].get<double>() : NAN);
    }
    // Each replicate's difference, from the runs.
    std::map<std::tuple<long, long, std::string>, double> val;
    for (const auto& r : runs) {
      const double v = r.contains("metrics") && r["metrics"].contains(name) && r["metrics"][name].is_number() && r.value("status", "") == "done"
                           ? r["metrics"][name].get<double>() : NAN;
      val[{r.value("level", 0L), r.value("replicate", 0L), r.value("controller", "")}] = v;
    }
    for (auto& s : diff)
      for (const auto& [k, v] : val) {
        if (std::get<2>(k) != s.label) continue;
        auto c = val.find({std::get<0>(k), std::get<1>(k), candidate});
        if (c == val.end()) continue;
        s.px.push_back(level_x(level_of.count(std::get<0>(k)) ? level_of[std::get<0>(k)] : json::object(), factors, std::get<0>(k)));
        s.py.push_back(c->second - v);
      }
    for (auto& s : diff) s.label = candidate + " - " + s.label;
    const fs::path d = plots / fmt::format("{:02d}_{}_difference.png", fig, name);
    plot_intervals(d.string(), "paired difference of " + name + fmt::format(" (mean, {:g} % CI; circles: replicates)", 100 * conf),
                   xlabel, "difference" + yu, diff, 760, 460);
    // (2) Each controller's values: mean and CI of the mean per level.
    std::vector<IntervalSeries> abs;
    std::map<std::string, size_t> ci;
    std::map<std::pair<std::string, long>, std::vector<double>> by;
    for (const auto& [k, v] : val) by[{std::get<2>(k), std::get<0>(k)}].push_back(v);
    for (const auto& c : ctls) {
      const std::string cn = c.value("name", "");
      IntervalSeries s{cn, {}, {}, {}, {}, {}, {}};
      for (const auto& [k, vs] : by) {
        if (k.first != cn) continue;
        const auto mc = mean_ci(vs, conf);
        const double x = level_x(level_of.count(k.second) ? level_of[k.second] : json::object(), factors, k.second);
        s.x.push_back(x), s.mid.push_back(mc[0]), s.lo.push_back(mc[0] - mc[1]), s.hi.push_back(mc[0] + mc[1]);
      }
      abs.push_back(std::move(s));
    }
    const fs::path a = plots / fmt::format("{:02d}_{}_values.png", fig++, name);
    plot_intervals(a.string(), name + fmt::format(" per controller (mean, {:g} % CI)", 100 * conf), xlabel, name + yu, abs, 760, 460);
    figs += "<h3>" + xml::escape(name) + xml::escape(yu) + "</h3><div class=\"plots grid\">" + img_tag(d, name) + img_tag(a, name) + "</div>";
  }

  std::string body = "<section><h2>Study</h2><table>";
  body += "<tr><th>study</th><td>" + xml::escape(st.value("study", "")) + "</td></tr>";
  body += "<tr><th>scene</th><td>" + xml::escape(st.value("scene", "")) + "</td></tr>";
  std::string cs;
  for (const auto& c : ctls)
    cs += (cs.empty() ? "" : ", ") + xml::escape(c.value("name", "")) + (c.value("candidate", false) ? " (candidate)" : "") +
          (c.value("matched", false) ? " (matched)" : "");
  body += "<tr><th>controllers</th><td>" + cs + "</td></tr>";
  std::string fs_;
  for (const auto& f : factors) {
    std::string lv;
    for (const auto& l : f["levels"]) lv += (lv.empty() ? "" : ", ") + l.get<std::string>();
    fs_ += xml::escape(f.value("name", "")) + ": " + xml::escape(lv) + "<br>";
  }
  body += "<tr><th>factors</th><td>" + (fs_.empty() ? std::string("-") : fs_) + "</td></tr>";
  body += "<tr><th>replicates</th><td>" + std::to_string(st.value("replicate_seeds", json::array()).size()) + "</td></tr>";
  body += "<tr><th>rounds</th><td>" + num(st.value("rounds", json())) + "</td></tr>";
  body += "<tr><th>statistics</th><td>" + xml::escape(st["statistics"].value("method", "t")) + fmt::format(", {:g} % intervals on the paired differences", 100 * conf) + "</td></tr></table></section>";

  std::string t = "<table><tr>";
  for (const auto& f : factors) t += "<th>" + xml::escape(f.value("name", "")) + "</th>";
  t += "<th>baseline</th><th>metric</th><th>n</th><th>" + xml::escape(candidate) + "</th><th>baseline</th><th>difference [CI]</th><th>relative</th><th>p</th><th>verdict</th></tr>";
  const auto g = [](const json& v) { return v.is_number() ? fmt::format("{:.4g}", v.get<double>()) : std::string("-"); };
  for (const auto& c : comps) {
    t += "<tr>";
    for (const auto& f : factors) t += "<td>" + xml::escape(c["level"].value(f.value("name", ""), "")) + "</td>";
    const std::string v = c.value("verdict", "");
    const std::string cls = v == "better" ? "done" : v == "worse" ? "failed" : "pending";
    t += "<td>" + xml::escape(c.value("baseline", "")) + "</td><td>" + xml::escape(c.value("metric", "")) + "</td><td class=\"num\">" + num(c["n"]) +
         "</td><td class=\"num\">" + g(c["mean_candidate"]) + "</td><td class=\"num\">" + g(c["mean_baseline"]) + "</td><td class=\"num\">" +
         g(c["mean_difference"]) + " [" + g(c["ci"][0]) + ", " + g(c["ci"][1]) + "]</td><td class=\"num\">" +
         (c["relative_difference"].is_number() ? fmt::format("{:+.1f} %", 100 * c["relative_difference"].get<double>()) : std::string("-")) +
         "</td><td class=\"num\">" + g(c["p_value"]) + "</td><td><span class=\"badge " + cls + "\">" + xml::escape(v) + "</span></td></tr>";
  }
  body += "<section><h2>Comparisons: " + xml::escape(candidate) + " against each baseline</h2><p class=\"muted\">Differences are " +
          xml::escape(candidate) + " - baseline on the same replicate; the verdict is for " + xml::escape(candidate) +
          " (better: the whole interval on the metric's good side of 0). Also in comparisons.csv and comparisons.md.</p>" + t + "</table></section>";
  body += "<section><h2>Figures</h2>" + figs + "</section>";

  // Matching summary per baseline and level.
  std::map<std::pair<std::string, long>, std::array<double, 4>> ms;  // matched, total, max |rel err|, iterations
  for (const auto& r : runs) {
    if (!r.contains("match")) continue;
    auto& a = ms[{r.value("controller", ""), r.value("level", 0L)}];
    a[1] += 1;
    const json& m = r["match"];
    if (m.value("status", "") == "matched") {
      a[0] += 1;
      if (m["target"].is_number() && m["achieved"].is_number() && m["target"].get<double>() != 0)
        a[2] = std::max(a[2], std::fabs(m["achieved"].get<double>() / m["target"].get<double>() - 1));
    }
    a[3] += m.value("iterations", 0);
  }
  if (!ms.empty()) {
    std::string mt = "<table><tr><th>baseline</th><th>level</th><th>matched</th><th>largest relative difference</th><th>runs per match (mean)</th></tr>";
    for (const auto& [k, a] : ms)
      mt += "<tr><td>" + xml::escape(k.first) + "</td><td>" + xml::escape(level_of.count(k.second) ? level_of[k.second].dump() : std::to_string(k.second)) +
            "</td><td class=\"num\">" + fmt::format("{:g} of {:g}", a[0], a[1]) + "</td><td class=\"num\">" + fmt::format("{:.3g} %", 100 * a[2]) +
            "</td><td class=\"num\">" + fmt::format("{:.1f}", a[3] / std::max(1.0, a[1])) + "</td></tr>";
    body += "<section><h2>Matching of the baselines' gains</h2>" + mt + "</table><p class=\"muted\">Per replicate in matching.csv.</p></section>";
  }
  write_text_file(out, page("Study " + st.value("study", ""), xml::escape(dir) + " &middot; " + xml::escape(generated_note()), body));
  return out;
}

}  // namespace tvsim
