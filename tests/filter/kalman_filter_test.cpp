#include "mot3d/filter/kalman_filter.hpp"

#include <gtest/gtest.h>

#include "mot3d/filter/motion_model.hpp"

namespace mot3d {
namespace {

using Model = ConstantVelocityModel<10>;
using Filter = KalmanFilter<10, 7>;

Filter start_at(const BoxMeasurement& z, const Model& m) {
  Filter::State x0 = Filter::State::Zero();
  x0.head<7>() = z;
  return Filter(x0, m.p0);
}

TEST(KalmanFilter, OnePredictAndUpdateByHand) {
  // AB3DMOT's model: P0 = 10 (velocities 10000), Q = 1 (velocities 0.01), R = 1. Every axis decouples, so
  // the covariance algebra reduces to scalars per axis.
  const Model m;
  BoxMeasurement z0;
  z0 << 1.0, 2.0, 3.0, 0.5, 4.0, 2.0, 1.5;
  Filter kf = start_at(z0, m);
  kf.predict(m.f, m.q);
  // Velocities are 0, so the prediction stays; P(pos) = 10 + 10000 + 1, P(pos, vel) = 10000,
  // P(vel) = 10000.01, P(yaw, size) = 10 + 1.
  EXPECT_DOUBLE_EQ(kf.x()(0), 1.0);
  EXPECT_DOUBLE_EQ(kf.p()(0, 0), 10011.0);
  EXPECT_DOUBLE_EQ(kf.p()(0, 7), 10000.0);
  EXPECT_DOUBLE_EQ(kf.p()(7, 7), 10000.01);
  EXPECT_DOUBLE_EQ(kf.p()(3, 3), 11.0);

  BoxMeasurement z1 = z0;
  z1(0) += 1.0;  // moved 1 m along x
  z1(4) += 0.6;  // measured 0.6 m longer
  ASSERT_TRUE(kf.update(z1, m.h, m.r));
  // Gains: position 10011 / 10012, velocity 10000 / 10012, size 11 / 12.
  EXPECT_NEAR(kf.x()(0), 1.0 + 10011.0 / 10012.0, 1e-12);
  EXPECT_NEAR(kf.x()(7), 10000.0 / 10012.0, 1e-12);
  EXPECT_NEAR(kf.x()(4), 4.0 + 0.6 * 11.0 / 12.0, 1e-12);
  EXPECT_NEAR(kf.x()(1), 2.0, 1e-12);
  // Posterior variances: (1 - K) P for the measured state, P_v - P_pv^2 / S for the velocity.
  EXPECT_NEAR(kf.p()(0, 0), 10011.0 / 10012.0, 1e-9);
  EXPECT_NEAR(kf.p()(4, 4), 11.0 / 12.0, 1e-12);
  EXPECT_NEAR(kf.p()(7, 7), 10000.01 - 1e8 / 10012.0, 1e-6);
  EXPECT_TRUE(kf.p().isApprox(kf.p().transpose(), 1e-12));
}

TEST(KalmanFilter, PredictMovesByTheVelocity) {
  const Model m;
  Filter::State x0 = Filter::State::Zero();
  x0(7) = 1.0;
  x0(9) = -2.0;
  Filter kf(x0, m.p0);
  kf.predict(m.f, m.q);
  EXPECT_DOUBLE_EQ(kf.x()(0), 1.0);
  EXPECT_DOUBLE_EQ(kf.x()(2), -2.0);
}

TEST(KalmanFilter, RefusesNonFiniteMeasurementAndStaysUnchanged) {
  const Model m;
  Filter kf = start_at(BoxMeasurement::Ones(), m);
  const Filter before = kf;
  BoxMeasurement bad = BoxMeasurement::Ones();
  bad(2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(kf.update(bad, m.h, m.r));
  EXPECT_EQ(kf.x(), before.x());
  EXPECT_EQ(kf.p(), before.p());
}

TEST(KalmanFilter, MahalanobisOfThePredictionIsZeroAndGrowsWithTheResidual) {
  const Model m;
  Filter kf = start_at(BoxMeasurement::Ones(), m);
  const auto none = [](BoxMeasurement&) {};
  EXPECT_DOUBLE_EQ(kf.mahalanobis_squared(BoxMeasurement::Ones(), m.h, m.r, none), 0.0);
  BoxMeasurement z = BoxMeasurement::Ones();
  z(3) += 1.1;  // yaw variance 10 + R 1 = 11: d^2 = 1.21 / 11
  EXPECT_NEAR(kf.mahalanobis_squared(z, m.h, m.r, none), 1.21 / 11.0, 1e-12);
}

}  // namespace
}  // namespace mot3d
