// The XML reader core (engine/xml) that scenes and sweeps share: lines of elements,
// attributes and text, errors with file:line, encodings, and attributes by the thousand.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/scene/load.h"
#include "engine/xml/document.h"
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
  // Text runs: a comment does not split one, CDATA is text.
  EXPECT_EQ(a.text(), "\n  \n  hello world\n<raw>");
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

// Failure 15 of the trust review: a controller with 20 000 attributes took seconds to read
// (tinyxml2 looks up every new attribute among the earlier ones, and the reader did the same;
// the time is measured in tests/bench/reader_bench.cc). Here: all of them arrive, in order,
// with their lines, and the unknown one is named.
TEST(XmlReader, TwentyThousandAttributesArriveInOrderWithTheirLines) {
  constexpr int n = 20000;
  std::string text = "<tvsim>\n<physics dt=\"0.001\" duration=\"0.01\" plant=\"analytic\"/>\n"
                     "<analytic model=\"single_link\" name=\"arm\"/>\n<controller name=\"ctl\" type=\"pd\" body=\"arm\"";
  for (int i = 0; i < n; ++i) text += "\n p" + std::to_string(i) + "=\"" + std::to_string(i) + "\"";
  text += "/>\n</tvsim>\n";
  const auto doc = xml::Document::parse(text, "big.xml");
  const xml::Element* c = doc.root().elements()[2];
  ASSERT_EQ(c->attributes().size(), size_t(n) + 3);
  EXPECT_EQ(c->attribute("p12345")->value, "12345");
  EXPECT_EQ(c->attribute("p12345")->line, 4 + 1 + 12345);
  xml::Fields f(*c);
  (void)f.get("name"), (void)f.get("type"), (void)f.get("body");
  auto rest = f.rest();
  ASSERT_EQ(rest.size(), size_t(n));
  for (int i = 0; i < n; i += 997) EXPECT_EQ(rest[size_t(i)].attr, "p" + std::to_string(i));
  // Through the scene reader: the parameters reach the controller, which names the first
  // one it does not know at its own line.
  try {
    SceneSpec spec = parse_scene_string(text, "big.xml");
    ASSERT_EQ(spec.controllers.size(), 1u);
    EXPECT_EQ(spec.controllers[0].params.values().size(), size_t(n));
    EXPECT_EQ(spec.controllers[0].params.loc_of("p19999").line, 4 + 1 + 19999);
  } catch (const InputError& e) {
    FAIL() << e.what();
  }
}

}  // namespace
}  // namespace tvsim
