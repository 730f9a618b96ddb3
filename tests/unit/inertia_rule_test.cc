// The one rule for inertia tensors (engine/core/inertia.h) against closed forms, and the
// scene reader applying it as written.
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tvsim/error.h"
#include "engine/core/inertia.h"
#include "engine/scene/load.h"

namespace tvsim {
namespace {

Mat3 rotated(const Vec3& moments) {
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  return R * moments.asDiagonal() * R.transpose();
}

// A thin disk (m = 2 kg, r = 0.3 m) is the equality case I1 + I2 = I3: m r^2/4, m r^2/4,
// m r^2/2. Rotated, its tensor carries round-off, and the rule accepts it and gives back
// the closed-form principal moments.
TEST(InertiaRule, APlanarBodyRotatedIsAcceptedWithItsClosedFormMoments) {
  const double m = 2, r = 0.3;
  const Vec3 disk(m * r * r / 4, m * r * r / 4, m * r * r / 2);
  const InertiaCheck c = check_inertia(rotated(disk));
  EXPECT_TRUE(c.ok) << c.why;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.moments[i], disk[i], 1e-15) << i;
  // A solid box 0.1 x 0.2 x 0.3 m of 3 kg: m/12 (b^2 + c^2) etc., ascending.
  const double a = 0.1, b = 0.2, h = 0.3;
  const Vec3 box(3.0 / 12 * (b * b + h * h), 3.0 / 12 * (a * a + h * h), 3.0 / 12 * (a * a + b * b));
  const InertiaCheck cb = check_inertia(rotated(box));
  EXPECT_TRUE(cb.ok) << cb.why;
  EXPECT_NEAR(cb.moments[0], box[2], 1e-15);
  EXPECT_NEAR(cb.moments[2], box[0], 1e-15);
}

// The tolerance kInertiaTolerance (1e-9 of the moments' sum) separates round-off from a
// tensor no body has.
TEST(InertiaRule, TheTriangleInequalityHoldsToTheToleranceAndNoFurther) {
  EXPECT_TRUE(check_inertia(Vec3(1, 1, 2 * (1 + 1e-12)).asDiagonal()).ok);
  const InertiaCheck bad = check_inertia(Vec3(1, 1, 2 * (1 + 1e-6)).asDiagonal());
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.why.find("triangle inequality"), std::string::npos) << bad.why;
  EXPECT_NE(bad.why.find("kg m^2"), std::string::npos) << bad.why;
}

TEST(InertiaRule, AsymmetricIndefiniteAndNonFiniteTensorsAreRefused) {
  Mat3 I = Vec3(1, 1, 1).asDiagonal();
  I(0, 1) = 1e-12;  // round-off
  EXPECT_TRUE(check_inertia(I).ok);
  I(0, 1) = 1e-6;
  EXPECT_NE(check_inertia(I).why.find("not symmetric"), std::string::npos);
  EXPECT_NE(check_inertia(Vec3(1, -1, 1).asDiagonal()).why.find("not positive definite"), std::string::npos);
  EXPECT_NE(check_inertia(Vec3(1, 0, 1).asDiagonal()).why.find("not positive definite"), std::string::npos);
  I = Vec3(1, 1, 1).asDiagonal();
  I(2, 2) = std::nan("");
  EXPECT_NE(check_inertia(I).why.find("not finite"), std::string::npos);
}

// ixx ixy ixz iyy iyz izz, written with every digit.
std::string fmt_inertia(const Mat3& I) {
  char b[256];
  std::snprintf(b, sizeof b, "%.17g %.17g %.17g %.17g %.17g %.17g", I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2));
  return b;
}

std::string one_link(const std::string& inertial) {
  return "<tvsim>\n<physics dt=\"0.001\" duration=\"0.01\"/>\n<multibody name=\"arm\">\n<link name=\"l1\">"
         "<joint name=\"j1\" type=\"revolute\" axis=\"0 0 1\"/>\n<inertial mass=\"2\" " + inertial +
         "/>\n</link>\n</multibody>\n</tvsim>\n";
}

// The scene reader applies the same rule: the rotated disk given as a full tensor loads,
// a tensor 1e-6 past the triangle inequality is refused at its line.
TEST(InertiaRule, TheSceneReaderAppliesTheRule) {
  const Mat3 I = rotated(Vec3(0.045, 0.045, 0.09));
  const std::string full = fmt_inertia(I);
  EXPECT_NO_THROW(parse_scene_string(one_link("inertia=\"" + full + "\""), "disk.xml"));
  try {
    parse_scene_string(one_link("diag=\"1 1 2.000002\""), "flat.xml");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("flat.xml:5: error: <inertial>"), std::string::npos) << msg;
    EXPECT_NE(msg.find("triangle inequality"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace tvsim
