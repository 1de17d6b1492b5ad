#include "mot3d/assign/sparse_matching.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/assign/linear_assignment.hpp"

namespace mot3d {
namespace {

/// Union-find over rows 0..rows-1 and columns rows..rows+cols-1.
class Components {
 public:
  explicit Components(int n) : parent_(static_cast<std::size_t>(n)) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

/// Keeps one edge per (row, col) pair (the heaviest, the first on ties) and drops edges that no maximum
/// matching needs: a column whose only neighbour is row r ("a leaf") can only ever be matched to r, so of
/// r's leaf columns only the heaviest can be in an optimum; likewise for leaf rows of a column. Exact for
/// the optimum's weight; it turns the stars of "every detection its own track" into single edges.
std::vector<int> prune(int rows, int cols, const std::vector<WeightedEdge>& edges) {
  std::vector<int> order(edges.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (edges[a].row != edges[b].row) return edges[a].row < edges[b].row;
    if (edges[a].col != edges[b].col) return edges[a].col < edges[b].col;
    if (edges[a].weight != edges[b].weight) return edges[a].weight > edges[b].weight;
    return a < b;
  });
  std::vector<int> unique;
  for (std::size_t i = 0; i < order.size(); ++i) {
    const WeightedEdge& e = edges[order[i]];
    if (i > 0 && edges[order[i - 1]].row == e.row && edges[order[i - 1]].col == e.col) continue;
    unique.push_back(order[i]);
  }
  // One side's leaves at a time: `side_of(e)` is the leaf's side, `other_of(e)` the vertex they hang on.
  const auto keep_best_leaves = [&](const std::vector<int>& in, auto side_of, auto other_of, int n_side, int n_other) {
    std::vector<int> degree(static_cast<std::size_t>(n_side), 0);
    for (const int k : in) ++degree[side_of(edges[k])];
    std::vector<int> best(static_cast<std::size_t>(n_other), -1);  // best leaf edge hanging on each vertex
    for (const int k : in) {
      if (degree[side_of(edges[k])] != 1) continue;
      int& b = best[other_of(edges[k])];
      if (b < 0 || edges[k].weight > edges[b].weight || (edges[k].weight == edges[b].weight && k < b)) b = k;
    }
    std::vector<int> out;
    for (const int k : in) {
      if (degree[side_of(edges[k])] != 1 || best[other_of(edges[k])] == k) out.push_back(k);
    }
    return out;
  };
  const auto row_of = [](const WeightedEdge& e) { return e.row; };
  const auto col_of = [](const WeightedEdge& e) { return e.col; };
  const std::vector<int> no_leaf_cols = keep_best_leaves(unique, col_of, row_of, cols, rows);
  return keep_best_leaves(no_leaf_cols, row_of, col_of, rows, cols);
}

}  // namespace

SparseMatching max_weight_matching(int rows, int cols, const std::vector<WeightedEdge>& edges) {
  if (rows < 0 || cols < 0) throw std::invalid_argument("max_weight_matching: negative dimensions");
  for (const WeightedEdge& e : edges) {
    if (e.row < 0 || e.row >= rows || e.col < 0 || e.col >= cols) {
      throw std::invalid_argument(
          fmt::format("max_weight_matching: edge ({}, {}) outside {} x {}", e.row, e.col, rows, cols));
    }
    if (!std::isfinite(e.weight) || e.weight < 0.0) {
      throw std::invalid_argument(
          fmt::format("max_weight_matching: edge weight must be finite and >= 0, got {}", e.weight));
    }
  }
  const std::vector<int> kept = prune(rows, cols, edges);
  Components comp(rows + cols);
  for (const int k : kept) comp.join(edges[k].row, rows + edges[k].col);
  // Edges grouped by component, then by (row, col) within it.
  std::vector<int> order = kept;
  std::vector<int> root(edges.size(), -1);
  for (const int k : kept) root[k] = comp.find(edges[k].row);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (root[a] != root[b]) return root[a] < root[b];
    if (edges[a].row != edges[b].row) return edges[a].row < edges[b].row;
    return edges[a].col < edges[b].col;
  });

  SparseMatching out;
  LinearAssignmentSolver solver;
  std::vector<int> local_row(static_cast<std::size_t>(rows), -1), local_col(static_cast<std::size_t>(cols), -1);
  std::vector<int> comp_rows, comp_cols, best_edge, row_to_col;
  std::vector<double> weight;
  for (std::size_t begin = 0; begin < order.size();) {
    std::size_t end = begin;
    while (end < order.size() && root[order[end]] == root[order[begin]]) ++end;
    comp_rows.clear();
    comp_cols.clear();
    for (std::size_t i = begin; i < end; ++i) {
      const WeightedEdge& e = edges[order[i]];
      if (local_row[e.row] < 0) {
        local_row[e.row] = 0;
        comp_rows.push_back(e.row);
      }
      if (local_col[e.col] < 0) {
        local_col[e.col] = 0;
        comp_cols.push_back(e.col);
      }
    }
    std::sort(comp_rows.begin(), comp_rows.end());
    std::sort(comp_cols.begin(), comp_cols.end());
    for (std::size_t r = 0; r < comp_rows.size(); ++r) local_row[comp_rows[r]] = static_cast<int>(r);
    for (std::size_t c = 0; c < comp_cols.size(); ++c) local_col[comp_cols[c]] = static_cast<int>(c);
    const std::size_t nr = comp_rows.size(), nc = comp_cols.size();
    weight.assign(nr * nc, 0.0);
    best_edge.assign(nr * nc, -1);
    for (std::size_t i = begin; i < end; ++i) {
      const int k = order[i];
      const std::size_t cell = static_cast<std::size_t>(local_row[edges[k].row]) * nc + local_col[edges[k].col];
      if (best_edge[cell] < 0 || edges[k].weight > weight[cell]) {
        weight[cell] = edges[k].weight;
        best_edge[cell] = k;
      }
    }
    row_to_col.assign(nr, -1);
    solver.solve({weight.data(), static_cast<int>(nr), static_cast<int>(nc)}, /*maximize=*/true, row_to_col);
    for (std::size_t r = 0; r < nr; ++r) {
      if (row_to_col[r] < 0) continue;
      const std::size_t cell = r * nc + static_cast<std::size_t>(row_to_col[r]);
      if (best_edge[cell] < 0 || !(weight[cell] > 0.0)) continue;  // a non-edge or a 0 edge adds nothing
      out.edges.push_back(best_edge[cell]);
      out.total_weight += weight[cell];
    }
    for (int r : comp_rows) local_row[r] = -1;
    for (int c : comp_cols) local_col[c] = -1;
    begin = end;
  }
  std::sort(out.edges.begin(), out.edges.end());
  return out;
}

}  // namespace mot3d
