#include "mot3d/geometry/overlap.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

namespace mot3d {
namespace {

/// A convex polygon with a fixed capacity: clipping a quadrilateral by four half-planes adds at most one
/// vertex per half-plane, so 8 vertices suffice; 12 leaves room for rounding.
struct Polygon {
  std::array<PointBev, 12> v;
  int n = 0;
};

double cross(const PointBev& o, const PointBev& a, const PointBev& b) noexcept {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

double signed_area(const PointBev* p, int n) noexcept {
  double twice = 0.0;
  for (int i = 0, j = n - 1; i < n; j = i++) twice += p[j].x() * p[i].y() - p[i].x() * p[j].y();
  return 0.5 * twice;
}

/// Keeps the part of `in` on the left of (or on) the directed line a -> b. Returns false, leaving `out`
/// untouched, when every vertex is on that side (or there is none): the part kept is `in` itself, vertex
/// for vertex.
bool clip_half_plane(const Polygon& in, const PointBev& a, const PointBev& b, Polygon& out) noexcept {
  // cross(a, b, p) for every vertex first, with a and the edge held apart from the polygons (the same
  // operations: the same values).
  const double ax = a.x(), ay = a.y(), ex = b.x() - ax, ey = b.y() - ay;
  std::array<double, 12> d;
  bool all_in = true;
  for (int i = 0; i < in.n; ++i) {
    d[i] = ex * (in.v[i].y() - ay) - ey * (in.v[i].x() - ax);
    all_in = all_in && d[i] >= 0.0;
  }
  if (all_in) return false;  // an empty polygon too: it stays empty
  out.n = 0;
  for (int i = 0, p = in.n - 1; i < in.n; p = i++) {
    const bool cur_in = d[i] >= 0.0;
    if (cur_in != (d[p] >= 0.0) && out.n < static_cast<int>(out.v.size())) {
      // One of d[p], d[i] is >= 0 and the other < 0, so the denominator is never 0.
      const double t = d[p] / (d[p] - d[i]);
      out.v[out.n++] = in.v[p] + t * (in.v[i] - in.v[p]);
    }
    if (cur_in && out.n < static_cast<int>(out.v.size())) out.v[out.n++] = in.v[i];
  }
  return true;
}

/// The enclosing hull is never smaller than the union; a hull that exceeds it by rounding noise only (the
/// hull's corners are computed, the union's areas are products) is taken as the union, so identical and
/// nested boxes have GIoU = IoU exactly.
double hull_not_below(double hull, double uni) noexcept {
  return hull - uni <= 1e-12 * std::max(hull, uni) ? uni : hull;
}

}  // namespace

/// 0.5 hypot(l, w): may_overlap_bev's circumradius.
double bev_footprint_radius(const Box3D& b) noexcept { return 0.5 * std::hypot(b.l, b.w); }

bool may_overlap_bev(const Box3D& a, const Box3D& b) noexcept {
  const double dx = a.x - b.x;
  const double dz = a.z - b.z;
  const double d2 = dx * dx + dz * dz;
  // The test is d2 <= (ra + rb)^2 with the circumradii from hypot, which is slow. Since
  // max(l, w) <= hypot(l, w) <= l + w, bounds on ra + rb settle almost every pair without it; only a pair
  // within a relative 1e-9 of a bound, far above the rounding of either side, takes the hypot test, so
  // the answer is always the hypot test's.
  const double hi = 0.5 * ((a.l + a.w) + (b.l + b.w));
  if (d2 > hi * hi * (1.0 + 1e-9)) return false;
  const double lo = 0.5 * (std::max(a.l, a.w) + std::max(b.l, b.w));
  if (d2 < lo * lo * (1.0 - 1e-9)) return true;
  const double r = bev_footprint_radius(a) + bev_footprint_radius(b);
  return d2 <= r * r;
}

BevFootprint bev_footprint(const Box3D& box) noexcept {
  const BevCorners corners = corners_bev(box);
  return {corners, bev_footprint_radius(box), hull_corners(corners)};
}

BevFootprint bev_footprint(const Box3D& box, const BevRect& rect) noexcept {
  const BevCorners corners = corners_bev(rect);
  return {corners, bev_footprint_radius(box), hull_corners(corners)};
}

bool may_overlap_bev(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept {
  if (std::isnan(fa.radius) || std::isnan(fb.radius)) return may_overlap_bev(a, b);
  // The hypot test of may_overlap_bev, whose shortcuts only ever agree with it.
  const double dx = a.x - b.x;
  const double dz = a.z - b.z;
  const double r = fa.radius + fb.radius;
  return dx * dx + dz * dz <= r * r;
}

namespace {

/// The clipping, from the corners (the box forms below compute them, the footprint forms take them).
double clipped_area(const Box3D& a, const Box3D& b, const BevCorners& ca, const BevCorners& cb) noexcept {
  Polygon p0;
  Polygon p1;
  std::copy(ca.begin(), ca.end(), p0.v.begin());
  p0.n = 4;
  Polygon* cur = &p0;
  Polygon* next = &p1;
  for (int i = 0; i < 4 && cur->n > 0; ++i) {
    if (clip_half_plane(*cur, cb[i], cb[(i + 1) % 4], *next)) std::swap(cur, next);
  }
  if (cur->n < 3) return 0.0;
  const double area = signed_area(cur->v.data(), cur->n);
  return std::clamp(area, 0.0, std::min(a.area_bev(), b.area_bev()));
}

/// The early answers of intersection_area_bev, before any corner is needed; nullopt when it must clip.
/// `overlap` is may_overlap_bev's answer, asked only when needed.
template <typename MayOverlap>
std::optional<double> intersection_shortcut(const Box3D& a, const Box3D& b, MayOverlap overlap) noexcept {
  if (a.area_bev() <= 0.0 || b.area_bev() <= 0.0) return 0.0;
  if (a.x == b.x && a.z == b.z && a.l == b.l && a.w == b.w && a.yaw == b.yaw) return a.area_bev();
  if (!overlap()) return 0.0;
  return std::nullopt;
}

}  // namespace

double intersection_area_bev(const Box3D& a, const Box3D& b) noexcept {
  if (const auto quick = intersection_shortcut(a, b, [&] { return may_overlap_bev(a, b); })) return *quick;
  return clipped_area(a, b, corners_bev(a), corners_bev(b));
}

double intersection_area_bev(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept {
  if (const auto quick = intersection_shortcut(a, b, [&] { return may_overlap_bev(a, b, fa, fb); })) return *quick;
  return clipped_area(a, b, fa.corners, fb.corners);
}

double hull_area_bev(const Box3D& a, const Box3D& b) noexcept { return hull_area_bev(corners_bev(a), corners_bev(b)); }

namespace {

bool lexicographic_less(const PointBev& p, const PointBev& q) noexcept {
  return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y());
}

/// cross(o, a, b) with its sign known exactly: false when the value is within a relative 1e-12 of the two
/// products' sizes (far above the rounding of corners given exactly, 3.4e-16 by Shewchuk's orient2d bound),
/// or not finite. The corners are points given exactly, so a clear sign is the sign of exact arithmetic.
bool clear_cross(const PointBev& o, const PointBev& a, const PointBev& b, double& value) noexcept {
  const double left = (a.x() - o.x()) * (b.y() - o.y());
  const double right = (a.y() - o.y()) * (b.x() - o.x());
  value = left - right;
  return std::abs(value) > 1e-12 * (std::abs(left) + std::abs(right)) + 1e-300;
}

/// Andrew's monotone chain over both rectangles' corners, sorted by (x, y): each rectangle's corners
/// merged (fewer comparisons and moves than sorting all eight). Points that compare equal are equal (up to
/// the sign of a zero), so every sorting order gives the same hull and the same area bits.
int monotone_chain(const BevCorners& sa, const BevCorners& sb, std::array<PointBev, 17>& hull) noexcept {
  std::array<PointBev, 8> pts;
  for (int i = 0, j = 0, k = 0; k < 8; ++k) {
    pts[k] = (j == 4 || (i < 4 && !lexicographic_less(sb[j], sa[i]))) ? sa[i++] : sb[j++];
  }
  int k = 0;  // the hull has at most 8 vertices (+1 for the closing duplicate)
  for (int i = 0; i < 8; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (int i = 6, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  return k - 1;  // the last point repeats the first
}

/// The monotone chain over three corners of each rectangle a pass: a rectangle's corner left of its
/// diagonal from the lowest corner to the highest is not on the lower hull of the pair (that hull runs on
/// or below the rectangle's lower chain, which runs below the diagonal), nor its corner right of it on the
/// upper hull. With every turn clear of rounding that is the exact hull, vertex for vertex in the order of
/// the monotone chain over all eight corners (which gives the exact hull too whenever its own turns are
/// clear); -1 when a turn is not clear (equal or collinear corners), for the chain over all eight.
int chains_hull(const BevHullCorners& a, const BevHullCorners& b, std::array<PointBev, 17>& hull) noexcept {
  const auto merge = [](const BevHullCorners& p, const BevHullCorners& q, int p_mid, int q_mid, PointBev* out) {
    const PointBev* x[3] = {&p.sorted[0], &p.sorted[p_mid], &p.sorted[3]};
    const PointBev* y[3] = {&q.sorted[0], &q.sorted[q_mid], &q.sorted[3]};
    for (int i = 0, j = 0, k = 0; k < 6; ++k) {
      out[k] = (j == 3 || (i < 3 && !lexicographic_less(*y[j], *x[i]))) ? *x[i++] : *y[j++];
    }
  };
  PointBev lower[6], upper[6];
  merge(a, b, a.below, b.below, lower);
  merge(a, b, 3 - a.below, 3 - b.below, upper);
  bool clear = true;
  const auto turns_right = [&clear](const PointBev& o, const PointBev& p, const PointBev& q) {
    double value = 0.0;
    clear &= clear_cross(o, p, q, value);
    return value <= 0.0;
  };
  int k = 0;
  for (int i = 0; i < 6; ++i) {
    while (k >= 2 && turns_right(hull[k - 2], hull[k - 1], lower[i])) --k;
    hull[k++] = lower[i];
  }
  for (int i = 4, bottom = k + 1; i >= 0; --i) {  // upper[5] is lower[5], the highest corner
    while (k >= bottom && turns_right(hull[k - 2], hull[k - 1], upper[i])) --k;
    hull[k++] = upper[i];
  }
  return clear ? k - 1 : -1;
}

/// The convex hull of both rectangles, counter-clockwise from the lowest corner, into `hull` (its size is
/// the return value; the point after the last repeats the first).
int hull_of(const BevHullCorners& a, const BevHullCorners& b, std::array<PointBev, 17>& hull) noexcept {
  if (a.clear && b.clear) {
    if (const int n = chains_hull(a, b, hull); n >= 0) return n;
  }
  return monotone_chain(a.sorted, b.sorted, hull);
}

const BevHullCorners& hull_corners_of(const BevFootprint& f, BevHullCorners& scratch) noexcept {
  if (f.hull) return *f.hull;
  scratch = hull_corners(f.corners);
  return scratch;
}

double hull_area(const BevHullCorners& a, const BevHullCorners& b) noexcept {
  std::array<PointBev, 17> hull;
  const int n = hull_of(a, b, hull);
  if (n < 3) return 0.0;
  return std::max(0.0, signed_area(hull.data(), n));
}

EnclosingRect min_enclosing_rect(const BevHullCorners& a, const BevHullCorners& b) noexcept {
  // The smallest rectangle around a convex polygon has a side on one of its edges: try each edge's
  // direction, the extents of the hull's vertices along it and across it.
  std::array<PointBev, 17> hull;
  const int n = hull_of(a, b, hull);
  EnclosingRect best{std::numeric_limits<double>::infinity(), 0.0};
  for (int e = 0; e < n; ++e) {
    const PointBev d = hull[e + 1] - hull[e];
    const double len = d.norm();
    if (!(len > 0.0)) continue;
    const PointBev u = d / len;
    double lo_u = std::numeric_limits<double>::infinity(), hi_u = -lo_u, lo_v = lo_u, hi_v = -lo_u;
    for (int i = 0; i < n; ++i) {
      const double pu = hull[i].dot(u), pv = hull[i].x() * -u.y() + hull[i].y() * u.x();
      lo_u = std::min(lo_u, pu);
      hi_u = std::max(hi_u, pu);
      lo_v = std::min(lo_v, pv);
      hi_v = std::max(hi_v, pv);
    }
    const double su = hi_u - lo_u, sv = hi_v - lo_v;
    if (su * sv < best.area) best = {su * sv, su * su + sv * sv};
  }
  return best;
}

}  // namespace

BevHullCorners hull_corners(const BevCorners& corners) noexcept {
  // Sorted with a 5-comparator network.
  BevHullCorners h;
  BevCorners& s = h.sorted;
  s = corners;
  const auto cmp_swap = [&](int i, int j) {
    if (lexicographic_less(s[j], s[i])) std::swap(s[i], s[j]);
  };
  cmp_swap(0, 1);
  cmp_swap(2, 3);
  cmp_swap(0, 2);
  cmp_swap(1, 3);
  cmp_swap(1, 2);
  // The middle two on opposite sides of the diagonal, each clearly (the lowest and highest corners are
  // opposite ones but for rounding in near ties).
  double side1 = 0.0, side2 = 0.0;
  const bool clear1 = clear_cross(s[0], s[3], s[1], side1);
  const bool clear2 = clear_cross(s[0], s[3], s[2], side2);
  h.below = side1 < 0.0 ? 1 : 2;
  h.clear = clear1 && clear2 && (side1 < 0.0) != (side2 < 0.0);
  return h;
}

double hull_area_bev(const BevCorners& ca, const BevCorners& cb) noexcept {
  return hull_area(hull_corners(ca), hull_corners(cb));
}

double hull_area_bev(const BevFootprint& fa, const BevFootprint& fb) noexcept {
  BevHullCorners sa, sb;
  return hull_area(hull_corners_of(fa, sa), hull_corners_of(fb, sb));
}

EnclosingRect min_enclosing_rect_bev(const BevCorners& ca, const BevCorners& cb) noexcept {
  return min_enclosing_rect(hull_corners(ca), hull_corners(cb));
}

EnclosingRect min_enclosing_rect_bev(const BevFootprint& fa, const BevFootprint& fb) noexcept {
  BevHullCorners sa, sb;
  return min_enclosing_rect(hull_corners_of(fa, sa), hull_corners_of(fb, sb));
}

double ro_gdiou_bev(const Box3D& a,
                    const Box3D& b,
                    const BevFootprint& fa,
                    const BevFootprint& fb,
                    double area_weight,
                    double centre_weight) noexcept {
  const double inter = intersection_area_bev(a, b, fa, fb);
  const double uni = a.l * a.w + b.l * b.w - inter;
  const EnclosingRect r = min_enclosing_rect_bev(fa, fb);
  const double dx = a.x - b.x, dz = a.z - b.z;
  return inter / uni - area_weight * std::max(0.0, r.area - uni) / r.area -
         centre_weight * (dx * dx + dz * dz) / r.diagonal2;
}

BevRect bev_rect(const Box3D& box) noexcept {
  // The half axes exactly as corners_bev() computes them.
  const double c = std::cos(box.yaw);
  const double s = std::sin(box.yaw);
  return {box.centre_bev(),
          {0.5 * box.l * c, -0.5 * box.l * s},
          {0.5 * box.w * s, 0.5 * box.w * c},
          box.area_bev(),
          std::min(box.l, box.w)};
}

BevCorners corners_bev(const BevRect& rect) noexcept {
  // corners_bev(box)'s order and sums.
  const PointBev& c = rect.centre;
  const PointBev& l = rect.half_length;
  const PointBev& w = rect.half_width;
  return {c + l + w, c - l + w, c - l - w, c + l - w};
}

double vertical_overlap(const Box3D& a, const Box3D& b) noexcept {
  return std::max(0.0, std::min(a.y_bottom(), b.y_bottom()) - std::max(a.y_top(), b.y_top()));
}

double vertical_span(const Box3D& a, const Box3D& b) noexcept {
  return std::max(a.y_bottom(), b.y_bottom()) - std::min(a.y_top(), b.y_top());
}

namespace {

// The IoU family from an intersection and a hull taken as callables, so the box forms and the footprint forms
// are one formula each (the same operations in the same order: the same bits).
template <typename Inter>
double iou_bev_of(const Box3D& a, const Box3D& b, Inter inter_area) noexcept {
  const double inter = inter_area();
  const double uni = a.area_bev() + b.area_bev() - inter;
  return uni > 0.0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

template <typename Inter>
double iou_3d_of(const Box3D& a, const Box3D& b, Inter inter_area) noexcept {
  const double dy = vertical_overlap(a, b);
  const double inter = dy > 0.0 ? inter_area() * dy : 0.0;
  const double uni = a.volume() + b.volume() - inter;
  return uni > 0.0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

template <typename Inter, typename Hull>
double giou_bev_of(const Box3D& a, const Box3D& b, Inter inter_area, Hull hull_area) noexcept {
  const double inter = inter_area();
  const double uni = a.area_bev() + b.area_bev() - inter;
  const double iou = uni > 0.0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
  const double hull = hull_not_below(hull_area(), uni);
  return hull > 0.0 ? iou - (hull - uni) / hull : iou;
}

template <typename Inter, typename Hull>
double giou_3d_of(const Box3D& a, const Box3D& b, Inter inter_area, Hull hull_area) noexcept {
  const double inter = inter_area() * vertical_overlap(a, b);
  const double uni = a.volume() + b.volume() - inter;
  const double iou = uni > 0.0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
  const double hull = hull_not_below(hull_area() * vertical_span(a, b), uni);
  return hull > 0.0 ? iou - (hull - uni) / hull : iou;
}

}  // namespace

double iou_bev(const Box3D& a, const Box3D& b) noexcept {
  return iou_bev_of(a, b, [&] { return intersection_area_bev(a, b); });
}
double iou_3d(const Box3D& a, const Box3D& b) noexcept {
  return iou_3d_of(a, b, [&] { return intersection_area_bev(a, b); });
}
double giou_bev(const Box3D& a, const Box3D& b) noexcept {
  return giou_bev_of(
      a, b, [&] { return intersection_area_bev(a, b); }, [&] { return hull_area_bev(a, b); });
}
double giou_3d(const Box3D& a, const Box3D& b) noexcept {
  return giou_3d_of(
      a, b, [&] { return intersection_area_bev(a, b); }, [&] { return hull_area_bev(a, b); });
}

double iou_bev(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept {
  return iou_bev_of(a, b, [&] { return intersection_area_bev(a, b, fa, fb); });
}
double iou_3d(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept {
  return iou_3d_of(a, b, [&] { return intersection_area_bev(a, b, fa, fb); });
}
double giou_bev(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept {
  return giou_bev_of(
      a, b, [&] { return intersection_area_bev(a, b, fa, fb); }, [&] { return hull_area_bev(fa, fb); });
}
double giou_3d(const Box3D& a, const Box3D& b, const BevFootprint& fa, const BevFootprint& fb) noexcept {
  return giou_3d_of(
      a, b, [&] { return intersection_area_bev(a, b, fa, fb); }, [&] { return hull_area_bev(fa, fb); });
}

double centre_distance_3d(const Box3D& a, const Box3D& b) noexcept { return (a.centre() - b.centre()).norm(); }

double centre_distance_bev(const Box3D& a, const Box3D& b) noexcept { return std::hypot(a.x - b.x, a.z - b.z); }

}  // namespace mot3d
