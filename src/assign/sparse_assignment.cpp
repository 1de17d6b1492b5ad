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

void SparseAssignmentSolver::solve(const SparseMatrixView& m, bool maximize, std::span<int> row_to_col) {
  if (row_to_col.size() != static_cast<std::size_t>(std::max(m.rows, 0))) {
    throw std::invalid_argument("sparse assignment: row_to_col must have one entry per row");
  }
  detail::check_sparse_matrix(m, stamp_);
  std::fill(row_to_col.begin(), row_to_col.end(), -1);
  if (m.rows == 0 || m.cols == 0) return;
  const bool transpose = m.cols < m.rows;
  wide_.load(m, maximize ? -1.0 : 1.0, transpose);
  nr_ = wide_.rows;
  nc_ = wide_.cols;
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
  scan_.start(nc_);
  stamp_.assign(nc, 0);
  step_ = 0;
  active_.clear();
  touched_.clear();
  for (int cur_row = 0; cur_row < nr_; ++cur_row) dijkstra(cur_row);
}

bool SparseAssignmentSolver::in_class(int j) const noexcept { return !explicit_[j] && !is_special_[j]; }

int SparseAssignmentSolver::class_first() const noexcept {
  for (int p = 0; p < scan_.remaining(); ++p) {
    const int j = scan_.column_at(p);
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
      if (!in_class(j) || !scan_.unmoved(j)) continue;
      best = j;
      best_pos = nc_ - 1 - j;
      break;
    }
  }
  for (const int j : scan_.moved()) {
    if (in_class(j) && row4col_[j] == -1 && scan_.position_of(j) > best_pos) {
      best = j;
      best_pos = scan_.position_of(j);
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
  scan_.begin_search();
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
    for (int k = wide_.begin[i]; k < wide_.begin[i + 1]; ++k) {
      const int j = wide_.col[k];
      if (removed_[j]) continue;
      if (!explicit_[j]) {
        if (is_special_[j]) {
          materialize_special(j);  // over the rows before this one
        } else {
          make_explicit(j, class_min_, class_path_);
        }
      }
      stamp_[j] = step_;
      const double r = min_val + wide_.cost[k] - u_[i] - v_[j];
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
    const bool class_nonempty = scan_.remaining() > static_cast<int>(active_.size()) + lazy_specials_;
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
    detail::ScanPick pick = detail::pick_least(active_, shortest_, lowest, scan_, row4col_);
    if (class_nonempty && class_min_ == lowest) {
      if (const int j = class_last_free(); j >= 0) pick.offer(j, scan_.position_of(j), true);
      if (pick.free_col < 0) {
        if (const int j = class_first(); j >= 0) pick.offer(j, scan_.position_of(j), row4col_[j] == -1);
      }
    }
    const int j = pick.column();
    if (!explicit_[j]) make_explicit(j, class_min_, class_path_);
    min_val = lowest;
    scan_.remove_at(scan_.position_of(j));
    removed_[j] = 1;
    detail::remove_listed(j, active_, active_slot_);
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
  scan_.end_search();
  scanned_rows_.clear();
  scanned_cols_.clear();
}

}  // namespace mot3d
