#pragma once
/// \file
/// Overlap and distance measures between two Box3D: exact BEV polygon intersection, IoU and GIoU in BEV and
/// in 3D, and centre distances. All functions are total: they return finite values for every pair of valid
/// boxes (finite fields, non-negative sizes), including identical boxes, shared edges, containment and zero
/// sizes, and never allocate.

#include <array>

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

/// The same measures with each box's corners_bev() given (`ca` of `a`, `cb` of `b`): the very same values,
/// without the trigonometry of the corners for every pair (a tracker computes them once a box a frame).
[[nodiscard]] double intersection_area_bev(const Box3D& a,
                                           const Box3D& b,
                                           const BevCorners& ca,
                                           const BevCorners& cb) noexcept;
[[nodiscard]] double hull_area_bev(const BevCorners& ca, const BevCorners& cb) noexcept;
[[nodiscard]] double iou_bev(const Box3D& a, const Box3D& b, const BevCorners& ca, const BevCorners& cb) noexcept;
[[nodiscard]] double iou_3d(const Box3D& a, const Box3D& b, const BevCorners& ca, const BevCorners& cb) noexcept;
[[nodiscard]] double giou_bev(const Box3D& a, const Box3D& b, const BevCorners& ca, const BevCorners& cb) noexcept;
[[nodiscard]] double giou_3d(const Box3D& a, const Box3D& b, const BevCorners& ca, const BevCorners& cb) noexcept;

/// Euclidean distance between the boxes' geometric centres (metres).
[[nodiscard]] double centre_distance_3d(const Box3D& a, const Box3D& b) noexcept;

/// Euclidean distance between the boxes' centres in the BEV (x, z) plane (metres).
[[nodiscard]] double centre_distance_bev(const Box3D& a, const Box3D& b) noexcept;

/// Cheap conservative test: false only when the BEV rectangles certainly do not intersect (their
/// circumscribed circles are disjoint). Used to gate pairs before exact geometry.
[[nodiscard]] bool may_overlap_bev(const Box3D& a, const Box3D& b) noexcept;

}  // namespace mot3d
