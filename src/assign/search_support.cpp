#include "mot3d/assign/detail/search_support.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/assign/sparse_assignment.hpp"

namespace mot3d::detail {

void check_sparse_matrix(const SparseMatrixView& m, std::vector<std::uint32_t>& scratch) {
  if (m.rows < 0 || m.cols < 0) throw std::invalid_argument("sparse matrix: negative size");
  if (m.row_begin.size() != static_cast<std::size_t>(m.rows) + 1 || m.row_begin[0] != 0 ||
      m.col.size() != m.value.size() || static_cast<std::size_t>(m.row_begin[m.rows]) != m.col.size()) {
    throw std::invalid_argument("sparse matrix: row offsets do not match the entries");
  }
  scratch.assign(static_cast<std::size_t>(m.cols), 0);  // row + 1 of the last row holding each column
  for (int r = 0; r < m.rows; ++r) {
    if (m.row_begin[r + 1] < m.row_begin[r]) throw std::invalid_argument("sparse matrix: decreasing row offsets");
    for (int k = m.row_begin[r]; k < m.row_begin[r + 1]; ++k) {
      const int c = m.col[k];
      if (c < 0 || c >= m.cols) {
        throw std::invalid_argument(fmt::format("sparse matrix: column {} out of range in row {}", c, r));
      }
      if (!std::isfinite(m.value[k])) {
        throw std::invalid_argument(fmt::format("sparse matrix: non-finite value at ({}, {})", r, c));
      }
      if (scratch[c] == static_cast<std::uint32_t>(r) + 1) {
        throw std::invalid_argument(fmt::format("sparse matrix: column {} repeated in row {}", c, r));
      }
      scratch[c] = static_cast<std::uint32_t>(r) + 1;
    }
  }
}

void WideRows::load(const SparseMatrixView& m, double sign, bool transpose) {
  rows = transpose ? m.cols : m.rows;
  cols = transpose ? m.rows : m.cols;
  const std::size_t entries = m.col.size();
  begin.assign(static_cast<std::size_t>(rows) + 1, 0);
  col.resize(entries);
  cost.resize(entries);
  if (!transpose) {
    std::copy(m.row_begin.begin(), m.row_begin.end(), begin.begin());
    std::copy(m.col.begin(), m.col.end(), col.begin());
    for (std::size_t k = 0; k < entries; ++k) cost[k] = sign * m.value[k];
    return;
  }
  for (const int c : m.col) ++begin[static_cast<std::size_t>(c) + 1];
  for (int r = 0; r < rows; ++r) begin[r + 1] += begin[r];
  count.assign(begin.begin(), begin.end() - 1);
  for (int r = 0; r < m.rows; ++r) {
    for (int k = m.row_begin[r]; k < m.row_begin[r + 1]; ++k) {
      const int slot = count[m.col[k]]++;
      col[slot] = r;
      cost[slot] = sign * m.value[k];
    }
  }
}

void ScanOrder::start(int nc) {
  nc_ = nc;
  remaining_ = nc;
  pos_of_.assign(static_cast<std::size_t>(nc), -1);
  col_at_.assign(static_cast<std::size_t>(nc), -1);
  moved_cols_.clear();
  moved_pos_.clear();
}

void ScanOrder::remove_at(int p) {
  const int tail = remaining_ - 1;
  if (p != tail) {
    const int moved = column_at(tail);
    col_at_[p] = moved;
    pos_of_[moved] = p;
    moved_pos_.push_back(p);
    moved_cols_.push_back(moved);
  }
  --remaining_;
}

void ScanOrder::end_search() noexcept {
  for (const int p : moved_pos_) col_at_[p] = -1;
  for (const int c : moved_cols_) pos_of_[c] = -1;
  moved_pos_.clear();
  moved_cols_.clear();
}

}  // namespace mot3d::detail
