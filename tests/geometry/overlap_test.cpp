#include "mot3d/geometry/overlap.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace mot3d {
namespace {

constexpr double kPi = std::numbers::pi;

Box3D car(double x, double z, double yaw) { return Box3D{x, 1.6, z, yaw, 4.0, 2.0, 1.5}; }

TEST(Overlap, BoxWithItselfHasIouOne) {
  const Box3D b{3.2, 1.7, 25.0, 0.4, 4.1, 1.8, 1.5};
  EXPECT_DOUBLE_EQ(iou_3d(b, b), 1.0);
  EXPECT_DOUBLE_EQ(iou_bev(b, b), 1.0);
  EXPECT_DOUBLE_EQ(giou_3d(b, b), 1.0);
  EXPECT_DOUBLE_EQ(giou_bev(b, b), 1.0);
  EXPECT_DOUBLE_EQ(intersection_area_bev(b, b), b.area_bev());
}

TEST(Overlap, CopyWithRoundingNoiseStillHasIouNearOne) {
  const Box3D a{3.2, 1.7, 25.0, 0.4, 4.1, 1.8, 1.5};
  Box3D b = a;
  b.x = std::nextafter(a.x, 10.0);
  EXPECT_NEAR(iou_3d(a, b), 1.0, 1e-12);
  EXPECT_NEAR(giou_3d(a, b), 1.0, 1e-12);
}

TEST(Overlap, RotatedNinetyDegreesAboutTheSameCentre) {
  // 4 x 2 rectangles crossing at right angles share a 2 x 2 square: I = 4, U = 8 + 8 - 4 = 12.
  const Box3D a = car(0, 10, 0);
  const Box3D b = car(0, 10, kPi / 2);
  EXPECT_NEAR(intersection_area_bev(a, b), 4.0, 1e-12);
  EXPECT_NEAR(iou_bev(a, b), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(iou_3d(a, b), 1.0 / 3.0, 1e-12);  // same heights: the 3D ratio equals the BEV one
  // Hull of the cross: a 4 x 4 square minus four 1 x 1 corner triangles: 16 - 4 * 0.5 = 14.
  EXPECT_NEAR(hull_area_bev(a, b), 14.0, 1e-12);
  EXPECT_NEAR(giou_bev(a, b), 1.0 / 3.0 - (14.0 - 12.0) / 14.0, 1e-12);
}

TEST(Overlap, SquareAndItsFortyFiveDegreeTurnShareAnOctagon) {
  // Unit-apothem square (side 2) and its 45-degree rotation: regular octagon of area 8 (sqrt 2 - 1).
  const Box3D a{0, 0, 0, 0, 2, 2, 1};
  const Box3D b{0, 0, 0, kPi / 4, 2, 2, 1};
  const double octagon = 8.0 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(intersection_area_bev(a, b), octagon, 1e-12);
  EXPECT_NEAR(iou_3d(a, b), octagon / (8.0 - octagon), 1e-12);
}

TEST(Overlap, HalfLengthShiftAlongTheHeading) {
  const Box3D a = car(0, 10, 0.3);
  Box3D b = a;
  b.x += 2.0 * std::cos(0.3);
  b.z -= 2.0 * std::sin(0.3);
  EXPECT_NEAR(iou_3d(a, b), 4.0 / 12.0, 1e-12);
}

TEST(Overlap, VerticalOffsetOfHalfAHeight) {
  const Box3D a = car(0, 10, 0);
  Box3D b = a;
  b.y -= 0.75;  // half of h = 1.5, upwards
  EXPECT_NEAR(vertical_overlap(a, b), 0.75, 1e-12);
  EXPECT_NEAR(vertical_span(a, b), 2.25, 1e-12);
  EXPECT_NEAR(iou_3d(a, b), 6.0 / 18.0, 1e-12);
  EXPECT_DOUBLE_EQ(iou_bev(a, b), 1.0);
}

TEST(Overlap, SharedEdgeAndDisjointBoxesHaveZeroIou) {
  const Box3D a = car(0, 10, 0);
  const Box3D touching = car(4.0, 10, 0);
  const Box3D far = car(30.0, 10, 0);
  EXPECT_DOUBLE_EQ(iou_3d(a, touching), 0.0);
  EXPECT_DOUBLE_EQ(iou_3d(a, far), 0.0);
  EXPECT_FALSE(may_overlap_bev(a, far));
  Box3D above = a;
  above.y -= 3.0;  // entirely above
  EXPECT_DOUBLE_EQ(iou_3d(a, above), 0.0);
}

TEST(Overlap, GiouOfDisjointUnitCubes) {
  // Unit cubes 3 m apart along x: hull 4 x 1 in BEV, union 2: GIoU = 0 - (4 - 2) / 4.
  const Box3D a{0, 0, 0, 0, 1, 1, 1};
  const Box3D b{3, 0, 0, 0, 1, 1, 1};
  EXPECT_NEAR(giou_bev(a, b), -0.5, 1e-12);
  EXPECT_NEAR(giou_3d(a, b), -0.5, 1e-12);
  Box3D c = b;
  c.y -= 1.0;  // also stacked one height up: hull 4 x 2 volume 8, union 2
  EXPECT_NEAR(giou_3d(a, c), -0.75, 1e-12);
}

TEST(Overlap, ContainmentGivesTheVolumeRatio) {
  const Box3D big{0, 2, 10, 0.2, 6, 3, 2};
  const Box3D small{0.5, 1.5, 10.2, 0.2, 2, 1, 1};
  EXPECT_NEAR(iou_3d(big, small), 2.0 / 36.0, 1e-12);
  EXPECT_NEAR(iou_3d(small, big), 2.0 / 36.0, 1e-12);
  EXPECT_NEAR(giou_3d(big, small), 2.0 / 36.0, 1e-12);  // the hull is the big box: no penalty
}

TEST(Overlap, ZeroSizesNeverGiveNaN) {
  const Box3D point{0, 0, 0, 0, 0, 0, 0};
  const Box3D flat{0, 0, 0, 0, 4, 2, 0};
  const Box3D b = car(0, 0, 0);
  for (const Box3D& z : {point, flat}) {
    for (double v :
         {iou_3d(z, z), iou_3d(z, b), iou_bev(z, z), giou_3d(z, z), giou_3d(z, b), giou_bev(z, b), giou_bev(z, z)}) {
      EXPECT_TRUE(std::isfinite(v));
    }
    EXPECT_DOUBLE_EQ(iou_3d(z, b), 0.0);
  }
  EXPECT_DOUBLE_EQ(iou_3d(point, point), 0.0);
}

TEST(Overlap, CentreDistances) {
  const Box3D a{0, 2, 0, 0, 4, 2, 2};
  const Box3D b{3, 1, 4, 1.0, 4, 2, 0};  // bottom 1 m higher, zero height: centre y 1 vs a's 1
  EXPECT_DOUBLE_EQ(centre_distance_bev(a, b), 5.0);
  EXPECT_DOUBLE_EQ(centre_distance_3d(a, b), 5.0);
}

// ---- properties over random pairs -------------------------------------------------------------------

Box3D random_box(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-3, 3), yaw(-kPi, kPi), size(0.3, 5), y(-0.5, 0.5);
  return Box3D{pos(rng), y(rng), pos(rng), yaw(rng), size(rng), size(rng), size(rng)};
}

Box3D rigid(const Box3D& b, double angle, double tx, double ty, double tz) {
  // Rotate about the camera y axis by `angle` (R_y as in corners_3d), then translate.
  const double c = std::cos(angle), s = std::sin(angle);
  return Box3D{c * b.x + s * b.z + tx, b.y + ty, -s * b.x + c * b.z + tz, wrap_angle(b.yaw + angle), b.l, b.w, b.h};
}

TEST(OverlapProperties, SymmetricBoundedAndRigidInvariant) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int i = 0; i < 2000; ++i) {
    const Box3D a = random_box(rng);
    const Box3D b = random_box(rng);
    const double iou = iou_3d(a, b);
    EXPECT_GE(iou, 0.0);
    EXPECT_LE(iou, 1.0);
    EXPECT_NEAR(iou, iou_3d(b, a), 1e-12);
    EXPECT_NEAR(giou_3d(a, b), giou_3d(b, a), 1e-12);
    EXPECT_GE(giou_3d(a, b), -1.0);
    EXPECT_LE(giou_3d(a, b), iou + 1e-15);
    EXPECT_NEAR(iou_bev(a, b), iou_bev(b, a), 1e-12);
    const double ang = u(rng), tx = u(rng), ty = u(rng), tz = u(rng);
    EXPECT_NEAR(iou, iou_3d(rigid(a, ang, tx, ty, tz), rigid(b, ang, tx, ty, tz)), 1e-9);
    EXPECT_NEAR(giou_3d(a, b), giou_3d(rigid(a, ang, tx, ty, tz), rigid(b, ang, tx, ty, tz)), 1e-9);
  }
}

TEST(OverlapProperties, IntersectionAgreesWithMonteCarlo) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Box3D a = random_box(rng);
    const Box3D b = random_box(rng);
    const auto inside = [](const Box3D& box, double x, double z) {
      const double c = std::cos(box.yaw), s = std::sin(box.yaw);
      const double dx = x - box.x, dz = z - box.z;
      const double along = c * dx - s * dz;   // projection on the length axis (c, -s)
      const double across = s * dx + c * dz;  // on the width axis (s, c)
      return std::abs(along) <= box.l / 2 && std::abs(across) <= box.w / 2;
    };
    std::uniform_real_distribution<double> ux(-6, 6);
    constexpr int kSamples = 200000;
    int hits = 0;
    for (int k = 0; k < kSamples; ++k) {
      const double x = ux(rng), z = ux(rng);
      hits += inside(a, x, z) && inside(b, x, z);
    }
    const double estimate = 144.0 * hits / kSamples;
    EXPECT_NEAR(intersection_area_bev(a, b), estimate, 0.15) << "trial " << trial;
  }
}

}  // namespace

TEST(Overlap, FootprintPreTestIsTheCircumcircleTestExactly) {
  // may_overlap_bev settles most pairs from bounds on the circumradii; its answer must be the plain
  // circumcircle test's (the IoU of a pair it rejects is taken as 0), on pairs at the circles' edge too.
  auto circles_meet = [](const Box3D& a, const Box3D& b) {
    const double r = 0.5 * std::hypot(a.l, a.w) + 0.5 * std::hypot(b.l, b.w);
    const double dx = a.x - b.x, dz = a.z - b.z;
    return dx * dx + dz * dz <= r * r;
  };
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 300000; ++trial) {
    Box3D a{0.0, 1.0, 0.0, 0.0, 0.05 + 6.0 * u(rng), 0.05 + 3.0 * u(rng), 1.5};
    Box3D b{0.0, 1.0, 0.0, 0.0, 0.05 + 6.0 * u(rng), 0.05 + 3.0 * u(rng), 1.5};
    if (trial % 5 == 0) b.w = b.l;  // squares: hypot = sqrt(2) l
    if (trial % 7 == 0) {           // slivers: hypot(l, w) within 1e-12 of both max(l, w) and l + w, so both bounds
      a.w = 1e-12 * a.l;            // are as tight as the margin and the edge cases reach the exact test
      b.w = 1e-12 * b.l;
    }
    const double r = 0.5 * std::hypot(a.l, a.w) + 0.5 * std::hypot(b.l, b.w);
    const double angle = 6.283185307179586 * u(rng);
    // Distances anywhere, or on the edge within a few units in the last place.
    double d = trial % 2 == 0 ? 3.0 * r * u(rng) : r;
    for (int k = static_cast<int>(rng() % 9) - 4; k != 0; k += k > 0 ? -1 : 1) {
      d = std::nextafter(d, k > 0 ? 1e9 : 0.0);
    }
    b.x = a.x + d * std::cos(angle);
    b.z = a.z + d * std::sin(angle);
    ASSERT_EQ(may_overlap_bev(a, b), circles_meet(a, b)) << "trial " << trial;
  }
}

// The forms taking precomputed corners (the tracker's) return the box forms' values bit for bit: random
// pairs near and far, identical, rotated copies and zero-sized boxes.
TEST(OverlapProperties, FootprintFormsEqualTheBoxFormsBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-6, 6), size(0, 5), yaw(-4, 4), y(-1, 1);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (int k = 0; k < 100000; ++k) {
    Box3D a{pos(rng), y(rng), pos(rng), yaw(rng), size(rng), size(rng), size(rng)};
    Box3D b = k % 7 == 0 ? a : Box3D{pos(rng), y(rng), pos(rng), yaw(rng), size(rng), size(rng), size(rng)};
    if (k % 11 == 0) b.yaw = a.yaw + std::numbers::pi / 2;
    if (k % 13 == 0) a.l = 0;
    if (k % 17 == 0) {  // circles just meeting or just apart: may_overlap_bev's shortcuts against its hypot test
      const double r = 0.5 * std::hypot(a.l, a.w) + 0.5 * std::hypot(b.l, b.w);
      b.x = a.x + r * (1.0 + 1e-12 * (pos(rng) / 6.0));
      b.z = a.z;
    }
    const BevFootprint fa = k % 2 == 0 ? bev_footprint(a) : bev_footprint(a, bev_rect(a));
    const BevFootprint fb = k % 3 == 0 ? BevFootprint{corners_bev(b)} : bev_footprint(b);  // radius left out
    ASSERT_EQ(may_overlap_bev(a, b, fa, fb), may_overlap_bev(a, b)) << k;
    ASSERT_EQ(bits(intersection_area_bev(a, b, fa, fb)), bits(intersection_area_bev(a, b))) << k;
    ASSERT_EQ(bits(hull_area_bev(fa.corners, fb.corners)), bits(hull_area_bev(a, b))) << k;
    ASSERT_EQ(bits(iou_bev(a, b, fa, fb)), bits(iou_bev(a, b))) << k;
    ASSERT_EQ(bits(iou_3d(a, b, fa, fb)), bits(iou_3d(a, b))) << k;
    ASSERT_EQ(bits(giou_bev(a, b, fa, fb)), bits(giou_bev(a, b))) << k;
    ASSERT_EQ(bits(giou_3d(a, b, fa, fb)), bits(giou_3d(a, b))) << k;
  }
}

}  // namespace mot3d

namespace mot3d {
namespace {

// corners_bev of a box's bev_rect is corners_bev of the box, bit for bit, for any heading and size.
TEST(BevRect, CornersAreTheBoxCornersBitForBit) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 20000; ++k) {
    const Box3D b{3000 * u(rng), u(rng), 3000 * u(rng), 10 * u(rng), 6 * std::abs(u(rng)), 3 * std::abs(u(rng)), 1};
    const BevCorners from_box = corners_bev(b), from_rect = corners_bev(bev_rect(b));
    for (int c = 0; c < 4; ++c) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(from_rect[c].x()), std::bit_cast<std::uint64_t>(from_box[c].x())) << k;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(from_rect[c].y()), std::bit_cast<std::uint64_t>(from_box[c].y())) << k;
    }
  }
}

// disjoint_hull_area_floor, by hand: two 4 x 2 boxes (area 8) 10 apart along their length have the hull
// (10 + 4) x 2 = 28; 5 apart across it, 4 x (5 + 2) = 28. The bound is exact for both (the chord bound
// the tracker had, D (s_a + s_b) / 2 + (A_a + A_b) / 2, is 28 and 18).
TEST(DisjointHullFloor, IsExactForEqualBoxesSideBySide) {
  const Box3D a = car(0, 0, 0);
  EXPECT_NEAR(hull_area_bev(a, car(10, 0, 0)), 28.0, 1e-12);
  EXPECT_NEAR(disjoint_hull_area_floor(bev_rect(a), bev_rect(car(10, 0, 0))), 28.0, 1e-12);
  EXPECT_NEAR(hull_area_bev(a, car(0, 5, 0)), 28.0, 1e-12);
  EXPECT_NEAR(disjoint_hull_area_floor(bev_rect(a), bev_rect(car(0, 5, 0))), 28.0, 1e-12);
  // Turned by 90 degrees (and any multiple of it), the same footprints.
  EXPECT_NEAR(disjoint_hull_area_floor(bev_rect(car(0, 0, kPi / 2)), bev_rect(car(0, 10, -kPi / 2))), 28.0, 1e-12);
}

// A 10 x 0.2 needle along x at the origin and a unit square at (6, 0.3): across the joining line
// n = (-0.3, 6) the needle's diagonal runs from (5, -0.1) to (-5, 0.1), and the square's corners extreme
// along n, (5.5, -0.2) and (6.5, 0.8), lie on both sides of it. So only the quadrilateral counts:
// Q = |(5, 0).n| + |(0, 0.1).n| + |(0.5, 0).n| + |(0, 0.5).n| = 1.5 + 0.6 + 0.15 + 3 = 5.25, which beats
// A_a + A_b = 3. (The halves are left out because the proof needs them apart from Q, not because they
// would overshoot here.)
TEST(DisjointHullFloor, OnlyTheQuadrilateralWhenADiagonalSplitsTheOtherBox) {
  const Box3D needle{0, 0, 0, 0, 10, 0.2, 1}, square{6, 0, 0.3, 0, 1, 1, 1};
  const double floor = disjoint_hull_area_floor(bev_rect(needle), bev_rect(square));
  EXPECT_NEAR(floor, 5.25, 1e-12);
  EXPECT_LE(floor, hull_area_bev(needle, square));  // 7.3
}

// Random pairs whose circumscribed circles are apart (from just apart to far), any sizes and headings,
// up to 1 km from the origin: the bound never exceeds the hull computed from the corners beyond rounding, and it
// is within a few per cent of it on most pairs.
/// A pair of boxes for the hull floor tests, the k-th of a family: a of any size and heading within
/// `spread` of the origin, b of any size and heading (every fifth the same footprint as a, turned by 0 or
/// 90 degrees; every seventh a's heading; every seventeenth a of zero width), b's centre `distance(r, u)`
/// from a's, with r their circumradii's sum, in any direction (every eleventh along x).
template <typename Distance>
std::pair<Box3D, Box3D> hull_test_pair(std::mt19937_64& rng, int k, double spread, Distance distance) {
  std::uniform_real_distribution<double> u(0, 1), size(0, 6), yaw(-4, 4);
  const double ox = spread * (u(rng) - 0.5), oz = spread * (u(rng) - 0.5);
  Box3D a{ox, 0, oz, yaw(rng), size(rng), size(rng), 1};
  Box3D b{0, 0, 0, yaw(rng), size(rng), size(rng), 1};
  if (k % 5 == 0) b = Box3D{0, 0, 0, a.yaw + (k % 10 == 0 ? 0.0 : kPi / 2), a.l, a.w, 1};  // equal boxes
  if (k % 7 == 0) b.yaw = a.yaw;
  if (k % 17 == 0) a.w = 0;
  const double r = 0.5 * std::hypot(a.l, a.w) + 0.5 * std::hypot(b.l, b.w);
  const double d = distance(r, [&] { return u(rng); });
  const double angle = k % 11 == 0 ? 0.0 : 6.283185307179586 * u(rng);
  b.x = a.x + d * std::cos(angle);
  b.z = a.z + d * std::sin(angle);
  return {a, b};
}

TEST(DisjointHullFloor, NeverExceedsTheHull) {
  std::mt19937_64 rng(11);
  int tight = 0;
  constexpr int kTrials = 200000;
  for (int k = 0; k < kTrials; ++k) {
    const auto [a, b] = hull_test_pair(rng, k, 2000.0, [&](double r, auto u) {
      return r * (1.0 + 1e-9 + (k % 3 == 0 ? 0.0 : 4.0 * u()));  // from just apart to far
    });
    const double hull = hull_area_bev(a, b);
    const double floor = disjoint_hull_area_floor(bev_rect(a), bev_rect(b));
    ASSERT_LE(floor, hull * (1.0 + 1e-12) + 1e-9) << "trial " << k;
    if (floor >= 0.95 * hull) ++tight;
  }
  EXPECT_GT(tight, kTrials / 2);
}

// apart_along_centre_line, by hand: two 4 x 2 cars side by side 2.5 apart across their length (the gap
// 0.5) have circumscribed circles that meet (radii sqrt(5) = 2.24 each) but are apart along the joining
// line; 1.9 apart they overlap; nose to tail 4.1 apart they are apart, 3.9 apart not; touching is not apart.
TEST(ApartAlongCentreLine, SideBySideAndNoseToTail) {
  const BevRect a = bev_rect(car(0, 0, 0));
  EXPECT_TRUE(apart_along_centre_line(a, bev_rect(car(0, 2.5, 0))));
  EXPECT_FALSE(apart_along_centre_line(a, bev_rect(car(0, 1.9, 0))));
  EXPECT_TRUE(apart_along_centre_line(a, bev_rect(car(4.1, 0, 0))));
  EXPECT_FALSE(apart_along_centre_line(a, bev_rect(car(3.9, 0, 0))));
  EXPECT_FALSE(apart_along_centre_line(a, bev_rect(car(4.0, 0, 0))));
  EXPECT_FALSE(apart_along_centre_line(a, a));  // the same box: no line joins the centres
  // Turned by 90 degrees the second car reaches 2 along x: 3.1 apart is clear, 2.9 is not.
  EXPECT_TRUE(apart_along_centre_line(a, bev_rect(car(3.1, 0, kPi / 2))));
  EXPECT_FALSE(apart_along_centre_line(a, bev_rect(car(2.9, 0, kPi / 2))));
}

// Random pairs close enough for their circles to meet, any sizes and headings, near and far from the origin:
// whenever apart_along_centre_line says apart, the computed intersection is exactly 0 and
// disjoint_hull_area_floor does not exceed the computed hull, which is what the tracker's GIoU floor needs.
// Many such pairs are apart (the test fails if the test rarely says so).
TEST(ApartAlongCentreLine, ApartMeansNoIntersectionAndTheHullFloorHolds) {
  std::mt19937_64 rng(12);
  int apart = 0;
  constexpr int kTrials = 200000;
  for (int k = 0; k < kTrials; ++k) {
    const auto [a, b] = hull_test_pair(rng, k, k % 2 == 0 ? 1.0 : 2000.0, [&](double r, auto u) {
      return r * u() * (k % 3 == 0 ? 1.0 : 1.0 + 1e-9);  // the circles meet, or only just do not
    });
    if (!apart_along_centre_line(bev_rect(a), bev_rect(b))) continue;
    ++apart;
    ASSERT_EQ(intersection_area_bev(a, b), 0.0) << "trial " << k;
    ASSERT_EQ(iou_3d(a, b), 0.0) << "trial " << k;
    const double hull = hull_area_bev(a, b);
    ASSERT_LE(disjoint_hull_area_floor(bev_rect(a), bev_rect(b)), hull * (1.0 + 1e-12) + 1e-9) << "trial " << k;
  }
  EXPECT_GT(apart, kTrials / 10);
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

/// The textbook hull area: all 8 corners through std::sort, Andrew's monotone chain, the shoelace.
double reference_hull_area(const BevCorners& ca, const BevCorners& cb) {
  std::array<PointBev, 8> pts;
  std::copy(ca.begin(), ca.end(), pts.begin());
  std::copy(cb.begin(), cb.end(), pts.begin() + 4);
  std::sort(pts.begin(), pts.end(),
            [](const PointBev& p, const PointBev& q) { return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y()); });
  const auto cross = [](const PointBev& o, const PointBev& a, const PointBev& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::array<PointBev, 17> hull;
  int k = 0;
  for (int i = 0; i < 8; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  for (int i = 6, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
    hull[k++] = pts[i];
  }
  const int n = k - 1;
  if (n < 3) return 0.0;
  double twice = 0.0;
  for (int i = 0, j = n - 1; i < n; j = i++) twice += hull[j].x() * hull[i].y() - hull[i].x() * hull[j].y();
  return std::max(0.0, 0.5 * twice);
}

// hull_area_bev sorts each rectangle's corners and merges them, and takes three of each rectangle's
// corners a chain where every turn is clear of rounding, rather than sorting all eight: the same bits as
// the textbook monotone chain on random pairs, axis-aligned ones (equal coordinates, collinear corners),
// identical and touching boxes, zero sizes and corners at -0.0.
TEST(OverlapProperties, HullAreaEqualsTheTextbookMonotoneChainBitForBit) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> pos(-6, 6), size(0, 5), yaw(-4, 4);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (int k = 0; k < 200000; ++k) {
    Box3D a{pos(rng), 0, pos(rng), yaw(rng), size(rng), size(rng), 1};
    Box3D b{pos(rng), 0, pos(rng), yaw(rng), size(rng), size(rng), 1};
    if (k % 3 == 0) a.yaw = b.yaw = (k % 4) * kPi / 2;  // axis-aligned: ties in x and in y
    if (k % 5 == 0) b = a;
    if (k % 7 == 0) a.l = 0;
    if (k % 9 == 0) b.x = a.x + 0.5 * (a.l + b.l);    // touching
    if (k % 11 == 0) a = Box3D{0, 0, 0, 0, 2, 2, 1};  // corners at +-1 and, below, at -0.0
    BevCorners ca = corners_bev(a), cb = corners_bev(b);
    if (k % 13 == 0) ca[0].x() = -0.0, cb[1].x() = 0.0, cb[2].y() = -0.0;
    ASSERT_EQ(bits(hull_area_bev(ca, cb)), bits(reference_hull_area(ca, cb))) << k;
  }
}

// The tracker's pairs in a dense scene: cars nose to tail and side by side in lanes, headings a few
// hundredths of a radian apart (near-parallel edges: the chains' turns closest to straight), their hull
// from the chains of corners (bev_footprint's) against the textbook chain over all eight corners.
TEST(OverlapProperties, HullOfNeighbouringCarsEqualsTheTextbookMonotoneChainBitForBit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  int chained = 0;
  for (int k = 0; k < 200000; ++k) {
    const double road = 2 * kPi * unit(rng);
    const double along = k % 2 == 0 ? 0.0 : kPi / 2;  // behind or beside
    const double d = 8 * unit(rng), turn = road + along + 0.3 * (unit(rng) - 0.5);
    const Box3D a{400 * unit(rng) - 200, 0,  400 * unit(rng) - 200, road + 0.04 * (unit(rng) - 0.5), 3.5 + unit(rng),
                  1.5 + 0.4 * unit(rng), 1.5};
    Box3D b{a.x + d * std::cos(turn), 0,  a.z + d * std::sin(turn), road + 0.04 * (unit(rng) - 0.5), 3.5 + unit(rng),
            1.5 + 0.4 * unit(rng),    1.5};
    if (k % 10 == 0) b.yaw = a.yaw;  // parallel: collinear edges within rounding
    const BevFootprint fa = bev_footprint(a), fb = bev_footprint(b);
    chained += fa.hull->clear && fb.hull->clear ? 1 : 0;
    ASSERT_EQ(bits(hull_area_bev(fa, fb)), bits(reference_hull_area(fa.corners, fb.corners))) << k;
    ASSERT_EQ(bits(hull_area_bev(fa, fb)), bits(hull_area_bev(a, b))) << k;
  }
  EXPECT_GT(chained, 190000);  // the chains, not the fallback, were tested
}

// hull_corners: the corners sorted, the middle two on either side of the diagonal, and a rectangle of no
// area (or with a corner not finite) left to the chain over all eight corners.
TEST(OverlapProperties, HullCornersSplitARectangleAtItsDiagonal) {
  const BevHullCorners h = hull_corners(corners_bev(Box3D{0, 0, 0, 0.3, 4, 2, 1}));
  ASSERT_TRUE(h.clear);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(h.sorted[i].x() <= h.sorted[i + 1].x()) << i;
  const auto side = [&](int i) {
    const PointBev& o = h.sorted[0];
    const PointBev& e = h.sorted[3];
    const PointBev& p = h.sorted[i];
    return (e.x() - o.x()) * (p.y() - o.y()) - (e.y() - o.y()) * (p.x() - o.x());
  };
  EXPECT_LT(side(h.below), 0.0);
  EXPECT_GT(side(3 - h.below), 0.0);
  EXPECT_FALSE(hull_corners(corners_bev(Box3D{0, 0, 0, 0.3, 4, 0, 1})).clear);  // a segment
  EXPECT_FALSE(hull_corners(corners_bev(Box3D{1, 0, 1, 0.0, 0, 0, 1})).clear);  // a point
  BevCorners inf = corners_bev(Box3D{0, 0, 0, 0.3, 4, 2, 1});
  inf[2].x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(hull_corners(inf).clear);
  // Footprints without their hull corners (BevFootprint{corners}) give the same hull.
  const Box3D a{0, 0, 0, 0.3, 4, 2, 1}, b{3, 0, 1, -0.2, 4.2, 1.8, 1};
  EXPECT_EQ(hull_area_bev(BevFootprint{corners_bev(a)}, bev_footprint(b)), hull_area_bev(a, b));
  EXPECT_EQ(min_enclosing_rect_bev(BevFootprint{corners_bev(a)}, bev_footprint(b)).area,
            min_enclosing_rect_bev(corners_bev(a), corners_bev(b)).area);
}

/// The textbook intersection of two footprints: Sutherland-Hodgman, clipping a's corners by each of b's
/// edges in turn (every vertex's side from cross(), every polygon rebuilt), then the shoelace, clamped as
/// intersection_area_bev clamps it, which answers an identical footprint with its area.
double reference_intersection_area(const Box3D& a, const Box3D& b) {
  if (a.x == b.x && a.z == b.z && a.l == b.l && a.w == b.w && a.yaw == b.yaw) return a.area_bev();
  const auto cross = [](const PointBev& o, const PointBev& p, const PointBev& q) {
    return (p.x() - o.x()) * (q.y() - o.y()) - (p.y() - o.y()) * (q.x() - o.x());
  };
  const BevCorners cb = corners_bev(b);
  std::vector<PointBev> poly;
  for (const PointBev& c : corners_bev(a)) poly.push_back(c);
  for (int e = 0; e < 4 && !poly.empty(); ++e) {
    const PointBev& p0 = cb[e];
    const PointBev& p1 = cb[(e + 1) % 4];
    std::vector<PointBev> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const PointBev& prev = poly[(i + poly.size() - 1) % poly.size()];
      const PointBev& cur = poly[i];
      const double dp = cross(p0, p1, prev), dc = cross(p0, p1, cur);
      if ((dc >= 0.0) != (dp >= 0.0)) out.push_back(prev + dp / (dp - dc) * (cur - prev));
      if (dc >= 0.0) out.push_back(cur);
    }
    poly = std::move(out);
  }
  if (poly.size() < 3) return 0.0;
  double twice = 0.0;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    twice += poly[j].x() * poly[i].y() - poly[i].x() * poly[j].y();
  }
  return std::clamp(0.5 * twice, 0.0, std::min(a.area_bev(), b.area_bev()));
}

// intersection_area_bev finds each vertex's side of a clipping edge once and keeps a polygon that an edge
// holds whole: the same bits as the textbook clipping on overlapping random pairs, nested ones (every edge
// holds the polygon), near-identical ones, axis-aligned ones on a grid (shared edges and corners) and
// boxes far from the origin.
TEST(OverlapProperties, IntersectionEqualsTheTextbookClippingBitForBit) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-2, 2), size(0.5, 5), yaw(-4, 4), tiny(-1e-6, 1e-6);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  int clipped = 0;
  for (int k = 0; k < 100000; ++k) {
    Box3D a{pos(rng), 0, pos(rng), yaw(rng), size(rng), size(rng), 1};
    Box3D b{pos(rng), 0, pos(rng), yaw(rng), size(rng), size(rng), 1};
    if (k % 3 == 0) b = Box3D{a.x + tiny(rng), 0, a.z + tiny(rng), a.yaw + tiny(rng), a.l, a.w, 1};
    if (k % 5 == 0) b = Box3D{a.x, 0, a.z, a.yaw, 0.3 * a.l, 0.3 * a.w, 1};  // nested in a
    if (k % 7 == 0) {
      a.yaw = (k % 4) * kPi / 2, b.yaw = ((k / 7) % 4) * kPi / 2;
      a.x = std::round(a.x), a.z = std::round(a.z), b.x = std::round(b.x), b.z = std::round(b.z);
      a.l = b.l = 4, a.w = b.w = 2;
    }
    if (k % 11 == 0) a.x += 1e6, b.x += 1e6;
    for (const auto& [p, q] : {std::pair{a, b}, std::pair{b, a}}) {
      const double want = reference_intersection_area(p, q);
      clipped += want > 0.0;
      ASSERT_EQ(bits(intersection_area_bev(p, q)), bits(want)) << k;
      ASSERT_EQ(bits(intersection_area_bev(p, q, bev_footprint(p), bev_footprint(q))), bits(want)) << k;
    }
  }
  EXPECT_GT(clipped, 100000);  // most pairs overlap
}

}  // namespace
}  // namespace mot3d

namespace mot3d {
namespace {

TEST(RoGdiou, HandComputedCases) {
  const Box3D car{0, 1.6, 20, 0.0, 4.0, 1.8, 1.5};
  const auto ro = [](const Box3D& a, const Box3D& b) {
    return ro_gdiou_bev(a, b, bev_footprint(a), bev_footprint(b), 1.0, 1.0);
  };
  EXPECT_NEAR(ro(car, car), 1.0, 1e-12);
  // Turned a quarter in place: intersection 1.8 x 1.8 = 3.24, union 11.16, the smallest enclosing
  // rectangle the 4 x 4 square (at 45 degrees it would be 4.1 x 4.1), the centres together.
  Box3D turned = car;
  turned.yaw = std::numbers::pi / 2;
  EXPECT_NEAR(ro(car, turned), 3.24 / 11.16 - (16.0 - 11.16) / 16.0, 1e-9);
  const EnclosingRect r = min_enclosing_rect_bev(bev_footprint(car).corners, bev_footprint(turned).corners);
  EXPECT_NEAR(r.area, 16.0, 1e-9);
  EXPECT_NEAR(r.diagonal2, 32.0, 1e-9);
  // Two 1 x 1 footprints 10 m apart: no overlap, enclosed by 11 x 1 (diagonal^2 122), centres 10 m apart.
  const Box3D a{0, 0, 0, 0.0, 1.0, 1.0, 1.0}, b{10, 0, 0, 0.0, 1.0, 1.0, 1.0};
  EXPECT_NEAR(ro(a, b), -9.0 / 11.0 - 100.0 / 122.0, 1e-12);
  EXPECT_NEAR(ro_gdiou_bev(a, b, bev_footprint(a), bev_footprint(b), 2.0, 0.0), -18.0 / 11.0, 1e-12);
  // Symmetric, and a rotation of the whole scene changes nothing.
  EXPECT_NEAR(ro(b, a), ro(a, b), 1e-12);
}

}  // namespace
}  // namespace mot3d
