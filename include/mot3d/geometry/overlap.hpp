#pragma once
/// \file
/// Overlap and distance measures between two Box3D: exact BEV polygon intersection, IoU and GIoU in BEV and
/// in 3D, and centre distances. All functions are total: they return finite values for every pair of valid
/// boxes (finite fields, non-negative sizes), including identical boxes, shared edges, containment and zero
/// sizes, and never allocate.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "mot3d/geometry/box3d.hpp"

namespace mot3d {

/// Area of the intersection of the two boxes' BEV rectangles (square metres), computed exactly by clipping
/// one convex quadrilateral against the other (Sutherland-Hodgman). Returns 0 without any polygon work
/// when the rectangles' circumscribed circles are disjoint.
[[nodiscard]] double intersection_area_bev(const Box3D& a, const Box3D& b) noexcept;

/// Area of the convex hull of the two boxes' BEV rectangles (square metres).
[[nodiscard]] double hull_area_bev(const Box3D& a, const Box3D& b) noexcept;

/// Length of the overlap of the two boxes' vertical extents (metres, >= 0).
[[nodiscard]] double vertical_overlap(const Box3D& a, const Box3D& b) noexcept;

/// Length of the smallest interval holding both boxes' vertical extents (metres).
[[nodiscard]] double vertical_span(const Box3D& a, const Box3D& b) noexcept;

/// Bird's-eye-view IoU: I / (A_a + A_b - I) with I = intersection_area_bev. In [0, 1]; 0 when the union is
/// empty (two zero-area boxes).
[[nodiscard]] double iou_bev(const Box3D& a, const Box3D& b) noexcept;

/// 3D IoU: I_bev * vertical_overlap / (V_a + V_b - I_3d). In [0, 1]; 0 when the union volume is 0.
/// This is the measure of AB3DMOT's `iou3d` (2020) and `iou(..., 'iou_3d')` (2022).
[[nodiscard]] double iou_3d(const Box3D& a, const Box3D& b) noexcept;

/// Generalised IoU in BEV (Rezatofighi et al., CVPR 2019): IoU - (C - U) / C with C the area of the convex
/// hull of both rectangles and U their union. In [-1, 1].
[[nodiscard]] double giou_bev(const Box3D& a, const Box3D& b) noexcept;

/// Generalised 3D IoU as AB3DMOT 2022 defines `giou_3d`: I_3d / U_3d - (C_3d - U_3d) / C_3d, with
/// C_3d = hull_area_bev * vertical_span. In [-1, 1]; the penalty term is 0 when C_3d is 0.
[[nodiscard]] double giou_3d(const Box3D& a, const Box3D& b) noexcept;

/// A box's corners_bev(), computed once for the many pairs it takes part in.
using BevCorners = std::array<PointBev, 4>;

/// A rectangle's corners as the convex hull of two rectangles reads them: sorted by (x, y), and which of
/// the middle two lies right of the diagonal from the first to the last (on the lower chain) and which
/// left (on the upper chain). `clear` says both sides were told apart with room to spare for rounding
/// (false for a rectangle of no area): then the hull of a pair takes each rectangle's three corners of a
/// chain instead of all four.
struct BevHullCorners {
  BevCorners sorted{};
  int below = 1;  ///< 1 or 2: sorted[below] is right of sorted[0] -> sorted[3], sorted[3 - below] left of it
  bool clear = false;
};

[[nodiscard]] BevHullCorners hull_corners(const BevCorners& corners) noexcept;

/// What the pair measures need of a box's footprint, computed once for the many pairs it takes part in
/// (a tracker does it once a box a frame): its corners_bev(), the radius of its circumscribed circle
/// exactly as may_overlap_bev computes it, 0.5 hypot(l, w), or NaN to leave that to may_overlap_bev
/// (whose cheap bounds settle most pairs of a sparse scene: there a hypot per box costs more than it
/// saves), and hull_corners(corners), or nothing to have the hull measures find them pair by pair (the
/// same values; IoU needs no hull). Make it with bev_footprint(), or as BevFootprint{corners} without the
/// radius and the hull corners.
struct BevFootprint {
  BevCorners corners{};
  double radius = std::numeric_limits<double>::quiet_NaN();
  std::optional<BevHullCorners> hull{};
};

[[nodiscard]] BevFootprint bev_footprint(const Box3D& box) noexcept;

/// BevFootprint::radius of a box: 0.5 hypot(l, w).
[[nodiscard]] double bev_footprint_radius(const Box3D& box) noexcept;

/// may_overlap_bev(a, b) from the boxes' footprints (`fa` of `a`, `fb` of `b`): the same answer, without
/// its hypot when both radii are given.
[[nodiscard]] bool may_overlap_bev(const Box3D& a,
                                   const Box3D& b,
                                   const BevFootprint& fa,
                                   const BevFootprint& fb) noexcept;

/// The same measures with each box's footprint given: the very same values, without the trigonometry of
/// the corners and the circles' radii for every pair.
[[nodiscard]] double intersection_area_bev(const Box3D& a,
                                           const Box3D& b,
                                           const BevFootprint& fa,
                                           const BevFootprint& fb) noexcept;
[[nodiscard]] double hull_area_bev(const BevCorners& ca, const BevCorners& cb) noexcept;
[[nodiscard]] double hull_area_bev(const BevFootprint& fa, const BevFootprint& fb) noexcept;

/// The smallest rectangle, at any angle, holding both footprints: its area and its squared diagonal.
struct EnclosingRect {
  double area = 0.0;
  double diagonal2 = 0.0;
};
[[nodiscard]] EnclosingRect min_enclosing_rect_bev(const BevCorners& ca, const BevCorners& cb) noexcept;
[[nodiscard]] EnclosingRect min_enclosing_rect_bev(const BevFootprint& fa, const BevFootprint& fb) noexcept;

/// MCTrack's Ro-GDIoU in the ground plane: IoU_bev - area_weight (E - U) / E - centre_weight c^2 / d^2, with
/// U the footprints' union, E the area of min_enclosing_rect_bev and d its diagonal, c the distance between
/// the centres. In (-(area_weight + centre_weight), 1]; 1 for a box against itself.
[[nodiscard]] double ro_gdiou_bev(const Box3D& a,
                                  const Box3D& b,
                                  const BevFootprint& fa,
                                  const BevFootprint& fb,
                                  double area_weight,
                                  double centre_weight) noexcept;
[[nodiscard]] double iou_bev(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept;
[[nodiscard]] double iou_3d(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept;
[[nodiscard]] double giou_bev(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept;
[[nodiscard]] double giou_3d(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept;

/// A box's BEV rectangle as its centre and half axes (the vectors corners_bev() adds to the centre), for
/// disjoint_hull_area_floor.
struct BevRect {
  PointBev centre;
  PointBev half_length;
  PointBev half_width;
  double area = 0.0;
  double short_side = 0.0;  ///< min(l, w)
};

[[nodiscard]] BevRect bev_rect(const Box3D& box) noexcept;

/// The corners of a BevRect: for bev_rect(box), corners_bev(box) bit for bit (the same sums), without its
/// second cosine and sine for a caller that needs both.
[[nodiscard]] BevCorners corners_bev(const BevRect& rect) noexcept;

/// bev_footprint(box) with the corners from rect = bev_rect(box).
[[nodiscard]] BevFootprint bev_footprint(const Box3D& box, const BevRect& rect) noexcept;

/// A lower bound on the area of the convex hull of two rectangles that do not overlap, a few
/// multiplications where the hull takes a sort, and exact for equal boxes side by side. With n across the
/// line joining the centres and p+, p- each rectangle's corners extreme along n and -n (opposite corners),
/// the hull holds the quadrilateral (a-, b-, b+, a+), whose area is half the cross product of its
/// diagonals: sum over both rectangles of |half_length . n| + |half_width . n| with |n| the centres'
/// distance. When each rectangle's diagonal p- p+ leaves the other's p+ and p- on one side, the hull also
/// holds the half of each rectangle beyond that diagonal, apart from the quadrilateral and from each other:
/// then hull >= Q + (A_a + A_b) / 2. Else the hull holds the trapezoid between the chords through the
/// centres across the joining line (each at least the shorter side s) and the half of each rectangle
/// beyond its chord, so hull >= max(Q, A_a + A_b, D (s_a + s_b) / 2 + (A_a + A_b) / 2) (the first bound is
/// never below this one: a rectangle's width across a line is at least its chord). Exact arithmetic; the
/// computed hull of the computed corners differs by rounding, for which the caller leaves room.
[[nodiscard]] inline double disjoint_hull_area_floor(const BevRect& a, const BevRect& b) noexcept {
  const PointBev delta = b.centre - a.centre;
  const PointBev n{-delta.y(), delta.x()};
  const double la = a.half_length.dot(n), wa = a.half_width.dot(n);
  const double lb = b.half_length.dot(n), wb = b.half_width.dot(n);
  const double quad = std::abs(la) + std::abs(wa) + std::abs(lb) + std::abs(wb);
  // p+ - centre of each rectangle: the half axes turned towards n.
  const PointBev ha = std::copysign(1.0, la) * a.half_length + std::copysign(1.0, wa) * a.half_width;
  const PointBev hb = std::copysign(1.0, lb) * b.half_length + std::copysign(1.0, wb) * b.half_width;
  auto cross = [](const PointBev& p, const PointBev& q) { return p.x() * q.y() - p.y() * q.x(); };
  // b's p+ and p- are delta +- hb from a's centre: on one side of a's diagonal (through the centre along
  // ha) when |ha x delta| >= |ha x hb|, and a's likewise for b's diagonal.
  const double straddle = std::abs(cross(ha, hb));
  if (std::abs(cross(ha, delta)) >= straddle && std::abs(cross(hb, delta)) >= straddle) {
    return quad + 0.5 * (a.area + b.area);
  }
  const double chord = 0.5 * (std::sqrt(delta.squaredNorm()) * (a.short_side + b.short_side) + (a.area + b.area));
  return std::max({quad, a.area + b.area, chord});
}

/// True when the two rectangles are apart along the line joining their centres, with room for the rounding
/// of their computed corners: each reaches |half_length . u| + |half_width . u| along the unit u from its
/// centre to the other's, and the reaches leave a gap. Then the footprints are disjoint (their
/// intersection clips to nothing, so their IoU is exactly 0) and disjoint_hull_area_floor holds, also for
/// boxes whose circumscribed circles meet (side by side, across their length). The margin, a relative
/// 1e-9 of the reaches and of the coordinates' size, is far above that rounding; boxes that nearly touch
/// are not called apart.
[[nodiscard]] inline bool apart_along_centre_line(const BevRect& a, const BevRect& b) noexcept {
  const PointBev delta = b.centre - a.centre;
  // Along delta (|delta| times the reaches, compared with |delta|^2: no square root).
  const double reach = std::abs(a.half_length.dot(delta)) + std::abs(a.half_width.dot(delta)) +
                       std::abs(b.half_length.dot(delta)) + std::abs(b.half_width.dot(delta));
  const double scale =
      1.0 + std::max({std::abs(a.centre.x()), std::abs(a.centre.y()), std::abs(b.centre.x()), std::abs(b.centre.y())});
  const double margin = 1e-9 * (reach + scale * (std::abs(delta.x()) + std::abs(delta.y())));
  return delta.squaredNorm() - reach > margin;
}

/// Euclidean distance between the boxes' geometric centres (metres).
[[nodiscard]] double centre_distance_3d(const Box3D& a, const Box3D& b) noexcept;

/// Euclidean distance between the boxes' centres in the BEV (x, z) plane (metres).
[[nodiscard]] double centre_distance_bev(const Box3D& a, const Box3D& b) noexcept;

/// Cheap conservative test: false only when the BEV rectangles certainly do not intersect (their
/// circumscribed circles are disjoint). Used to gate pairs before exact geometry.
[[nodiscard]] bool may_overlap_bev(const Box3D& a, const Box3D& b) noexcept;

}  // namespace mot3d
