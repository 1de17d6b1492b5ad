#include "mot3d/geometry/box3d.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace mot3d {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Box3D, CornersBevAtZeroYawAreCounterClockwiseFromFrontLeft) {
  const Box3D b{1.0, 0.0, 2.0, 0.0, 4.0, 2.0, 1.5};
  const auto c = corners_bev(b);
  EXPECT_DOUBLE_EQ(c[0].x(), 3.0);
  EXPECT_DOUBLE_EQ(c[0].y(), 3.0);
  EXPECT_DOUBLE_EQ(c[1].x(), -1.0);
  EXPECT_DOUBLE_EQ(c[1].y(), 3.0);
  EXPECT_DOUBLE_EQ(c[2].x(), -1.0);
  EXPECT_DOUBLE_EQ(c[2].y(), 1.0);
  EXPECT_DOUBLE_EQ(c[3].x(), 3.0);
  EXPECT_DOUBLE_EQ(c[3].y(), 1.0);
}

TEST(Box3D, YawTurnsTheLengthAxisTowardsMinusZ) {
  // KITTI: rot_y = +pi/2 points the box's length along -z (a car driving towards the camera).
  const Box3D b{0.0, 0.0, 0.0, kPi / 2, 4.0, 2.0, 1.5};
  const auto c = corners_3d(b);
  EXPECT_NEAR(c[0].x(), 1.0, 1e-12);  // +l/2 along (cos, -sin) = (0, -1); +w/2 along (sin, cos) = (1, 0)
  EXPECT_NEAR(c[0].z(), -2.0, 1e-12);
  EXPECT_DOUBLE_EQ(c[0].y(), 0.0);
  EXPECT_DOUBLE_EQ(c[4].y(), -1.5);  // top face is at y - h
}

TEST(Box3D, Corners3dBottomFaceMatchesCornersBev) {
  const Box3D b{0.3, 1.6, 12.0, 0.7, 4.2, 1.7, 1.5};
  const auto c3 = corners_3d(b);
  const auto cb = corners_bev(b);
  // Same four points (the BEV list starts elsewhere but is the same set).
  for (const auto& p : cb) {
    bool found = false;
    for (int i = 0; i < 4; ++i) found |= std::abs(c3[i].x() - p.x()) < 1e-12 && std::abs(c3[i].z() - p.y()) < 1e-12;
    EXPECT_TRUE(found);
  }
}

TEST(Box3D, CentreIsHalfAHeightAboveTheBottom) {
  const Box3D b{1, 2, 3, 0, 4, 2, 1.5};
  EXPECT_DOUBLE_EQ(b.centre().y(), 1.25);
  EXPECT_DOUBLE_EQ(b.volume(), 12.0);
}

TEST(WrapAngle, KeepsAnglesInHalfOpenRange) {
  EXPECT_DOUBLE_EQ(wrap_angle(0.5), 0.5);
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), -kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), -kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(7 * kPi + 0.25), -kPi + 0.25, 1e-9);
  for (double a = -50.0; a < 50.0; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GE(w, -kPi);
    EXPECT_LT(w, kPi);
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-9);
  }
  EXPECT_TRUE(std::isnan(wrap_angle(std::nan(""))));
}

TEST(Box3D, ValidityRejectsNonFiniteAndNegativeSizes) {
  EXPECT_TRUE(is_valid(Box3D{0, 0, 0, 0, 1, 1, 1}));
  EXPECT_TRUE(is_valid(Box3D{0, 0, 0, 0, 0, 0, 0}));
  EXPECT_FALSE(is_valid(Box3D{0, 0, 0, 0, -1, 1, 1}));
  EXPECT_FALSE(is_valid(Box3D{std::nan(""), 0, 0, 0, 1, 1, 1}));
  EXPECT_FALSE(is_valid(Box3D{0, 0, 0, INFINITY, 1, 1, 1}));
}

}  // namespace
}  // namespace mot3d
