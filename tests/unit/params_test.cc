#include "tvsim/params.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace tvsim {
namespace {

ParamMap make() {
  ParamMap m("controller", {"scene.xml", 7});
  m.set("kp", {"100", {"scene.xml", 8}});
  m.set("bad", {"1e999", {"scene.xml", 9}});
  m.set("v", {"1 2, 3", {"scene.xml", 10}});
  m.set("I", {"10 1 0 15 2 20", {"scene.xml", 11}});
  return m;
}

TEST(ParamMap, TypedValuesAndTheirLines) {
  ParamMap m = make();
  EXPECT_EQ(m.number("kp"), 100.0);
  EXPECT_EQ(m.vec3("v"), Eigen::Vector3d(1, 2, 3));
  Eigen::Matrix3d I = m.mat3("I");
  EXPECT_EQ(I(0, 1), 1.0);
  EXPECT_EQ(I(1, 0), 1.0);
  EXPECT_EQ(I(2, 1), 2.0);
  EXPECT_EQ(m.number("absent", 3.5), 3.5);
}

TEST(ParamMap, ErrorsNameFileLineElementAndParameter) {
  ParamMap m = make();
  try {
    m.number("bad");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("scene.xml:9: error: <controller>: parameter 'bad'"));
  }
  try {
    m.number("missing");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::StartsWith("scene.xml:7: error: <controller>: parameter 'missing'"));
  }
  EXPECT_THROW(m.vector("v", 2), InputError);
  EXPECT_THROW(m.positive("v"), InputError);
}

TEST(ParamMap, UnreadParametersAreRejected) {
  ParamMap m = make();
  m.number("kp");
  m.vec3("v");
  m.mat3("I");
  try {
    m.reject_unread();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("scene.xml:9: error: <controller>: unknown parameter 'bad'"));
  }
}

TEST(ParseNumber, IsStrict) {
  EXPECT_EQ(parse_number(" 2.5 "), 2.5);
  EXPECT_FALSE(parse_number("nan"));
  EXPECT_FALSE(parse_number("inf"));
  EXPECT_FALSE(parse_number("3x"));
  EXPECT_FALSE(parse_number(""));
  EXPECT_FALSE(parse_number("1e999"));
}

}  // namespace
}  // namespace tvsim
