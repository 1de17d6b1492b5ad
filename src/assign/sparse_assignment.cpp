#include "mot3d/assign/sparse_assignment.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace mot3d {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// The search below is LinearAssignmentSolver::solve_wide (Crouse's shortest augmenting path) with the
// columns split in two. Explicit columns (an entry in a row visited by this search, or a dual that is no
// longer 0) carry their own shortest path length, exactly as the dense code computes it. Every other
// remaining column has cost 0 in each visited row and dual 0, so the dense code gives each of them the same
// length, the running minimum of (min_val + 0) - u(i) over the visited rows, and the same predecessor, the
// first row reaching it: one value for the class. The dense scan picks, among the columns of least length,
// the last free one in its scan order, or the first one when none is free; for the class that is its free
// member at the largest scan position and its member at the smallest. The scan order starts as
// nc - 1, ..., 0 and each pick moves the order's last column into the picked one's place, so only the
// columns moved in this search sit elsewhere: they are listed, and everything else is where it started.

void SparseAssignmentSolver::check(const SparseMatrixView& m) {
  if (m.rows < 0 || m.cols < 0) throw std::invalid_argument("sparse matrix: negative size");
  if (m.row_begin.size() != static_cast<std::size_t>(m.rows) + 1 || m.row_begin[0] != 0 ||
      m.col.size() != m.value.size() || static_cast<std::size_t>(m.row_begin[m.rows]) != m.col.size()) {
    throw std::invalid_argument("sparse matrix: row offsets do not match the entries");
  }
  stamp_.assign(static_cast<std::size_t>(m.cols), 0);  // reused below to find repeats, then reset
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
      if (stamp_[c] == static_cast<std::uint32_t>(r) + 1) {
        throw std::invalid_argument(fmt::format("sparse matrix: column {} repeated in row {}", c, r));
      }
      stamp_[c] = static_cast<std::uint32_t>(r) + 1;
    }
  }
  std::fill(stamp_.begin(), stamp_.end(), 0);
  step_ = 0;
}

void SparseAssignmentSolver::load(const SparseMatrixView& m, bool maximize, bool transpose) {
  const double sign = maximize ? -1.0 : 1.0;
  nr_ = transpose ? m.cols : m.rows;
  nc_ = transpose ? m.rows : m.cols;
  const std::size_t entries = m.col.size();
  begin_.assign(static_cast<std::size_t>(nr_) + 1, 0);
  col_.resize(entries);
  cost_.resize(entries);
  if (!transpose) {
    std::copy(m.row_begin.begin(), m.row_begin.end(), begin_.begin());
    std::copy(m.col.begin(), m.col.end(), col_.begin());
    for (std::size_t k = 0; k < entries; ++k) cost_[k] = sign * m.value[k];
    return;
  }
  for (const int c : m.col) ++begin_[static_cast<std::size_t>(c) + 1];
  for (int r = 0; r < nr_; ++r) begin_[r + 1] += begin_[r];
  count_.assign(begin_.begin(), begin_.end() - 1);
  for (int r = 0; r < m.rows; ++r) {
    for (int k = m.row_begin[r]; k < m.row_begin[r + 1]; ++k) {
      const int slot = count_[m.col[k]]++;
      col_[slot] = r;
      cost_[slot] = sign * m.value[k];
    }
  }
}

void SparseAssignmentSolver::solve(const SparseMatrixView& m, bool maximize, std::span<int> row_to_col) {
  if (row_to_col.size() != static_cast<std::size_t>(std::max(m.rows, 0))) {
    throw std::invalid_argument("sparse assignment: row_to_col must have one entry per row");
  }
  check(m);
  std::fill(row_to_col.begin(), row_to_col.end(), -1);
  if (m.rows == 0 || m.cols == 0) return;
  const bool transpose = m.cols < m.rows;
  load(m, maximize, transpose);
  background_ = maximize ? -0.0 : 0.0;  // the dense solver's sign * 0.0
  solve_wide();
  for (int i = 0; i < nr_; ++i) {
    if (transpose) {
      row_to_col[col4row_[i]] = i;
    } else {
      row_to_col[i] = col4row_[i];
    }
  }
}

void SparseAssignmentSolver::solve_wide() {
  const auto nr = static_cast<std::size_t>(nr_);
  const auto nc = static_cast<std::size_t>(nc_);
  u_.assign(nr, 0.0);
  v_.assign(nc, 0.0);
  col4row_.assign(nr, -1);
  row4col_.assign(nc, -1);
  free_.assign((nc + 63) / 64, ~std::uint64_t{0});
  if (nc % 64 != 0) free_.back() = (std::uint64_t{1} << (nc % 64)) - 1;
  first_free_word_ = 0;
  special_.clear();
  is_special_.assign(nc, 0);
  shortest_.assign(nc, kInf);
  path_.assign(nc, -1);
  explicit_.assign(nc, 0);
  removed_.assign(nc, 0);
  active_slot_.assign(nc, -1);
  pos_of_.assign(nc, -1);
  col_at_.assign(nc, -1);
  stamp_.assign(nc, 0);
  step_ = 0;
  active_.clear();
  touched_.clear();
  for (int cur_row = 0; cur_row < nr_; ++cur_row) dijkstra(cur_row);
}

int SparseAssignmentSolver::position_of(int j) const noexcept { return pos_of_[j] >= 0 ? pos_of_[j] : nc_ - 1 - j; }

int SparseAssignmentSolver::column_at(int p) const noexcept { return col_at_[p] >= 0 ? col_at_[p] : nc_ - 1 - p; }

void SparseAssignmentSolver::remove_at(int p) {
  const int tail = num_remaining_ - 1;
  if (p != tail) {
    const int moved = column_at(tail);
    col_at_[p] = moved;
    pos_of_[moved] = p;
    moved_pos_.push_back(p);
    moved_cols_.push_back(moved);
  }
  --num_remaining_;
}

bool SparseAssignmentSolver::in_class(int j) const noexcept { return !explicit_[j] && !is_special_[j]; }

int SparseAssignmentSolver::class_first() const noexcept {
  for (int p = 0; p < num_remaining_; ++p) {
    const int j = column_at(p);
    if (in_class(j)) return j;
  }
  return -1;
}

int SparseAssignmentSolver::class_last_free() const noexcept {
  int best = -1;
  int best_pos = -1;
  // Columns where the scan order started them: the largest position is the smallest free index.
  for (std::size_t w = first_free_word_; w < free_.size() && best < 0; ++w) {
    for (std::uint64_t bits = free_[w]; bits != 0; bits &= bits - 1) {
      const int j = static_cast<int>(w * 64 + static_cast<std::size_t>(std::countr_zero(bits)));
      if (!in_class(j) || pos_of_[j] >= 0) continue;
      best = j;
      best_pos = nc_ - 1 - j;
      break;
    }
  }
  for (const int j : moved_cols_) {
    if (in_class(j) && row4col_[j] == -1 && pos_of_[j] > best_pos) {
      best = j;
      best_pos = pos_of_[j];
    }
  }
  return best;
}

std::size_t SparseAssignmentSolver::special_rank(double v) const noexcept {
  // special_ is ordered by dual, largest first: the first position whose dual is at most v.
  return static_cast<std::size_t>(
      std::partition_point(special_.begin(), special_.end(), [&](int c) { return v_[c] > v; }) - special_.begin());
}

void SparseAssignmentSolver::materialize_special(int j) {
  // The dense scan's length for column j over the rows visited so far: for each in order, K - v(j).
  double shortest = kInf;
  int path = -1;
  for (const auto& [row, k] : scan_k_) {
    const double r = k - v_[j];
    if (r < shortest) {
      shortest = r;
      path = row;
    }
  }
  make_explicit(j, shortest, path);
  --lazy_specials_;
}

void SparseAssignmentSolver::make_explicit(int j, double shortest, int path) {
  explicit_[j] = 1;
  shortest_[j] = shortest;
  path_[j] = path;
  touched_.push_back(j);
  active_slot_[j] = static_cast<int>(active_.size());
  active_.push_back(j);
}

void SparseAssignmentSolver::set_assigned(int j, int row) {
  if (row4col_[j] == -1) {
    free_[static_cast<std::size_t>(j) / 64] &= ~(std::uint64_t{1} << (static_cast<unsigned>(j) % 64));
    while (first_free_word_ < free_.size() && free_[first_free_word_] == 0) ++first_free_word_;
  }
  row4col_[j] = row;
}

void SparseAssignmentSolver::dijkstra(int cur_row) {
  double min_val = 0.0;
  int i = cur_row;
  num_remaining_ = nc_;
  class_min_ = kInf;
  class_path_ = -1;
  lazy_specials_ = static_cast<int>(special_.size());
  scan_k_.clear();
  int sink = -1;
  while (sink == -1) {
    if (++step_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0);
      step_ = 1;
    }
    scanned_rows_.push_back(i);
    const double k_row = (min_val + background_) - u_[i];
    for (int k = begin_[i]; k < begin_[i + 1]; ++k) {
      const int j = col_[k];
      if (removed_[j]) continue;
      if (!explicit_[j]) {
        if (is_special_[j]) {
          materialize_special(j);  // over the rows before this one
        } else {
          make_explicit(j, class_min_, class_path_);
        }
      }
      stamp_[j] = step_;
      const double r = min_val + cost_[k] - u_[i] - v_[j];
      if (r < shortest_[j]) {
        shortest_[j] = r;
        path_[j] = i;
      }
    }
    for (const int j : active_) {
      if (stamp_[j] == step_) continue;
      const double r = k_row - v_[j];
      if (r < shortest_[j]) {
        shortest_[j] = r;
        path_[j] = i;
      }
    }
    if (k_row < class_min_) {
      class_min_ = k_row;
      class_path_ = i;
    }
    scan_k_.push_back({i, k_row});
    // The dense scan's pick: least length; among equals the last free column in scan order, else the first.
    const bool class_nonempty = num_remaining_ > static_cast<int>(active_.size()) + lazy_specials_;
    double lowest = class_nonempty ? class_min_ : kInf;
    for (const int j : active_) lowest = std::min(lowest, shortest_[j]);
    // A special column no visited row has an entry in has length min over the rows of K - v, which is
    // (K - v is monotone in K) class_min_ - v: those that could be picked join the explicit ones, in order
    // of their dual, largest first, until one is longer than the least length so far.
    for (std::size_t s = 0; lazy_specials_ > 0 && s < special_.size(); ++s) {
      const int j = special_[s];
      if (explicit_[j]) continue;
      if (!(class_min_ - v_[j] <= lowest)) break;
      materialize_special(j);
      lowest = std::min(lowest, shortest_[j]);
    }
    if (lowest == kInf) throw std::logic_error("sparse assignment: no augmenting path");
    int free_pick = -1, free_pos = -1, first_pick = -1, first_pos = nc_;
    for (const int j : active_) {
      if (shortest_[j] != lowest) continue;
      const int p = position_of(j);
      if (row4col_[j] == -1 && p > free_pos) {
        free_pick = j;
        free_pos = p;
      }
      if (p < first_pos) {
        first_pick = j;
        first_pos = p;
      }
    }
    if (class_nonempty && class_min_ == lowest) {
      if (const int j = class_last_free(); j >= 0 && position_of(j) > free_pos) {
        free_pick = j;
        free_pos = position_of(j);
      }
      if (free_pick < 0) {
        if (const int j = class_first(); j >= 0 && position_of(j) < first_pos) {
          first_pick = j;
          first_pos = position_of(j);
        }
      }
    }
    const int j = free_pick >= 0 ? free_pick : first_pick;
    if (!explicit_[j]) make_explicit(j, class_min_, class_path_);
    min_val = lowest;
    remove_at(position_of(j));
    removed_[j] = 1;
    const int slot = active_slot_[j];
    active_[slot] = active_.back();
    active_slot_[active_[slot]] = slot;
    active_.pop_back();
    scanned_cols_.push_back(j);
    if (row4col_[j] == -1) {
      sink = j;
    } else {
      i = row4col_[j];
    }
  }
  // Dual update.
  u_[cur_row] += min_val;
  for (const int r : scanned_rows_) {
    if (r != cur_row) u_[r] += min_val - shortest_[col4row_[r]];
  }
  for (const int c : scanned_cols_) {
    const double v_new = v_[c] - (min_val - shortest_[c]);
    if (v_new == v_[c]) continue;
    if (is_special_[c]) {
      special_.erase(std::find(special_.begin() + special_rank(v_[c]), special_.end(), c));
    } else {
      is_special_[c] = 1;
    }
    v_[c] = v_new;
    special_.insert(special_.begin() + special_rank(v_new), c);
  }
  // Augment along the path back to cur_row.
  int j = sink;
  while (true) {
    const int r = path_[j];
    set_assigned(j, r);
    std::swap(col4row_[r], j);
    if (r == cur_row) break;
  }
  // Reset the per-search state.
  for (const int c : touched_) {
    explicit_[c] = 0;
    removed_[c] = 0;
    shortest_[c] = kInf;
  }
  touched_.clear();
  active_.clear();
  for (const int p : moved_pos_) col_at_[p] = -1;
  for (const int c : moved_cols_) pos_of_[c] = -1;
  moved_pos_.clear();
  moved_cols_.clear();
  scanned_rows_.clear();
  scanned_cols_.clear();
}

}  // namespace mot3d
