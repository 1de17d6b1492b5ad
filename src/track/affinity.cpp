#include "affinity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace mot3d::track_detail {
namespace {

/// Residual of a Mahalanobis comparison: the yaw difference is taken modulo pi into [-pi/2, pi/2], the
/// same ambiguity that orientation correction resolves.
void wrap_yaw_residual(BoxMeasurement& y) noexcept {
  constexpr double kPi = std::numbers::pi;
  double d = wrap_angle(y(3));
  if (d > kPi / 2.0) d -= kPi;
  if (d < -kPi / 2.0) d += kPi;
  y(3) = d;
}

/// The same settings without back_predict: the affinities of the boxes one step back.
TrackerConfig without_back_predict(TrackerConfig c) noexcept {
  c.back_predict = 0.0;
  return c;
}

}  // namespace

Affinities::Affinities(const TrackerConfig& config)
    : metric_(config.metric),
      threshold_(config.threshold),
      hungarian_(config.algorithm == MatchAlgorithm::kHungarian),
      aligned_(config.aligned_overlap),
      ro_area_weight_(config.ro_gdiou_area_weight),
      ro_centre_weight_(config.ro_gdiou_centre_weight),
      back_weight_(config.back_predict),
      frame_period_(config.frame_period) {
  if (back_weight_ > 0.0) back_ = CopiedPtr<Affinities>(std::make_unique<Affinities>(without_back_predict(config)));
}

/// MCTrack's BackPredict boxes: each detection moved back `step` steps by its own velocity (metres a
/// second over the ground plane; a detection without one stays), each track back to where its filter was
/// before the prediction, its centre less its velocity (per step) times the step.
void Affinities::prepare_back(std::span<const Detection> detections, std::span<const Track> tracks, double step) {
  back_dets_.assign(detections.begin(), detections.end());
  for (Detection& d : back_dets_) {
    if (!d.velocity) continue;
    d.box.x -= d.velocity->x() * frame_period_ * step;
    d.box.z -= d.velocity->y() * frame_period_ * step;
  }
  back_tracks_.assign(tracks.begin(), tracks.end());
  for (Track& t : back_tracks_) {
    t.box.x -= t.velocity.x() * step;
    t.box.y -= t.velocity.y() * step;
    t.box.z -= t.velocity.z() * step;
  }
  back_->prepare(back_dets_, back_tracks_, {}, step);
}

void Affinities::prepare(std::span<const Detection> detections,
                         std::span<const Track> tracks,
                         std::span<const MeasurementPrediction> predictions,
                         double step) {
  if (back_) prepare_back(detections, tracks, step);
  dets_ = detections;
  tracks_ = tracks;
  predictions_ = predictions;
  if (aligned_ && uses_corners()) {
    // Every later step (the metric, its bounds, the far pairs' floors) sees the aligned boxes alone.
    aligned_dets_.assign(detections.begin(), detections.end());
    aligned_tracks_.assign(tracks.begin(), tracks.end());
    for (Detection& d : aligned_dets_) d.box.yaw = 0.0;
    for (Track& t : aligned_tracks_) t.box.yaw = 0.0;
    dets_ = aligned_dets_;
    tracks_ = aligned_tracks_;
  }
  if (uses_corners()) prepare_corners();
  if (needs_predictions()) {
    innovation_.resize(tracks.size());
    for (std::size_t t = 0; t < tracks.size(); ++t) innovation_[t].compute(predictions[t].s);
  }
}

/// Each box's BEV rectangle and footprint, once a frame, for the overlap metrics (the pairs would each
/// recompute them).
void Affinities::prepare_corners() {
  // The circles' radii (a hypot each) pay in a dense frame, where many neighbours fall between
  // may_overlap_bev's cheap bounds.
  const bool dense = dets_.size() + tracks_.size() >= 64;
  // The hull's corners for the metrics with a hull (sorted once a box, not once a pair).
  const bool hulls = is_giou() || metric_ == AffinityMetric::kRoGdiouBev;
  const auto fill = [dense, hulls](auto&& box_at, std::size_t n, std::vector<BevRect>& rects,
                                   std::vector<BevFootprint>& shapes) {
    rects.resize(n);
    shapes.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      rects[i] = bev_rect(box_at(i));
      BevFootprint& f = shapes[i];
      f = BevFootprint{corners_bev(rects[i])};
      if (dense) f.radius = bev_footprint_radius(box_at(i));
      if (hulls) f.hull = hull_corners(f.corners);
    }
  };
  fill([&](std::size_t i) -> const Box3D& { return dets_[i].box; }, dets_.size(), det_rects_, det_shapes_);
  fill([&](std::size_t i) -> const Box3D& { return tracks_[i].box; }, tracks_.size(), trk_rects_, trk_shapes_);
}

double Affinities::own_affinity(std::size_t d, std::size_t t) const noexcept {
  const Box3D& det = dets_[d].box;
  const Box3D& trk = tracks_[t].box;
  switch (metric_) {
    case AffinityMetric::kIou3d:
      return iou_3d(det, trk, det_shapes_[d], trk_shapes_[t]);
    case AffinityMetric::kGiou3d:
      return giou_3d(det, trk, det_shapes_[d], trk_shapes_[t]);
    case AffinityMetric::kIouBev:
      return iou_bev(det, trk, det_shapes_[d], trk_shapes_[t]);
    case AffinityMetric::kGiouBev:
      return giou_bev(det, trk, det_shapes_[d], trk_shapes_[t]);
    case AffinityMetric::kDist3d:
      return -centre_distance_3d(det, trk);
    case AffinityMetric::kDistBev:
      return -centre_distance_bev(det, trk);
    case AffinityMetric::kMahalanobis: {
      BoxMeasurement y = to_measurement(det) - predictions_[t].hx;
      wrap_yaw_residual(y);
      return -std::sqrt(std::max(0.0, y.dot(innovation_[t].solve(y))));
    }
    case AffinityMetric::kRoGdiouBev:
      return ro_gdiou_bev(det, trk, det_shapes_[d], trk_shapes_[t], ro_area_weight_, ro_centre_weight_);
  }
  return 0.0;
}

void Affinities::fill_rows(std::size_t rows, std::vector<double>& out) const {
  const std::size_t nt = tracks_.size();
  out.resize(rows * nt);
  for (std::size_t d = 0; d < rows; ++d) {
    double* row = out.data() + d * nt;
    for (std::size_t t = 0; t < nt; ++t) row[t] = entry(d, t);
  }
}

void Affinities::fill_block(std::span<const int> detections,
                            std::span<const int> tracks,
                            std::vector<double>& out) const {
  const std::size_t nc = tracks.size();
  out.resize(detections.size() * nc);
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const auto d = static_cast<std::size_t>(detections[i]);
    for (std::size_t j = 0; j < nc; ++j) out[i * nc + j] = entry(d, static_cast<std::size_t>(tracks[j]));
  }
}

/// Fills far_terms_ for detections 0..rows and the tracks.
void Affinities::prepare_box_terms(std::size_t rows) {
  far_terms_[0].resize(rows);
  for (std::size_t i = 0; i < rows; ++i) far_terms_[0][i] = BoxTerms::of(dets_[i].box, det_rects_[i]);
  far_terms_[1].resize(tracks_.size());
  for (std::size_t i = 0; i < tracks_.size(); ++i) far_terms_[1][i] = BoxTerms::of(tracks_[i].box, trk_rects_[i]);
}

/// The largest standard deviation of the x-z block of track t's innovation covariance (slightly
/// enlarged): a BEV centre offset D gives a Mahalanobis distance of at least D / sigma (the marginal
/// distance never exceeds the full one), so distance <= tau needs D <= tau sigma.
double Affinities::mahalanobis_sigma(std::size_t t) const noexcept {
  const auto& s = predictions_[t].s;
  const double a = s(0, 0), b = s(0, 2), c = s(2, 2);
  const double lambda = 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  const double sigma = std::sqrt(lambda) * (1.0 + 1e-6);
  return std::isfinite(sigma) ? sigma : std::numeric_limits<double>::infinity();
}

void Affinities::candidates(std::size_t nd, CandidateRows& out) {
  const std::size_t nt = tracks_.size();
  out.begin.assign(nd + 1, 0);
  out.cols.clear();
  out.values.clear();
  if (nd == 0 || nt == 0) return;
  if (is_giou()) prepare_box_terms(nd);
  tx_.resize(nt);
  tz_.resize(nt);
  double r_max = 0.0, v_max = 0.0, a_max = 0.0, a_min = std::numeric_limits<double>::infinity(),
         s_min = std::numeric_limits<double>::infinity();
  reach_.resize(nt);
  sigma_.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const Box3D& b = tracks_[t].box;
    tx_[t] = b.x;
    tz_[t] = b.z;
    reach_[t] = circumradius(b);
    r_max = std::max(r_max, reach_[t]);
    v_max = std::max(v_max, b.l * b.w * b.h);
    a_max = std::max(a_max, b.l * b.w);
    a_min = std::min(a_min, b.l * b.w);
    s_min = std::min(s_min, std::min(b.l, b.w));
    if (metric_ == AffinityMetric::kMahalanobis) {
      sigma_[t] = mahalanobis_sigma(t);
      reach_[t] = std::isfinite(sigma_[t]) ? threshold_ * sigma_[t] : sigma_[t];
    }
  }
  const double tau = threshold_;
  const double min_aff = min_affinity();
  const bool iou = is_iou();
  const bool bev = metric_ == AffinityMetric::kGiouBev;
  double reach_max = 0.0;
  for (const double r : reach_) reach_max = std::max(reach_max, r);
  // Query radius of detection d: no track further away can reach the threshold.
  auto query_radius = [&](const Box3D& det) {
    switch (metric_) {
      case AffinityMetric::kIou3d:
      case AffinityMetric::kIouBev:
        return circumradius(det) + r_max;
      case AffinityMetric::kGiou3d:
      case AffinityMetric::kGiouBev: {
        const GiouTerms g{bev ? det.l * det.w + a_max : det.l * det.w * det.h + v_max, std::min(det.l, det.w) + s_min,
                          det.l * det.w + a_min, bev ? 1.0 : det.h};
        return std::max(circumradius(det) + r_max, giou_reach(g, tau));
      }
      case AffinityMetric::kDist3d:
      case AffinityMetric::kDistBev:
        return tau;
      case AffinityMetric::kMahalanobis:
        return reach_max;
      case AffinityMetric::kRoGdiouBev:  // never sparse (see Associator)
        break;
    }
    return std::numeric_limits<double>::infinity();
  };
  // Exact gate of a pair at BEV centre distance^2 dist2: false only when it cannot reach the threshold.
  auto in_gate = [&](std::size_t d, const Box3D& det, std::size_t t, double dist2) {
    double reach = 0.0;
    switch (metric_) {
      case AffinityMetric::kIou3d:
      case AffinityMetric::kIouBev:
        return may_overlap_bev(det, tracks_[t].box, det_shapes_[d], trk_shapes_[t]);
      case AffinityMetric::kGiou3d:
      case AffinityMetric::kGiouBev:
        // Out only when the pair's cost floor shows GIoU below the threshold (most pairs by the chord
        // bound's few products).
        return !giou_chord_rules_out(far_terms_[0][d], far_terms_[1][t], dist2, tau, bev) && !(giou_floor(d, t) > -tau);
      case AffinityMetric::kDist3d:
      case AffinityMetric::kDistBev:
        reach = tau;
        break;
      case AffinityMetric::kMahalanobis:
        reach = reach_[t];
        break;
      case AffinityMetric::kRoGdiouBev:
        return true;
    }
    reach *= 1.0 + 1e-9;
    return dist2 <= reach * reach;
  };
  // Cells about as wide as a typical query reaches.
  double cell = 0.0;
  for (std::size_t d = 0; d < nd; ++d) cell += query_radius(dets_[d].box);
  cell = std::max(cell / static_cast<double>(nd), 1e-3);
  grid_.build(tx_, tz_, std::isfinite(cell) ? cell : 1e300);
  for (std::size_t d = 0; d < nd; ++d) {
    const Box3D& det = dets_[d].box;
    const double radius = query_radius(det);
    // The grid's cells cover a square about the circle: the tracks in its corners are out at the cost of
    // a comparison (with room for the rounding of the squares; the radius bounds every track).
    const double reach2 = radius * radius * (1.0 + 1e-9);
    grid_.for_each_near(det.x, det.z, radius, [&](int ti) {
      const auto t = static_cast<std::size_t>(ti);
      const double dx = det.x - tx_[t], dz = det.z - tz_[t];
      const double dist2 = dx * dx + dz * dz;
      if (dist2 > reach2 || !in_gate(d, det, t, dist2)) return;
      // entry() without its second overlap test: IoU's gate is that test.
      const double a = affinity(d, t);
      if (hungarian_ ? (!iou || a != 0.0) : a >= min_aff) {
        out.cols.push_back(ti);
        out.values.push_back(a);
      }
    });
    out.begin[d + 1] = static_cast<int>(out.cols.size());
  }
}

const BevGrid& Affinities::detection_grid(std::size_t rows) const {
  det_x_.resize(rows);
  det_z_.resize(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    det_x_[i] = dets_[i].box.x;
    det_z_[i] = dets_[i].box.z;
  }
  det_grid_.build(det_x_, det_z_, grid_.cell_size());
  return det_grid_;
}

}  // namespace mot3d::track_detail
