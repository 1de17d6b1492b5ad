#include "mot3d/assign/gated_assignment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace mot3d {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();  // a pair bound not computed yet

}  // namespace

// The search below is LinearAssignmentSolver::solve_wide with the remaining columns split in two. A
// column "in the search" carries its path length exactly as the dense scan computes it: the least over
// the visited rows, in order, of min_val + c(i, j) - u(i) - v(j), the first row reaching it its path.
// Every other column j is provably longer than the shortest path found: for each visited row i, c(i, j)
// is at least the row's bound b(i) (from its entries, or from how far out its neighbourhood has been
// searched), v(j) is at most v_max, and rounding is monotone, so min_val + b(i) - u(i) - v_max bounds j's
// length from below. The dense scan picks a column of least length, so it never picks such a column, and
// nothing else of it is used before the search ends. Columns join when a visited row has an entry in them
// or when a row's bound is not above the least length: its neighbourhood is then searched further out.

void GatedAssignmentSolver::solve(const SparseMatrixView& m, const FarCosts& far, std::span<int> row_to_col) {
  if (row_to_col.size() != static_cast<std::size_t>(std::max(m.rows, 0))) {
    throw std::invalid_argument("gated assignment: row_to_col must have one entry per row");
  }
  detail::check_sparse_matrix(m, stamp_);
  std::fill(row_to_col.begin(), row_to_col.end(), -1);
  if (m.rows == 0 || m.cols == 0) return;
  far_ = &far;
  off_entry_ = far.off_entry_bound();
  transposed_ = m.cols < m.rows;
  wide_.load(m, 1.0, transposed_);
  nr_ = wide_.rows;
  nc_ = wide_.cols;
  memo_.clear(8 * static_cast<std::size_t>(nr_));
  hoods_.assign(static_cast<std::size_t>(nr_), Neighbourhood{});
  hood_pool_.clear();
  hood_budget_ = 64 * static_cast<std::size_t>(nc_);
  known_stamp_.assign(static_cast<std::size_t>(nc_), 0);
  known_bound_.resize(static_cast<std::size_t>(nc_));
  known_step_ = 0;
  solve_wide();
  for (int i = 0; i < nr_; ++i) {
    if (transposed_) {
      row_to_col[col4row_[i]] = i;
    } else {
      row_to_col[i] = col4row_[i];
    }
  }
  far_ = nullptr;
}

void GatedAssignmentSolver::solve_wide() {
  const auto nr = static_cast<std::size_t>(nr_);
  const auto nc = static_cast<std::size_t>(nc_);
  u_.assign(nr, 0.0);
  v_.assign(nc, 0.0);
  v_max_ = 0.0;
  col4row_.assign(nr, -1);
  row4col_.assign(nc, -1);
  shortest_.assign(nc, kInf);
  path_.assign(nc, -1);
  explicit_.assign(nc, 0);
  lazy_.assign(nc, 0);
  removed_.assign(nc, 0);
  active_slot_.assign(nc, -1);
  stamp_.assign(nc, 0);
  step_ = 0;
  scan_.start(nc_);
  active_.clear();
  touched_.clear();
  for (int cur_row = 0; cur_row < nr_; ++cur_row) dijkstra(cur_row);
}

void GatedAssignmentSolver::CostMemo::clear(std::size_t expected) {
  if (keys_.size() < 2 * expected || keys_.empty()) {
    std::size_t n = 64;
    while (n < 2 * expected) n *= 2;
    keys_.assign(n, 0);
    values_.assign(n, 0.0);
    stamps_.assign(n, 0);
    generation_ = 0;
  }
  if (++generation_ == 0) {
    std::fill(stamps_.begin(), stamps_.end(), 0);
    generation_ = 1;
  }
  count_ = 0;
}

double& GatedAssignmentSolver::CostMemo::slot(std::uint64_t key, bool& found) {
  if (2 * (count_ + 1) > keys_.size()) grow();
  const std::size_t mask = keys_.size() - 1;
  for (std::size_t s = ((key * 0x9E3779B97F4A7C15ULL) >> 20) & mask;; s = (s + 1) & mask) {
    if (stamps_[s] != generation_) {
      stamps_[s] = generation_;
      keys_[s] = key;
      ++count_;
      found = false;
      return values_[s];
    }
    if (keys_[s] == key) {
      found = true;
      return values_[s];
    }
  }
}

void GatedAssignmentSolver::CostMemo::grow() {
  std::vector<std::uint64_t> keys;
  std::vector<double> values;
  for (std::size_t s = 0; s < keys_.size(); ++s) {
    if (stamps_[s] != generation_) continue;
    keys.push_back(keys_[s]);
    values.push_back(values_[s]);
  }
  const std::size_t n = std::max<std::size_t>(64, 2 * keys_.size());
  keys_.assign(n, 0);
  values_.assign(n, 0.0);
  stamps_.assign(n, 0);
  generation_ = 1;
  count_ = 0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    bool found = false;
    slot(keys[k], found) = values[k];
  }
}

double GatedAssignmentSolver::far_cost(int i, int j) {
  bool found = false;
  const std::uint64_t key =
      static_cast<std::uint64_t>(i) * static_cast<std::uint64_t>(nc_) + static_cast<std::uint64_t>(j);
  double& value = memo_.slot(key, found);
  if (!found) value = transposed_ ? far_->cost(j, i) : far_->cost(i, j);
  return value;
}

double GatedAssignmentSolver::far_bound(int i, int j) const {
  return transposed_ ? far_->pair_bound(j, i) : far_->pair_bound(i, j);
}

void GatedAssignmentSolver::relax(int i, double min_val, int j) {
  // Off the entries, from the cheapest proof up: the floor every off-entry cost meets (enough for most
  // pairs: a well-matched row's dual is low), the pair's bound, and the cost only when neither shows that
  // row i cannot shorten the path. (The same operations in the same order as the length: rounding is
  // monotone, so a lower cost never gives a longer length.) A column whose length is not yet needed only
  // keeps its lower bound.
  if (!(min_val + off_entry_ - u_[i] - v_[j] < shortest_[j])) return;
  const double bound = min_val + std::max(off_entry_, far_bound(i, j)) - u_[i] - v_[j];
  if (lazy_[j]) {
    shortest_[j] = std::min(shortest_[j], bound);
    return;
  }
  if (!(bound < shortest_[j])) return;
  const double r = min_val + far_cost(i, j) - u_[i] - v_[j];
  if (r < shortest_[j]) {
    shortest_[j] = r;
    path_[j] = i;
  }
}

void GatedAssignmentSolver::materialize(int j, bool lazy) {
  explicit_[j] = 1;
  shortest_[j] = kInf;
  path_[j] = -1;
  touched_.push_back(j);
  active_slot_[j] = static_cast<int>(active_.size());
  active_.push_back(j);
  lazy_[j] = lazy ? 1 : 0;
  for (const Visit& visit : visits_) relax(visit.row, visit.min_val, j);
}

void GatedAssignmentSolver::resolve(int j) {
  // The relaxations over the visited rows in their order, as an eager column had them.
  lazy_[j] = 0;
  shortest_[j] = kInf;
  path_[j] = -1;
  for (const Visit& visit : visits_) relax(visit.row, visit.min_val, j);
}

double GatedAssignmentSolver::resolve_below(double lowest, std::size_t from) {
  // A lazy column's bound above `lowest` shows it longer than the pick; one at or below it is resolved,
  // which can only lower `lowest` (so one pass settles every column).
  for (std::size_t a = from; a < active_.size(); ++a) {
    const int j = active_[a];
    if (!lazy_[j] || shortest_[j] > lowest) continue;
    resolve(j);
    lowest = std::min(lowest, shortest_[j]);
  }
  return lowest;
}

double GatedAssignmentSolver::lower_length(const Visit& visit) const noexcept {
  return visit.min_val + visit.bound - u_[visit.row] - v_max_;
}

bool GatedAssignmentSolver::expand(Visit& visit, double lowest, bool all) {
  const int side = transposed_ ? 1 : 0;
  // The cost every column left out must exceed for the row's bound to clear `lowest`, with room for
  // rounding. With no column in the search yet every column found joins, out to the reach of the
  // entries' bound at first and twice as far each time nothing is found.
  double need = kInf;
  double radius = kInf;
  if (std::isfinite(lowest)) {
    const double u = u_[visit.row];
    const double slack = 1e-9 * (1.0 + std::abs(lowest) + std::abs(visit.min_val) + std::abs(u) + std::abs(v_max_));
    need = lowest - visit.min_val + u + v_max_ + slack;
    radius = far_->radius_for(side, visit.row, need);
  }
  // At most double what has been searched (from the reach of the entries' bound at first): nearer
  // columns found first lower `lowest`, and with it how far out the search must go.
  const double step =
      visit.radius < 0.0 ? far_->radius_for(side, visit.row, far_->off_entry_bound()) : 2.0 * visit.radius;
  if (!(radius <= step)) radius = step;
  if (visit.complete) {
    radius = visit.radius;  // nothing further out
  } else if (!(radius > visit.radius)) {
    // Far enough already when what held the bound down were columns left out for a smaller `need`.
    const bool far_enough =
        std::isfinite(lowest) && visit.radius >= 0.0 && far_->bound_beyond(side, visit.row, visit.radius) > need;
    radius = far_enough ? visit.radius : std::max(1e-3, 2.0 * std::max(visit.radius, 0.0));
  }
  // The row's neighbourhood as an earlier search of this solve found it, if that reached far enough: a row
  // whose path is long is visited by search after search, each time with a new `need`.
  Neighbourhood& hood = hoods_[static_cast<std::size_t>(visit.row)];
  if (!(hood.complete || hood.radius >= radius)) {
    near_.clear();
    const bool complete_now = far_->within(side, visit.row, radius, near_);
    hood.complete = complete_now;
    hood.radius = radius;
    // The bounds the smaller neighbourhood computed carry over.
    if (++known_step_ == 0) {
      std::fill(known_stamp_.begin(), known_stamp_.end(), 0);
      known_step_ = 1;
    }
    for (std::size_t k = hood.begin; k < hood.end; ++k) {
      const NearColumn& near = hood_pool_[k];
      if (std::isnan(near.bound)) continue;
      known_stamp_[near.col] = known_step_;
      known_bound_[near.col] = near.bound;
    }
    // Memory stays bounded: the old list's room is reused when it is the last one (a row widened again in
    // the same search), and past a budget every kept neighbourhood is dropped and found again when needed.
    if (hood.end == hood_pool_.size()) {
      hood_pool_.resize(hood.begin);
    } else if (hood_pool_.size() + near_.size() > hood_budget_) {
      std::fill(hoods_.begin(), hoods_.end(), Neighbourhood{});
      hood_pool_.clear();
      hood.radius = radius;
      hood.complete = complete_now;
    }
    hood.begin = hood_pool_.size();
    for (const int j : near_) hood_pool_.push_back({j, known_stamp_[j] == known_step_ ? known_bound_[j] : kUnknown});
    hood.end = hood_pool_.size();
  }
  radius = hood.radius;
  // A column found whose own bound already clears `need` stays out; the row's bound covers it. (visit
  // stays valid: materialize() reads visits_ but does not grow it.)
  const std::size_t before = active_.size();
  double left_out = kInf;
  for (std::size_t k = hood.begin; k < hood.end; ++k) {
    NearColumn& near = hood_pool_[k];
    const int j = near.col;
    if (removed_[j] || explicit_[j]) continue;
    if (!all && need < kInf) {
      if (std::isnan(near.bound)) near.bound = std::max(off_entry_, far_bound(visit.row, j));
      if (near.bound > need) {
        left_out = std::min(left_out, near.bound);
        continue;
      }
    }
    materialize(j, /*lazy=*/true);
  }
  const double old_bound = visit.bound, old_radius = visit.radius;
  visit.radius = radius;
  visit.complete = hood.complete;
  const double beyond = hood.complete ? kInf : far_->bound_beyond(side, visit.row, radius);
  visit.bound = std::max(far_->off_entry_bound(), std::min(beyond, left_out));
  return active_.size() > before || visit.bound > old_bound || radius > old_radius;
}

void GatedAssignmentSolver::dijkstra(int cur_row) {
  double min_val = 0.0;
  int i = cur_row;
  scan_.begin_search();
  visits_.clear();
  int sink = -1;
  while (sink == -1) {
    if (++step_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0);
      step_ = 1;
    }
    // Visit row i: its entries, exactly; the columns in the search, through the bound first.
    for (int k = wide_.begin[i]; k < wide_.begin[i + 1]; ++k) {
      const int j = wide_.col[k];
      if (removed_[j]) continue;
      if (!explicit_[j]) {
        materialize(j, /*lazy=*/false);  // over the rows before this one
      } else if (lazy_[j]) {
        resolve(j);
      }
      stamp_[j] = step_;
      const double r = min_val + wide_.cost[k] - u_[i] - v_[j];
      if (r < shortest_[j]) {
        shortest_[j] = r;
        path_[j] = i;
      }
    }
    for (std::size_t a = 0; a < active_.size(); ++a) {
      const int j = active_[a];
      if (stamp_[j] != step_) relax(i, min_val, j);
    }
    visits_.push_back({i, min_val, -1.0, far_->off_entry_bound(), false});
    double lowest = kInf;
    for (const int j : active_) {
      if (!lazy_[j]) lowest = std::min(lowest, shortest_[j]);
    }
    lowest = resolve_below(lowest, 0);
    // Bring in every column that a visited row's bound cannot show to be longer than `lowest`. Each round
    // grows a search or tightens a bound; a FarCosts whose bounds contradict its costs could stall that,
    // which ends in an error rather than a hang.
    for (long round = 0;; ++round) {
      // (Doubling a radius through the whole range of a double takes under 1,100 rounds.)
      if (round > 2048 * static_cast<long>(visits_.size()) + 8 * static_cast<long>(nc_)) {
        throw std::logic_error("gated assignment: the search does not settle (FarCosts bounds inconsistent?)");
      }
      Visit* weakest = nullptr;
      double weakest_length = kInf;
      for (Visit& visit : visits_) {
        const double l = lower_length(visit);
        if (l <= lowest && (weakest == nullptr || l < weakest_length)) {
          weakest = &visit;
          weakest_length = l;
        }
      }
      if (weakest == nullptr) break;
      const std::size_t before = active_.size();
      // A row searched out to the end that made no progress (rounding at the bound) takes in everything.
      if (!expand(*weakest, lowest, /*all=*/false)) expand(*weakest, lowest, /*all=*/true);
      for (std::size_t a = before; a < active_.size(); ++a) {
        if (!lazy_[active_[a]]) lowest = std::min(lowest, shortest_[active_[a]]);
      }
      lowest = resolve_below(lowest, before);
    }
    if (lowest == kInf) throw std::logic_error("gated assignment: no augmenting path");
    // The dense scan's pick: least length; among equals the last free column in scan order, else the first.
    const int j = detail::pick_least(active_, shortest_, lowest, scan_, row4col_).column();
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
  // Dual update, as the dense solver does it.
  u_[cur_row] += min_val;
  for (const Visit& visit : visits_) {
    if (visit.row != cur_row) u_[visit.row] += min_val - shortest_[col4row_[visit.row]];
  }
  for (const int c : scanned_cols_) {
    v_[c] -= min_val - shortest_[c];
    v_max_ = std::max(v_max_, v_[c]);
  }
  detail::augment(sink, cur_row, path_, row4col_, col4row_);
  for (const int c : touched_) {
    explicit_[c] = 0;
    lazy_[c] = 0;
    removed_[c] = 0;
    shortest_[c] = kInf;
  }
  touched_.clear();
  active_.clear();
  scan_.end_search();
  scanned_cols_.clear();
}

}  // namespace mot3d
