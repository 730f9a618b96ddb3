// Parameter declarations (tvsim/params.h): what declare() rejects, how the accessors hold
// the code to the declarations, and that every built-in declaration is well formed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <cctype>
#include <set>
#include <sstream>

#include "engine/app/describe_cmd.h"
#include "tvsim/controller.h"
#include "tvsim/params.h"
#include "tests/read_file.h"

namespace tvsim {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using enum ParamType;

std::shared_ptr<const ParamDecls> decls() {
  return std::make_shared<const ParamDecls>(
      ParamDecls("a test controller")
          .required("Kp", Numbers, "N m/rad", "proportional gain")
          .optional("Kd", Number, "N m s/rad", "0.5", "derivative gain")
          .optional("n", Integer, "", "3", "a count")
          .optional("on", Boolean, "", "false", "a switch")
          .optional("w0", Numbers, "rad/s", "0 0 0", "initial rates")
          .count(3)
          .choice("law", {"sign", "sat"}, "sign", "switching law")
          .optional("boundary", Number, "rad/s", "", "only with law=sat")
          .optional("derived", Number, "s", "(from the plant)", "derived default")
          .optional("khat<i>_sigma", Numbers, "", "", "box half-widths"));
}

ParamMap given(std::initializer_list<std::pair<const char*, const char*>> kv) {
  ParamMap m("controller", {"scene.xml", 7});
  int line = 8;
  for (const auto& [k, v] : kv) m.set(k, {v, {"scene.xml", line++}});
  return m;
}

std::string declare_error(ParamMap m) {
  try {
    m.declare(decls());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamDecls, UnknownNameIsAnErrorAtItsLineNamingTheCaseMismatch) {
  const std::string e = declare_error(given({{"Kp", "1"}, {"kd", "2"}}));
  EXPECT_THAT(e, StartsWith("scene.xml:9: error: <controller>: unknown parameter 'kd'"));
  EXPECT_THAT(e, HasSubstr("did you mean 'Kd'?"));
  EXPECT_THAT(e, HasSubstr("known: Kp, Kd, n, on, w0, law, boundary, derived, khat<i>_sigma"));
}

TEST(ParamDecls, MalformedValuesAreErrorsAtTheirLine) {
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"Kd", "x"}})),
              StartsWith("scene.xml:9: error: <controller>: parameter 'Kd': expected a finite number, got 'x'"));
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"n", "2.5"}})), HasSubstr("parameter 'n': expected an integer"));
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"on", "maybe"}})), HasSubstr("parameter 'on': expected true or false"));
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"w0", "1 2"}})), HasSubstr("parameter 'w0': expected 3 numbers, got 2"));
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"law", "smooth"}})),
              HasSubstr("parameter 'law': expected one of sign, sat; got 'smooth'"));
  EXPECT_THAT(declare_error(given({{"Kp", "1 nan"}})), HasSubstr("parameter 'Kp': expected finite numbers"));
}

TEST(ParamDecls, MissingRequiredParameterIsAnErrorAtTheElement) {
  EXPECT_THAT(declare_error(given({{"Kd", "1"}})),
              StartsWith("scene.xml:7: error: <controller>: parameter 'Kp' missing: proportional gain"));
  EXPECT_EQ(declare_error(given({{"Kp", "1"}})), "");
}

TEST(ParamDecls, PatternNamesMatchWholeNumbersOnly) {
  EXPECT_EQ(declare_error(given({{"Kp", "1"}, {"khat0_sigma", "1"}, {"khat12_sigma", "2"}})), "");
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"khat_sigma", "1"}})), HasSubstr("unknown parameter 'khat_sigma'"));
  EXPECT_THAT(declare_error(given({{"Kp", "1"}, {"khatx_sigma", "1"}})), HasSubstr("unknown parameter 'khatx_sigma'"));
}

TEST(ParamDecls, RequiredAccessorReturnsTheDeclaredDefault) {
  ParamMap m = given({{"Kp", "2"}});
  m.declare(decls());
  EXPECT_EQ(m.number("Kd"), 0.5);
  EXPECT_EQ(m.integer("n"), 3);
  EXPECT_FALSE(m.boolean("on"));
  EXPECT_EQ(m.vec3("w0"), Eigen::Vector3d::Zero());
  EXPECT_EQ(m.string("law"), "sign");
  EXPECT_FALSE(m.has("Kd"));  // a default is not a given value
  EXPECT_THROW(m.number("boundary"), InputError);  // no default: still required when read
}

TEST(ParamDecls, ReadingAnUndeclaredNameIsAProgrammingError) {
  ParamMap m = given({{"Kp", "2"}});
  m.declare(decls());
  EXPECT_THROW(m.number("kp", 1.0), ParamDeclarationError);
  EXPECT_THROW(m.has("Ki"), ParamDeclarationError);
  try {
    m.string("mode", "full");
    FAIL();
  } catch (const ParamDeclarationError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scene.xml:7: <controller>: the code reads parameter 'mode'"));
  }
  // Undeclared maps (a plugin without declarations) read anything.
  ParamMap free = given({{"Kp", "2"}});
  EXPECT_EQ(free.number("Ki", 4.0), 4.0);
}

TEST(ParamDecls, ACodeDefaultOtherThanTheDeclaredOneIsAProgrammingError) {
  ParamMap m = given({{"Kp", "2"}});
  m.declare(decls());
  EXPECT_EQ(m.number("Kd", 0.5), 0.5);
  EXPECT_THROW(m.number("Kd", 0.4), ParamDeclarationError);
  EXPECT_THROW(m.integer("n", 4), ParamDeclarationError);
  EXPECT_THROW(m.boolean("on", true), ParamDeclarationError);
  EXPECT_THROW(m.string("law", "sat"), ParamDeclarationError);
  EXPECT_EQ(m.vec3("w0", Eigen::Vector3d::Zero()), Eigen::Vector3d::Zero());
  EXPECT_THROW(m.vec3("w0", Eigen::Vector3d(1, 0, 0)), ParamDeclarationError);
  EXPECT_THROW(m.number("boundary", 0.1), ParamDeclarationError);  // declared without a default
  EXPECT_EQ(m.number("derived", 7.0), 7.0);                         // "(...)": the code decides
  // The check holds whether or not the scene gives the value.
  ParamMap g = given({{"Kp", "2"}, {"Kd", "1"}});
  g.declare(decls());
  EXPECT_THROW(g.number("Kd", 0.4), ParamDeclarationError);
}

TEST(ParamDecls, AGivenValueThatNothingReadHasNoEffect) {
  ParamMap m = given({{"Kp", "2"}, {"boundary", "0.1"}});
  m.declare(decls());
  m.vector("Kp");
  try {
    m.reject_unread();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), StartsWith("scene.xml:9: error: <controller>: parameter 'boundary' has no effect"));
  }
}

TEST(ParamDecls, AskedRecordsEveryNameTheCodeAsksFor) {
  ParamMap m = given({{"Kp", "2"}});
  m.declare(decls());
  m.vector("Kp");
  m.has("boundary");
  m.number("Kd", 0.5);
  EXPECT_EQ(m.asked(), (std::set<std::string>{"Kp", "boundary", "Kd"}));
}

TEST(ControllerRegistry, MergeKeepsDeclarations) {
  ControllerRegistry plugin, host;
  plugin.add("a", [] { return std::unique_ptr<Controller>(); }, ParamDecls("declared"));
  plugin.add("b", [] { return std::unique_ptr<Controller>(); });
  host.add("b", [] { return std::unique_ptr<Controller>(); }, ParamDecls("replaced"));
  host.merge(plugin);
  ASSERT_TRUE(host.params("a"));
  EXPECT_EQ(host.params("a")->summary(), "declared");
  EXPECT_EQ(host.params("b"), nullptr);  // the plugin's undeclared "b" replaces the host's
}

// Every built-in declaration is well formed: unique names, a meaning, required ones
// without a default, and every literal default a value its own declaration accepts.
TEST(BuiltinDeclarations, AreWellFormedAndTheirDefaultsAreValidValues) {
  int n = 0;
  for (const DescribedType& t : builtin_types()) {
    if (!t.params) continue;
    SCOPED_TRACE(t.kind + " " + t.name);
    EXPECT_FALSE(t.params->summary().empty());
    std::set<std::string> names;
    for (const ParamDecl& d : t.params->all()) {
      SCOPED_TRACE(d.name);
      ++n;
      EXPECT_TRUE(names.insert(d.name).second) << "declared twice";
      EXPECT_FALSE(d.doc.empty());
      if (d.required) { EXPECT_EQ(d.default_value, ""); }
      if (d.type == Choice) { EXPECT_FALSE(d.choices.empty()); }
      if (!d.has_literal_default()) continue;
      std::string name = d.name;
      for (size_t p; (p = name.find('<')) != std::string::npos;) name.replace(p, name.find('>') - p + 1, "0");
      ParamMap m("x", {"f.xml", 1});
      m.set(name, {d.default_value, {"f.xml", 2}});
      for (const ParamDecl& r : t.params->all())
        if (r.required && r.name != d.name) {
          std::string v = r.type == Choice ? r.choices.front() : "1";
          for (int i = 1; i < r.count; ++i) v += " 1";  // numbers of a fixed count
          m.set(r.name, {v, {"f.xml", 3}});
        }
      EXPECT_NO_THROW(m.declare(t.params)) << "default '" << d.default_value << "'";
    }
  }
  EXPECT_GT(n, 100);
}

}  // namespace
}  // namespace tvsim

namespace tvsim {
namespace {

using tvsim::testing::read_file;

// docs/parameters.md is what `tvsim describe --markdown` prints.
TEST(ParametersDoc, IsGeneratedFromTheDeclarations) {
  const std::string path = std::string(TVSIM_SOURCE_DIR) + "/docs/parameters.md";
  EXPECT_EQ(read_file(path), parameters_markdown())
      << path << " is stale: regenerate it with `build/tvsim describe --markdown > docs/parameters.md`";
}

// Every parameter the hand-written docs give a built-in controller in an example
// (<controller type="T" name="value" .../> or its <param name="..."/> children) is one T
// declares: the README and scenes/README.md cannot show a parameter that does not exist.
TEST(ParametersDoc, ExamplesInTheReadmesUseDeclaredParameters) {
  ControllerRegistry reg;
  for (const DescribedType& t : builtin_types())
    if (t.kind == "controller") reg.add(t.name, [] { return std::unique_ptr<Controller>(); }, *t.params);
  int checked = 0;
  for (const char* doc : {"/README.md", "/scenes/README.md"}) {
    const std::string text = read_file(std::string(TVSIM_SOURCE_DIR) + doc);
    ASSERT_FALSE(text.empty()) << doc;
    for (size_t at = text.find("<controller"); at != std::string::npos; at = text.find("<controller", at + 1)) {
      const size_t tag_end = text.find('>', at);
      if (tag_end == std::string::npos) break;
      const bool self_closing = text[tag_end - 1] == '/';
      const std::string attrs = text.substr(at + 11, tag_end - at - 11);
      const size_t close = self_closing ? tag_end : text.find("</controller>", tag_end);
      const std::string body = close == std::string::npos ? "" : text.substr(tag_end, close - tag_end);
      std::map<std::string, std::string> a;  // name="value" pairs of the start tag
      for (size_t q = attrs.find("=\""); q != std::string::npos; q = attrs.find("=\"", q + 2)) {
        size_t b = q;
        while (b > 0 && (std::isalnum(static_cast<unsigned char>(attrs[b - 1])) || attrs[b - 1] == '_')) --b;
        const size_t v_end = attrs.find('"', q + 2);
        if (v_end == std::string::npos) break;
        a[attrs.substr(b, q - b)] = attrs.substr(q + 2, v_end - q - 2);
        q = v_end - 1;
      }
      if (!a.count("type") || !reg.params(a["type"])) continue;  // a plugin's type, or not an example
      std::vector<std::string> names;
      for (const auto& [k, v] : a)
        if (k != "name" && k != "type" && k != "body" && k != "period") names.push_back(k);
      for (size_t p = body.find("<param name=\""); p != std::string::npos; p = body.find("<param name=\"", p + 1)) {
        const size_t v = p + 13;
        names.push_back(body.substr(v, body.find('"', v) - v));
      }
      for (const auto& n : names) {
        EXPECT_TRUE(reg.params(a["type"])->find(n)) << doc << ": <controller type=\"" << a["type"]
                                                    << "\"> has no parameter '" << n << "'";
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

// The same for the scene elements the docs show (<tank .../>, <sensor .../>, ...): every
// attribute but name, body and link is a parameter the kind declares (the element catalog).
TEST(ParametersDoc, ElementExamplesInTheReadmesUseDeclaredParameters) {
  int checked = 0;
  for (const char* doc : {"/README.md", "/scenes/README.md"}) {
    const std::string text = read_file(std::string(TVSIM_SOURCE_DIR) + doc);
    for (const DescribedType& t : builtin_types()) {
      if (t.kind != "element") continue;
      const std::string open = "<" + t.name + " ";
      for (size_t at = text.find(open); at != std::string::npos; at = text.find(open, at + 1)) {
        const size_t tag_end = text.find('>', at);
        if (tag_end == std::string::npos) break;
        const std::string attrs = text.substr(at + open.size(), tag_end - at - open.size());
        for (size_t q = attrs.find("=\""); q != std::string::npos; q = attrs.find("=\"", q + 2)) {
          size_t b = q;
          while (b > 0 && (std::isalnum(static_cast<unsigned char>(attrs[b - 1])) || attrs[b - 1] == '_')) --b;
          const std::string name = attrs.substr(b, q - b);
          const size_t v_end = attrs.find('"', q + 2);
          if (v_end == std::string::npos) break;
          q = v_end - 1;
          if (name == "name" || name == "body" || name == "link") continue;
          EXPECT_TRUE(t.params->find(name)) << doc << ": <" << t.name << "> has no parameter '" << name << "'";
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 20);
}

}  // namespace
}  // namespace tvsim
