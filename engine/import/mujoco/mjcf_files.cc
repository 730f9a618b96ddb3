#include "engine/import/mujoco/mjcf_files.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/core/sha256.h"
#include "engine/import/common.h"
#include "engine/xml/escape.h"

namespace tvsim::mjcf {
namespace {

namespace fs = std::filesystem;
using xml::Element;
using import_detail::check_model_path;
using import_detail::read_model_file;

const char* kVfsDir = "/nonexistent-tvsim-vfs/";

// ------------------------------------------------------------------ the number rule
// Attributes that hold names, references, paths or free text: never numbers.
bool text_attribute(const std::string& tag, const std::string& name) {
  static const std::set<std::string> names{
      "name", "class", "childclass", "model", "prefix", "file", "fileright", "fileleft", "fileup", "filedown",
      "filefront", "fileback", "meshdir", "texturedir", "body", "body1", "body2", "joint", "joint1", "joint2", "geom",
      "geom1", "geom2", "site", "tendon", "tendon1", "tendon2", "mesh", "material", "texture", "hfield", "target",
      "objname", "objtype", "refname", "reftype", "cranksite", "slidersite", "jointinparent", "refsite", "sidesite",
      "actuator", "skin"};
  return names.count(name) > 0 || (tag == "text" && name == "data");
}

// NaN, infinities and numbers that overflow (1e999) are refused wherever MuJoCo reads a
// number, at the attribute's line, as in scenes and URDF files.
void check_numbers(const Element& e, const std::string& file) {
  for (const xml::Attribute& a : e.attributes()) {
    if (text_attribute(e.name(), a.name)) continue;
    const std::string& v = a.value;
    for (size_t i = 0; i < v.size();) {
      while (i < v.size() && std::isspace(static_cast<unsigned char>(v[i]))) ++i;
      size_t j = i;
      while (j < v.size() && !std::isspace(static_cast<unsigned char>(v[j]))) ++j;
      if (j > i) {
        const std::string tok = v.substr(i, j - i);
        char* end = nullptr;
        errno = 0;
        const double x = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() + tok.size() && !std::isfinite(x))
          throw InputError({file, a.line}, e.name(),
                           fmt::format("attribute '{}': '{}' is not a finite number (NaN, infinities and numbers "
                                       "beyond 1.8e308 are refused)", a.name, tok));
      }
      i = j;
    }
  }
}

// ------------------------------------------------------------------ MuJoCo's paths
bool abs_path(const std::string& p) {  // mjuu_isabspath
  return !p.empty() && (p[0] == '/' || p[0] == '\\' || p.find(":/") != std::string::npos ||
                        p.find(":\\") != std::string::npos);
}

std::string file_dir(const std::string& f) {  // mjuu_getfiledir: up to the last separator
  const size_t s = f.find_last_of("/\\");
  return s == std::string::npos ? std::string() : f.substr(0, s + 1);
}

std::string strip_path(const std::string& f) {  // mjuu_strippath
  const size_t s = f.find_last_of("/\\");
  return s == std::string::npos ? f : f.substr(s + 1);
}

std::string strip_ext(const std::string& f) {  // mjuu_stripext
  const size_t d = f.find_last_of('.');
  return d == std::string::npos ? f : f.substr(0, d);
}

// A name of its own for file k in the virtual file system: letters, digits, '.', '-'
// and '_' of the file's name kept (its extension tells MuJoCo the format).
std::string vfs_name(size_t k, const std::string& path) {
  std::string base = strip_path(path);
  for (char& c : base)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) c = '_';
  if (base.size() > 200) base = base.substr(base.size() - 200);
  return fmt::format("tvsim{}_{}", k, base);
}

// ------------------------------------------------------------------ renaming in place
struct Edit {
  std::string attribute;   // whose value becomes `value`
  std::string value;
  std::string add_name;    // when not empty: name="add_name" is added after it
};

// The start tags of a well-formed document (the XML reader has accepted it), in document
// order, each with its attributes' value ranges (between the quotes) in the text.
struct RawAttr {
  std::string name;
  size_t begin = 0, end = 0;  // the value: text[begin, end)
};
struct RawTag {
  std::string name;
  std::vector<RawAttr> attrs;
};

std::vector<RawTag> start_tags(const std::string& t) {
  std::vector<RawTag> tags;
  auto skip_to = [&](size_t from, const char* what) {
    const size_t e = t.find(what, from);
    return e == std::string::npos ? t.size() : e + std::char_traits<char>::length(what);
  };
  auto space = [&](size_t i) { return i < t.size() && std::isspace(static_cast<unsigned char>(t[i])); };
  size_t i = 0;
  while ((i = t.find('<', i)) != std::string::npos) {
    if (t.compare(i, 4, "<!--") == 0) { i = skip_to(i + 4, "-->"); continue; }
    if (t.compare(i, 9, "<![CDATA[") == 0) { i = skip_to(i + 9, "]]>"); continue; }
    if (t.compare(i, 2, "<?") == 0) { i = skip_to(i + 2, "?>"); continue; }
    if (t.compare(i, 2, "<!") == 0 || t.compare(i, 2, "</") == 0) { i = skip_to(i + 2, ">"); continue; }
    RawTag tag;
    size_t j = i + 1;
    while (j < t.size() && !space(j) && t[j] != '/' && t[j] != '>') tag.name += t[j++];
    while (j < t.size()) {
      while (space(j)) ++j;
      if (j >= t.size() || t[j] == '/' || t[j] == '>') break;
      RawAttr a;
      while (j < t.size() && !space(j) && t[j] != '=') a.name += t[j++];
      while (space(j)) ++j;
      if (j >= t.size() || t[j] != '=') break;
      ++j;
      while (space(j)) ++j;
      if (j >= t.size()) break;
      const char q = t[j];
      a.begin = j + 1;
      a.end = t.find(q, a.begin);
      if (a.end == std::string::npos) a.end = t.size();
      j = a.end + 1;
      tag.attrs.push_back(std::move(a));
    }
    tags.push_back(std::move(tag));
    i = j;
  }
  return tags;
}

// The document's elements in document order (pre-order), without recursion.
std::vector<const Element*> elements_in_order(const Element& root) {
  std::vector<const Element*> out, stack{&root};
  while (!stack.empty()) {
    const Element* e = stack.back();
    stack.pop_back();
    out.push_back(e);
    const std::vector<const Element*> kids = e->elements();
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back(*it);
  }
  return out;
}

std::string rewrite(const SourceFile& f, const std::map<const Element*, std::vector<Edit>>& edits) {
  if (edits.empty()) return f.bytes;
  const std::vector<const Element*> elems = elements_in_order(f.doc->root());
  const std::vector<RawTag> tags = start_tags(f.bytes);
  if (tags.size() != elems.size())
    throw InputError({f.path, 1}, "mjcf", fmt::format("cannot find the file's {} elements in its text", elems.size()));
  struct Splice {
    size_t begin, end;  // replaces text[begin, end)
    std::string with;
  };
  std::vector<Splice> splices;
  for (size_t k = 0; k < elems.size(); ++k) {
    auto it = edits.find(elems[k]);
    if (it == edits.end()) continue;
    if (tags[k].name != elems[k]->name())
      throw InputError(elems[k]->loc(), elems[k]->name(), "cannot find the element in the file's text");
    for (const Edit& ed : it->second) {
      const RawAttr* a = nullptr;
      for (const auto& ra : tags[k].attrs) if (ra.name == ed.attribute) a = &ra;
      if (!a || a->end >= f.bytes.size())
        throw InputError(elems[k]->loc(), elems[k]->name(), "cannot find attribute '" + ed.attribute + "' in the text");
      // value and closing quote; the lines the old value spanned are kept as new lines
      const char quote = f.bytes[a->end];
      std::string with = ed.value + quote;
      if (!ed.add_name.empty()) with += " name=\"" + xml::escape(ed.add_name) + "\"";
      with += std::string(size_t(std::count(f.bytes.begin() + long(a->begin), f.bytes.begin() + long(a->end), '\n')),
                          '\n');
      splices.push_back({a->begin, a->end + 1, std::move(with)});
    }
  }
  std::sort(splices.begin(), splices.end(), [](const Splice& x, const Splice& y) { return x.begin > y.begin; });
  std::string out = f.bytes;
  for (const Splice& s : splices) out.replace(s.begin, s.end - s.begin, s.with);
  return out;
}

// ------------------------------------------------------------------ reading
struct AssetRef {
  const Element* e;
  const xml::Attribute* a;
  size_t file;   // the XML file holding e
  bool texture;  // texturedir, else meshdir
};

class Reader {
 public:
  Reader(const ModelImportRequest& rq, std::vector<SourceFile>& files, std::map<const Element*, size_t>& includes)
      : rq_(rq), files_(files), includes_(includes), model_dir_(file_dir(rq.file)) {}

  void run() {
    SourceFile top;
    top.path = rq_.file;
    top.bytes = read_model_file(rq_.file, {rq_.file, 1}, "mjcf");
    std::error_code ec;
    real_.push_back(fs::weakly_canonical(fs::absolute(rq_.file), ec).string());
    add(std::move(top), true);
    const Element& root = files_[0].doc->root();
    if (root.name() != "mujoco")
      throw InputError(root.loc(), root.name(), "the root element of an MJCF file must be <mujoco>");
    check_numbers(root, files_[0].path);
    chain_.push_back({0, -1, 0});
    walk(root, 0);
    assets();
    for (size_t k = 0; k < files_.size(); ++k)
      if (files_[k].doc) files_[k].vfs_bytes = rewrite(files_[k], edits_[k]);
  }

 private:
  struct Node {
    const Element* e;
    int depth;  // once includes are spliced in (the root is 1)
    int chain;  // the include chain link of the file holding e
  };
  struct ChainLink {
    size_t file;
    int parent;  // -1: the model file
    int depth;
  };

  void add(SourceFile f, bool xml_file) {
    if (int(files_.size()) >= kMaxModelFiles)
      throw InputError({f.path, 1}, "mjcf", fmt::format("the model has more than {} files", kMaxModelFiles));
    if (f.bytes.empty()) throw InputError({f.path, 1}, "mjcf", fmt::format("'{}' is empty", f.path));
    f.sha256 = sha256_hex(f.bytes);
    f.vfs_name = vfs_name(files_.size(), f.path);
    if (xml_file) f.doc = std::make_unique<xml::Document>(xml::Document::parse(f.bytes, f.path));
    else f.vfs_bytes = f.bytes;
    files_.push_back(std::move(f));
    edits_.emplace_back();
  }

  void walk(const Element& root, int chain) {
    std::vector<Node> stack;
    auto push_children = [&](const Element& parent, int depth, int ch) {
      const std::vector<const Element*> kids = parent.elements();
      for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back({*it, depth, ch});
    };
    push_children(root, 2, chain);
    while (!stack.empty()) {
      const Node n = stack.back();
      stack.pop_back();
      const Element& e = *n.e;
      const size_t file = chain_[size_t(n.chain)].file;
      const std::string& path = files_[file].path;
      if (n.depth > int(xml::kMaxDepth))
        throw InputError(e.loc(), e.name(),
                         fmt::format("elements nested deeper than {} once the includes are spliced in", xml::kMaxDepth));
      check_numbers(e, path);
      const std::string& tag = e.name();
      if (tag == "include") {
        const int inc = include(e, n.chain);
        // the included file's elements take the <include>'s place
        push_children(files_[chain_[size_t(inc)].file].doc->root(), n.depth, inc);
        continue;
      }
      if (tag == "compiler") {
        if (const auto* a = e.attribute("meshdir")) meshdir_ = a->value;
        if (const auto* a = e.attribute("texturedir")) texturedir_ = a->value;
        if (const auto* a = e.attribute("strippath")) strippath_ = a->value == "true";
      }
      if (tag == "mesh" || tag == "skin" || tag == "hfield") {
        if (const auto* a = e.attribute("file")) refs_.push_back({&e, a, file, false});
      } else if (tag == "texture") {
        for (const char* k : {"file", "fileright", "fileleft", "fileup", "filedown", "filefront", "fileback"})
          if (const auto* a = e.attribute(k)) refs_.push_back({&e, a, file, true});
      }
      push_children(e, n.depth + 1, n.chain);
    }
  }

  // Reads the file an <include> names; returns its chain link.
  int include(const Element& e, int chain) {
    const size_t holder = chain_[size_t(chain)].file;
    const std::string& path = files_[holder].path;
    const xml::Attribute* f = e.attribute("file");
    if (!f) throw InputError(e.loc(), "include", "missing attribute 'file'");
    const SourceLoc at{path, f->line};
    if (f->value.empty()) throw InputError(at, "include", "attribute 'file': expected a path, got an empty string");
    // MuJoCo 2.2.2 joins every include to the model file's directory, also in included files
    const std::string joined = fs::path(model_dir_ + f->value).lexically_normal().string();
    const std::string real = check_model_path(joined, f->value, rq_, at, "include");
    std::vector<std::string> cycle;
    for (int c = chain; c >= 0; c = chain_[size_t(c)].parent) {
      cycle.push_back(files_[chain_[size_t(c)].file].path);
      if (real_[chain_[size_t(c)].file] == real) {
        std::reverse(cycle.begin(), cycle.end());
        std::string text;
        for (const auto& p : cycle) text += "'" + p + "' -> ";
        throw InputError(at, "include", fmt::format("include cycle: {}'{}'", text, joined));
      }
    }
    for (size_t k = 0; k < real_.size(); ++k)
      if (real_[k] == real && files_[k].doc)
        throw InputError(at, "include",
                         fmt::format("'{}' is already included (MuJoCo includes each file once)", f->value));
    const int depth = chain_[size_t(chain)].depth + 1;
    if (depth > kMaxIncludeDepth)
      throw InputError(at, "include", fmt::format("includes nested deeper than {}", kMaxIncludeDepth));
    SourceFile s;
    s.path = joined;
    s.written = f->value;
    s.bytes = read_model_file(real, at, "include");
    real_.push_back(real);
    add(std::move(s), true);
    const size_t k = files_.size() - 1;
    includes_[&e] = k;
    edits_[holder][&e].push_back({"file", files_[k].vfs_name, ""});
    chain_.push_back({k, chain, depth});
    return int(chain_.size()) - 1;
  }

  // Meshes, skins, height fields and textures, with the compiler's final directories.
  void assets() {
    auto with_slash = [](std::string d) {
      if (!d.empty() && d.back() != '/' && d.back() != '\\') d += '/';
      return d;
    };
    const std::string meshdir = with_slash(meshdir_), texturedir = with_slash(texturedir_);
    for (const AssetRef& r : refs_) {
      const SourceLoc at{files_[r.file].path, r.a->line};
      const std::string& tag = r.e->name();
      if (r.a->value.empty())
        throw InputError(at, tag, fmt::format("attribute '{}': expected a path, got an empty string", r.a->name));
      const std::string name = strippath_ ? strip_path(r.a->value) : r.a->value;
      const std::string& dir = r.texture ? texturedir : meshdir;
      const std::string full = abs_path(name) ? name : abs_path(dir) ? dir + name : model_dir_ + dir + name;
      const std::string joined = fs::path(full).lexically_normal().string();
      const std::string real = check_model_path(joined, r.a->value, rq_, at, tag);
      size_t k = 0;
      while (k < real_.size() && !(real_[k] == real && !files_[k].doc)) ++k;
      if (k == real_.size()) {
        SourceFile s;
        s.path = real;
        s.written = r.a->value;
        s.bytes = read_model_file(real, at, tag);
        real_.push_back(real);
        add(std::move(s), false);
        k = files_.size() - 1;
      }
      Edit ed{r.a->name, files_[k].vfs_name, ""};
      // MuJoCo names an asset without a name after its file: keep that name
      if (r.a->name == "file" && !r.e->attribute("name")) ed.add_name = strip_ext(strip_path(r.a->value));
      edits_[r.file][r.e].push_back(std::move(ed));
    }
  }

  const ModelImportRequest& rq_;
  std::vector<SourceFile>& files_;
  std::map<const Element*, size_t>& includes_;
  std::string model_dir_;
  std::vector<std::string> real_;  // canonical path of each file
  std::vector<ChainLink> chain_;
  std::vector<std::map<const Element*, std::vector<Edit>>> edits_;  // per file
  std::vector<AssetRef> refs_;
  std::string meshdir_, texturedir_;
  bool strippath_ = false;
};

}  // namespace

ModelFiles::ModelFiles(const ModelImportRequest& rq) {
  Reader r(rq, files_, includes_);
  r.run();
}

const SourceFile& ModelFiles::included(const xml::Element* include) const {
  auto it = includes_.find(include);
  if (it == includes_.end()) throw std::logic_error("ModelFiles::included: not an <include> of the model");
  return files_[it->second];
}

std::string ModelFiles::vfs_model_path() const { return kVfsDir + files_.front().vfs_name; }

std::string ModelFiles::translate(std::string message) const {
  for (size_t k = files_.size(); k-- > 0;) {  // tvsim12_ before tvsim1_
    for (const std::string& from : {std::string(kVfsDir) + files_[k].vfs_name, files_[k].vfs_name}) {
      for (size_t p = message.find(from); p != std::string::npos; p = message.find(from, p + files_[k].path.size()))
        message.replace(p, from.size(), files_[k].path);
    }
  }
  return message;
}

}  // namespace tvsim::mjcf
