#include "mot3d/assign/linear_assignment.hpp"

#include "mot3d/assign/detail/search_support.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>

namespace mot3d {

bool LinearAssignmentSolver::solve(MatrixView cost, bool maximize, std::span<int> row_to_col) {
  assert(static_cast<int>(row_to_col.size()) == cost.rows);
  std::fill(row_to_col.begin(), row_to_col.end(), -1);
  if (cost.rows == 0 || cost.cols == 0) return true;
  const bool transpose = cost.cols < cost.rows;
  const int nr = transpose ? cost.cols : cost.rows;
  const int nc = transpose ? cost.rows : cost.cols;
  cost_.resize(static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc));
  const double sign = maximize ? -1.0 : 1.0;
  for (int i = 0; i < nr; ++i) {
    for (int j = 0; j < nc; ++j) {
      const double c = transpose ? cost(j, i) : cost(i, j);
      cost_[static_cast<std::size_t>(i) * nc + j] = sign * c;
    }
  }
  if (!solve_wide(nr, nc)) return false;
  for (int i = 0; i < nr; ++i) {
    if (transpose) {
      row_to_col[col4row_[i]] = i;
    } else {
      row_to_col[i] = col4row_[i];
    }
  }
  return true;
}

bool LinearAssignmentSolver::solve_wide(int nr, int nc) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  u_.assign(nr, 0.0);
  v_.assign(nc, 0.0);
  shortest_.resize(nc);
  path_.assign(nc, -1);
  col4row_.assign(nr, -1);
  row4col_.assign(nc, -1);
  remaining_.resize(nc);
  sr_.resize(nr);
  sc_.resize(nc);

  for (int cur_row = 0; cur_row < nr; ++cur_row) {
    // Dijkstra-like search for the shortest augmenting path from cur_row to a free column, on reduced
    // costs c(i, j) - u(i) - v(j) >= 0.
    double min_val = 0.0;
    int i = cur_row;
    int num_remaining = nc;
    for (int it = 0; it < nc; ++it) remaining_[it] = nc - it - 1;
    std::fill(sr_.begin(), sr_.end(), 0);
    std::fill(sc_.begin(), sc_.end(), 0);
    std::fill(shortest_.begin(), shortest_.end(), kInf);
    int sink = -1;
    while (sink == -1) {
      int index = -1;
      double lowest = kInf;
      sr_[i] = 1;
      const double* row = cost_.data() + static_cast<std::size_t>(i) * nc;
      for (int it = 0; it < num_remaining; ++it) {
        const int j = remaining_[it];
        const double r = min_val + row[j] - u_[i] - v_[j];
        if (r < shortest_[j]) {
          path_[j] = i;
          shortest_[j] = r;
        }
        // Prefer a free column among equals: it ends the search sooner.
        if (shortest_[j] < lowest || (shortest_[j] == lowest && row4col_[j] == -1)) {
          lowest = shortest_[j];
          index = it;
        }
      }
      min_val = lowest;
      if (min_val == kInf || index < 0) {
        std::fill(col4row_.begin(), col4row_.end(), -1);
        return false;
      }
      const int j = remaining_[index];
      if (row4col_[j] == -1) {
        sink = j;
      } else {
        i = row4col_[j];
      }
      sc_[j] = 1;
      remaining_[index] = remaining_[--num_remaining];
    }
    // Dual update.
    u_[cur_row] += min_val;
    for (int r = 0; r < nr; ++r) {
      if (sr_[r] && r != cur_row) u_[r] += min_val - shortest_[col4row_[r]];
    }
    for (int c = 0; c < nc; ++c) {
      if (sc_[c]) v_[c] -= min_val - shortest_[c];
    }
    detail::augment(sink, cur_row, path_, row4col_, col4row_);
  }
  return true;
}

std::vector<int> linear_sum_assignment(MatrixView cost, bool maximize) {
  LinearAssignmentSolver solver;
  std::vector<int> row_to_col(cost.rows, -1);
  solver.solve(cost, maximize, row_to_col);
  return row_to_col;
}

void greedy_assignment(MatrixView cost, bool maximize, std::span<int> row_to_col, std::vector<int>& scratch) {
  assert(static_cast<int>(row_to_col.size()) == cost.rows);
  std::fill(row_to_col.begin(), row_to_col.end(), -1);
  const int n = cost.rows * cost.cols;
  // scratch = [pair order (n) | column taken flags (cols)]
  scratch.resize(static_cast<std::size_t>(n) + static_cast<std::size_t>(cost.cols));
  const auto order = std::span<int>(scratch).first(n);
  const auto col_taken = std::span<int>(scratch).subspan(n);
  std::iota(order.begin(), order.end(), 0);
  std::fill(col_taken.begin(), col_taken.end(), 0);
  const double sign = maximize ? -1.0 : 1.0;
  // Index as tie-breaker: a total order, so the result equals a stable sort's without its buffer.
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double ca = sign * cost.data[a];
    const double cb = sign * cost.data[b];
    return ca < cb || (ca == cb && a < b);
  });
  int matched = 0;
  const int max_matches = std::min(cost.rows, cost.cols);
  for (int k = 0; k < n && matched < max_matches; ++k) {
    const double c_k = cost.data[order[k]];
    if (!std::isfinite(c_k)) break;  // forbidden pairs sort last
    const int r = order[k] / cost.cols;
    const int c = order[k] % cost.cols;
    if (row_to_col[r] != -1 || col_taken[c]) continue;
    row_to_col[r] = c;
    col_taken[c] = 1;
    ++matched;
  }
}

}  // namespace mot3d
