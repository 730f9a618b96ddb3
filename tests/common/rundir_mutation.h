// Hostile run directories for the readers' property test (tests/unit/rundir_property_test.cc)
// and fuzzer (tests/fuzz/fuzz_rundir.cc): a small but complete run directory, mutations of
// its JSON files and log, and the checks every page the report writes must pass.
#pragma once

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tvsim::testing {

// A marker no run directory holds: a file beside the run holds it, and no page may.
inline const std::string kSecretMarker = "SECRET-7f3a9c-NOT-FOR-THE-PAGE";

// The smallest PNG (1x1, grey), enough for the report to embed.
inline std::string tiny_png() {
  static const unsigned char png[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
      0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 0x3a, 0x7e, 0x9b, 0x55, 0x00, 0x00, 0x00,
      0x0a, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x60, 0x00, 0x00, 0x00, 0x02, 0x00, 0x01, 0x48, 0xaf, 0xa4,
      0x71, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  return std::string(reinterpret_cast<const char*>(png), sizeof png);
}

inline nlohmann::json base_summary() {
  return nlohmann::json::parse(R"({
    "status": "done", "reason": "", "scene": "/s/pendulum.xml", "steps": 100, "simulated_time": 0.1,
    "duration": 0.1, "wall_time": 0.01, "steps_per_second": 10000, "realtime_factor": 10,
    "metrics": {"ctl.e1_rms": {"value": 0.01, "unit": "rad"}, "ctl.tau1_peak": {"value": null, "unit": "N m",
                "reason": "no samples"}},
    "events": ["t = 0.05 s: something"],
    "log": {"files": ["log.csv"], "file": "log.csv", "rows": 3, "rate": 1000, "columns": "log_columns.json"},
    "frames": {"cameras": {"side": {"frames": 2, "fps": 10, "dir": "frames/side", "video": null}}, "warnings": []}
  })");
}

inline nlohmann::json base_manifest() {
  return nlohmann::json::parse(R"({
    "format": "tvsim-run/1", "scene": "/s/pendulum.xml", "title": "Pendulum", "scene_hash": "abc",
    "parameters": {"kp": {"value": "40", "overridden": false}}, "seed": 1, "dt": 0.001,
    "stepper": "rk4", "command_line": ["tvsim", "run", "pendulum.xml"],
    "versions": {"tvsim": "0.1.0"},
    "plots": [{"name": "tracking", "title": "Tracking", "channels": ["ctl.*"], "x": "time", "ylabel": "",
               "width": 64, "height": 48, "yscale": "linear", "labels": [], "xlim": null, "ylim": null, "window": null}],
    "scene_copy": [{"file": "/s/pendulum.xml", "copy": "scene/pendulum.xml", "sha256": "x"}],
    "outputs": {"files": ["summary.json", "manifest.json", "log.csv", "log_columns.json", "plots/tracking.png",
                          "scene/pendulum.xml"], "frame_dirs": ["frames/side"]}
  })");
}

inline const char* kLog = "time,ctl.e1,ctl.tau1\n0,0.1,1\n0.001,0.09,0.9\n0.002,0.08,0.8\n";
inline const char* kColumns =
    R"({"format": "tvsim-log-columns/1", "files": ["log.csv"], "rate": 1000, "columns": [
        {"name": "time", "unit": "s", "description": ""}, {"name": "ctl.e1", "unit": "rad", "description": ""},
        {"name": "ctl.tau1", "unit": "N m", "description": ""}]})";

// Writes a run directory `dir` (and a secret file beside it) with the given JSON.
inline void write_run(const std::filesystem::path& dir, const nlohmann::json& summary, const nlohmann::json& manifest,
                      const std::string& log = kLog, const std::string& columns = kColumns) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir / "plots");
  fs::create_directories(dir / "frames" / "side");
  fs::create_directories(dir / "scene");
  std::ofstream(dir.parent_path() / "secret.txt") << kSecretMarker << "\n";
  std::ofstream(dir / "summary.json") << summary.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::ofstream(dir / "manifest.json") << manifest.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::ofstream(dir / "log.csv") << log;
  std::ofstream(dir / "log_columns.json") << columns;
  std::ofstream(dir / "plots" / "tracking.png", std::ios::binary) << tiny_png();
  std::ofstream(dir / "frames" / "side" / "000000.png", std::ios::binary) << tiny_png();
  std::ofstream(dir / "frames" / "side" / "000001.png", std::ios::binary) << tiny_png();
  std::ofstream(dir / "scene" / "pendulum.xml") << "<tvsim title=\"Pendulum\"/>\n";
  std::error_code ec;
  fs::create_symlink(dir.parent_path() / "secret.txt", dir / "plots" / "evil.png", ec);
}

// Values an attacker puts anywhere in a JSON file.
inline std::vector<nlohmann::json> hostile_values(const std::filesystem::path& run) {
  using nlohmann::json;
  const std::string secret = (run.parent_path() / "secret.txt").string();
  return {json("<script>alert(1)</script>"), json("\"><img src=x onerror=alert(1)>"), json("' onmouseover='x"),
          json("</td></tr></table><b id=pwn>"), json("javascript:alert(1)"), json(secret), json("../secret.txt"),
          json("../../../../../../etc/passwd"), json("/etc/passwd"), json("plots/evil.png"), json("frames/../../"),
          json(""), json("\xff\xfe invalid utf-8"), json(nullptr), json(true), json(-1), json(0), json(17),
          json(1e308), json(-1e308), json(1e9), json(3.5), json(std::uint64_t(18446744073709551615ull)),
          json::array(), json::array({"<script>", 1, nullptr}), json::object(),
          json::object({{"<b>", "<i>"}, {"value", "<script>"}, {"unit", "\"'><"}})};
}

// One random change of j: a value replaced by a hostile one, a key dropped or added (with a
// hostile name), or an array entry added.
inline void mutate(nlohmann::json& j, std::mt19937& rng, const std::vector<nlohmann::json>& palette, int depth = 0) {
  using nlohmann::json;
  std::uniform_int_distribution<int> pick(0, 99);
  const auto any = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const json& value = palette[any(palette.size())];
  if (j.is_object() && !j.empty() && depth < 6) {
    auto it = j.begin();
    std::advance(it, long(any(j.size())));
    const int p = pick(rng);
    if (p < 10) {
      j.erase(it);
    } else if (p < 20) {
      const json& key = palette[any(palette.size())];  // a hostile key (one draw: it must be a string)
      j[key.is_string() ? key.get<std::string>() : "k"] = value;
    } else if (p < 45) {
      *it = value;
    } else {
      mutate(*it, rng, palette, depth + 1);
    }
  } else if (j.is_array() && !j.empty() && depth < 6) {
    const int p = pick(rng);
    if (p < 20) j.push_back(value);
    else if (p < 50) j[any(j.size())] = value;
    else mutate(j[any(j.size())], rng, palette, depth + 1);
  } else {
    j = value;
  }
}

// What a page may hold: the elements and attributes the report writes, nothing else; no
// text of the secret file; no javascript: URL.
inline std::string page_problem(const std::string& html) {
  static const std::set<std::string> tags{"!doctype", "html", "head", "meta", "title", "link", "style", "body",
                                          "header", "h1", "h2", "h3", "p", "main", "section", "table", "tr", "th",
                                          "td", "span", "code", "ul", "li", "div", "img", "figure", "figcaption",
                                          "details", "summary", "pre", "video", "a", "br"};
  static const std::set<std::string> attributes{"lang", "charset", "http-equiv", "content", "name", "rel", "href",
                                                "class", "style", "alt", "title", "src", "controls", "muted",
                                                "preload"};
  if (html.find(kSecretMarker) != std::string::npos) return "the page holds the secret file's text";
  // A javascript: URL is one in an attribute (href, src); as escaped text in a cell it is text.
  for (const char* a : {"=\"javascript:", "='javascript:", "=javascript:"})
    if (html.find(a) != std::string::npos) return "the page holds a javascript: URL";
  // Tags: everything between '<' and '>' outside <style>.
  std::size_t i = 0;
  while ((i = html.find('<', i)) != std::string::npos) {
    const std::size_t end = html.find('>', i);
    if (end == std::string::npos) return "a '<' without its '>'";
    std::string tag = html.substr(i + 1, end - i - 1);
    i = end + 1;
    if (!tag.empty() && tag[0] == '/') {
      if (!tags.count(tag.substr(1))) return "a closing tag of an unknown element: <" + tag + ">";
      continue;
    }
    std::string name = tag.substr(0, tag.find_first_of(" \t\n"));
    for (auto& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (!tags.count(name)) return "an unknown element: <" + tag.substr(0, 80) + ">";
    if (name == "!doctype") continue;
    if (name == "style") {  // the style sheet is the report's own: skip to its end
      i = html.find("</style>", i);
      if (i == std::string::npos) return "an unclosed <style>";
      continue;
    }
    // Attributes: name="value" with no '"' inside the value (escaped as &quot;), scanned by
    // hand (std::regex recurses per character and overflows the stack on a long value).
    const std::string rest = tag.substr(name.size());
    std::size_t k = 0;
    const auto is_name = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '-'; };
    while (k < rest.size()) {
      const std::size_t ws = k;
      while (k < rest.size() && std::isspace(static_cast<unsigned char>(rest[k]))) ++k;
      if (k == rest.size()) break;
      if (rest[k] == '/' && k + 1 == rest.size()) break;  // <br/>
      if (k == ws) return "text between the attributes of <" + tag.substr(0, 80) + ">";
      const std::size_t n0 = k;
      while (k < rest.size() && is_name(rest[k])) ++k;
      if (k == n0) return "an attribute that is not name=\"value\" in <" + tag.substr(0, 80) + ">";
      if (!attributes.count(rest.substr(n0, k - n0))) return "an unknown attribute in <" + tag.substr(0, 80) + ">";
      if (k < rest.size() && rest[k] == '=') {
        if (k + 1 >= rest.size() || rest[k + 1] != '"')
          return "an attribute that is not name=\"value\" in <" + tag.substr(0, 80) + ">";
        const std::size_t close = rest.find('"', k + 2);
        if (close == std::string::npos) return "an attribute that is not name=\"value\" in <" + tag.substr(0, 80) + ">";
        k = close + 1;
      }
    }
  }
  return "";
}

}  // namespace tvsim::testing
