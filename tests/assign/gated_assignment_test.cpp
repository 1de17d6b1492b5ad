#include "mot3d/assign/gated_assignment.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "mot3d/assign/linear_assignment.hpp"

namespace mot3d {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Rows and columns as points; the cost of a pair grows with their distance d, as a tracker's costs do:
///   kDistance: d plus a non-negative noise, rounded down to a grid of 1 / levels (ties when levels is small);
///   kSaturating: -1 / (1 + d) plus a non-negative noise below `noise` (every cost below 0, as -GIoU of
///   far boxes approaches 1 from below).
/// Entries are the pairs within `gate`; everything else comes through FarCosts.
struct PointProblem final : FarCosts {
  enum class Kind { kDistance, kSaturating };
  Kind kind = Kind::kDistance;
  int rows = 0, cols = 0, levels = 0;
  double gate = 0.0, noise = 0.0;
  std::vector<double> rx, ry, cx, cy;
  std::vector<double> dense;
  std::vector<int> begin{0}, col;
  std::vector<double> value;
  mutable long far_evaluations = 0;

  [[nodiscard]] double dist(int r, int c) const { return std::hypot(rx[r] - cx[c], ry[r] - cy[c]); }
  [[nodiscard]] double floor_bound(double d) const {
    const double rounding = levels > 0 ? 1.0 / levels : 0.0;  // floor() to the grid lowers a cost by less
    return (kind == Kind::kDistance ? d : -1.0 / (1.0 + d)) - rounding;
  }
  [[nodiscard]] double cost(int r, int c) const override {
    ++far_evaluations;
    return dense[static_cast<std::size_t>(r) * cols + c];
  }
  [[nodiscard]] double pair_bound(int r, int c) const override { return floor_bound(dist(r, c)) - 1e-12; }
  [[nodiscard]] double off_entry_bound() const override { return floor_bound(gate) - 1e-12; }
  [[nodiscard]] double bound_beyond(int, int, double radius) const override {
    return floor_bound(std::max(radius, 0.0)) - 1e-12;
  }
  [[nodiscard]] double radius_for(int, int, double c) const override {
    const double raw = c + (levels > 0 ? 1.0 / levels : 0.0);  // the bound before rounding
    if (kind == Kind::kDistance) return std::max(0.0, raw);
    return raw >= 0.0 ? kInf : std::max(0.0, -1.0 / raw - 1.0);
  }
  bool within(int side, int index, double radius, std::vector<int>& out) const override {
    bool all = true;
    const int n = side == 0 ? cols : rows;
    for (int k = 0; k < n; ++k) {
      const double d = side == 0 ? dist(index, k) : dist(k, index);
      if (d <= radius) {
        out.push_back(k);
      } else {
        all = false;
      }
    }
    return all;
  }
  [[nodiscard]] SparseMatrixView view() const { return {rows, cols, begin, col, value}; }
};

PointProblem make_problem(
    std::mt19937& rng, int rows, int cols, PointProblem::Kind kind, int levels, double scale = 1.0) {
  PointProblem p;
  p.kind = kind;
  p.rows = rows;
  p.cols = cols;
  p.levels = levels;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double extent = scale * (1.0 + 10.0 * unit(rng));  // from crowded to sparse
  p.gate = 0.5 + 2.0 * unit(rng);
  p.noise = kind == PointProblem::Kind::kSaturating ? 0.3 * unit(rng) : 0.0;
  auto place = [&](std::vector<double>& x, std::vector<double>& y, int n) {
    for (int k = 0; k < n; ++k) {
      x.push_back(extent * unit(rng));
      y.push_back(extent * unit(rng));
    }
  };
  place(p.rx, p.ry, rows);
  // Columns are often the rows moved a little (detections of the tracks), with some of their own.
  for (int c = 0; c < cols; ++c) {
    if (c < rows && rng() % 4 != 0) {
      p.cx.push_back(p.rx[c] + 0.3 * (unit(rng) - 0.5));
      p.cy.push_back(p.ry[c] + 0.3 * (unit(rng) - 0.5));
    } else {
      p.cx.push_back(extent * unit(rng));
      p.cy.push_back(extent * unit(rng));
    }
  }
  p.dense.resize(static_cast<std::size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double d = p.dist(r, c);
      double v = 0.0;
      if (kind == PointProblem::Kind::kDistance) {
        v = d + (rng() % 3 == 0 ? unit(rng) : 0.0);
        if (levels > 0) v = std::floor(v * levels) / levels;
      } else {
        v = -1.0 / (1.0 + d) + p.noise * unit(rng) / (1.0 + d);
        if (levels > 0) v = std::floor(v * levels) / levels;
      }
      p.dense[static_cast<std::size_t>(r) * cols + c] = v;
      if (d <= p.gate) {
        p.col.push_back(c);
        p.value.push_back(v);
      }
    }
    p.begin.push_back(static_cast<int>(p.col.size()));
  }
  return p;
}

/// The bounds the problem reports must hold, or the comparison below proves nothing.
void check_bounds(const PointProblem& p) {
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c < p.cols; ++c) {
      const double v = p.dense[static_cast<std::size_t>(r) * p.cols + c];
      ASSERT_LE(p.pair_bound(r, c), v);
      if (p.dist(r, c) > p.gate) {
        ASSERT_LE(p.off_entry_bound(), v);
      }
    }
  }
}

void expect_same_as_dense(const PointProblem& p, GatedAssignmentSolver& gated, const std::string& what) {
  LinearAssignmentSolver dense;
  std::vector<int> expected(p.rows, -1), got(p.rows, -1);
  ASSERT_TRUE(dense.solve({p.dense.data(), p.rows, p.cols}, /*maximize=*/false, expected));
  gated.solve(p.view(), p, got);
  ASSERT_EQ(got, expected) << what;
}

// The property everything rests on: the gated search is the dense one, choice among ties included.
TEST(GatedAssignment, EqualsTheDenseSolverOnRandomPointProblems) {
  std::mt19937 rng(20261215);
  GatedAssignmentSolver solver;  // reused: warm buffers must not leak state between problems
#ifdef NDEBUG
  const int trials = 20000;
#else
  const int trials = 3000;
#endif
  for (int trial = 0; trial < trials; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 16);
    const int cols = 1 + static_cast<int>(rng() % 16);
    const auto kind = rng() % 2 == 0 ? PointProblem::Kind::kDistance : PointProblem::Kind::kSaturating;
    const int levels = rng() % 3 == 0 ? 0 : 2 + static_cast<int>(rng() % 6);
    const PointProblem p = make_problem(rng, rows, cols, kind, levels);
    check_bounds(p);
    if (HasFatalFailure()) return;
    expect_same_as_dense(p, solver, "trial " + std::to_string(trial));
    if (HasFatalFailure()) return;
  }
}

TEST(GatedAssignment, EqualsTheDenseSolverOnLargeProblemsAndEvaluatesFewFarCosts) {
  std::mt19937 rng(7);
  GatedAssignmentSolver solver;
  for (int trial = 0; trial < 12; ++trial) {
    const int rows = 150 + static_cast<int>(rng() % 100);
    const int cols = 150 + static_cast<int>(rng() % 100);
    // Spread out, as boxes over a scene are: a row's near neighbours are a handful of columns.
    PointProblem p =
        make_problem(rng, rows, cols, trial % 2 == 0 ? PointProblem::Kind::kDistance : PointProblem::Kind::kSaturating,
                     trial % 3 == 0 ? 4 : 0, /*scale=*/12.0);
    check_bounds(p);
    if (HasFatalFailure()) return;
    p.far_evaluations = 0;
    expect_same_as_dense(p, solver, "large trial " + std::to_string(trial));
    if (HasFatalFailure()) return;
    // The point of the solver: far costs are looked at near the searched rows only. (How near depends on
    // the costs: long augmenting paths through a sparse scene reach far; 0.01 to 0.3 of the pairs here.)
    EXPECT_LT(p.far_evaluations, static_cast<long>(rows) * cols / 2) << "large trial " << trial;
  }
}

TEST(GatedAssignment, HandlesEmptyAndDegenerateShapes) {
  std::mt19937 rng(3);
  GatedAssignmentSolver solver;
  for (const auto& [rows, cols] : {std::pair{0, 0}, {0, 3}, {3, 0}, {1, 1}, {1, 9}, {9, 1}}) {
    const PointProblem p = make_problem(rng, rows, cols, PointProblem::Kind::kDistance, 0);
    expect_same_as_dense(p, solver, std::to_string(rows) + " x " + std::to_string(cols));
  }
}

TEST(GatedAssignment, RefusesAMalformedMatrix) {
  std::mt19937 rng(5);
  PointProblem p = make_problem(rng, 3, 3, PointProblem::Kind::kDistance, 0);
  GatedAssignmentSolver solver;
  std::vector<int> out(2);
  EXPECT_THROW(solver.solve(p.view(), p, out), std::invalid_argument);  // wrong output size
  out.resize(3);
  p.value.assign(p.value.size(), std::numeric_limits<double>::quiet_NaN());
  if (!p.value.empty()) {
    EXPECT_THROW(solver.solve(p.view(), p, out), std::invalid_argument);
  }
}

/// A FarCosts that never lets a column in: its search cannot settle, and must say so rather than hang.
struct NeverNear final : FarCosts {
  [[nodiscard]] double cost(int, int) const override { return 1.0; }
  [[nodiscard]] double pair_bound(int, int) const override { return -kInf; }
  [[nodiscard]] double off_entry_bound() const override { return -kInf; }
  [[nodiscard]] double bound_beyond(int, int, double) const override { return -kInf; }
  [[nodiscard]] double radius_for(int, int, double) const override { return 1.0; }
  bool within(int, int, double, std::vector<int>&) const override { return false; }
};

TEST(GatedAssignment, ThrowsRatherThanHangsOnBoundsThatNeverSettle) {
  const std::vector<int> begin{0, 0, 0}, col;
  const std::vector<double> value;
  GatedAssignmentSolver solver;
  std::vector<int> out(2);
  EXPECT_THROW(solver.solve({2, 3, begin, col, value}, NeverNear{}, out), std::logic_error);
}

}  // namespace
}  // namespace mot3d
