#include "mot3d/filter/motion_model.hpp"

#include <gtest/gtest.h>

namespace mot3d {
namespace {

TEST(ConstantVelocityModel, AB3DMOTMatrices) {
  const ConstantVelocityModel<10> m;
  Eigen::Matrix<double, 10, 10> f = Eigen::Matrix<double, 10, 10>::Identity();
  f(0, 7) = f(1, 8) = f(2, 9) = 1.0;
  EXPECT_EQ(m.f, f);
  EXPECT_EQ(m.h.leftCols<7>(), (Eigen::Matrix<double, 7, 7>::Identity()));
  EXPECT_TRUE(m.h.rightCols<3>().isZero());
  EXPECT_DOUBLE_EQ(m.p0(0, 0), 10.0);
  EXPECT_DOUBLE_EQ(m.p0(7, 7), 10000.0);
  EXPECT_DOUBLE_EQ(m.q(6, 6), 1.0);
  EXPECT_DOUBLE_EQ(m.q(9, 9), 0.01);
  EXPECT_EQ(m.r, (Eigen::Matrix<double, 7, 7>::Identity()));
}

TEST(ConstantVelocityModel, AngularVelocityVariantTurnsTheYaw) {
  const ConstantVelocityModel<11> m;
  EXPECT_DOUBLE_EQ(m.f(3, 10), 1.0);
  EXPECT_DOUBLE_EQ(m.p0(10, 10), 10000.0);
  EXPECT_DOUBLE_EQ(m.q(10, 10), 0.01);
}

TEST(ConstantVelocityModel, NoiseIsConfigurable) {
  MotionNoise n;
  n.measurement_variance = 0.25;
  n.initial_velocity_variance = 4.0;
  const ConstantVelocityModel<10> m(n);
  EXPECT_DOUBLE_EQ(m.r(2, 2), 0.25);
  EXPECT_DOUBLE_EQ(m.p0(8, 8), 4.0);
}

TEST(ConstantVelocityModel, MeasurementRoundTrip) {
  const Box3D b{1, 2, 3, 0.4, 5, 6, 7};
  EXPECT_EQ(box_from_state(to_measurement(b)), b);
}

}  // namespace
}  // namespace mot3d
