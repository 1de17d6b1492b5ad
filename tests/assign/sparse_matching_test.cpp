#include "mot3d/assign/sparse_matching.hpp"

#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "mot3d/assign/linear_assignment.hpp"

namespace mot3d {
namespace {

/// The dense optimum: rows x cols, weight 0 off the edges (an edge listed twice keeps the larger weight).
double dense_optimum(int rows, int cols, const std::vector<WeightedEdge>& edges) {
  std::vector<double> w(static_cast<std::size_t>(rows) * cols, 0.0);
  for (const WeightedEdge& e : edges) {
    double& cell = w[static_cast<std::size_t>(e.row) * cols + e.col];
    cell = std::max(cell, e.weight);
  }
  const std::vector<int> r2c = linear_sum_assignment({w.data(), rows, cols}, /*maximize=*/true);
  double total = 0.0;
  for (int r = 0; r < rows; ++r) {
    if (r2c[r] >= 0) total += w[static_cast<std::size_t>(r) * cols + r2c[r]];
  }
  return total;
}

TEST(SparseMatching, EqualsTheDenseOptimumOnRandomSparseGraphs) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + static_cast<int>(rng() % 12), cols = 1 + static_cast<int>(rng() % 30);
    const int n_edges = static_cast<int>(rng() % (2 * (rows + cols)));
    std::vector<WeightedEdge> edges;
    for (int k = 0; k < n_edges; ++k) {
      // Integer weights (frame counts, as the identity metric has) and some stars of leaves.
      edges.push_back({static_cast<int>(rng() % rows), static_cast<int>(rng() % cols), static_cast<double>(rng() % 5)});
    }
    const SparseMatching m = max_weight_matching(rows, cols, edges);
    EXPECT_EQ(m.total_weight, dense_optimum(rows, cols, edges)) << "trial " << trial;
    std::vector<int> used_row(rows, 0), used_col(cols, 0);
    double sum = 0.0;
    for (const int k : m.edges) {
      EXPECT_EQ(used_row[edges[k].row]++, 0) << "row matched twice";
      EXPECT_EQ(used_col[edges[k].col]++, 0) << "column matched twice";
      sum += edges[k].weight;
    }
    EXPECT_EQ(sum, m.total_weight);
  }
}

TEST(SparseMatching, AStarOfLeavesKeepsItsHeaviestEdge) {
  // Row 0 shares frames with ten columns that touch nothing else: "every detection its own track".
  std::vector<WeightedEdge> edges;
  for (int c = 0; c < 10; ++c) edges.push_back({0, c, c == 6 ? 3.0 : 1.0});
  edges.push_back({1, 6, 2.0});  // column 6 is no leaf: row 1 wants it too
  edges.push_back({1, 11, 1.0});
  const SparseMatching m = max_weight_matching(2, 12, edges);
  EXPECT_EQ(m.total_weight, 4.0);  // 0-6 (3) + 1-11 (1) beats 0-x (1) + 1-6 (2)
  EXPECT_EQ(m.total_weight, dense_optimum(2, 12, edges));
}

TEST(SparseMatching, EmptyAndBadInput) {
  EXPECT_EQ(max_weight_matching(0, 0, {}).total_weight, 0.0);
  EXPECT_TRUE(max_weight_matching(3, 3, {}).edges.empty());
  EXPECT_THROW((void)max_weight_matching(2, 2, {{2, 0, 1.0}}), std::invalid_argument);
  EXPECT_THROW((void)max_weight_matching(2, 2, {{0, 0, -1.0}}), std::invalid_argument);
  EXPECT_THROW((void)max_weight_matching(2, 2, {{0, 0, std::nan("")}}), std::invalid_argument);
}

}  // namespace
}  // namespace mot3d
