// Every file of an MJCF model, read and checked by tvsim and handed to MuJoCo through its
// virtual file system (mjVFS), so that MuJoCo opens no file itself.
//
// tvsim finds every path MuJoCo 2.2.2 would open, by MuJoCo's own rules:
//   <include file>                      model directory + file (also inside included files)
//   <mesh|skin|hfield file>             model directory + meshdir + file
//   <texture file|fileright|...>        model directory + texturedir + file
// (an absolute file, or an absolute meshdir / texturedir, replaces what is before it;
// compiler strippath="true" keeps only the file's name). Each path must exist, be a
// regular file once symbolic links are resolved, lie under the allowed roots (those of
// URDF import: the request's roots and the model file's directory), and be at most
// kMaxModelFileBytes. Includes are bounded: no file included twice (MuJoCo's rule), no
// cycle, at most kMaxIncludeDepth nested, at most kMaxModelFiles files in all, elements at
// most xml::kMaxDepth deep once includes are spliced in. Every numeric attribute follows
// the one number rule of scenes and URDF: NaN, infinities and overflowing numbers
// (1e999) are refused at their line.
//
// MuJoCo 2.2.2's virtual file system looks files up by their base name, lower-cased, so
// two files called `foot.stl` in two directories would be confused. Each file therefore
// gets a name of its own in the file system (tvsim<k>_<name>); what MuJoCo is given of the
// XML files has its file attributes renamed to match, in place (line numbers stay), and a
// mesh, skin, height field or texture without a name gets the one MuJoCo would have
// derived from its file. The model is handed over as /nonexistent-tvsim-vfs/<name>: were a
// file missing from the file system, MuJoCo would look for it there and fail.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/spec/model_import.h"
#include "engine/xml/document.h"

namespace tvsim::mjcf {

inline constexpr int kMaxIncludeDepth = 32;  // includes nested in includes
inline constexpr int kMaxModelFiles = 1000;  // XML files and assets of one model (mjVFS holds 1999)

struct SourceFile {
  std::string path;        // the canonical path (messages, the manifest)
  std::string written;     // the path as the model file writes it ("" for the model itself)
  std::string vfs_name;    // its name in MuJoCo's virtual file system
  std::string bytes;       // what was read
  std::string sha256;      // hex SHA-256 of bytes
  std::string vfs_bytes;   // what MuJoCo gets (XML files: file attributes renamed)
  std::unique_ptr<xml::Document> doc;  // XML files (the model and its includes)
};

class ModelFiles {
 public:
  // Reads and checks the model file rq.file and every file it names; throws InputError
  // at the element (and line) at fault.
  explicit ModelFiles(const ModelImportRequest& rq);

  const xml::Element& root() const { return files_.front().doc->root(); }
  // The file an <include> element of one of the documents brings in.
  const SourceFile& included(const xml::Element* include) const;
  // The model first, then every other file in the order they were read.
  const std::vector<SourceFile>& files() const { return files_; }
  // The path mj_loadXML is given (in the virtual file system only).
  std::string vfs_model_path() const;
  // A MuJoCo message with every virtual file name replaced by the file's path.
  std::string translate(std::string message) const;

 private:
  std::vector<SourceFile> files_;
  std::map<const xml::Element*, size_t> includes_;  // <include> element -> index in files_
};

}  // namespace tvsim::mjcf
