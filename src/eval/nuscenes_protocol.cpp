#include "mot3d/eval/nuscenes_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <unordered_map>

#include "lower.hpp"
#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/geometry/overlap.hpp"

namespace mot3d::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using detail::lower;

struct Frame {
  std::vector<const io::KittiObject*> gt, pred;
};

struct Pass {
  std::int64_t matches = 0, switches = 0, fp = 0, fn = 0;
  double distance_sum = 0.0;
  std::vector<double> match_scores;
};

/// The class's GT and predictions per sequence and frame, and each prediction trajectory's mean score.
struct Data {
  std::vector<std::vector<Frame>> seqs;
  std::vector<std::unordered_map<std::int64_t, double>> mean_score;
  std::int64_t gt_count = 0;
};

Data load(const std::vector<EvalSequence>& sequences, const EvalClass& cls) {
  Data d;
  for (const EvalSequence& s : sequences) {
    std::map<int, Frame> frames;
    for (const io::KittiObject& o : s.ground_truth) {
      if (lower(o.type) == cls.type && is_gt_object_id(o.track_id)) {
        frames[o.frame].gt.push_back(&o);
        ++d.gt_count;
      }
    }
    std::unordered_map<std::int64_t, std::pair<double, int>> sums;
    for (const io::KittiObject& o : s.tracks) {
      if (lower(o.type) != cls.type) continue;
      frames[o.frame].pred.push_back(&o);
      auto& [sum, n] = sums[o.track_id];
      sum += o.score.value_or(1.0);
      ++n;
    }
    std::unordered_map<std::int64_t, double> means;
    for (const auto& [id, sn] : sums) means[id] = sn.first / sn.second;
    std::vector<Frame> ordered;
    for (auto& [f, fr] : frames) ordered.push_back(std::move(fr));
    d.seqs.push_back(std::move(ordered));
    d.mean_score.push_back(std::move(means));
  }
  return d;
}

/// py-motmetrics' MOTAccumulator over every sequence with the trajectories whose mean score >= threshold.
Pass accumulate(const Data& d, double threshold, const NuscenesOptions& o) {
  Pass p;
  LinearAssignmentSolver solver;
  for (std::size_t s = 0; s < d.seqs.size(); ++s) {
    std::unordered_map<std::int64_t, std::int64_t> last_match;  // GT id -> hypothesis id, across gaps
    std::unordered_map<std::int64_t, std::int64_t> prev_frame;  // pairs matched in the previous frame
    for (const Frame& f : d.seqs[s]) {
      std::vector<const io::KittiObject*> pred;
      for (const auto* t : f.pred) {
        if (d.mean_score[s].at(t->track_id) >= threshold) pred.push_back(t);
      }
      const std::size_t n = f.gt.size(), m = pred.size();
      std::vector<double> dist(n * m, kNaN);
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < m; ++j) {
          const double v = centre_distance_bev(f.gt[i]->box, pred[j]->box);
          if (v < o.distance_threshold_m) dist[i * m + j] = v;
        }
      }
      std::vector<int> gt_to(n, -1);
      std::vector<char> pred_used(m, 0);
      // 1. Keep last frame's pairs that are still within the distance threshold.
      for (std::size_t i = 0; i < n; ++i) {
        const auto it = prev_frame.find(f.gt[i]->track_id);
        if (it == prev_frame.end()) continue;
        for (std::size_t j = 0; j < m; ++j) {
          if (!pred_used[j] && pred[j]->track_id == it->second && !std::isnan(dist[i * m + j])) {
            gt_to[i] = static_cast<int>(j);
            pred_used[j] = 1;
            break;
          }
        }
      }
      // 2. Minimum-distance assignment of the rest.
      std::vector<std::size_t> rows, cols;
      for (std::size_t i = 0; i < n; ++i) {
        if (gt_to[i] < 0) rows.push_back(i);
      }
      for (std::size_t j = 0; j < m; ++j) {
        if (!pred_used[j]) cols.push_back(j);
      }
      if (!rows.empty() && !cols.empty()) {
        std::vector<double> cost(rows.size() * cols.size());
        for (std::size_t a = 0; a < rows.size(); ++a) {
          for (std::size_t b = 0; b < cols.size(); ++b) {
            const double v = dist[rows[a] * m + cols[b]];
            cost[a * cols.size() + b] = std::isnan(v) ? 1e9 : v;
          }
        }
        std::vector<int> r2c(rows.size(), -1);
        solver.solve({cost.data(), static_cast<int>(rows.size()), static_cast<int>(cols.size())}, false, r2c);
        for (std::size_t a = 0; a < rows.size(); ++a) {
          if (r2c[a] < 0 || cost[a * cols.size() + static_cast<std::size_t>(r2c[a])] >= 1e9) continue;
          gt_to[rows[a]] = static_cast<int>(cols[static_cast<std::size_t>(r2c[a])]);
        }
      }
      prev_frame.clear();
      std::int64_t matched_here = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (gt_to[i] < 0) {
          ++p.fn;
          continue;
        }
        const auto* h = pred[static_cast<std::size_t>(gt_to[i])];
        const std::int64_t gid = f.gt[i]->track_id;
        const auto last = last_match.find(gid);
        if (last != last_match.end() && last->second != h->track_id) {
          ++p.switches;
        } else {
          ++p.matches;
          p.match_scores.push_back(h->score.value_or(1.0));
        }
        p.distance_sum += dist[i * m + static_cast<std::size_t>(gt_to[i])];
        last_match[gid] = h->track_id;
        prev_frame[gid] = h->track_id;
        ++matched_here;
      }
      p.fp += static_cast<std::int64_t>(m) - matched_here;
    }
  }
  return p;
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
  if (xp.empty()) return kNaN;
  if (x <= xp.front()) return fp.front();
  if (x > xp.back()) return right;
  if (x == xp.back()) return fp.back();
  const auto it = std::upper_bound(xp.begin(), xp.end(), x);
  const std::size_t j = static_cast<std::size_t>(it - xp.begin());  // xp[j-1] <= x < xp[j]
  const double t = (x - xp[j - 1]) / (xp[j] - xp[j - 1]);
  return fp[j - 1] + t * (fp[j] - fp[j - 1]);
}

std::vector<NuscenesPoint> nuscenes_recall_grid(std::vector<double> scores,
                                                std::int64_t gt_count,
                                                const NuscenesOptions& o) {
  std::sort(scores.begin(), scores.end(), std::greater<>());
  std::vector<double> rec(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) rec[i] = static_cast<double>(i + 1) / static_cast<double>(gt_count);
  const double max_recall = rec.empty() ? 0.0 : rec.back();
  std::vector<NuscenesPoint> out;
  for (int k = 0; k < o.num_thresholds; ++k) {
    // np.linspace(0, 1, n): k * (1 / (n - 1)), the last exactly 1.
    const double r = k == o.num_thresholds - 1 ? 1.0 : k * (1.0 / (o.num_thresholds - 1));
    if (r < o.min_recall) continue;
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
  const Data d = load(sequences, cls);
  if (d.gt_count == 0) return r;
  r.has_ground_truth = true;
  // Every trajectory (the devkit's accumulate(0.0) is every trajectory for nuScenes' [0, 1] scores).
  const Pass all = accumulate(d, -std::numeric_limits<double>::infinity(), o);
  r.points = nuscenes_recall_grid(all.match_scores, d.gt_count, o);
  double motar_sum = 0.0, motp_sum = 0.0, best_mota = -std::numeric_limits<double>::infinity();
  for (NuscenesPoint& pt : r.points) {
    pt.num_objects = d.gt_count;
    if (!pt.reached) {
      motp_sum += o.distance_threshold_m;  // worst value
      continue;
    }
    const Pass p = accumulate(d, pt.threshold, o);
    pt.matches = p.matches;
    pt.switches = p.switches;
    pt.FP = p.fp;
    pt.FN = p.fn;
    const double P = static_cast<double>(d.gt_count);
    pt.recall = static_cast<double>(p.matches) / P;
    pt.MOTAR = motar(p.matches, p.fn, p.switches, p.fp, d.gt_count);
    pt.MOTA = std::max(0.0, 1.0 - static_cast<double>(p.fn + p.switches + p.fp) / P);
    const std::int64_t detections = p.matches + p.switches;
    pt.MOTP_m = detections > 0 ? p.distance_sum / static_cast<double>(detections) : o.distance_threshold_m;
    motar_sum += std::isnan(pt.MOTAR) ? 0.0 : pt.MOTAR;
    motp_sum += pt.MOTP_m;
    if (pt.MOTA > best_mota) {
      best_mota = pt.MOTA;
      r.best = pt;
    }
  }
  if (!std::isfinite(best_mota)) {
    // No recall point reached (no match at all): the figures of every trajectory, every GT box a miss.
    r.best.num_objects = d.gt_count;
    r.best.matches = all.matches;
    r.best.switches = all.switches;
    r.best.FP = all.fp;
    r.best.FN = all.fn;
    r.best.recall = static_cast<double>(all.matches) / static_cast<double>(d.gt_count);
    r.best.MOTA =
        std::max(0.0, 1.0 - static_cast<double>(all.fn + all.switches + all.fp) / static_cast<double>(d.gt_count));
    r.best.MOTAR = kNaN;
    r.best.MOTP_m = kNaN;
    r.best.threshold = kNaN;
  }
  if (!r.points.empty()) {
    r.AMOTA = motar_sum / static_cast<double>(r.points.size());
    r.AMOTP_m = motp_sum / static_cast<double>(r.points.size());
  }
  return r;
}

}  // namespace mot3d::eval
