#pragma once
// The affinity matrix's pairs off the candidates, for the gated Hungarian search (internal to the tracker).

#include <array>
#include <cstddef>
#include <limits>
#include <vector>

#include "affinity.hpp"
#include "mot3d/assign/gated_assignment.hpp"

namespace mot3d::track_detail {

/// The pairs of detections 0..rows (side 0) and predicted tracks (side 1) that are not candidates, as
/// costs (-affinity) for GatedAssignmentSolver, with lower bounds from their BEV distance:
///   GIoU: boxes further apart than their circumradii are disjoint, so the cost is at least
///     max(0, 1 - U / C_floor) (see GiouTerms);
///   distances: the 3D distance is at least the BEV one;
///   Mahalanobis: at least D / sigma (see Affinities::sigma).
/// For a whole side the other side's largest volume (area), smallest short side and largest
/// circumradius (sigma) stand in. Every bound leaves 1e-9 for rounding. Reads `affinities` after its
/// candidates(rows, ...).
class FarAffinities final : public FarCosts {
 public:
  FarAffinities(const Affinities& affinities, std::size_t rows);

  [[nodiscard]] double cost(int row, int col) const override;
  [[nodiscard]] double pair_bound(int row, int col) const override;
  [[nodiscard]] double off_entry_bound() const override;
  [[nodiscard]] double bound_beyond(int side, int index, double radius) const override;
  [[nodiscard]] double radius_for(int side, int index, double c) const override;
  bool within(int side, int index, double radius, std::vector<int>& out) const override;

 private:
  struct Stats {
    double volume_max = 0.0, area_max = 0.0, area_min = std::numeric_limits<double>::infinity();
    double short_min = std::numeric_limits<double>::infinity();
    double radius_max = 0.0, sigma_max = 0.0;
    double x_min = 0.0, x_max = 0.0, z_min = 0.0, z_max = 0.0;
  };

  [[nodiscard]] Stats side_stats(int side, std::size_t n) const;
  [[nodiscard]] GiouTerms side_terms(const Box3D& q, const Stats& other) const noexcept;
  [[nodiscard]] const Box3D& box(int side, int index) const noexcept {
    return a_.box(side, static_cast<std::size_t>(index));
  }
  [[nodiscard]] double sigma(int side, int index) const noexcept {
    return side == 0 ? stats_[1].sigma_max : a_.sigma(static_cast<std::size_t>(index));
  }
  [[nodiscard]] std::size_t side_size(int side) const noexcept { return side == 0 ? rows_ : a_.track_count(); }

  const Affinities& a_;
  std::size_t rows_;
  std::array<Stats, 2> stats_;
  mutable const BevGrid* det_grid_ = nullptr;  // over the detections, built on first use (a transposed search)
};

}  // namespace mot3d::track_detail
