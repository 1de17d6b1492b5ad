#pragma once
/// \file
/// Internal: what the solvers that replay LinearAssignmentSolver's search on part of a matrix share: checking and
/// loading a sparse matrix (transposed when tall, as the dense solver transposes), and the dense scan's
/// order of the remaining columns, which decides its ties.

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace mot3d {
struct SparseMatrixView;
}  // namespace mot3d

namespace mot3d::detail {

/// Throws std::invalid_argument for a malformed matrix: offsets that do not match the entries, a column
/// out of range or repeated within a row, a non-finite value. `scratch` is working memory.
void check_sparse_matrix(const SparseMatrixView& m, std::vector<std::uint32_t>& scratch);

/// A sparse matrix in compressed rows, wide (rows <= cols), with its values multiplied by `sign`: the
/// dense solver's working copy of the problem.
struct WideRows {
  int rows = 0, cols = 0;
  std::vector<int> begin, col;
  std::vector<double> cost;
  std::vector<int> count;  // transposition scratch

  /// Loads m, transposed when `transpose`.
  void load(const SparseMatrixView& m, double sign, bool transpose);
};

/// The dense search keeps its remaining columns in an array that starts as nc - 1, ..., 0 and removes a
/// picked column by moving the array's last one into its place; which column a tie goes to depends on
/// those positions. Only the columns moved in the current search sit anywhere else, so they alone are
/// stored: resetting costs what the search moved.
class ScanOrder {
 public:
  /// Sizes for nc columns, all where the dense order starts them.
  void start(int nc);
  /// Starts a search: all columns remaining, where the order starts them.
  void begin_search() noexcept { remaining_ = nc_; }
  /// Puts back every column the search moved.
  void end_search() noexcept;

  [[nodiscard]] int position_of(int j) const noexcept { return pos_of_[j] >= 0 ? pos_of_[j] : nc_ - 1 - j; }
  [[nodiscard]] int column_at(int p) const noexcept { return col_at_[p] >= 0 ? col_at_[p] : nc_ - 1 - p; }
  /// True when column j sits where the order started it.
  [[nodiscard]] bool unmoved(int j) const noexcept { return pos_of_[j] < 0; }
  [[nodiscard]] int remaining() const noexcept { return remaining_; }
  /// The columns moved in this search (some may since have been removed).
  [[nodiscard]] std::span<const int> moved() const noexcept { return moved_cols_; }
  /// Removes the column at position p, as the dense scan does.
  void remove_at(int p);

 private:
  int nc_ = 0;
  int remaining_ = 0;
  std::vector<int> pos_of_, col_at_;  // -1: where the order starts it
  std::vector<int> moved_cols_, moved_pos_;
};

/// Where the dense scan's pick stands among some columns of least length: the free one latest in scan
/// order and the one earliest (the scan takes the first if there is one, else the second).
struct ScanPick {
  int free_col = -1, free_pos = -1;
  int first_col = -1, first_pos = 0;
  /// Considers column j at scan position p, free or not.
  void offer(int j, int p, bool free) noexcept {
    if (free && p > free_pos) {
      free_col = j;
      free_pos = p;
    }
    if (first_col < 0 || p < first_pos) {
      first_col = j;
      first_pos = p;
    }
  }
  [[nodiscard]] int column() const noexcept { return free_col >= 0 ? free_col : first_col; }
};

/// The pick among `columns` (explicit in a search) whose length is `lowest`.
inline ScanPick pick_least(std::span<const int> columns,
                           std::span<const double> shortest,
                           double lowest,
                           const ScanOrder& scan,
                           std::span<const int> row4col) noexcept {
  ScanPick pick;
  for (const int j : columns) {
    if (shortest[j] == lowest) pick.offer(j, scan.position_of(j), row4col[j] == -1);
  }
  return pick;
}

/// Removes column j from a list that records each column's index in `slot`, in O(1) (order not kept).
inline void remove_listed(int j, std::vector<int>& list, std::vector<int>& slot) noexcept {
  const int k = slot[j];
  list[k] = list.back();
  slot[list[k]] = k;
  list.pop_back();
}

/// Flips the alternating path that ends at free column `sink` and starts at `cur_row` (path[j]: the row
/// before column j), as the dense solver's augmentation does.
inline void augment(
    int sink, int cur_row, std::span<const int> path, std::span<int> row4col, std::span<int> col4row) noexcept {
  int j = sink;
  while (true) {
    const int r = path[j];
    row4col[j] = r;
    std::swap(col4row[r], j);
    if (r == cur_row) break;
  }
}

}  // namespace mot3d::detail
