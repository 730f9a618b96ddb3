#include "engine/xml/document.h"

#include <expat.h>

#include <algorithm>
#include <cctype>
#include <climits>

#include <fmt/format.h>

#include "tvsim/error.h"

namespace tvsim::xml {

// Elements with more attributes than this get a hash index; fewer are searched in order.
constexpr std::size_t kIndexFrom = 8;

const Attribute* Element::attribute(std::string_view name) const {
  if (!index_.empty()) {
    auto it = index_.find(name);
    return it == index_.end() ? nullptr : &attributes_[it->second];
  }
  for (const auto& a : attributes_)
    if (a.name == name) return &a;
  return nullptr;
}

std::vector<const Element*> Element::elements() const {
  std::vector<const Element*> out;
  for (const auto& i : content_)
    if (i.element) out.push_back(i.element);
  return out;
}

std::string Element::text() const {
  std::string out;
  for (const auto& i : content_)
    if (!i.element) out += i.text;
  return out;
}

bool valid_utf8(std::string_view s, std::size_t* bad) {
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    std::size_t len = 0;
    unsigned cp = 0, min = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2, cp = c & 0x1F, min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3, cp = c & 0x0F, min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4, cp = c & 0x07, min = 0x10000;
    } else {
      if (bad) *bad = i;
      return false;
    }
    if (i + len > n) {
      if (bad) *bad = i;
      return false;
    }
    for (std::size_t k = 1; k < len; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) {
        if (bad) *bad = i;
        return false;
      }
      cp = (cp << 6) | (p[i + k] & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      if (bad) *bad = i;
      return false;
    }
    i += len;
  }
  return true;
}

namespace {

int line_at(const std::string& text, std::size_t offset) {
  return 1 + int(std::count(text.begin(), text.begin() + long(std::min(offset, text.size())), '\n'));
}

}  // namespace

// Builds the tree from expat's callbacks. Lines of elements come from expat; lines of
// attributes from a scan of the start tag's bytes (expat gives the tag's offset and length).
class Builder {
 public:
  Builder(const std::string& text, const std::string& file) : text_(text) {
    doc_.file_ = std::make_unique<std::string>(file);
  }

  Document run() {
    const std::string& file = *doc_.file_;
    if (auto nul = text_.find('\0'); nul != std::string::npos)
      throw InputError({file, line_at(text_, nul)}, "xml", "the file contains a NUL byte; expected XML text");
    if (text_.size() > std::size_t(INT_MAX)) throw InputError({file, 1}, "xml", "the file is larger than 2 GB");
    check_encoding();
    parser_ = XML_ParserCreate(nullptr);  // the document's declaration decides; UTF-8 without one
    if (!parser_) throw std::bad_alloc();
    struct Free {
      XML_Parser p;
      ~Free() { XML_ParserFree(p); }
    } free_parser{parser_};
    XML_SetUserData(parser_, this);
    XML_SetElementHandler(parser_, &Builder::on_start, &Builder::on_end);
    XML_SetCharacterDataHandler(parser_, &Builder::on_text);
    XML_SetProcessingInstructionHandler(parser_, &Builder::on_pi);
    XML_SetStartDoctypeDeclHandler(parser_, &Builder::on_doctype);
    XML_SetCommentHandler(parser_, &Builder::on_comment);
    XML_SetParamEntityParsing(parser_, XML_PARAM_ENTITY_PARSING_NEVER);
    const XML_Status st = XML_Parse(parser_, text_.data(), int(text_.size()), XML_TRUE);
    if (!error_.empty()) throw InputError({file, error_line_}, "xml", error_);
    if (st != XML_STATUS_OK) fail_parse();
    if (!doc_.root_) throw InputError({file, 1}, "xml", "no root element");
    return std::move(doc_);
  }

 private:
  [[noreturn]] void fail_parse() {
    const std::string& file = *doc_.file_;
    const XML_Error code = XML_GetErrorCode(parser_);
    int line = int(XML_GetErrorLineNumber(parser_));
    const long offset = long(XML_GetErrorByteIndex(parser_));
    std::string what = XML_ErrorString(code) ? XML_ErrorString(code) : "error";
    if (code == XML_ERROR_JUNK_AFTER_DOC_ELEMENT && doc_.root_ && offset >= 0 && std::size_t(offset) < text_.size()) {
      const bool element = text_[std::size_t(offset)] == '<';
      throw InputError({file, std::max(1, line)}, "xml",
                       element ? fmt::format("a second root element; everything must be inside one <{}>", doc_.root_->name_)
                               : fmt::format("text outside the <{}> root element", doc_.root_->name_));
    }
    if (code == XML_ERROR_TAG_MISMATCH && !open_.empty()) {
      const Element* e = open_.back();
      throw InputError({file, e->line_}, "xml",
                       fmt::format("malformed XML: <{}> opened here is not closed (line {} closes another element)",
                                   e->name_, line));
    }
    if (code == XML_ERROR_NO_ELEMENTS && !open_.empty()) {
      const Element* e = open_.back();
      throw InputError({file, e->line_}, "xml",
                       fmt::format("malformed XML: <{}> opened here is not closed (the file ends first)", e->name_));
    }
    if (code == XML_ERROR_NO_ELEMENTS && !doc_.root_) what = "no root element";
    if (line < 1) line = 1;
    throw InputError({file, line}, "xml", fmt::format("malformed XML: {}", what));
  }

  // UTF-8 unless the XML declaration names another (ASCII-compatible) encoding, which
  // expat converts; invalid UTF-8 is reported at the line of its first bad byte.
  void check_encoding() const {
    const std::string& file = *doc_.file_;
    if (text_.size() >= 2 && ((text_[0] == '\xFE' && text_[1] == '\xFF') || (text_[0] == '\xFF' && text_[1] == '\xFE')))
      throw InputError({file, 1}, "xml", "the file is UTF-16 text; save it as UTF-8");
    if (text_.rfind("<?xml", 0) == 0) {
      const std::size_t close = text_.find("?>");
      const std::string decl = text_.substr(0, close == std::string::npos ? 0 : close);
      const std::size_t enc = decl.find("encoding");
      if (enc != std::string::npos) {
        std::size_t q = decl.find_first_of("\"'", enc);
        std::size_t q2 = q == std::string::npos ? q : decl.find(decl[q], q + 1);
        if (q2 != std::string::npos) {
          std::string name = decl.substr(q + 1, q2 - q - 1);
          for (char& c : name) c = char(std::tolower(static_cast<unsigned char>(c)));
          if (name != "utf-8" && name != "utf8") return;  // expat reads and converts it
        }
      }
    }
    std::size_t bad = 0;
    if (!valid_utf8(text_, &bad))
      throw InputError({file, line_at(text_, bad)}, "xml",
                       fmt::format("invalid UTF-8 (byte 0x{:02X}); the file must be UTF-8 text, or declare its "
                                   "encoding (<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>)",
                                   static_cast<unsigned char>(text_[bad])));
  }

  void stop(const std::string& what, int line) {
    if (error_.empty()) {
      error_ = what;
      error_line_ = std::max(1, line);
    }
    XML_StopParser(parser_, XML_FALSE);
  }

  int current_line() const { return int(XML_GetCurrentLineNumber(parser_)); }

  // Lines of a start tag's attributes, in document order, from its bytes.
  void attribute_lines(long offset, int count, int first_line, std::vector<int>& lines) const {
    lines.clear();
    if (offset < 0 || count <= 0) return;
    const char* p = text_.data() + offset;
    const char* end = text_.data() + offset + count;
    int line = first_line;
    auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    ++p;  // '<'
    while (p < end && !is_space(*p) && *p != '>' && *p != '/') ++p;  // the element name
    for (;;) {
      while (p < end && is_space(*p)) line += *p++ == '\n';
      if (p >= end || *p == '>' || *p == '/') return;
      lines.push_back(line);
      while (p < end && *p != '=') line += *p++ == '\n';
      ++p;
      while (p < end && is_space(*p)) line += *p++ == '\n';
      if (p >= end) return;
      const char q = *p++;
      while (p < end && *p != q) line += *p++ == '\n';
      ++p;
    }
  }

  static void on_start(void* self, const XML_Char* name, const XML_Char** atts) {
    auto& b = *static_cast<Builder*>(self);
    if (!b.error_.empty()) return;
    const int line = b.current_line();
    if (b.open_.empty() && b.doc_.root_) {
      b.stop("a second root element; everything must be inside one root element", line);
      return;
    }
    auto e = std::make_unique<Element>();
    e->name_ = name;
    e->line_ = line;
    e->file_ = b.doc_.file_.get();
    std::size_t n = 0;
    while (atts[2 * n]) ++n;
    e->attributes_.reserve(n);
    b.attribute_lines(long(XML_GetCurrentByteIndex(b.parser_)), XML_GetCurrentByteCount(b.parser_), line, b.lines_);
    for (std::size_t i = 0; i < n; ++i)
      e->attributes_.push_back({atts[2 * i], atts[2 * i + 1], i < b.lines_.size() ? b.lines_[i] : line});
    if (n >= kIndexFrom) {
      e->index_.reserve(n);
      for (std::size_t i = 0; i < n; ++i) e->index_.emplace(e->attributes_[i].name, i);
    }
    Element* raw = e.get();
    if (b.open_.empty()) {
      b.doc_.root_ = std::move(e);
    } else {
      Element* parent = b.open_.back();
      parent->content_.push_back({raw, {}, line});
      parent->children_.push_back(std::move(e));
    }
    b.open_.push_back(raw);
    b.in_text_ = false;
  }

  static void on_end(void* self, const XML_Char*) {
    auto& b = *static_cast<Builder*>(self);
    if (!b.open_.empty()) b.open_.pop_back();
    b.in_text_ = false;
  }

  static void on_text(void* self, const XML_Char* s, int len) {
    auto& b = *static_cast<Builder*>(self);
    if (!b.error_.empty()) return;
    if (b.open_.empty()) {
      // Outside the root: only white space is allowed.
      for (int i = 0; i < len; ++i)
        if (!(s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n')) {
          b.stop("text outside the root element", b.current_line());
          return;
        }
      return;
    }
    Element* e = b.open_.back();
    const int line = b.current_line();
    if (!(b.in_text_ && !e->content_.empty() && !e->content_.back().element)) {
      e->content_.push_back({nullptr, std::string(), line});
      b.in_text_ = true;
      b.text_blank_ = true;
    }
    Item& item = e->content_.back();
    // The text's line is that of its first character that is not white space.
    if (b.text_blank_) {
      int l = line;
      for (int i = 0; i < len; ++i) {
        if (s[i] == '\n') {
          ++l;
        } else if (!(s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) {
          item.line = l;
          b.text_blank_ = false;
          break;
        }
      }
    }
    item.text.append(s, std::size_t(len));
  }

  static void on_comment(void* self, const XML_Char*) {
    // Comments split no text: "a<!-- -->b" is the text "ab".
    (void)self;
  }

  static void on_pi(void* self, const XML_Char* target, const XML_Char*) {
    auto& b = *static_cast<Builder*>(self);
    b.stop(fmt::format("a processing instruction <?{} ...?> is not allowed here", target), b.current_line());
  }

  static void on_doctype(void* self, const XML_Char* name, const XML_Char*, const XML_Char*, int) {
    auto& b = *static_cast<Builder*>(self);
    b.stop(fmt::format("a document type declaration (<!DOCTYPE {}>) is not allowed: no entities or external "
                       "files are read",
                       name ? name : ""),
           b.current_line());
  }

  const std::string& text_;
  Document doc_;
  XML_Parser parser_ = nullptr;
  std::vector<Element*> open_;
  std::vector<int> lines_;
  bool in_text_ = false;
  bool text_blank_ = true;  // the current text run is white space so far
  std::string error_;
  int error_line_ = 1;
};

Document Document::parse(const std::string& text, const std::string& file) { return Builder(text, file).run(); }

}  // namespace tvsim::xml
