#pragma once
/// \file
/// Maximum-weight bipartite matching over a sparse edge list, solved one connected component at a time.

#include <vector>

namespace mot3d {

/// An edge of a bipartite graph: row `row`, column `col`, weight >= 0.
struct WeightedEdge {
  int row = 0;
  int col = 0;
  double weight = 0.0;
};

/// The result of max_weight_matching: the matched edges (indices into the input) and their total weight.
struct SparseMatching {
  std::vector<int> edges;  ///< indices of the chosen edges, ascending
  double total_weight = 0.0;
};

/// A matching of maximum total weight using only the given edges (no row or column twice). Rows and
/// columns absent from every edge stay unmatched, so the optimum equals that of the dense
/// rows x cols problem with weight 0 off the edges; it is found by splitting the graph into connected
/// components and solving each with LinearAssignmentSolver on its own rows and columns. Memory is linear
/// in the edges plus, per component, its rows x columns. Weights must be finite and >= 0; an edge listed
/// twice keeps the larger weight. Throws std::invalid_argument for an index outside [0, rows) x [0, cols)
/// or a negative or non-finite weight.
[[nodiscard]] SparseMatching max_weight_matching(int rows, int cols, const std::vector<WeightedEdge>& edges);

}  // namespace mot3d
