// The XML reader core (engine/xml) that scenes, sweeps and importers share: lines of elements,
// attributes and text, errors with file:line, encodings, entities, and the bounds on
// attributes and nesting.
#include <string>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/scene/load.h"
#include "engine/xml/document.h"
#include "engine/xml/escape.h"
#include "engine/xml/fields.h"
#include "tvsim/error.h"

namespace tvsim {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text) {
  try {
    (void)xml::Document::parse(text, "doc.xml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// What tvsim writes into XML (study rounds, renamed MJCF copies) and HTML (reports) goes
// through xml::escape; the reader gives each text back unchanged, inside a quoted
// attribute (where a bare tab or line break would become a space) and as element content.
TEST(XmlReader, EscapedTextReadsBackUnchangedInAttributesAndContent) {
  const std::string texts[] = {"plain", "a<b & \"c\" 'd'>", "two\nlines\r\n\tand a tab", "θ ≥ 1e-3 rad",
                               "&amp; as written", "]]> and <!-- -->"};
  for (const std::string& t : texts) {
    const std::string e = xml::escape(t);
    for (char c : std::string("<>\"'\t\n\r")) EXPECT_EQ(e.find(c), std::string::npos) << e;
    const auto doc = xml::Document::parse("<a v=\"" + e + "\" w='" + e + "'>" + e + "</a>", "doc.xml");
    ASSERT_NE(doc.root().attribute("v"), nullptr);
    EXPECT_EQ(doc.root().attribute("v")->value, t);
    EXPECT_EQ(doc.root().attribute("w")->value, t);
    EXPECT_EQ(doc.root().text(), t);
  }
  EXPECT_EQ(xml::escape("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
}

TEST(XmlReader, ElementsAttributesAndTextKeepTheirLines) {
  const auto doc = xml::Document::parse("<?xml version=\"1.0\"?>\n<a x=\"1\"\n   y=\"2\">\n  <b/>\n  hello <!-- c -->world\n<![CDATA[<raw>]]></a>\n",
                                        "doc.xml");
  const xml::Element& a = doc.root();
  EXPECT_EQ(a.name(), "a");
  EXPECT_EQ(a.line(), 2);
  ASSERT_EQ(a.attributes().size(), 2u);
  EXPECT_EQ(a.attributes()[0].line, 2);
  EXPECT_EQ(a.attributes()[1].line, 3);
  ASSERT_NE(a.attribute("y"), nullptr);
  EXPECT_EQ(a.attribute("y")->value, "2");
  EXPECT_EQ(a.attribute("z"), nullptr);
  ASSERT_EQ(a.elements().size(), 1u);
  EXPECT_EQ(a.elements()[0]->line(), 4);
  // Text runs: a comment does not split one, CDATA is text; white space between elements
  // alone is not text.
  EXPECT_EQ(a.text(), "\n  hello world\n<raw>");
  ASSERT_EQ(a.content().size(), 2u);
  EXPECT_EQ(a.content()[1].line, 5);  // the text's first character that is not white space
  EXPECT_EQ(a.loc_of(a.attributes()[1]).file, "doc.xml");
}

TEST(XmlReader, MalformedDocumentsNameTheirLine) {
  // An element left open is named at the line it was opened.
  EXPECT_THAT(error_of("<a>\n <b>\n</a>\n"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: <b> opened here"));
  EXPECT_THAT(error_of("<a>\n<b>\n"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: <b>"));
  EXPECT_THAT(error_of(""), HasSubstr("doc.xml:1: error: <xml>"));
  EXPECT_THAT(error_of("<a/>\n<b/>"), HasSubstr("doc.xml:2: error: <xml>: a second root element"));
  EXPECT_THAT(error_of("<a/>\ntext"), HasSubstr("doc.xml:2: error: <xml>: text outside the <a> root element"));
  EXPECT_THAT(error_of("<a x=\"1\" x=\"2\"/>"), HasSubstr("doc.xml:1: error: <xml>: malformed XML: duplicate attribute"));
  EXPECT_THAT(error_of(std::string("<a>\n\0</a>", 9)), HasSubstr("doc.xml:2: error: <xml>: the file contains a NUL byte"));
  EXPECT_THAT(error_of("<a>\n\x01</a>"), HasSubstr("doc.xml:2: error: <xml>: a control character (byte 0x01)"));
  EXPECT_THAT(error_of("<a\n x=\"1\"\n y=\"2\"\n x=\"3\"/>"),
              HasSubstr("doc.xml:4: error: <xml>: malformed XML: duplicate attribute 'x' in <a>"));
  EXPECT_THAT(error_of("<a>\n<b x=\"1 < 2\"/></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: '<' in an attribute value"));
  EXPECT_THAT(error_of("<a>\n<b/>\n</c>"), HasSubstr("doc.xml:1: error: <xml>: malformed XML: <a> opened here is not closed (line 3"));
  EXPECT_THAT(error_of("x<a/>"), HasSubstr("doc.xml:1: error: <xml>: text before the root element"));
  EXPECT_THAT(error_of("<a>\n<!-- open"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: a comment"));
  EXPECT_THAT(error_of("<a>\n<b x=\"1\"</a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML"));
  EXPECT_THAT(error_of("<a>\n<b x=\"1\"y=\"2\"/></a>"),
              HasSubstr("doc.xml:2: error: <xml>: malformed XML: no white space after an attribute value in <b>"));
  EXPECT_THAT(error_of("<a>\n\n x ]]> y</a>"), HasSubstr("doc.xml:3: error: <xml>: malformed XML: ']]>' is not allowed in text"));
  // The markup XML requires, each at its line, before the parser sees the text.
  EXPECT_THAT(error_of("<a>\n<b\n x/></a>"), HasSubstr("doc.xml:3: error: <xml>: malformed XML: attribute 'x' of <b> has no value"));
  EXPECT_THAT(error_of("<a>\n<b x=1/></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: the value of attribute 'x' of <b> is not in quotes"));
  EXPECT_THAT(error_of("<a>\n<b 1x=\"1\"/></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: unexpected '1' in the start tag <b>"));
  EXPECT_THAT(error_of("<a>\n<b x=\"1\" / ></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: '/' not followed by '>'"));
  EXPECT_THAT(error_of("<a>\n<1b/></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: '<' not followed by an element name"));
  EXPECT_THAT(error_of("<a>\n<b></b x></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: the end tag </b> takes nothing but its name"));
  EXPECT_NO_THROW((void)xml::Document::parse("<a>\n<b ></b >\n<!---->\n<!-- - -->\n</a>", "d"));
  EXPECT_THAT(error_of("<a>\n<!-- a -- b --></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: '--' inside a comment"));
  EXPECT_THAT(error_of("<a>\n<!-- a ---></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: '--' inside a comment"));
  EXPECT_THAT(error_of("<a>\n<!--></a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: a comment <!-- opened here is not closed"));
  EXPECT_THAT(error_of("<?xml version=\"1.</0>\"?><a/>"), HasSubstr("doc.xml:1: error: <xml>: malformed XML: the XML declaration must read"));
  EXPECT_THAT(error_of("<?xml encoding=\"UTF-8\"?><a/>"), HasSubstr("the XML declaration must read <?xml version=\"1.0\" encoding=\"...\"?> (version comes first)"));
  EXPECT_THAT(error_of("<?xml version=\"1.0\" standalone=\"maybe\"?><a/>"), HasSubstr("the XML declaration must read"));
  EXPECT_NO_THROW((void)xml::Document::parse("<?xml version='1.0' encoding='UTF-8' standalone='yes' ?><a/>", "d"));
}

// XML's line ends: "\r\n" and a lone "\r" are line breaks (read as "\n"), so lines are
// counted alike in files written on any system.
TEST(XmlReader, CarriageReturnsEndLines) {
  for (const std::string eol : {"\n", "\r\n", "\r"}) {
    const auto doc = xml::Document::parse("<a" + eol + " x=\"1\">" + eol + "<b/>" + eol + " text" + eol + "</a>", "d");
    EXPECT_EQ(doc.root().attribute("x")->line, 2);
    EXPECT_EQ(doc.root().elements()[0]->line(), 3);
    EXPECT_EQ(doc.root().content()[1].line, 4);
    EXPECT_EQ(doc.root().text(), "\n text\n");
    EXPECT_THAT(error_of("<a>" + eol + eol + "<b v=\"&nope;\"/></a>"), HasSubstr("doc.xml:3: error: <xml>: malformed XML: undefined entity"));
    EXPECT_THAT(error_of("<a>" + eol + "<b>" + eol + "</a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: <b> opened here is not closed"));
  }
}

TEST(XmlReader, EntitiesAreStrict) {
  EXPECT_THAT(error_of("<a>\n fish & chips</a>"), HasSubstr("doc.xml:2: error: <xml>: malformed XML: a bare '&'"));
  EXPECT_THAT(error_of("<a v=\"&nbsp;\"/>"), HasSubstr("doc.xml:1: error: <xml>: malformed XML: undefined entity '&nbsp;'"));
  // At the line of the attribute, and of the text's own line (after an element and blank lines).
  EXPECT_THAT(error_of("<a>\n<b\n v=\"&nbsp;\"/></a>"), HasSubstr("doc.xml:3: error: <xml>: malformed XML: undefined entity"));
  EXPECT_THAT(error_of("<a>\n<b/>\n\n  x\n &bad; </a>"), HasSubstr("doc.xml:5: error: <xml>: malformed XML: undefined entity '&bad;'"));
  EXPECT_THAT(error_of("<a>&#0;</a>"), HasSubstr("'&#0;' is not a character XML allows"));
  EXPECT_THAT(error_of("<a>&#xD800;</a>"), HasSubstr("'&#xD800;' is not a character XML allows"));
  // References resolve; CDATA keeps its text as written; attribute values are normalised.
  const auto doc = xml::Document::parse("<a v=\"x&#10;y\tz\nw\">&#x1F642;&quot;<![CDATA[&amp;]]></a>", "d");
  EXPECT_EQ(doc.root().attribute("v")->value, "x\ny z w");
  EXPECT_EQ(doc.root().text(), "\xf0\x9f\x99\x82\"&amp;");
}

TEST(XmlReader, ChildrenAndSiblingsByName) {
  const auto doc = xml::Document::parse("<a><b i=\"0\"/><c/><b i=\"1\"/><b i=\"2\"/></a>", "d");
  const xml::Element* b = doc.root().child("b");
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->parent(), &doc.root());
  EXPECT_EQ(doc.root().child()->name(), "b");
  EXPECT_EQ(b->next()->name(), "c");
  EXPECT_EQ(b->next("b")->attribute("i")->value, "1");
  EXPECT_EQ(b->next("b")->next("b")->attribute("i")->value, "2");
  EXPECT_EQ(b->next("b")->next("b")->next(), nullptr);
  EXPECT_EQ(doc.root().child("d"), nullptr);
  EXPECT_EQ(doc.root().next(), nullptr);
}

TEST(XmlReader, NoDoctypesEntitiesOrProcessingInstructions) {
  EXPECT_THAT(error_of("<!DOCTYPE a [<!ENTITY e \"lol\">]>\n<a>&e;</a>"), HasSubstr("document type declaration"));
  EXPECT_THAT(error_of("<a>\n<?php echo 1 ?>\n</a>"), HasSubstr("doc.xml:2: error: <xml>: a processing instruction"));
  // The five predefined entities and character references are fine.
  EXPECT_EQ(xml::Document::parse("<a v=\"&lt;&amp;&#233;\"/>", "d").root().attribute("v")->value, "<&\xc3\xa9");
}

TEST(XmlReader, InvalidUtf8IsReportedAtItsLineAndDeclaredEncodingsAreConverted) {
  EXPECT_THAT(error_of("<a>\n\n<b t=\"caf\xe9\"/></a>"), HasSubstr("doc.xml:3: error: <xml>: invalid UTF-8 (byte 0xE9)"));
  EXPECT_THAT(error_of("<a t=\"\xed\xa0\x80\"/>"), HasSubstr("invalid UTF-8"));  // a surrogate
  EXPECT_THAT(error_of("<a t=\"\xc0\xaf\"/>"), HasSubstr("invalid UTF-8"));      // an overlong '/'
  EXPECT_THAT(error_of("\xff\xfe<\0a\0/\0>\0"), HasSubstr("UTF-16"));
  EXPECT_THAT(error_of("<?xml version=\"1.0\" encoding=\"Shift_JIS\"?><a/>"), HasSubstr("encoding 'shift_jis' is not supported"));
  EXPECT_THAT(error_of("<?xml version=\"1.0\" encoding=\"US-ASCII\"?>\n<a t=\"caf\xc3\xa9\"/>"),
              HasSubstr("doc.xml:2: error: <xml>: byte 0xC3 in a file declared US-ASCII"));
  // A Latin-1 file that says so is read, and its text arrives as UTF-8.
  const auto doc = xml::Document::parse("<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?><a t=\"caf\xe9\"/>", "d");
  EXPECT_EQ(doc.root().attribute("t")->value, "caf\xc3\xa9");
  std::size_t bad = 0;
  EXPECT_TRUE(xml::valid_utf8("caf\xc3\xa9 \xf0\x9f\x99\x82", &bad));
  EXPECT_FALSE(xml::valid_utf8("ok\xe9", &bad));
  EXPECT_EQ(bad, 2u);
}

TEST(XmlReader, FieldsReportUnknownAttributesAndBadNumbersAtTheirLines) {
  const auto doc = xml::Document::parse("<a\n n=\"0x10\"\n m=\"1,,2\"\n k=\"3\"\n typo=\"1\"/>", "doc.xml");
  xml::Fields f(doc.root());
  try {
    f.number(*f.get("n"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("doc.xml:2: error: <a>: attribute 'n': expected a finite number, got '0x10'"));
  }
  EXPECT_THROW(f.numbers(*f.get("m"), -1), InputError);
  EXPECT_EQ(f.number("k", 0.0), 3.0);
  try {
    f.finish();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("doc.xml:5: error: <a>: unknown attribute 'typo'"));
  }
}

// A controller with 20 000 attributes used to take seconds to read
// (the parser looks up every new attribute among the earlier ones). The attributes of one
// element are bounded (xml::kMaxAttributes): a longer start tag is refused at its line by
// the linear pre-scan, before the parser runs (the time is measured in
// tests/bench/reader_bench.cc). Up to the bound, all of them arrive, in order, with their
// lines, and the unknown one is named.
std::string scene_with_params(int n) {
  std::string text = "<tvsim>\n<physics dt=\"0.001\" duration=\"0.01\" plant=\"analytic\"/>\n"
                     "<analytic model=\"single_link\" name=\"arm\"/>\n<controller name=\"ctl\" type=\"pd\" body=\"arm\"";
  for (int i = 0; i < n; ++i) text += "\n p" + std::to_string(i) + "=\"" + std::to_string(i) + "\"";
  return text + "/>\n</tvsim>\n";
}

TEST(XmlReader, TwentyThousandAttributesAreRefusedAtTheirElement) {
  EXPECT_THAT(error_of(scene_with_params(20000)),
              HasSubstr(fmt::format("doc.xml:4: error: <controller>: more than {0} attributes; the XML reader takes at "
                                    "most {0} on one element",
                                    xml::kMaxAttributes)));
  try {
    (void)parse_scene_string(scene_with_params(20000), "big.xml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("big.xml:4: error: <controller>: more than"));
  }
}

TEST(XmlReader, AttributesUpToTheBoundArriveInOrderWithTheirLines) {
  const int n = int(xml::kMaxAttributes) - 3;  // name, type and body are the other three
  const std::string text = scene_with_params(n);
  const auto doc = xml::Document::parse(text, "big.xml");
  const xml::Element* c = doc.root().elements()[2];
  ASSERT_EQ(c->attributes().size(), xml::kMaxAttributes);
  EXPECT_EQ(c->attribute("p123")->value, "123");
  EXPECT_EQ(c->attribute("p123")->line, 4 + 1 + 123);
  xml::Fields f(*c);
  (void)f.get("name"), (void)f.get("type"), (void)f.get("body");
  auto rest = f.rest();
  ASSERT_EQ(rest.size(), size_t(n));
  for (int i = 0; i < n; i += 17) EXPECT_EQ(rest[size_t(i)].attr, "p" + std::to_string(i));
  // Through the scene reader: the parameters reach the controller with their own lines.
  try {
    SceneSpec spec = parse_scene_string(text, "big.xml");
    ASSERT_EQ(spec.controllers.size(), 1u);
    EXPECT_EQ(spec.controllers[0].params.values().size(), size_t(n));
    EXPECT_EQ(spec.controllers[0].params.loc_of("p" + std::to_string(n - 1)).line, 4 + 1 + n - 1);
  } catch (const InputError& e) {
    FAIL() << e.what();
  }
  // One more is refused.
  EXPECT_THAT(error_of(scene_with_params(n + 1)), HasSubstr("<controller>: more than"));
}

TEST(XmlReader, NestingIsBounded) {
  auto nested = [](std::size_t depth) {
    std::string t;
    for (std::size_t i = 0; i < depth; ++i) t += "<e>\n";
    for (std::size_t i = 0; i < depth; ++i) t += "</e>";
    return t;
  };
  EXPECT_NO_THROW((void)xml::Document::parse(nested(xml::kMaxDepth), "d"));
  EXPECT_THAT(error_of(nested(xml::kMaxDepth + 1)),
              HasSubstr(fmt::format("doc.xml:{}: error: <e>: nested more than {} elements deep", xml::kMaxDepth + 1,
                                    xml::kMaxDepth)));
}

}  // namespace
}  // namespace tvsim
