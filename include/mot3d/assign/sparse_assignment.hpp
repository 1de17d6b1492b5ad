#pragma once
/// \file
/// The rectangular assignment of LinearAssignmentSolver on a sparse matrix (a few entries over a background
/// of zeros), with the dense solver's result exactly, ties included, at a cost that grows with the entries.

#include <cstdint>
#include <span>
#include <vector>

#include "mot3d/assign/detail/search_support.hpp"

namespace mot3d {

/// A read-only sparse matrix in compressed rows: row r holds the entries k in [row_begin[r], row_begin[r+1])
/// at column col[k] with value value[k]; every other element is 0. Columns within a row need no order but
/// must be distinct and in [0, cols); values must be finite.
struct SparseMatrixView {
  int rows = 0;
  int cols = 0;
  std::span<const int> row_begin;  ///< rows + 1 offsets into col and value, row_begin[0] == 0
  std::span<const int> col;
  std::span<const double> value;
};

/// Solves the rectangular linear sum assignment problem on a SparseMatrixView and returns exactly what
/// LinearAssignmentSolver::solve returns for the same matrix written out densely, including which of
/// several optimal assignments it picks (AB3DMOT's IDs depend on that choice through the pairs of zero
/// affinity it makes).
///
/// It runs the same shortest augmenting path search, step for step, but represents the columns that no
/// visited row has an entry in and whose dual is still 0 as one class: they all have the same reduced
/// cost, so the search needs only the class's value and, for ties, the first and the last of its members
/// in the dense search's scan order, which it tracks through the scan's swap-removals. Each step then costs
/// the entries of the visited rows plus the columns with a changed dual, not the width of the matrix. On a
/// warm solver (buffers sized to the largest problem seen) solve() allocates nothing.
class SparseAssignmentSolver {
 public:
  /// row_to_col must have `m.rows` entries; on return row_to_col[r] is r's column or -1. Throws
  /// std::invalid_argument for a malformed matrix (offsets, a column out of range or repeated in a row, a
  /// non-finite value).
  void solve(const SparseMatrixView& m, bool maximize, std::span<int> row_to_col);

 private:
  void solve_wide();
  void dijkstra(int cur_row);
  [[nodiscard]] bool in_class(int j) const noexcept;
  [[nodiscard]] int class_first() const noexcept;      // the class member scanned first, or -1
  [[nodiscard]] int class_last_free() const noexcept;  // the free class member scanned last, or -1
  void make_explicit(int j, double shortest, int path);
  void materialize_special(int j);
  [[nodiscard]] std::size_t special_rank(double v) const noexcept;
  void set_assigned(int j, int row);

  int nr_ = 0, nc_ = 0;
  detail::WideRows wide_;  // the problem, wide (nr_ <= nc_), costs signed for minimisation
  detail::ScanOrder scan_;
  // Persistent state of the search.
  std::vector<double> u_, v_;
  std::vector<int> col4row_, row4col_;
  std::vector<std::uint64_t> free_;  // bit j set while column j is unassigned
  std::size_t first_free_word_ = 0;
  std::vector<int> special_;                    // columns whose dual is no longer 0, largest dual first
  int lazy_specials_ = 0;                       // of them, those not explicit in the current search
  std::vector<std::pair<int, double>> scan_k_;  // rows visited by the current search, in order, with K
  std::vector<char> is_special_;
  // Per-search state, reset through the lists of what was touched.
  std::vector<double> shortest_;
  std::vector<int> path_;
  std::vector<char> explicit_, removed_;
  std::vector<int> active_;       // explicit columns not yet removed
  std::vector<int> active_slot_;  // index of a column in active_
  std::vector<int> touched_;      // explicit columns of this search
  std::vector<int> scanned_rows_, scanned_cols_;
  std::vector<std::uint32_t> stamp_;  // stamp_[j] == step_: column j is in the row being visited
  std::uint32_t step_ = 0;
  double background_ = 0.0;  // the dense solver's cost off the entries: sign * 0.0
  double class_min_ = 0.0;
  int class_path_ = -1;
};

}  // namespace mot3d
