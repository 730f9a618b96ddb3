#include "engine/io/run_files.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/io/io_error.h"
#include "engine/io/json_file.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace tvsim {

namespace {

constexpr const char* kLockName = ".tvsim.lock";
constexpr const char* kReserveName = ".tvsim.reserve";
constexpr const char* kLogReserveName = ".tvsim.log-reserve";

std::vector<std::string> split(const std::string& rel) {
  std::vector<std::string> parts;
  std::size_t b = 0;
  for (;;) {
    const std::size_t e = rel.find('/', b);
    parts.push_back(rel.substr(b, e == std::string::npos ? std::string::npos : e - b));
    if (e == std::string::npos) break;
    b = e + 1;
  }
  return parts;
}

std::string parent_of(const std::string& rel) {
  const auto s = rel.rfind('/');
  return s == std::string::npos ? "" : rel.substr(0, s);
}

std::string leaf_of(const std::string& rel) {
  const auto s = rel.rfind('/');
  return s == std::string::npos ? rel : rel.substr(s + 1);
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

// The names tvsim wrote before manifests listed their outputs.
bool legacy_owned(const std::string& rel) {
  static const std::set<std::string> fixed{"summary.json", "manifest.json", "log.csv", "log.h5", "log_columns.json",
                                           "report.html", "video.mp4"};
  if (fixed.count(rel)) return true;
  const std::vector<std::string> parts = split(rel);
  if (parts.size() == 1) return starts_with(rel, "video_") && ends_with(rel, ".mp4");
  if (parts.size() == 2 && parts[0] == "plots") return ends_with(parts[1], ".png");
  if (parts.size() == 3 && parts[0] == "frames") return frame_file_name(parts[2]);
  return false;
}

bool legacy_owned_dir(const std::string& rel) {
  const std::vector<std::string> parts = split(rel);
  if (parts.size() == 1) return parts[0] == "frames" || parts[0] == "plots";
  return parts.size() == 2 && parts[0] == "frames";
}

// The file a temporary name stands for: "summary.json.tmp" -> "summary.json".
std::string temporary_of(const std::string& rel) {
  for (const char* suffix : {".tmp.png", ".tmp", ".crash"})
    if (ends_with(rel, suffix)) return rel.substr(0, rel.size() - std::string(suffix).size());
  return "";
}

std::string stranger_in(const fs::path& dir, const std::string& prefix, const RunOutputs& out, int depth) {
  std::error_code ec;
  std::vector<std::pair<std::string, bool>> entries;  // name, is a real directory
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::error_code ec2;
    const bool link = e.is_symlink(ec2);
    entries.emplace_back(e.path().filename().string(), !link && e.is_directory(ec2));
  }
  if (ec) throw_io("read", dir.string(), ec.value());
  std::sort(entries.begin(), entries.end());
  for (const auto& [name, is_dir] : entries) {
    const std::string rel = prefix.empty() ? name : prefix + "/" + name;
    if (prefix.empty() && (name == kLockName || name == kReserveName || name == kLogReserveName) && !is_dir) continue;
    std::error_code ec2;
    if (fs::is_symlink(dir / name, ec2)) return rel;  // tvsim writes no links
    if (!owned_by_run(out, rel, is_dir)) return is_dir ? rel + "/" : rel;
    if (is_dir) {
      if (depth > 8) return rel + "/";
      std::string s = stranger_in(dir / name, rel, out, depth + 1);
      if (!s.empty()) return s;
    }
  }
  return "";
}

}  // namespace

bool plain_file_name(const std::string& name) {
  if (name.empty() || name == "." || name == ".." || name.size() > 255) return false;
  for (char c : name)
    if (c == '/' || c == '\\' || c == '\0') return false;
  return true;
}

bool plain_relative_path(const std::string& rel) {
  if (rel.empty() || rel.size() > 4096 || rel.front() == '/') return false;
  for (const auto& p : split(rel))
    if (!plain_file_name(p)) return false;
  return true;
}

bool frame_file_name(const std::string& name) {
  std::string n = name;
  for (const char* prefix : {"depth_", "seg_"})
    if (starts_with(n, prefix)) n = n.substr(std::string(prefix).size());
  if (!ends_with(n, ".png")) return false;
  n.resize(n.size() - 4);
  return n.size() >= 6 && n.size() <= 12 &&
         std::all_of(n.begin(), n.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

std::optional<json> read_run_json(const std::string& path, std::string* why) {
  const auto say = [&](const std::string& w) {
    if (why) *why = w;
    return std::nullopt;
  };
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return say("it does not exist");
  if (!S_ISREG(st.st_mode)) return say("it is not a regular file");
  if (std::size_t(st.st_size) > kMaxRunJsonBytes)
    return say("it is larger than " + std::to_string(kMaxRunJsonBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) return say("it cannot be read");
  std::string text(std::size_t(st.st_size), '\0');
  in.read(text.data(), std::streamsize(text.size()));
  text.resize(std::size_t(in.gcount()));
  try {
    return json::parse(text);
  } catch (const std::exception& e) {
    return say(std::string("it is not JSON: ") + e.what());
  }
}

std::optional<json> read_tvsim_manifest(const std::string& dir) {
  auto j = read_run_json((fs::path(dir) / kManifestFile).string());
  if (!j || !j->is_object()) return std::nullopt;
  const auto f = j->find("format");
  if (f != j->end() && f->is_string() && *f == kRunFormat) return j;
  const auto v = j->find("versions");
  if (v != j->end() && v->is_object() && v->contains("tvsim") && j->contains("scene")) return j;
  return std::nullopt;
}

bool holds_tvsim_summary(const std::string& dir) {
  auto j = read_run_json((fs::path(dir) / kSummaryFile).string());
  return j && j->is_object() && j->contains("status") && (*j)["status"].is_string() && j->contains("scene");
}

bool is_run_directory(const std::string& dir) { return read_tvsim_manifest(dir) || holds_tvsim_summary(dir); }

RunOutputs run_outputs(const json& manifest) {
  RunOutputs out;
  const auto o = manifest.is_object() ? manifest.find("outputs") : manifest.end();
  if (!manifest.is_object() || o == manifest.end() || !o->is_object()) {
    out.legacy = true;
    return out;
  }
  for (const char* key : {"files", "frame_dirs"}) {
    const auto list = o->find(key);
    if (list == o->end() || !list->is_array()) continue;
    auto& dst = std::string(key) == "files" ? out.files : out.frame_dirs;
    for (const auto& f : *list)
      if (f.is_string() && plain_relative_path(f.get<std::string>())) dst.push_back(f.get<std::string>());
  }
  return out;
}

bool owned_by_run(const RunOutputs& out, const std::string& rel, bool is_dir) {
  if (!plain_relative_path(rel)) return false;
  if (out.legacy) {
    if (is_dir) return legacy_owned_dir(rel);
    if (legacy_owned(rel)) return true;
    const std::string t = temporary_of(rel);
    return !t.empty() && legacy_owned(t);
  }
  const auto listed = [&](const std::string& r) {
    if (std::find(out.files.begin(), out.files.end(), r) != out.files.end()) return true;
    const std::string parent = parent_of(r);
    return !parent.empty() && std::find(out.frame_dirs.begin(), out.frame_dirs.end(), parent) != out.frame_dirs.end() &&
           frame_file_name(leaf_of(r));
  };
  if (is_dir) {
    // A directory of the run: a frame directory, or one that leads to a listed file.
    for (const auto& d : out.frame_dirs)
      if (d == rel || starts_with(d, rel + "/")) return true;
    for (const auto& f : out.files)
      if (starts_with(f, rel + "/")) return true;
    return false;
  }
  if (listed(rel)) return true;
  const std::string t = temporary_of(rel);
  if (t.empty()) return false;
  if (listed(t)) return true;
  // A plot or frame written through a temporary name before the manifest listed it.
  const std::string parent = parent_of(t);
  return std::find(out.frame_dirs.begin(), out.frame_dirs.end(), parent) != out.frame_dirs.end();
}

std::string first_stranger(const std::string& dir, const RunOutputs& out) { return stranger_in(dir, "", out, 0); }

std::string run_file(const std::string& dir, const RunOutputs& out, const std::string& rel) {
  if (!plain_relative_path(rel) || !owned_by_run(out, rel, false) || !temporary_of(rel).empty()) return "";
  std::error_code ec;
  const fs::path root = fs::canonical(dir, ec);
  if (ec) return "";
  const fs::path real = fs::canonical(root / rel, ec);
  if (ec || !fs::is_regular_file(real, ec)) return "";
  const std::string r = real.string(), base = root.string();
  if (r.size() <= base.size() + 1 || r.compare(0, base.size(), base) != 0 || (base != "/" && r[base.size()] != '/'))
    return "";
  return r;
}

void add_run_outputs(const std::string& dir, const std::vector<std::string>& rel) {
  auto m = read_tvsim_manifest(dir);
  if (!m || !m->contains("outputs") || !(*m)["outputs"].is_object()) return;  // legacy: fixed names
  json& o = (*m)["outputs"];
  if (!o.contains("files") || !o["files"].is_array()) o["files"] = json::array();
  bool changed = false;
  for (const auto& r : rel) {
    if (!plain_relative_path(r)) continue;
    if (std::find(o["files"].begin(), o["files"].end(), json(r)) != o["files"].end()) continue;
    o["files"].push_back(r);
    changed = true;
  }
  if (changed) write_json_file((fs::path(dir) / kManifestFile).string(), *m);
}

bool note_written_into_run(const std::string& file) {
  std::error_code ec;
  const fs::path real = fs::weakly_canonical(fs::absolute(file, ec), ec);
  if (ec) return false;
  fs::path dir = real.parent_path();
  for (int up = 0; up < 2 && !dir.empty(); ++up, dir = dir.parent_path()) {
    if (!read_tvsim_manifest(dir.string())) continue;
    try {
      add_run_outputs(dir.string(), {real.lexically_relative(dir).string()});
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }
  return false;
}

}  // namespace tvsim
