#pragma once
/// \file
/// Rectangular linear assignment (Hungarian / shortest augmenting path) and greedy matching.

#include <cstddef>
#include <span>
#include <vector>

namespace mot3d {

/// A read-only row-major matrix view: element (r, c) is data[r * cols + c].
struct MatrixView {
  const double* data = nullptr;
  int rows = 0;
  int cols = 0;
  [[nodiscard]] double operator()(int r, int c) const noexcept {
    return data[static_cast<std::size_t>(r) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(c)];
  }
};

/// Solves the rectangular linear sum assignment problem: choose min(rows, cols) pairs, no row or column
/// twice, minimising (or, with maximize, maximising) the total cost.
///
/// The algorithm is the shortest augmenting path method of Jonker and Volgenant as formulated for
/// rectangular problems by Crouse (IEEE TAES 2016), the method behind scipy's `linear_sum_assignment`;
/// it visits rows and columns in the same order, so ties are broken the same way. O(n^2 m) worst case.
/// A reusable object: buffers grow to the largest problem seen and are reused, so a warm solver never
/// allocates. Costs must be finite (+inf marks a forbidden pair; a problem without a complete
/// assignment of the smaller side returns false).
class LinearAssignmentSolver {
 public:
  /// row_to_col must have `cost.rows` entries; on return row_to_col[r] is r's column or -1.
  /// Returns false when no complete assignment of finite cost exists (row_to_col then all -1).
  bool solve(MatrixView cost, bool maximize, std::span<int> row_to_col);

 private:
  bool solve_wide(int nr, int nc);  // on cost_ (nr <= nc), fills col4row_

  std::vector<double> cost_;  // row-major, nr x nc with nr <= nc (transposed input when tall)
  std::vector<double> u_, v_, shortest_;
  std::vector<int> path_, col4row_, row4col_, remaining_;
  std::vector<char> sr_, sc_;
};

/// Convenience form that allocates: returns row_to_col for a row-major rows x cols cost matrix.
[[nodiscard]] std::vector<int> linear_sum_assignment(MatrixView cost, bool maximize = false);

/// Greedy matching: repeatedly takes the lowest-cost (with maximize, the highest) remaining pair whose row
/// and column are both free; ties go to the lower row-major index. This is AB3DMOT 2022's `greedy_matching`
/// (with a stable sort). Pairs of infinite cost are never taken. `scratch` is reused working memory
/// (resized to rows * cols + cols), so a warm caller does not allocate.
void greedy_assignment(MatrixView cost, bool maximize, std::span<int> row_to_col, std::vector<int>& scratch);

}  // namespace mot3d
