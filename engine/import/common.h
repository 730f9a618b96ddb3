// What the URDF and MJCF importers share: warnings, names, mesh paths, mass checks.
#pragma once

#include <string>
#include <vector>

#include "engine/spec/model_import.h"
#include "engine/spec/spec.h"

#include "engine/xml/document.h"

namespace tvsim::import_detail {

// Collects the warnings of one import.
class Diagnostics {
 public:
  explicit Diagnostics(ImportSpec& record) : record_(record) {}
  void warn(const std::string& code, const std::string& element, const SourceLoc& loc, const std::string& message);
  ImportSpec& record() { return record_; }

 private:
  ImportSpec& record_;
};

// A name tvsim accepts (no spaces, none of . * ? , $ { } [ ] / \): others become '_', a
// leading run of them is dropped. "" stays "".
std::string clean_name(const std::string& name);

// Names of links and joints, made valid and unique in one multibody; a changed name is
// reported (code "name").
class NameTable {
 public:
  explicit NameTable(Diagnostics& d) : d_(d) {}
  std::string link(const std::string& name, const std::string& element, const SourceLoc& loc);
  std::string joint(const std::string& name, const std::string& element, const SourceLoc& loc);

 private:
  std::string make(std::vector<std::string>& used, const std::string& name, const std::string& element,
                   const SourceLoc& loc, const char* what);
  Diagnostics& d_;
  std::vector<std::string> links_{"base"}, joints_;
};

// A mesh (or other asset) reference of a model file: package://NAME/path through the
// package path, file:///abs, absolute, or relative to the model file's directory. Returns
// the canonical path; throws InputError at loc (naming element) when it does not resolve,
// or resolves outside the allowed roots (the request's roots, its package path and the
// model's directory count as allowed).
std::string resolve_asset(const std::string& uri, const std::string& model_file, const ModelImportRequest& rq,
                          const SourceLoc& loc, const std::string& element);

// The largest file a model may consist of (the model file, an included file, a mesh, a
// texture, a height field) [bytes]: 256 MiB.
inline constexpr long long kMaxModelFileBytes = 256LL << 20;

// Reads a whole file; throws InputError naming the file when it cannot.
std::string read_text(const std::string& path);

// A path a model file names (after the importer has made it whole: relative paths joined
// to the directory the format says), checked as URDF meshes are: it must exist, be a
// regular file once symbolic links are resolved (a FIFO, a device or a directory is
// refused, never opened), and lie under the allowed roots (the request's roots, its
// package path and the model file's directory count, when the request has roots).
// Returns the canonical path; throws InputError at loc naming element, quoting `written`
// (the path as the model file writes it).
std::string check_model_path(const std::string& path, const std::string& written, const ModelImportRequest& rq,
                             const SourceLoc& loc, const std::string& element);

// The bytes of a regular file of at most kMaxModelFileBytes: opened without following a
// final symbolic link and without blocking, checked with fstat on the open descriptor (so
// a file swapped for a FIFO after check_model_path is refused too), then read. Throws
// InputError at loc naming element.
std::string read_model_file(const std::string& path, const SourceLoc& loc, const std::string& element);

// The first n bytes of a regular file, opened as read_model_file opens it; "" when it is
// not one or cannot be read (never blocks on a FIFO).
std::string read_model_file_head(const std::string& path, size_t n);

// Parses XML text with line numbers (engine/xml); throws "file:line: error: <xml>: ...".
xml::Document parse_xml(const std::string& text, const std::string& file);

// Checks a link's or base's inertia (positive definite, triangle inequality) when the mass
// is > 0; throws InputError at in.loc naming element.
void check_inertial(const InertialSpec& in, const std::string& what, const std::string& element);

// Every moving joint must carry mass beyond it (else its dynamics are singular): throws at
// the joint's line. A massless floating base without massive links is refused too.
void check_masses(const MultibodySpec& mb);

// Rotation from URDF's roll, pitch, yaw (fixed axes x, then y, then z).
Quat rpy_to_quat(double roll, double pitch, double yaw);

}  // namespace tvsim::import_detail
