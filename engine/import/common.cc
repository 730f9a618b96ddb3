#include "engine/import/common.h"

#include "engine/core/inertia.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string_view>

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include "tvsim/error.h"

namespace tvsim::import_detail {

namespace fs = std::filesystem;

void Diagnostics::warn(const std::string& code, const std::string& element, const SourceLoc& loc,
                       const std::string& message) {
  record_.warnings.push_back({code, element, message, loc});
}

std::string clean_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool bad = std::isspace(static_cast<unsigned char>(c)) ||
                     std::string_view(".*?,${}[]/\\").find(c) != std::string_view::npos;
    if (bad && out.empty()) continue;
    out += bad ? '_' : c;
  }
  return out;
}

std::string NameTable::make(std::vector<std::string>& used, const std::string& name, const std::string& element,
                            const SourceLoc& loc, const char* what) {
  std::string n = clean_name(name);
  if (n.empty()) n = what;
  std::string base = n;
  for (int k = 2; std::find(used.begin(), used.end(), n) != used.end(); ++k) n = fmt::format("{}_{}", base, k);
  if (n != name)
    d_.warn("name", element, loc,
            fmt::format("{} '{}' is called '{}' in tvsim (names take no spaces or . * ? , $ {{ }} [ ] / \\, "
                        "are unique, and 'base' is the base)", what, name, n));
  used.push_back(n);
  return n;
}

std::string NameTable::link(const std::string& name, const std::string& element, const SourceLoc& loc) {
  return make(links_, name, element, loc, "link");
}

std::string NameTable::joint(const std::string& name, const std::string& element, const SourceLoc& loc) {
  return make(joints_, name, element, loc, "joint");
}

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError({}, "import", fmt::format("cannot read model file '{}'", path));
  return read_model_file(path, {path, 1}, "import");
}

std::string read_model_file_head(const std::string& path, size_t n) {
  std::error_code ec;
  const std::string real = fs::canonical(path, ec).string();
  if (ec) return {};
  const int fd = ::open(real.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return {};
  struct stat st {};
  std::string out;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    out.resize(n);
    size_t got = 0;
    while (got < n) {
      const ssize_t r = ::read(fd, out.data() + got, n - got);
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      got += size_t(r);
    }
    out.resize(got);
  }
  ::close(fd);
  return out;
}

std::string read_model_file(const std::string& path, const SourceLoc& loc, const std::string& element) {
  std::error_code ec;
  const std::string real = fs::canonical(path, ec).string();
  if (ec) throw InputError(loc, element, fmt::format("cannot open '{}': {}", path, ec.message()));
  const int fd = ::open(real.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) throw InputError(loc, element, fmt::format("cannot open '{}': {}", path, std::strerror(errno)));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw InputError(loc, element, fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) throw InputError(loc, element, fmt::format("'{}' is not a regular file", path));
  if (st.st_size > kMaxModelFileBytes)
    throw InputError(loc, element,
                     fmt::format("'{}' is {} bytes; a model's files may be at most {} bytes ({} MiB) each", path,
                                 (long long)st.st_size, kMaxModelFileBytes, kMaxModelFileBytes >> 20));
  std::string out;
  out.resize(size_t(st.st_size));
  size_t got = 0;
  while (got < out.size()) {
    const ssize_t r = ::read(fd, out.data() + got, out.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw InputError(loc, element, fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
    if (r == 0) break;  // the file shrank while it was read
    got += size_t(r);
  }
  out.resize(got);
  return out;
}

xml::Document parse_xml(const std::string& text, const std::string& file) { return xml::Document::parse(text, file); }

namespace {

bool under(const std::string& path, const std::string& root) {
  return root == "/" || path == root || path.rfind(root + "/", 0) == 0;
}

std::string canonical_or_empty(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::canonical(p, ec);
  return ec ? std::string() : c.string();
}

std::string checked_path(const std::string& path, const std::string& written, const ModelImportRequest& rq,
                         const SourceLoc& loc, const std::string& element, const std::vector<std::string>& extra);

// A ROS package directory NAME under root: root/NAME, root itself when named NAME, or a
// directory NAME holding package.xml up to three levels down (a workspace's src/...).
std::string find_package(const std::string& root, const std::string& name) {
  std::error_code ec;
  fs::path r(root);
  if (fs::is_directory(r / name, ec)) return (r / name).string();
  if (r.filename() == name && fs::is_directory(r, ec)) return r.string();
  std::function<std::string(const fs::path&, int)> walk = [&](const fs::path& d, int depth) -> std::string {
    if (depth > 3) return {};
    std::error_code e;
    for (fs::directory_iterator it(d, fs::directory_options::skip_permission_denied, e), end; !e && it != end;
         it.increment(e)) {
      if (!it->is_directory(e)) continue;
      if (it->path().filename() == name && fs::exists(it->path() / "package.xml", e)) return it->path().string();
      std::string s = walk(it->path(), depth + 1);
      if (!s.empty()) return s;
    }
    return {};
  };
  return walk(r, 0);
}

}  // namespace

std::string resolve_asset(const std::string& uri, const std::string& model_file, const ModelImportRequest& rq,
                          const SourceLoc& loc, const std::string& element) {
  if (uri.empty()) throw InputError(loc, element, "empty file name");
  fs::path p;
  const std::string model_dir = fs::absolute(fs::path(model_file)).parent_path().string();
  if (uri.rfind("package://", 0) == 0) {
    const std::string rest = uri.substr(10);
    const size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0)
      throw InputError(loc, element, fmt::format("'{}': expected package://NAME/path", uri));
    const std::string pkg = rest.substr(0, slash), inner = rest.substr(slash + 1);
    if (rq.package_path.empty())
      throw InputError(loc, element,
                       fmt::format("'{}': no package path to find package '{}' in (give --package-path DIR or "
                                   "set ROS_PACKAGE_PATH)", uri, pkg));
    std::string dir;
    for (const auto& root : rq.package_path) {
      dir = find_package(root, pkg);
      if (!dir.empty()) break;
    }
    if (dir.empty())
      throw InputError(loc, element,
                       fmt::format("'{}': package '{}' is not found under the package path ({})", uri, pkg,
                                   fmt::join(rq.package_path, ":")));
    p = fs::path(dir) / inner;
  } else if (uri.rfind("file://", 0) == 0) {
    p = uri.substr(7);
  } else if (uri.find("://") != std::string::npos) {
    throw InputError(loc, element, fmt::format("'{}': only package://, file:// and plain paths are supported", uri));
  } else {
    p = uri;
    if (p.is_relative()) p = fs::path(model_dir) / p;
  }
  std::vector<std::string> extra;
  if (uri.rfind("package://", 0) == 0) extra = rq.package_path;
  return checked_path(p.string(), uri, rq, loc, element, extra);
}

std::string check_model_path(const std::string& path, const std::string& written, const ModelImportRequest& rq,
                             const SourceLoc& loc, const std::string& element) {
  return checked_path(path, written, rq, loc, element, {});
}

namespace {

std::string checked_path(const std::string& path, const std::string& written, const ModelImportRequest& rq,
                         const SourceLoc& loc, const std::string& element, const std::vector<std::string>& extra) {
  std::vector<std::string> roots = rq.allowed_roots;
  for (const auto& r : extra) roots.push_back(r);
  const fs::path p(path);
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);  // follows symbolic links
  if (ec || !fs::exists(st)) throw InputError(loc, element, fmt::format("'{}': file '{}' does not exist", written, path));
  const std::string real = canonical_or_empty(p);
  if (real.empty()) throw InputError(loc, element, fmt::format("'{}': cannot resolve '{}'", written, path));
  if (!rq.allowed_roots.empty()) {
    roots.push_back(fs::absolute(fs::path(rq.file)).parent_path().string());
    bool ok = false;
    for (const auto& r : roots) {
      const std::string c = canonical_or_empty(r);
      if (!c.empty() && under(real, c)) { ok = true; break; }
    }
    if (!ok)
      throw InputError(loc, element,
                       fmt::format("'{}' resolves to '{}', outside the allowed roots; pass --allow-root to allow it",
                                   written, real));
  }
  if (!fs::is_regular_file(st))
    throw InputError(loc, element,
                     fmt::format("'{}': '{}' is not a regular file (a {}); model files must be regular files", written,
                                 path, fs::is_directory(st) ? "directory" : fs::is_fifo(st) ? "FIFO" : "special file"));
  return real;
}

}  // namespace

void check_inertial(const InertialSpec& in, const std::string& what, const std::string& element) {
  if (!std::isfinite(in.mass) || in.mass < 0.0)
    throw InputError(in.loc, element, fmt::format("{}: mass must be >= 0 kg, got {}", what, in.mass));
  if (in.mass == 0.0) return;
  const Mat3& I = in.inertia;
  if (const InertiaCheck c = check_inertia(I); !c.ok) throw InputError(in.loc, element, what + ": " + c.why);
}

void check_masses(const MultibodySpec& mb) {
  const size_t n = mb.links.size();
  std::vector<double> subtree(n, 0.0);
  for (size_t k = n; k-- > 0;) {
    subtree[k] += mb.links[k].inertial.mass;
    if (mb.links[k].parent >= 0) subtree[size_t(mb.links[k].parent)] += subtree[k];
  }
  for (size_t k = 0; k < n; ++k) {
    const JointSpec& j = mb.links[k].joint;
    if (j.type != JointType::Fixed && !(subtree[k] > 0.0))
      throw InputError(j.loc, "joint",
                       fmt::format("joint '{}' moves link '{}', but neither it nor the links beyond it have mass "
                                   "(its motion would be undefined); give the link an <inertial>",
                                   j.name, mb.links[k].name));
  }
  if (!mb.fixed_base && !(mb.base_inertial.mass > 0.0)) {
    throw InputError(mb.base_inertial.loc.known() ? mb.base_inertial.loc : mb.loc, "link",
                     fmt::format("the floating base of '{}' has no mass; give its root link an <inertial>", mb.name));
  }
}

Quat rpy_to_quat(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
          Eigen::AngleAxisd(roll, Vec3::UnitX())).normalized();
}

}  // namespace tvsim::import_detail
