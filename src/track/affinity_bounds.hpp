#pragma once
// Bounds on a box pair's affinity from their sizes and distance: what lets association skip the pairs that
// cannot match (internal to the tracker).

#include <algorithm>
#include <cmath>
#include <limits>

#include "mot3d/geometry/box3d.hpp"
#include "mot3d/geometry/overlap.hpp"

namespace mot3d::track_detail {

/// The radius of the circle about the footprint, rounded up (every use needs a radius at least the exact
/// one: a reach, or "further apart than this, the footprints are disjoint"). sqrt is within 2 ulp of the
/// exact value, and much cheaper than hypot, which only takes over when the squares under- or overflow.
[[nodiscard]] inline double circumradius(const Box3D& b) noexcept {
  constexpr double kUp = 1.0 + 1e-15;
  const double s = b.l * b.l + b.w * b.w;
  if (s > 1e-300 && s < 1e300) return 0.5 * std::sqrt(s) * kUp;
  return 0.5 * std::hypot(b.l, b.w) * kUp;
}

/// GIoU of boxes far apart. Boxes whose centres are further apart than their circumradii have disjoint
/// footprints, IoU 0 and GIoU = U / C - 1, with U their summed volumes (areas in BEV) and C their hull's.
/// With centres D apart the BEV hull holds three disjoint pieces: the trapezoid between the boxes' chords
/// through their centres across the joining line (each chord at least the box's shorter side s: at least
/// D (s_a + s_b) / 2) and the half of each box beyond its chord (A / 2: a rectangle is symmetric about
/// its centre). A 3D hull is that times the vertical span h, so C >= (D (s_a + s_b) + A_a + A_b) h / 2.
/// The terms of that bound for a pair, or, with the extremes of a set standing in, for a box against
/// any box of the set (U and A_a + A_b's largest and smallest, s's smallest, h's smallest):
struct GiouTerms {
  double u;  ///< summed volumes (areas in BEV)
  double s;  ///< summed shorter sides
  double a;  ///< summed footprint areas
  double h;  ///< vertical span (1 in BEV)
};

/// The largest centre distance at which two disjoint boxes can still have GIoU >= tau: C <= U / (1 + tau)
/// needs D <= (2 U / ((1 + tau) h) - A_a - A_b) / (s_a + s_b). (Overlapping boxes are within the sum of
/// their circumradii, which callers add.)
[[nodiscard]] inline double giou_reach(const GiouTerms& g, double tau) noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (!(1.0 + tau > 0.0)) return kInf;  // every GIoU reaches a threshold of -1
  const double r = (2.0 * g.u / ((1.0 + tau) * g.h) - g.a) / g.s;
  return std::isfinite(r) ? std::max(r, 0.0) * (1.0 + 1e-6) : kInf;
}

/// A lower bound on the cost -GIoU of disjoint boxes from a lower bound `hull` on their BEV hull's area:
/// 1 - U / C, and at least 0 (GIoU <= IoU = 0), less a slack for rounding; `hull` loses a relative 1e-12
/// first.
[[nodiscard]] inline double giou_cost_floor_of_hull(double u, double hull, double h) noexcept {
  const double f = 1.0 - u / (hull * (1.0 - 1e-12) * h);
  return (f > 0.0 ? f : 0.0) - 1e-9;
}

/// The same for disjoint boxes with centres d apart, from the chord bound.
[[nodiscard]] inline double giou_cost_floor(const GiouTerms& g, double d) noexcept {
  return giou_cost_floor_of_hull(g.u, 0.5 * (d * g.s + g.a), g.h);
}

/// What the GIoU bound of a pair needs of each box, computed once a frame.
struct BoxTerms {
  double x = 0.0, z = 0.0, radius = 0.0, area = 0.0, volume = 0.0, short_side = 0.0, top = 0.0, bottom = 0.0;
  BevRect rect;

  /// The terms of box b, whose bev_rect is `rect`.
  static BoxTerms of(const Box3D& b, const BevRect& rect) noexcept {
    return {b.x, b.z, circumradius(b), b.l * b.w, b.l * b.w * b.h, std::min(b.l, b.w), b.y_top(), b.y_bottom(), rect};
  }
};

/// True when boxes a and b, centres dist2 apart squared, are out of the GIoU gate for threshold tau by the
/// chord bound alone: their circumscribed circles are apart and giou_cost_floor() of the pair's own terms
/// at that distance passes -tau with a relative 1e-6 to spare, far above the floors' slack. Then
/// giou_pair_floor() rules the pair out too (its hull floor is never below the chord bound's), so this only
/// spares it: D s h (1 + tau) >= 2 U (1 + 1e-6) - A h (1 + tau), squared, is a few products where the hull
/// floor takes a square root and a division. Thresholds within 0.01 of -1 leave every pair to the floor.
[[nodiscard]] inline bool giou_chord_rules_out(
    const BoxTerms& a, const BoxTerms& b, double dist2, double tau, bool bev) noexcept {
  const double room = 1.0 + tau;
  if (!(room >= 0.01)) return false;
  const double r = a.radius + b.radius;
  if (!(dist2 > r * r * (1.0 + 1e-9))) return false;  // may overlap: the chord bound is for disjoint boxes
  const double u = bev ? a.area + b.area : a.volume + b.volume;
  const double h = bev ? 1.0 : std::max(a.bottom, b.bottom) - std::min(a.top, b.top);
  const double per_metre = (a.short_side + b.short_side) * h * room;
  const double needed = 2.0 * u * (1.0 + 1e-6) - (a.area + b.area) * h * room;
  return needed <= 0.0 || dist2 * per_metre * per_metre >= needed * needed * (1.0 + 1e-6);
}

/// A lower bound on the cost -GIoU of boxes a and b (no tighter than -1 for footprints that may overlap),
/// from disjoint_hull_area_floor, which is exact for equal boxes side by side. Footprints are disjoint when
/// their circumscribed circles are, or else when they are apart along the line joining the centres (cars
/// side by side in neighbouring lanes: their circles meet).
[[nodiscard]] inline double giou_pair_floor(const BoxTerms& a, const BoxTerms& b, bool bev) noexcept {
  const double dx = a.x - b.x, dz = a.z - b.z;
  const double d2 = dx * dx + dz * dz;
  const double r = a.radius + b.radius;
  if (d2 <= r * r && !apart_along_centre_line(a.rect, b.rect)) return -1.0 - 1e-9;  // they may overlap
  return giou_cost_floor_of_hull(bev ? a.area + b.area : a.volume + b.volume, disjoint_hull_area_floor(a.rect, b.rect),
                                 bev ? 1.0 : std::max(a.bottom, b.bottom) - std::min(a.top, b.top));
}

}  // namespace mot3d::track_detail
