#pragma once
/// \file
/// The rectangular assignment of LinearAssignmentSolver on a matrix whose every element is defined but
/// only a few are cheap to know: rows and columns are points in the plane (box centres), the elements near
/// each point are given, and every other one is computed on demand, only where a bound from the distance
/// between its row and its column cannot rule it out. The dense solver's result exactly, ties included.

#include <cstdint>
#include <span>
#include <vector>

#include "mot3d/assign/detail/search_support.hpp"
#include "mot3d/assign/sparse_assignment.hpp"

namespace mot3d {

/// The costs of a matrix off its given entries, for GatedAssignmentSolver (minimisation). Rows are side 0,
/// columns side 1; each element of either side is a point, and a pair's cost is bounded from below by the
/// distance between its points. Every bound must hold for the value cost() computes, rounding included.
class FarCosts {
 public:
  virtual ~FarCosts() = default;
  /// The element (row, col) of a pair that is not among the entries, exactly as the dense matrix holds it.
  [[nodiscard]] virtual double cost(int row, int col) const = 0;
  /// A lower bound on cost(row, col), much cheaper than it.
  [[nodiscard]] virtual double pair_bound(int row, int col) const = 0;
  /// A lower bound on the cost of every pair that is not among the entries.
  [[nodiscard]] virtual double off_entry_bound() const = 0;
  /// A lower bound on the cost between element `index` of `side` and every element of the other side
  /// further than `radius` from it.
  [[nodiscard]] virtual double bound_beyond(int side, int index, double radius) const = 0;
  /// A radius beyond which every cost of element `index` of `side` is at least `cost` (an estimate: the
  /// solver checks bound_beyond() after using it); infinity when no radius is known to be enough.
  [[nodiscard]] virtual double radius_for(int side, int index, double cost) const = 0;
  /// Appends to `out` every element of the other side within `radius` of element `index` of `side` (and
  /// maybe some further away). Returns true when it appended them all.
  virtual bool within(int side, int index, double radius, std::vector<int>& out) const = 0;
};

/// Solves the rectangular linear sum assignment problem (minimisation) on a matrix given as its entries
/// (a SparseMatrixView: the pairs that are cheap to know, such as those whose boxes are close) and a
/// FarCosts for every other element, and returns exactly what LinearAssignmentSolver::solve returns for
/// the whole matrix written out densely, including the choice among optimal assignments.
///
/// It runs the dense shortest augmenting path search step for step. A column enters a search (its path
/// length is computed, over every row visited so far, as the dense scan computes it) when a visited row
/// has an entry in it or when the distance bound of some visited row cannot show it longer than the
/// shortest path so far; every other column is provably longer, so the dense scan could not pick it and
/// its length is never needed. Each visited row's neighbourhood is searched out only as far as that
/// proof needs, and what it finds (the columns and, once computed, their pair bounds) is kept for the rest
/// of the solve: near the end of a nearly square problem the same rows lie on search after search. A
/// column's length is first bounded by off_entry_bound() (which settles most, since a well-matched row's
/// dual is low), then by its pair bound, and its cost computed only when neither shows it longer. The cost
/// of a search is then the entries and near neighbours of the rows it visits, not the width of the
/// matrix. On a warm solver solve() allocates nothing.
class GatedAssignmentSolver {
 public:
  /// row_to_col must have `m.rows` entries; on return row_to_col[r] is r's column or -1. Throws
  /// std::invalid_argument for a malformed matrix (see SparseAssignmentSolver::solve).
  void solve(const SparseMatrixView& m, const FarCosts& far, std::span<int> row_to_col);

 private:
  /// A row visited by the current search.
  struct Visit {
    int row = 0;
    double min_val = 0.0;   // the search's min_val when the row was visited
    double radius = -1.0;   // its neighbourhood searched out to here (< 0: not at all)
    double bound = 0.0;     // a lower bound on its cost to every column not in the search
    bool complete = false;  // the neighbourhood searched holds every column
  };

  /// The far costs computed in this solve, each computed once: an open-addressing table keyed by
  /// row * cols + col, cleared in O(1) by a generation stamp.
  class CostMemo {
   public:
    void clear(std::size_t expected);
    /// The slot of `key`; `found` says whether it already holds a value.
    double& slot(std::uint64_t key, bool& found);

   private:
    void grow();
    std::vector<std::uint64_t> keys_;
    std::vector<double> values_;
    std::vector<std::uint32_t> stamps_;
    std::uint32_t generation_ = 0;
    std::size_t count_ = 0;
  };

  /// The columns within `radius` of a row (maybe more) with their pair bounds, kept for the whole solve.
  struct Neighbourhood {
    std::size_t begin = 0, end = 0;  // in hood_pool_
    double radius = -1.0;            // < 0: not searched yet
    bool complete = false;           // holds every column
  };
  struct NearColumn {
    int col = 0;
    double bound = 0.0;
  };

  void solve_wide();
  void dijkstra(int cur_row);
  [[nodiscard]] double far_cost(int i, int j);
  [[nodiscard]] double far_bound(int i, int j) const;
  void relax(int i, double min_val, int j);
  /// Brings column j into the search; a lazy column keeps only a lower bound on its length until
  /// resolve() computes it (when the bound reaches the least length).
  void materialize(int j, bool lazy);
  void resolve(int j);
  /// Resolves the lazy columns from active_[from] on whose bound is not above `lowest`; returns the
  /// least length with them.
  [[nodiscard]] double resolve_below(double lowest, std::size_t from);
  /// Searches the visit's neighbourhood further out and brings in the columns found that its bound cannot
  /// rule out (with `all`, every column found). False when that changed nothing.
  bool expand(Visit& visit, double lowest, bool all);
  [[nodiscard]] double lower_length(const Visit& visit) const noexcept;

  const FarCosts* far_ = nullptr;
  double off_entry_ = 0.0;  // far_->off_entry_bound()
  bool transposed_ = false;
  int nr_ = 0, nc_ = 0;
  detail::WideRows wide_;
  detail::ScanOrder scan_;
  // Persistent state of the search.
  std::vector<double> u_, v_;
  double v_max_ = 0.0;  // at least every v_ (they start at 0 and, but for rounding, only fall)
  std::vector<int> col4row_, row4col_;
  // Per-search state.
  std::vector<Visit> visits_;
  std::vector<double> shortest_;
  std::vector<int> path_;
  std::vector<char> explicit_, removed_;
  std::vector<char> lazy_;  // in the search, with a lower bound in shortest_ rather than its length
  std::vector<int> active_, active_slot_, touched_;
  std::vector<int> scanned_cols_;
  std::vector<int> near_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t step_ = 0;
  CostMemo memo_;
  std::vector<Neighbourhood> hoods_;  // per row of the solve
  std::vector<NearColumn> hood_pool_;
  std::size_t hood_budget_ = 0;      // entries hood_pool_ may hold
  std::vector<double> known_bound_;  // a row's bounds while its neighbourhood grows, by column
  std::vector<std::uint32_t> known_stamp_;
  std::uint32_t known_step_ = 0;
};

}  // namespace mot3d
