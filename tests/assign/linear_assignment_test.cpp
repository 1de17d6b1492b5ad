#include "mot3d/assign/linear_assignment.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

namespace mot3d {
namespace {

double total(const std::vector<double>& c, int cols, const std::vector<int>& r2c) {
  double t = 0;
  for (std::size_t r = 0; r < r2c.size(); ++r) {
    if (r2c[r] >= 0) t += c[r * cols + r2c[r]];
  }
  return t;
}

/// Minimum total over every injective map of the smaller side into the larger.
double brute_force_min(const std::vector<double>& c, int rows, int cols) {
  const int k = std::min(rows, cols);
  std::vector<int> perm(std::max(rows, cols));
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double t = 0;
    for (int i = 0; i < k; ++i) t += rows <= cols ? c[i * cols + perm[i]] : c[perm[i] * cols + i];
    best = std::min(best, t);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

void expect_valid(const std::vector<int>& r2c, int rows, int cols) {
  std::vector<int> seen(cols, 0);
  int assigned = 0;
  for (int r = 0; r < rows; ++r) {
    if (r2c[r] < 0) continue;
    ASSERT_LT(r2c[r], cols);
    EXPECT_EQ(seen[r2c[r]]++, 0) << "column used twice";
    ++assigned;
  }
  EXPECT_EQ(assigned, std::min(rows, cols));
}

TEST(LinearAssignment, ScipyDocumentationExample) {
  const std::vector<double> c{4, 1, 3, 2, 0, 5, 3, 2, 2};
  const std::vector<int> r2c = linear_sum_assignment({c.data(), 3, 3});
  EXPECT_EQ(r2c, (std::vector<int>{1, 0, 2}));
  EXPECT_DOUBLE_EQ(total(c, 3, r2c), 5.0);
}

TEST(LinearAssignment, MatchesBruteForceOnRandomRectangularMatrices) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> size(1, 6);
  LinearAssignmentSolver solver;  // reused across problems of every shape
  for (int trial = 0; trial < 600; ++trial) {
    const int rows = size(rng), cols = size(rng);
    std::vector<double> c(rows * cols);
    for (double& v : c) v = trial % 3 == 0 ? std::round(u(rng) * 3) : u(rng);  // integer costs give ties
    std::vector<int> r2c(rows);
    ASSERT_TRUE(solver.solve({c.data(), rows, cols}, false, r2c));
    expect_valid(r2c, rows, cols);
    EXPECT_NEAR(total(c, cols, r2c), brute_force_min(c, rows, cols), 1e-12) << rows << "x" << cols;
    // Maximising c is minimising -c.
    std::vector<double> neg(c.size());
    std::transform(c.begin(), c.end(), neg.begin(), [](double v) { return -v; });
    ASSERT_TRUE(solver.solve({c.data(), rows, cols}, true, r2c));
    EXPECT_NEAR(-total(c, cols, r2c), brute_force_min(neg, rows, cols), 1e-12);
  }
}

TEST(LinearAssignment, EmptyAndForbidden) {
  LinearAssignmentSolver solver;
  std::vector<int> none;
  EXPECT_TRUE(solver.solve({nullptr, 0, 5}, false, none));
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::vector<double> c{kInf, 1, kInf, kInf};  // row 1 cannot be assigned at all
  std::vector<int> r2c(2);
  EXPECT_FALSE(solver.solve({c.data(), 2, 2}, false, r2c));
  EXPECT_EQ(r2c, (std::vector<int>{-1, -1}));
  const std::vector<double> ok{kInf, 1, 2, kInf};
  EXPECT_TRUE(solver.solve({ok.data(), 2, 2}, false, r2c));
  EXPECT_EQ(r2c, (std::vector<int>{1, 0}));
}

TEST(GreedyAssignment, TakesTheBestPairFirst) {
  // Greedy takes (0,0)=0.9 first, leaving (1,1)=0.1; the optimum would be 0.8 + 0.8.
  const std::vector<double> a{0.9, 0.8, 0.8, 0.1};
  std::vector<int> r2c(2), scratch;
  greedy_assignment({a.data(), 2, 2}, true, r2c, scratch);
  EXPECT_EQ(r2c, (std::vector<int>{0, 1}));
  LinearAssignmentSolver solver;
  solver.solve({a.data(), 2, 2}, true, r2c);
  EXPECT_EQ(r2c, (std::vector<int>{1, 0}));
}

TEST(GreedyAssignment, TiesGoToTheLowerIndexAndShapesAreRespected) {
  const std::vector<double> c{1, 1, 1, 1, 1, 1};  // 3 x 2
  std::vector<int> r2c(3), scratch;
  greedy_assignment({c.data(), 3, 2}, false, r2c, scratch);
  EXPECT_EQ(r2c, (std::vector<int>{0, 1, -1}));
}

}  // namespace
}  // namespace mot3d
