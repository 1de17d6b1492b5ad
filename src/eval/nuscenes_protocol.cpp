#include "mot3d/eval/nuscenes_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "lower.hpp"
#include "mot3d/eval/nuscenes_devkit.hpp"

namespace mot3d::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using detail::lower;

NuscenesDevkitOptions devkit_options(const NuscenesOptions& o) {
  NuscenesDevkitOptions d;
  d.distance_threshold_m = o.distance_threshold_m;
  d.num_thresholds = o.num_thresholds;
  d.min_recall = o.min_recall;
  return d;
}

/// The class's GT and tracks of every sequence as the devkit's scenes: BEV centres (x, z), IDs as text,
/// frames 0.1 s apart over the sequence's whole frame range (its seqmap range, or 0 to its last box), so
/// that a track's gap is filled at every frame it spans, whatever other objects the frames hold.
void load(const std::vector<EvalSequence>& sequences,
          const EvalClass& cls,
          std::vector<nuscenes_detail::Scene>& gt,
          std::vector<nuscenes_detail::Scene>& pred) {
  for (const EvalSequence& s : sequences) {
    // The range: the sequence's frames (EvalSequence counts the devkit's extra frame), widened to any box
    // outside them.
    int lo = s.first_frame, hi = s.first_frame + s.n_frames - 2;
    bool any = false;
    for (const io::KittiObject& o : s.ground_truth) {
      if (lower(o.type) != cls.type || !is_gt_object_id(o.track_id)) continue;
      lo = std::min(lo, o.frame);
      hi = std::max(hi, o.frame);
      any = true;
    }
    for (const io::KittiObject& o : s.tracks) {
      if (lower(o.type) != cls.type) continue;
      lo = std::min(lo, o.frame);
      hi = std::max(hi, o.frame);
      any = true;
    }
    nuscenes_detail::Scene& g = gt.emplace_back();
    nuscenes_detail::Scene& p = pred.emplace_back();
    if (!any) continue;  // nothing of the class: no frame to score (as before)
    const auto index_of = [&](int frame) { return static_cast<std::size_t>(frame - lo); };
    const auto n = static_cast<std::size_t>(hi - lo + 1);
    g.timestamps.resize(n);
    for (std::size_t k = 0; k < n; ++k) g.timestamps[k] = static_cast<std::int64_t>(lo + static_cast<int>(k)) * 100000;
    p.timestamps = g.timestamps;
    g.frames.resize(n);
    p.frames.resize(n);
    for (const io::KittiObject& o : s.ground_truth) {
      if (lower(o.type) != cls.type || !is_gt_object_id(o.track_id)) continue;
      g.frames[index_of(o.frame)].push_back({{o.box.x, o.box.z, 0.0}, std::to_string(o.track_id), 0, -1.0});
    }
    for (const io::KittiObject& o : s.tracks) {
      if (lower(o.type) != cls.type) continue;
      p.frames[index_of(o.frame)].push_back(
          {{o.box.x, o.box.z, 0.0}, std::to_string(o.track_id), 0, o.score.value_or(1.0)});
    }
    nuscenes_detail::average_track_scores(p);
    nuscenes_detail::fill_gaps(g, false);
    nuscenes_detail::fill_gaps(p, false);
  }
}

NuscenesPoint point_of(const NuscenesClassResult& c, std::size_t k) {
  NuscenesPoint pt;
  const auto at = [&](const char* m) { return c.detail(m)[k]; };
  pt.recall_target = at("recall_hypo");
  pt.threshold = at("confidence");
  pt.reached = !std::isnan(pt.threshold);
  pt.MOTAR = at("motar");
  pt.MOTA = at("mota");
  pt.MOTP_m = at("motp");
  pt.recall = at("recall");
  const auto count = [&](const char* m) {
    const double v = at(m);
    return std::isnan(v) ? std::int64_t{0} : static_cast<std::int64_t>(v);
  };
  pt.matches = count("tp");
  pt.switches = count("ids");
  pt.FP = count("fp");
  pt.FN = count("fn");
  pt.num_objects = count("gt");
  return pt;
}

}  // namespace

double motar(std::int64_t matches,
             std::int64_t misses,
             std::int64_t switches,
             std::int64_t fp,
             std::int64_t num_objects) noexcept {
  if (num_objects <= 0) return kNaN;
  const double p = static_cast<double>(num_objects);
  const double recall = static_cast<double>(matches) / p;
  const double denominator = recall * p;
  if (denominator == 0.0) return kNaN;
  const double nominator = static_cast<double>(misses + switches + fp) - (1.0 - recall) * p;
  return std::max(0.0, 1.0 - nominator / denominator);
}

double interp(double x, const std::vector<double>& xp, const std::vector<double>& fp, double right) noexcept {
  return nuscenes_detail::numpy_interp(x, xp, fp, right);
}

std::vector<NuscenesPoint> nuscenes_recall_grid(std::vector<double> scores,
                                                std::int64_t gt_count,
                                                const NuscenesOptions& o) {
  std::sort(scores.begin(), scores.end(), std::greater<>());
  std::vector<double> rec(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) rec[i] = static_cast<double>(i + 1) / static_cast<double>(gt_count);
  const double max_recall = rec.empty() ? 0.0 : rec.back();
  std::vector<NuscenesPoint> out;
  for (const double r : nuscenes_detail::recall_grid(o.min_recall, 1.0, o.num_thresholds)) {
    NuscenesPoint pt;
    pt.recall_target = r;
    pt.reached = !rec.empty() && r <= max_recall;
    pt.threshold = pt.reached ? interp(r, rec, scores, 0.0) : kNaN;
    out.push_back(pt);
  }
  return out;
}

NuscenesResult evaluate_nuscenes(const std::vector<EvalSequence>& sequences,
                                 const EvalClass& cls,
                                 const NuscenesOptions& o) {
  NuscenesResult r;
  r.cls = cls;
  for (const EvalSequence& s : sequences) check_type_words(s);
  std::vector<nuscenes_detail::Scene> gt, pred;
  load(sequences, cls, gt, pred);
  const NuscenesClassResult c = nuscenes_detail::evaluate_scenes(gt, pred, 0, cls.name, devkit_options(o));
  std::int64_t gt_boxes = 0;
  for (const auto& s : gt) {
    for (const auto& f : s.frames) gt_boxes += static_cast<std::int64_t>(f.size());
  }
  r.has_ground_truth = gt_boxes > 0;
  if (!r.has_ground_truth) return r;
  // The devkit's lists run from recall 1 down; the points here run up from min_recall.
  const std::size_t n = c.detail("confidence").size();
  for (std::size_t k = n; k-- > 0;) r.points.push_back(point_of(c, k));
  r.AMOTA = c.label_metric("amota");
  r.AMOTP_m = c.label_metric("amotp");
  // The best point: the devkit's (first of the highest MOTA in its order, from recall 1 down).
  const std::vector<double>& mota = c.detail("mota");
  std::size_t best = n;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isnan(mota[k]) && (best == n || mota[k] > mota[best])) best = k;
  }
  if (best != n) r.best = point_of(c, best);
  return r;
}

}  // namespace mot3d::eval
