#include "mot3d/assign/sparse_assignment.hpp"

#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "mot3d/assign/linear_assignment.hpp"

namespace mot3d {
namespace {

/// A sparse matrix with its dense twin (zeros off the entries).
struct Problem {
  int rows = 0, cols = 0;
  std::vector<int> begin{0}, col;
  std::vector<double> value, dense;
  [[nodiscard]] SparseMatrixView view() const { return {rows, cols, begin, col, value}; }
};

/// Entries drawn like a tracker's affinities: clustered (a row's entries near its own index, as boxes
/// overlap only nearby boxes) or scattered, with values from a small set so that ties are common.
Problem random_problem(std::mt19937& rng, int rows, int cols, double density, int levels, bool negative) {
  Problem p;
  p.rows = rows;
  p.cols = cols;
  p.dense.assign(static_cast<std::size_t>(rows) * cols, 0.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const bool clustered = rng() % 2 == 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double near = clustered ? (std::abs(r * cols / std::max(rows, 1) - c) <= 2 ? 1.0 : 0.05) : 1.0;
      if (unit(rng) >= density * near) continue;
      double v = levels > 0 ? static_cast<double>(rng() % levels) / levels : unit(rng);
      if (negative && rng() % 3 == 0) v = -v;
      p.col.push_back(c);  // an entry may be an explicit 0 (the dense twin then has 0 there too)
      p.value.push_back(v);
      p.dense[static_cast<std::size_t>(r) * cols + c] = v;
    }
    p.begin.push_back(static_cast<int>(p.col.size()));
  }
  return p;
}

void expect_same_as_dense(const Problem& p, bool maximize, SparseAssignmentSolver& sparse, const std::string& what) {
  LinearAssignmentSolver dense;
  std::vector<int> expected(p.rows, -1), got(p.rows, -1);
  ASSERT_TRUE(dense.solve({p.dense.data(), p.rows, p.cols}, maximize, expected));
  sparse.solve(p.view(), maximize, got);
  ASSERT_EQ(got, expected) << what;
}

// The property everything rests on: the sparse search is the dense one, choice among ties included.
TEST(SparseAssignment, EqualsTheDenseSolverOnRandomProblems) {
  std::mt19937 rng(20261214);
  SparseAssignmentSolver solver;  // reused: warm buffers must not leak state between problems
  for (int trial = 0; trial < 20000; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 14);
    const int cols = 1 + static_cast<int>(rng() % 14);
    const double density = std::uniform_real_distribution<double>(0.0, 0.6)(rng);
    const int levels = static_cast<int>(rng() % 4) * 2;  // 0: continuous values
    const bool negative = rng() % 4 == 0;
    const Problem p = random_problem(rng, rows, cols, density, levels, negative);
    expect_same_as_dense(p, rng() % 5 != 0, solver, "trial " + std::to_string(trial));
  }
}

TEST(SparseAssignment, EqualsTheDenseSolverWhenLengthsTie) {
  // Small integer costs make equal path lengths common, between explicit columns, the zero class and
  // columns whose dual has moved: every tie-break of the dense scan gets exercised.
  std::mt19937 rng(4242);
  SparseAssignmentSolver solver;
  for (int trial = 0; trial < 30000; ++trial) {
    const int rows = 2 + static_cast<int>(rng() % 9);
    const int cols = 2 + static_cast<int>(rng() % 9);
    Problem p;
    p.rows = rows;
    p.cols = cols;
    p.dense.assign(static_cast<std::size_t>(rows) * cols, 0.0);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (rng() % 3 != 0) continue;
        const double v = static_cast<double>(1 + rng() % 3);
        p.col.push_back(c);
        p.value.push_back(v);
        p.dense[static_cast<std::size_t>(r) * cols + c] = v;
      }
      p.begin.push_back(static_cast<int>(p.col.size()));
    }
    expect_same_as_dense(p, trial % 2 == 0, solver, "trial " + std::to_string(trial));
  }
}

TEST(SparseAssignment, EqualsTheDenseSolverOnLargeSparseProblems) {
  std::mt19937 rng(99);
  SparseAssignmentSolver solver;
  for (int trial = 0; trial < 60; ++trial) {
    const int rows = 50 + static_cast<int>(rng() % 250);
    const int cols = 50 + static_cast<int>(rng() % 250);
    const Problem p = random_problem(rng, rows, cols, 8.0 / cols, static_cast<int>(rng() % 3) * 5, false);
    expect_same_as_dense(p, true, solver, "trial " + std::to_string(trial));
  }
}

TEST(SparseAssignment, HandChecked) {
  // 4 detections x 3 tracks (maximise): the dense solver pairs track 2 with detection 1 at affinity 0,
  // leaving detection 0 out; a rule such as "the lowest free index" would pick detection 0.
  Problem p;
  p.rows = 4;
  p.cols = 3;
  p.begin = {0, 0, 1, 2, 4};
  p.col = {0, 0, 1, 2};
  p.value = {2, 4, 6, 5};
  SparseAssignmentSolver solver;
  std::vector<int> got(4, -1);
  solver.solve(p.view(), true, got);
  EXPECT_EQ(got, (std::vector<int>{-1, 2, 0, 1}));
}

TEST(SparseAssignment, EmptyAndAllZero) {
  SparseAssignmentSolver solver;
  Problem empty;
  empty.rows = 3;
  empty.cols = 0;
  empty.begin = {0, 0, 0, 0};
  std::vector<int> got(3, 7);
  solver.solve(empty.view(), true, got);
  EXPECT_EQ(got, (std::vector<int>{-1, -1, -1}));
  std::mt19937 rng(1);
  for (const auto& [r, c] : {std::pair{5, 9}, {9, 5}, {6, 6}}) {
    const Problem zeros = random_problem(rng, r, c, 0.0, 0, false);
    expect_same_as_dense(zeros, true, solver, "all zero");
  }
}

TEST(SparseAssignment, RefusesMalformedMatrices) {
  SparseAssignmentSolver solver;
  std::vector<int> out(2, -1);
  const std::vector<int> begin{0, 1, 2};
  const std::vector<int> repeated_begin{0, 2, 2};
  const std::vector<int> cols{0, 0};
  const std::vector<int> out_of_range{0, 3};
  const std::vector<double> values{1.0, 2.0};
  const std::vector<double> nan{1.0, std::numeric_limits<double>::quiet_NaN()};
  EXPECT_THROW(solver.solve({2, 3, repeated_begin, cols, values}, true, out), std::invalid_argument);
  EXPECT_THROW(solver.solve({2, 3, begin, out_of_range, values}, true, out), std::invalid_argument);
  EXPECT_THROW(solver.solve({2, 3, begin, cols, nan}, true, out), std::invalid_argument);
  EXPECT_THROW(solver.solve({2, 3, std::vector<int>{0, 1}, cols, values}, true, out), std::invalid_argument);
  std::vector<int> short_out(1, -1);
  EXPECT_THROW(solver.solve({2, 3, begin, cols, values}, true, short_out), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d
