// The XML reader core that scene files, sweep files and model importers share: a
// document tree of elements, attributes and text, each with its file and line. It is the
// only module that parses XML (with tinyxml2). Every failure is an InputError
// "file:line: error: <xml>: ...": malformed XML (naming the element left open), invalid
// UTF-8 (the byte and its line), a NUL byte or other control character, a DOCTYPE or
// processing instruction (not allowed: no entities, no external files), an undefined
// entity or bare '&', a duplicate attribute, no root element, text outside the root.
//
// Bounds (each refused with its line before the parser runs): at most kMaxAttributes
// attributes on one element and elements nested at most kMaxDepth deep. The parser looks
// every new attribute up among the element's earlier ones, so reading an element with k
// attributes costs k^2/2 name comparisons; with k <= kMaxAttributes a document costs at most
// kMaxAttributes/2 comparisons per attribute: linear in its size. (An element with 20 000
// attributes is refused at once instead of taking seconds; tests/bench/reader_bench.cc.)
//
// White space between elements is not kept as text; text keeps its white space.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "tvsim/source.h"

namespace tvsim::xml {

constexpr std::size_t kMaxAttributes = 256;
constexpr std::size_t kMaxDepth = 90;

struct Attribute {
  std::string name, value;
  int line = 0;  // where the attribute's name is written
};

class Element;

// One piece of an element's content, in document order: a child element or a run of text
// (character data and CDATA, entities resolved). Comments are dropped.
struct Item {
  const Element* element = nullptr;  // null for text
  std::string text;
  int line = 0;  // an element's line; for text, the line of its first character that is not white space
};

class Element {
 public:
  const std::string& name() const { return name_; }
  int line() const { return line_; }
  const std::string& file() const { return *file_; }
  SourceLoc loc() const { return {*file_, line_}; }
  SourceLoc loc_of(const Attribute& a) const { return {*file_, a.line}; }

  const std::vector<Attribute>& attributes() const { return attributes_; }
  const Attribute* attribute(std::string_view name) const;  // null when absent; constant time
  const std::vector<Item>& content() const { return content_; }
  std::vector<const Element*> elements() const;  // the child elements
  std::string text() const;                      // all text content, concatenated
  // The first child element (named `name`, if given), and the next sibling element after
  // this one (named `name`, if given); null when there is none.
  const Element* child(std::string_view name = {}) const;
  const Element* next(std::string_view name = {}) const;
  const Element* parent() const { return parent_; }

 private:
  friend class Builder;
  std::string name_;
  int line_ = 0;
  const std::string* file_ = nullptr;
  const Element* parent_ = nullptr;
  std::size_t sibling_ = 0;  // index in parent_->children_
  std::vector<Attribute> attributes_;
  std::unordered_map<std::string_view, std::size_t> index_;  // name -> attributes_ index (when many)
  std::vector<Item> content_;
  std::vector<std::unique_ptr<Element>> children_;
};

class Document {
 public:
  // `file` is how messages name the document.
  static Document parse(const std::string& text, const std::string& file);
  Document(Document&&) noexcept = default;
  Document& operator=(Document&&) noexcept = default;

  const Element& root() const { return *root_; }
  const std::string& file() const { return *file_; }

 private:
  Document() = default;
  friend class Builder;
  std::unique_ptr<std::string> file_;  // stable address: elements point to it
  std::unique_ptr<Element> root_;
};

// True when `s` is valid UTF-8 (no overlong forms, surrogates or values above U+10FFFF);
// else false with *bad set to the offset of the first bad byte.
bool valid_utf8(std::string_view s, std::size_t* bad = nullptr);

}  // namespace tvsim::xml
