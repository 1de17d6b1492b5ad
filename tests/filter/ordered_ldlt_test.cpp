#include "mot3d/filter/ordered_ldlt.hpp"

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Cholesky>

namespace mot3d {
namespace {

using Square = Eigen::Matrix<double, 7, 7>;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// Symmetric 7 x 7 matrices of the kinds an innovation covariance and its degenerate cousins are:
/// positive definite of every conditioning and scale, with a dominant diagonal (pivoting that rarely moves)
/// or not, with repeated diagonal values (pivot ties), indefinite, singular, zero.
Square random_symmetric(std::mt19937& rng, int kind) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, 7, 7> a;
  for (int i = 0; i < 49; ++i) a.data()[i] = u(rng);
  const double scale = std::pow(10.0, 6.0 * u(rng));
  switch (kind % 6) {
    case 0:  // well conditioned, the filter's own kind: P block + I
      return scale * (a * a.transpose()) + Square::Identity();
    case 1:  // ill conditioned
      return a * a.transpose() + 1e-9 * Square::Identity();
    case 2: {  // equal diagonal entries: the pivot search's ties
      Square s = a * a.transpose();
      s.diagonal().setConstant(s.diagonal().maxCoeff() + 1.0);
      return s;
    }
    case 3:  // indefinite
      return a + a.transpose();
    case 4: {  // rank deficient
      const Eigen::Matrix<double, 7, 3> b = a.leftCols<3>();
      return b * b.transpose();
    }
    default:  // zero rows and columns now and then
      Square s = a * a.transpose() + Square::Identity();
      if (rng() % 2 == 0) {
        const int z = static_cast<int>(rng() % 7);
        s.row(z).setZero();
        s.col(z).setZero();
      }
      return s;
  }
}

TEST(OrderedLdlt, EqualsEigensLdltToTheBit) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
#ifdef NDEBUG
  const int trials = 200000;
#else
  const int trials = 20000;
#endif
  for (int trial = 0; trial < trials; ++trial) {
    const Square s = random_symmetric(rng, trial);
    const Eigen::LDLT<Square> eigen(s);
    detail::OrderedLdlt<7> ours;
    const bool ok = ours.compute(s);
    ASSERT_EQ(ok, eigen.info() == Eigen::Success && eigen.isPositive()) << "trial " << trial;
    // The filter's expression, solve(pht.transpose()).transpose(): Eigen solves the transposed (row-major)
    // right-hand side by another path than a column-major one.
    Eigen::Matrix<double, 10, 7> bt;
    for (int i = 0; i < 70; ++i) bt.data()[i] = trial % 11 == 0 && i % 9 == 0 ? -0.0 : u(rng);
    const Eigen::Matrix<double, 10, 7> expected = eigen.solve(bt.transpose()).transpose();
    Eigen::Matrix<double, 10, 7> got = bt;
    ours.solve_transposed(got);
    for (int i = 0; i < 70; ++i) {
      ASSERT_TRUE(same_bits(got.data()[i], expected.data()[i]) ||
                  (std::isnan(got.data()[i]) && std::isnan(expected.data()[i])))
          << "trial " << trial << " entry " << i << ": " << std::hexfloat << got.data()[i] << " vs "
          << expected.data()[i];
    }
  }
}

TEST(OrderedLdlt, EqualsEigensSolveForElevenColumnsToo) {
  // The angular-velocity state has 11 entries, so its gain solves 11 right-hand sides.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 5000; ++trial) {
    const Square s = random_symmetric(rng, trial % 2 == 0 ? 0 : 2);
    const Eigen::LDLT<Square> eigen(s);
    detail::OrderedLdlt<7> ours;
    ASSERT_TRUE(ours.compute(s));
    Eigen::Matrix<double, 11, 7> bt;
    for (int i = 0; i < 77; ++i) bt.data()[i] = u(rng);
    const Eigen::Matrix<double, 11, 7> expected = eigen.solve(bt.transpose()).transpose();
    ours.solve_transposed(bt);
    for (int i = 0; i < 77; ++i) ASSERT_TRUE(same_bits(bt.data()[i], expected.data()[i])) << trial << " " << i;
  }
}

TEST(OrderedLdlt, ZeroMatrixAsEigen) {
  detail::OrderedLdlt<7> ours;
  const Eigen::LDLT<Square> eigen(Square::Zero());
  EXPECT_EQ(ours.compute(Square::Zero()), eigen.info() == Eigen::Success && eigen.isPositive());
  Eigen::Matrix<double, 10, 7> b = Eigen::Matrix<double, 10, 7>::Ones();
  ours.solve_transposed(b);
  EXPECT_TRUE(b.isZero(0.0));
}

}  // namespace
}  // namespace mot3d
