#include "mot3d/filter/kalman_filter.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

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

/// The dense filter as KalmanFilter computed it before it used structure, expression for expression
/// (Eigen's evaluation, and so the rounding, depends on the expression: `p = A * p * B + C` aliases and goes
/// through a temporary, `p_new = A * p * B + C` accumulates in place), the oracle of the structured one.
struct DenseFilter {
  Filter::State x;
  Filter::StateCov p;
  void predict(const Model& m) {
    x = m.f * x;
    p = m.f * p * m.f.transpose() + m.q;
  }
  void update(const BoxMeasurement& z, const Model& m) {
    const BoxMeasurement y = z - m.h * x;
    const Eigen::Matrix<double, 7, 7> s = m.h * p * m.h.transpose() + m.r;
    const Eigen::LDLT<Eigen::Matrix<double, 7, 7>> ldlt(s);
    const Eigen::Matrix<double, 10, 7> pht = p * m.h.transpose();
    const Eigen::Matrix<double, 10, 7> k = ldlt.solve(pht.transpose()).transpose();
    const Filter::State x_new = x + k * y;
    const Filter::StateCov i_kh = Filter::StateCov::Identity() - k * m.h;
    const Filter::StateCov p_new = i_kh * p * i_kh.transpose() + k * m.r * k.transpose();
    x = x_new;
    p = p_new;
  }
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

TEST(KalmanFilter, StructuredProductsEqualTheDenseOnesToTheBit) {
  // The constant-velocity F and H = [I 0] take the structured path; it must reproduce the dense products
  // exactly (AB3DMOT's output depends on it), signs of zero included, over random states and covariances.
  const Model m;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 200; ++trial) {
    Filter::State x0;
    for (int i = 0; i < 10; ++i) x0(i) = trial % 7 == 0 && i == 3 ? -0.0 : u(rng);  // a -0 yaw now and then
    for (int i = 4; i < 7; ++i) x0(i) = std::abs(x0(i)) + 0.5;                      // sizes are positive
    Eigen::Matrix<double, 10, 10> a;
    for (int i = 0; i < 100; ++i) a.data()[i] = u(rng);
    const Filter::StateCov p0 = a * a.transpose() + Filter::StateCov::Identity();
    Filter kf(x0, p0);
    DenseFilter dense{x0, p0};
    for (int step = 0; step < 5; ++step) {
      kf.predict(m.f, m.q);
      dense.predict(m);
      for (int i = 0; i < 10; ++i) ASSERT_TRUE(same_bits(kf.x()(i), dense.x(i))) << trial << " predicted x " << i;
      for (int i = 0; i < 100; ++i) {
        ASSERT_TRUE(same_bits(kf.p().data()[i], dense.p.data()[i]))
            << trial << " predicted P " << i << ": " << kf.p().data()[i] << " vs " << dense.p.data()[i];
      }
      BoxMeasurement z;
      for (int i = 0; i < 7; ++i) z(i) = dense.x(i) + 0.1 * u(rng);
      if (step == 2) z(3) = -0.0;
      ASSERT_TRUE(kf.update(z, m.h, m.r));
      dense.update(z, m);
      for (int i = 0; i < 10; ++i) ASSERT_TRUE(same_bits(kf.x()(i), dense.x(i))) << trial << " x " << i;
      for (int i = 0; i < 100; ++i) {
        ASSERT_TRUE(same_bits(kf.p().data()[i], dense.p.data()[i]))
            << trial << " P " << i << ": " << std::hexfloat << kf.p().data()[i] << " vs " << dense.p.data()[i];
      }
    }
  }
}

/// A model whose P0, Q and R are diagonal with entries drawn from `variance` (R's kept positive, so that S
/// is positive definite).
template <typename Variance>
Model diagonal_model(Variance&& variance) {
  Model m;
  for (int i = 0; i < 10; ++i) {
    m.p0(i, i) = variance();
    m.q(i, i) = variance();
  }
  for (int i = 0; i < 7; ++i) m.r(i, i) = variance() + 1e-9;
  return m;
}

TEST(KalmanFilter, PatternedCovariancesTakeTheStructuredGainWithTheDenseBits) {
  // Diagonal P0, Q and R of every scale (zeros too), random runs of hits and misses: every covariance
  // keeps the position-velocity pattern, takes structured_gain(), and gives the dense gain's bits and
  // Eigen's expressions' filter bit for bit.
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::uniform_real_distribution<double> exponent(-12.0, 12.0);
  const auto variance = [&] { return rng() % 9 == 0 ? 0.0 : std::pow(10.0, exponent(rng)); };
  int structured = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Model m = diagonal_model(variance);
    const Filter::Sensor sensor(m.h, m.r);
    Filter::State x0;
    for (int i = 0; i < 10; ++i) x0(i) = u(rng);
    Filter kf(x0, m.p0);
    DenseFilter dense{x0, m.p0};
    for (int step = 0; step < 12; ++step) {
      if (step > 0 || trial % 2 == 0) {  // an update straight after birth now and then
        kf.predict(m.f, m.q);
        dense.predict(m);
      }
      if (rng() % 4 == 0) continue;  // a miss
      Filter::Gain fast, slow;
      ASSERT_TRUE(Filter::structured_gain(kf.p(), sensor, fast)) << trial << " step " << step;
      ASSERT_TRUE(Filter::dense_gain(kf.p(), sensor, slow));
      for (int i = 0; i < 70; ++i) ASSERT_TRUE(same_bits(fast.k.data()[i], slow.k.data()[i])) << trial << " K " << i;
      for (int i = 0; i < 100; ++i) {
        ASSERT_TRUE(same_bits(fast.p.data()[i], slow.p.data()[i]))
            << trial << " step " << step << " P " << i << ": " << std::hexfloat << fast.p.data()[i] << " vs "
            << slow.p.data()[i];
      }
      ++structured;
      BoxMeasurement z;
      for (int i = 0; i < 7; ++i) z(i) = dense.x(i) + u(rng);
      ASSERT_TRUE(kf.update(z, sensor));
      dense.update(z, m);
      for (int i = 0; i < 10; ++i) ASSERT_TRUE(same_bits(kf.x()(i), dense.x(i))) << trial << " x " << i;
      for (int i = 0; i < 100; ++i) ASSERT_TRUE(same_bits(kf.p().data()[i], dense.p.data()[i])) << trial << " P " << i;
    }
  }
  EXPECT_GT(structured, 2000);
}

TEST(KalmanFilter, ACovarianceOffThePatternTakesTheDenseGain) {
  const Model m;
  const Filter::Sensor sensor(m.h, m.r);
  Filter::StateCov p = m.p0;
  Filter::Gain g;
  ASSERT_TRUE(Filter::structured_gain(p, sensor, g));
  p(0, 1) = p(1, 0) = 0.5;  // two measured entries correlated
  EXPECT_FALSE(Filter::structured_gain(p, sensor, g));
  p = m.p0;
  p(0, 7) = p(7, 0) = p(1, 7) = p(7, 1) = 0.5;  // one velocity paired with two positions
  EXPECT_FALSE(Filter::structured_gain(p, sensor, g));
  p = m.p0;
  p(0, 7) = 0.5;  // a pair on one side of the diagonal only
  EXPECT_FALSE(Filter::structured_gain(p, sensor, g));
  p = m.p0;
  p(8, 8) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(Filter::structured_gain(p, sensor, g));
  Filter::MeasurementCov r = m.r;
  r(2, 3) = r(3, 2) = 0.1;  // correlated measurement noise
  EXPECT_FALSE(Filter::structured_gain(m.p0, Filter::Sensor(m.h, r), g));
  // gain() still answers for each, through the dense path.
  p = m.p0;
  p(0, 1) = p(1, 0) = 0.5;
  Filter::Gain dense;
  ASSERT_TRUE(Filter::gain(p, sensor, g));
  ASSERT_TRUE(Filter::dense_gain(p, sensor, dense));
  EXPECT_EQ(std::memcmp(g.p.data(), dense.p.data(), sizeof(double) * 100), 0);
  EXPECT_EQ(std::memcmp(g.k.data(), dense.k.data(), sizeof(double) * 70), 0);
}

TEST(KalmanFilter, CovariancesTurnedByEgoMotionTakeTheDenseGainWithEigensBits) {
  // Ego motion turns the centre and velocity blocks of P about the vertical axis: x-z and vx-vz mix, the
  // other entries stay on the diagonal, so P is three quarters zeros, and the dense gain skips the zero
  // terms of its products. Random turns between hits and misses, zero variances now and then, and a -0
  // measurement: the filter through gain() equals Eigen's expressions bit for bit.
  std::mt19937 rng(47);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0);
  const auto variance = [&] { return rng() % 9 == 0 ? 0.0 : std::pow(10.0, exponent(rng)); };
  const auto turn = [&](Filter::StateCov& p) {
    const double yaw = u(rng);
    Filter::StateCov j = Filter::StateCov::Identity();
    for (const int b : {0, 7}) {
      j(b, b) = std::cos(yaw);
      j(b, b + 2) = std::sin(yaw);
      j(b + 2, b) = -std::sin(yaw);
      j(b + 2, b + 2) = std::cos(yaw);
    }
    p = j * p * j.transpose();
  };
  int dense = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Model m = diagonal_model(variance);
    const Filter::Sensor sensor(m.h, m.r);
    Filter::State x0;
    for (int i = 0; i < 10; ++i) x0(i) = u(rng);
    Filter kf(x0, m.p0);
    DenseFilter reference{x0, m.p0};
    for (int step = 0; step < 10; ++step) {
      kf.predict(m.f, m.q);
      reference.predict(m);
      if (step % 3 != 2) {
        Filter::StateCov p = kf.p();
        turn(p);
        kf = Filter(kf.x(), p);
        reference.p = p;
      }
      if (rng() % 4 == 0) continue;  // a miss
      Filter::Gain unused;
      if (!Filter::structured_gain(kf.p(), sensor, unused)) ++dense;
      BoxMeasurement z;
      for (int i = 0; i < 7; ++i) z(i) = reference.x(i) + u(rng);
      if (step == 4) z(0) = -0.0;
      ASSERT_TRUE(kf.update(z, sensor));
      reference.update(z, m);
      for (int i = 0; i < 10; ++i) ASSERT_TRUE(same_bits(kf.x()(i), reference.x(i))) << trial << " x " << i;
      for (int i = 0; i < 100; ++i) {
        ASSERT_TRUE(same_bits(kf.p().data()[i], reference.p.data()[i]))
            << trial << " step " << step << " P " << i << ": " << std::hexfloat << kf.p().data()[i] << " vs "
            << reference.p.data()[i];
      }
    }
  }
  EXPECT_GT(dense, 1500);
}

TEST(KalmanFilter, AGeneralTransitionTakesTheDenseProducts) {
  // F with a coefficient that is not 1 (a real time step) and a chained coupling: the dense path.
  Model m;
  m.f(0, 7) = 0.1;
  m.f(7, 8) = 1.0;  // velocity 7 gains 8, and position 0 gains 7: a chain, not a plain coupling
  Filter::State x0 = Filter::State::Constant(1.0);
  Filter kf(x0, m.p0);
  DenseFilter dense{x0, m.p0};
  kf.predict(m.f, m.q);
  dense.predict(m);
  EXPECT_EQ(kf.x(), dense.x);
  EXPECT_EQ(kf.p(), dense.p);
  EXPECT_DOUBLE_EQ(kf.x()(0), 1.1);
}

TEST(KalmanFilter, AGainDependsOnTheCovarianceAloneAndAppliesAsUpdateDoes) {
  // Two filters with the same P and different states and measurements: one Gain serves both, and
  // gain() + apply() is update() bit for bit (the tracker reuses gains by covariance).
  const Model m;
  const Filter::Sensor sensor(m.h, m.r);
  const Filter::Transition transition(m.f, m.q);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int trial = 0; trial < 100; ++trial) {
    Filter::State xa, xb;
    for (int i = 0; i < 10; ++i) {
      xa(i) = u(rng);
      xb(i) = u(rng);
    }
    Filter a(xa, m.p0), b(xb, m.p0), reference(xa, m.p0);
    for (int step = 0; step < 4; ++step) {
      a.predict(transition);
      b.predict(transition);
      reference.predict(transition);
      BoxMeasurement za, zb;
      for (int i = 0; i < 7; ++i) {
        za(i) = a.x()(i) + u(rng);
        zb(i) = b.x()(i) + u(rng);
      }
      Filter::Gain g;
      ASSERT_TRUE(Filter::gain(a.p(), sensor, g));
      ASSERT_TRUE(a.apply(za, sensor, g));
      ASSERT_TRUE(b.apply(zb, sensor, g));  // b's P equals a's: the same gain
      ASSERT_TRUE(reference.update(za, sensor));
      ASSERT_EQ(std::memcmp(a.x().data(), reference.x().data(), sizeof(double) * 10), 0) << trial;
      ASSERT_EQ(std::memcmp(a.p().data(), reference.p().data(), sizeof(double) * 100), 0) << trial;
      ASSERT_EQ(std::memcmp(a.p().data(), b.p().data(), sizeof(double) * 100), 0) << trial;
    }
  }
}

}  // namespace
}  // namespace mot3d
