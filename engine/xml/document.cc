#include "engine/xml/document.h"

#include <algorithm>
#include <cctype>
#include <climits>

#include <fmt/format.h>
#include <tinyxml2.h>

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

const Element* Element::child(std::string_view name) const {
  for (const auto& c : children_)
    if (name.empty() || c->name_ == name) return c.get();
  return nullptr;
}

const Element* Element::next(std::string_view name) const {
  if (!parent_) return nullptr;
  const auto& sib = parent_->children_;
  for (std::size_t i = sibling_ + 1; i < sib.size(); ++i)
    if (name.empty() || sib[i]->name_ == name) return sib[i].get();
  return nullptr;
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

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool name_start(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_' || c == ':' || static_cast<unsigned char>(c) >= 0x80;
}
bool name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.' ||
         static_cast<unsigned char>(c) >= 0x80;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void append_utf8(std::string& out, unsigned long cp) {
  if (cp < 0x80) {
    out += char(cp);
  } else if (cp < 0x800) {
    out += char(0xC0 | (cp >> 6));
    out += char(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += char(0xE0 | (cp >> 12));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  } else {
    out += char(0xF0 | (cp >> 18));
    out += char(0x80 | ((cp >> 12) & 0x3F));
    out += char(0x80 | ((cp >> 6) & 0x3F));
    out += char(0x80 | (cp & 0x3F));
  }
}

// A pass over the bytes before the parser: the structure of the markup (elements opened and
// closed, one root, no text outside it, no DOCTYPE or processing instruction) and the bounds
// (attributes per element, depth), each failure at its own line. Linear in the text.
class Scan {
 public:
  Scan(const std::string& t, const std::string& file) : t_(t), file_(file) {}

  void run() {
    const std::size_t n = t_.size();
    if (t_.rfind("\xEF\xBB\xBF", 0) == 0) i_ = start_ = 3;
    while (i_ < n) {
      const char c = t_[i_];
      if (c != '<') {
        if (c == '\n') ++line_;
        else if (open_.empty() && !is_space(c))
          fail(line_, root_.empty() ? "text before the root element"
                                     : fmt::format("text outside the <{}> root element", root_));
        else if (c == ']' && starts("]]>"))
          fail(line_, "malformed XML: ']]>' is not allowed in text (write ]]&gt;)");
        ++i_;
        continue;
      }
      const int at = line_;
      if (starts("<!--")) {
        const std::size_t body = i_ + 4, end = t_.find("-->", body);
        if (end == std::string::npos) fail(at, "malformed XML: a comment <!-- opened here is not closed");
        if (t_.find("--", body) < end) fail(at, "malformed XML: '--' inside a comment <!-- ... --> (XML does not allow it)");
        i_ = body;
        skip_past("-->");
      } else if (starts("<![CDATA[")) {
        if (open_.empty()) fail(at, "malformed XML: CDATA outside the root element");
        if (!skip_past("]]>")) fail(at, "malformed XML: <![CDATA[ opened here is not closed");
      } else if (starts("<?")) {
        std::size_t k = i_ + 2;
        while (k < n && name_char(t_[k])) ++k;
        const std::string target = t_.substr(i_ + 2, k - i_ - 2);
        if (!(target == "xml" && i_ == start_ && k < n && is_space(t_[k])))
          fail(at, target == "xml" ? "malformed XML: the XML declaration <?xml ...?> must come first"
                                   : fmt::format("a processing instruction <?{} ...?> is not allowed here", target));
        const std::size_t decl = i_;
        if (!skip_past("?>")) fail(at, "malformed XML: the XML declaration is not closed");
        check_declaration(std::string_view(t_).substr(decl + 5, i_ - 2 - decl - 5), at);
      } else if (starts("<!DOCTYPE")) {
        std::size_t k = i_ + 9;
        while (k < n && is_space(t_[k])) ++k;
        std::size_t e = k;
        while (e < n && name_char(t_[e])) ++e;
        fail(at, fmt::format("a document type declaration (<!DOCTYPE {}>) is not allowed: no entities or external "
                             "files are read",
                             t_.substr(k, e - k)));
      } else if (starts("<!")) {
        fail(at, "malformed XML: a markup declaration <!...> is not allowed");
      } else if (starts("</")) {
        const std::string name = name_at(i_ + 2);
        if (open_.empty()) fail(at, fmt::format("malformed XML: </{}> closes an element that is not open", name));
        if (open_.back().first != name)
          fail(open_.back().second, fmt::format("malformed XML: <{}> opened here is not closed (line {} closes "
                                                "another element)",
                                                open_.back().first, at));
        open_.pop_back();
        std::size_t k = i_ + 2 + name.size();
        while (k < t_.size() && is_space(t_[k])) ++k;
        if (k >= t_.size()) fail(at, fmt::format("malformed XML: </{}> is not closed (the file ends first)", name));
        if (t_[k] != '>') fail(at, fmt::format("malformed XML: the end tag </{}> takes nothing but its name", name));
        skip_past(">");
      } else {
        start_tag(at);
      }
    }
    if (!open_.empty())
      fail(open_.back().second, fmt::format("malformed XML: <{}> opened here is not closed (the file ends first)",
                                            open_.back().first));
    if (root_.empty()) fail(1, "no root element");
  }

 private:
  struct Name {
    std::string_view name;
    int line;
  };

  [[noreturn]] void fail(int line, const std::string& what) const { throw InputError({file_, line}, "xml", what); }

  // The pseudo-attributes of <?xml ...?>: version="1.x", then optionally encoding and
  // standalone, in that order.
  void check_declaration(std::string_view d, int at) const {
    static constexpr const char* kNames[] = {"version", "encoding", "standalone"};
    std::size_t k = 0, next = 0;
    auto bad = [&](const std::string& why) {
      fail(at, "malformed XML: the XML declaration must read <?xml version=\"1.0\" encoding=\"...\"?> (" + why + ")");
    };
    for (;;) {
      const std::size_t from = k;
      while (k < d.size() && is_space(d[k])) ++k;
      if (k == d.size()) break;
      if (k == from) bad("no white space before a pseudo-attribute");
      const std::size_t b = k;
      while (k < d.size() && std::isalpha(static_cast<unsigned char>(d[k]))) ++k;
      const std::string_view attr = d.substr(b, k - b);
      std::size_t which = next;
      while (which < 3 && attr != kNames[which]) ++which;
      if (which == 3) bad(fmt::format("unexpected '{}'", attr.empty() ? d.substr(b, 1) : attr));
      if (next == 0 && which != 0) bad("version comes first");
      next = which + 1;
      while (k < d.size() && is_space(d[k])) ++k;
      if (k == d.size() || d[k] != '=') bad(fmt::format("'{}' has no value", attr));
      ++k;
      while (k < d.size() && is_space(d[k])) ++k;
      if (k == d.size() || (d[k] != '"' && d[k] != '\'')) bad(fmt::format("the value of '{}' is not in quotes", attr));
      const std::size_t e = d.find(d[k], k + 1);
      if (e == std::string_view::npos) bad(fmt::format("the value of '{}' is not closed", attr));
      const std::string_view v = d.substr(k + 1, e - k - 1);
      k = e + 1;
      bool ok = !v.empty();
      constexpr std::string_view kNameChars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._:-";
      if (which == 0) ok = ok && v.find_first_not_of(kNameChars) == std::string_view::npos;
      else if (which == 1) ok = ok && std::isalpha(static_cast<unsigned char>(v[0])) && v.find_first_not_of(kNameChars) == std::string_view::npos;
      else ok = v == "yes" || v == "no";
      if (!ok) bad(fmt::format("{}=\"{}\"", attr, v));
    }
    if (next == 0) bad("no version");
  }

  bool starts(std::string_view s) const { return t_.compare(i_, s.size(), s) == 0; }

  // The name at k ("" when there is none: a name starts with a letter, '_', ':' or a
  // non-ASCII character).
  std::string name_at(std::size_t k) const {
    if (k >= t_.size() || !name_start(t_[k])) return "";
    std::size_t e = k;
    while (e < t_.size() && name_char(t_[e])) ++e;
    return t_.substr(k, e - k);
  }

  // Moves past the next `end`, counting lines; false when there is none.
  bool skip_past(std::string_view end) {
    const std::size_t k = t_.find(end, i_);
    if (k == std::string::npos) return false;
    line_ += int(std::count(t_.begin() + long(i_), t_.begin() + long(k + end.size()), '\n'));
    i_ = k + end.size();
    return true;
  }

  // One start tag: Name (S Name S? '=' S? quoted-value)* S? '/'? '>', each mistake at its line.
  void start_tag(int at) {
    const std::size_t n = t_.size();
    const std::string name = name_at(i_ + 1);
    if (name.empty()) fail(at, "malformed XML: '<' not followed by an element name (write &lt; in text)");
    if (open_.empty() && !root_.empty())
      fail(at, fmt::format("a second root element; everything must be inside one <{}>", root_));
    std::vector<Name>& names = names_;
    names.clear();
    bool self_closing = false;
    std::size_t k = i_ + 1 + name.size();
    auto skip_space = [&] {
      const std::size_t from = k;
      for (; k < n && is_space(t_[k]); ++k) line_ += t_[k] == '\n';
      return k > from;
    };
    auto unclosed = [&] {
      fail(at, fmt::format("malformed XML: the start tag <{}> is not closed (the file ends first)", name));
    };
    for (;;) {
      const bool space = skip_space();
      if (k >= n) unclosed();
      const char d = t_[k];
      if (d == '>') break;
      if (d == '/') {
        if (k + 1 >= n || t_[k + 1] != '>')
          fail(line_, fmt::format("malformed XML: '/' not followed by '>' in the start tag <{}>", name));
        self_closing = true;
        ++k;
        break;
      }
      if (d == '<') fail(at, fmt::format("malformed XML: the start tag <{}> is not closed", name));
      if (!name_start(d))
        fail(line_, fmt::format("malformed XML: unexpected '{}' in the start tag <{}> (an attribute name must start "
                                "with a letter, '_' or ':')",
                                d, name));
      if (!space) fail(line_, fmt::format("malformed XML: no white space before an attribute of <{}>", name));
      const std::size_t b = k;
      while (k < n && name_char(t_[k])) ++k;
      const Name attr{std::string_view(t_).substr(b, k - b), line_};
      skip_space();
      if (k >= n) unclosed();
      if (t_[k] != '=')
        fail(attr.line, fmt::format("malformed XML: attribute '{}' of <{}> has no value (write {}=\"...\")", attr.name,
                                    name, attr.name));
      ++k;
      skip_space();
      if (k >= n) unclosed();
      const char q = t_[k];
      if (q != '"' && q != '\'')
        fail(line_, fmt::format("malformed XML: the value of attribute '{}' of <{}> is not in quotes", attr.name, name));
      for (++k; k < n && t_[k] != q; ++k) {
        if (t_[k] == '\n') ++line_;
        else if (t_[k] == '<')
          fail(line_, fmt::format("malformed XML: '<' in an attribute value of <{}> (write &lt;)", name));
      }
      if (k >= n) unclosed();
      ++k;
      if (names.size() == kMaxAttributes)
        throw InputError({file_, at}, name,
                         fmt::format("more than {0} attributes; the XML reader takes at most {0} on one element",
                                     kMaxAttributes));
      names.push_back(attr);
      if (k < n && !is_space(t_[k]) && t_[k] != '/' && t_[k] != '>')
        fail(line_, fmt::format("malformed XML: no white space after an attribute value in <{}>", name));
    }
    i_ = k + 1;
    if (names.size() > 1) {
      std::vector<Name> sorted = names;
      std::stable_sort(sorted.begin(), sorted.end(), [](const Name& a, const Name& b) { return a.name < b.name; });
      for (std::size_t j = 1; j < sorted.size(); ++j)
        if (sorted[j].name == sorted[j - 1].name)
          fail(std::max(sorted[j].line, sorted[j - 1].line),
               fmt::format("malformed XML: duplicate attribute '{}' in <{}>", sorted[j].name, name));
    }
    if (root_.empty()) root_ = name;
    if (!self_closing) {
      open_.emplace_back(name, at);
      if (open_.size() > kMaxDepth)
        throw InputError({file_, at}, name,
                         fmt::format("nested more than {0} elements deep; the XML reader takes at most {0} levels",
                                     kMaxDepth));
    }
  }

  const std::string& t_;
  const std::string& file_;
  std::size_t i_ = 0, start_ = 0;
  int line_ = 1;
  std::string root_;
  std::vector<std::pair<std::string, int>> open_;
  std::vector<Name> names_;  // the attributes of the current start tag
};

}  // namespace

// Builds the tree from tinyxml2's, resolving entities itself (strictly: the five predefined
// ones and character references; anything else is an error at its line).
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
    const std::string* text = &text_;
    std::string converted;
    if (convert_encoding(converted)) text = &converted;
    for (std::size_t i = 0; i < text->size(); ++i) {
      const unsigned char c = static_cast<unsigned char>((*text)[i]);
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F)
        throw InputError({file, line_at(*text, i)}, "xml",
                         fmt::format("a control character (byte 0x{:02X}) is not allowed in XML text", c));
    }
    Scan(*text, file).run();
    tinyxml2::XMLDocument doc(/*processEntities=*/false, tinyxml2::PRESERVE_WHITESPACE);
    if (doc.Parse(text->data(), text->size()) != tinyxml2::XML_SUCCESS) {
      std::string detail = doc.ErrorStr() ? doc.ErrorStr() : "";
      if (auto p = detail.find(": "); p != std::string::npos && detail.rfind("Error=", 0) == 0) detail = detail.substr(p + 2);
      throw InputError({file, std::max(1, doc.ErrorLineNum())}, "xml",
                       fmt::format("malformed XML ({}){}", tinyxml2::XMLDocument::ErrorIDToName(doc.ErrorID()),
                                   detail.empty() ? "" : ": " + detail));
    }
    const tinyxml2::XMLElement* root = doc.RootElement();
    if (!root) throw InputError({file, 1}, "xml", "no root element");
    doc_.root_ = std::make_unique<Element>();
    build(*root, *doc_.root_);
    return std::move(doc_);
  }

 private:
  // UTF-8 unless the XML declaration names ISO-8859-1 (converted here; lines stay) or
  // US-ASCII; invalid UTF-8 is reported at the line of its first bad byte. True when the
  // text was converted into `out`.
  bool convert_encoding(std::string& out) const {
    const std::string& file = *doc_.file_;
    if (text_.size() >= 2 && ((text_[0] == '\xFE' && text_[1] == '\xFF') || (text_[0] == '\xFF' && text_[1] == '\xFE')))
      throw InputError({file, 1}, "xml", "the file is UTF-16 text; save it as UTF-8");
    std::string name = "utf-8";
    if (text_.rfind("<?xml", 0) == 0) {
      const std::size_t close = text_.find("?>");
      const std::string decl = text_.substr(0, close == std::string::npos ? 0 : close);
      const std::size_t enc = decl.find("encoding");
      if (enc != std::string::npos) {
        const std::size_t q = decl.find_first_of("\"'", enc);
        const std::size_t q2 = q == std::string::npos ? q : decl.find(decl[q], q + 1);
        if (q2 != std::string::npos) name = lower(decl.substr(q + 1, q2 - q - 1));
      }
    }
    if (name == "iso-8859-1" || name == "latin1" || name == "latin-1" || name == "iso8859-1" || name == "l1") {
      out.reserve(text_.size() + text_.size() / 8);
      for (const char c : text_) append_utf8(out, static_cast<unsigned char>(c));
      return true;
    }
    if (name == "us-ascii" || name == "ascii") {
      for (std::size_t i = 0; i < text_.size(); ++i)
        if (static_cast<unsigned char>(text_[i]) >= 0x80)
          throw InputError({file, line_at(text_, i)}, "xml",
                           fmt::format("byte 0x{:02X} in a file declared US-ASCII",
                                       static_cast<unsigned char>(text_[i])));
      return false;
    }
    if (name != "utf-8" && name != "utf8")
      throw InputError({file, 1}, "xml",
                       fmt::format("encoding '{}' is not supported; save the file as UTF-8 (or declare ISO-8859-1 "
                                   "or US-ASCII)",
                                   name));
    std::size_t bad = 0;
    if (!valid_utf8(text_, &bad))
      throw InputError({file, line_at(text_, bad)}, "xml",
                       fmt::format("invalid UTF-8 (byte 0x{:02X}); the file must be UTF-8 text, or declare its "
                                   "encoding (<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>)",
                                   static_cast<unsigned char>(text_[bad])));
    return false;
  }

  // Resolves entities and character references; in attribute values, tabs and line breaks
  // become spaces (XML's attribute-value normalisation).
  std::string decode(const char* s, int line, bool attribute) const {
    std::string out;
    if (!s) return out;
    int l = line;
    for (const char* p = s; *p; ++p) {
      const char c = *p;
      if (c == '\n') ++l;
      if (c != '&') {
        out += attribute && (c == '\t' || c == '\n' || c == '\r') ? ' ' : c;
        continue;
      }
      const char* semi = p + 1;
      while (*semi && *semi != ';' && semi - p < 12 && !is_space(*semi) && *semi != '&') ++semi;
      if (*semi != ';') fail(l, "malformed XML: a bare '&' (write &amp;)");
      const std::string ent(p + 1, semi);
      if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "amp") out += '&';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        const bool hex = ent[1] == 'x';
        const std::string digits = ent.substr(hex ? 2 : 1);
        unsigned long cp = 0;
        bool ok = !digits.empty() && digits.size() <= 8;
        for (const char d : digits) {
          const bool dig = hex ? std::isxdigit(static_cast<unsigned char>(d)) : std::isdigit(static_cast<unsigned char>(d));
          if (!dig) ok = false;
          if (ok) cp = cp * (hex ? 16 : 10) + unsigned(std::isdigit(static_cast<unsigned char>(d)) ? d - '0' : (std::tolower(d) - 'a' + 10));
        }
        ok = ok && (cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
                    (cp >= 0xE000 && cp <= 0xFFFD) || (cp >= 0x10000 && cp <= 0x10FFFF));
        if (!ok) fail(l, fmt::format("malformed XML: '&{};' is not a character XML allows", ent));
        append_utf8(out, cp);
      } else {
        fail(l, fmt::format("malformed XML: undefined entity '&{};' (only &lt; &gt; &amp; &quot; &apos; and "
                            "character references)",
                            ent));
      }
      p = semi;
    }
    return out;
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError({*doc_.file_, std::max(1, line)}, "xml", what);
  }

  void build(const tinyxml2::XMLElement& x, Element& e) {
    e.name_ = x.Name();
    e.line_ = x.GetLineNum();
    e.file_ = doc_.file_.get();
    for (const tinyxml2::XMLAttribute* a = x.FirstAttribute(); a; a = a->Next())
      e.attributes_.push_back({a->Name(), decode(a->Value(), a->GetLineNum(), true), a->GetLineNum()});
    if (e.attributes_.size() >= kIndexFrom) {
      e.index_.reserve(e.attributes_.size());
      for (std::size_t i = 0; i < e.attributes_.size(); ++i) e.index_.emplace(e.attributes_[i].name, i);
    }
    bool blank = true;  // the current text run is white space so far
    for (const tinyxml2::XMLNode* n = x.FirstChild(); n; n = n->NextSibling()) {
      if (const tinyxml2::XMLElement* c = n->ToElement()) {
        auto child = std::make_unique<Element>();
        child->parent_ = &e;
        child->sibling_ = e.children_.size();
        build(*c, *child);
        e.content_.push_back({child.get(), {}, child->line_});
        e.children_.push_back(std::move(child));
      } else if (const tinyxml2::XMLText* t = n->ToText()) {
        // tinyxml2 gives a text's line as that of its first character that is not white
        // space; decoding counts lines from the text's first character.
        const char* raw = t->Value() ? t->Value() : "";
        int start = t->GetLineNum();
        for (const char* p = raw; is_space(*p); ++p) start -= *p == '\n';
        std::string s = t->CData() ? std::string(raw) : decode(raw, start, false);
        // Comments split no text: "a<!-- -->b" is the text "ab".
        if (e.content_.empty() || e.content_.back().element) {
          e.content_.push_back({nullptr, std::string(), t->GetLineNum()});
          blank = true;
        }
        Item& item = e.content_.back();
        // The text's line is that of its first character that is not white space.
        if (blank && s.find_first_not_of(" \t\r\n") != std::string::npos) {
          item.line = t->GetLineNum();
          blank = false;
        }
        item.text += s;
      } else if (n->ToComment()) {
        continue;
      } else {
        fail(n->GetLineNum(), "malformed XML: unexpected markup");  // the scan refuses these first
      }
    }
  }

  const std::string& text_;
  Document doc_;
};


Document Document::parse(const std::string& text, const std::string& file) {
  if (text.find('\r') == std::string::npos) return Builder(text, file).run();
  // XML's end-of-line handling: "\r\n" and a lone "\r" are line breaks, read as "\n" (the
  // parser and the line count then agree, also for a file with old Mac line ends).
  std::string normalized;
  normalized.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\r') normalized += text[i];
    else if (i + 1 == text.size() || text[i + 1] != '\n') normalized += '\n';
  }
  return Builder(normalized, file).run();
}

}  // namespace tvsim::xml
