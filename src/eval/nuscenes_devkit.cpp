#include "mot3d/eval/nuscenes_devkit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/detail/parallel_for.hpp"
#include "mot3d/eval/hota.hpp"
#include "mot3d/eval/identity.hpp"
#include "mot3d/eval/matched_sequence.hpp"

namespace mot3d::eval {

namespace nuscenes_detail {

namespace {

double pairwise_sum(const double* a, std::size_t n) noexcept {
  if (n < 8) {
    double res = 0.0;
    for (std::size_t i = 0; i < n; ++i) res += a[i];
    return res;
  }
  if (n <= 128) {
    std::array<double, 8> r{};
    for (std::size_t j = 0; j < 8; ++j) r[j] = a[j];
    std::size_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (std::size_t j = 0; j < 8; ++j) r[j] += a[i + j];
    }
    double res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) res += a[i];
    return res;
  }
  std::size_t n2 = n / 2;
  n2 -= n2 % 8;
  return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

}  // namespace

double numpy_sum(std::span<const double> v) noexcept { return pairwise_sum(v.data(), v.size()); }

double numpy_interp(double x, std::span<const double> xp, std::span<const double> fp, double right) noexcept {
  const std::size_t n = xp.size();
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  if (n == 1) return x < xp[0] ? fp[0] : (x > xp[0] ? right : fp[0]);
  if (x > xp[n - 1]) return right;
  if (x < xp[0]) return fp[0];
  if (x == xp[n - 1]) return fp[n - 1];
  // The j with xp[j] <= x < xp[j + 1].
  const std::size_t j = static_cast<std::size_t>(std::upper_bound(xp.begin(), xp.end(), x) - xp.begin()) - 1;
  if (xp[j] == x) return fp[j];
  const double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
  double r = slope * (x - xp[j]) + fp[j];
  if (std::isnan(r)) {
    r = slope * (x - xp[j + 1]) + fp[j + 1];
    if (std::isnan(r) && fp[j] == fp[j + 1]) r = fp[j];
  }
  return r;
}

std::vector<double> recall_grid(double start, double stop, int n) {
  std::vector<double> out(static_cast<std::size_t>(std::max(n, 0)));
  if (n == 1) {
    out[0] = start;
  } else if (n > 1) {
    const double step = (stop - start) / static_cast<double>(n - 1);
    for (int k = 0; k < n; ++k) out[static_cast<std::size_t>(k)] = static_cast<double>(k) * step + start;
    out.back() = stop;
  }
  for (double& r : out) r = std::nearbyint(r * 1e12) / 1e12;
  return out;
}

}  // namespace nuscenes_detail

namespace {

using nuscenes_detail::numpy_interp;
using nuscenes_detail::numpy_sum;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::array<std::string_view, 7> kClasses{"bicycle",    "bus",     "car",  "motorcycle",
                                                   "pedestrian", "trailer", "truck"};

double class_range(std::string_view name) {
  return (name == "car" || name == "truck" || name == "bus" || name == "trailer") ? 50.0 : 40.0;
}

int class_index(std::string_view name) {
  for (std::size_t i = 0; i < kClasses.size(); ++i) {
    if (kClasses[i] == name) return static_cast<int>(i);
  }
  return -1;
}

using nuscenes_detail::FrameBox;
using nuscenes_detail::Scene;
using Frame = std::vector<FrameBox>;

/// pyquaternion's rotation of a unit (normalised) quaternion.
Eigen::Matrix3d rotation_of(const Eigen::Quaterniond& q) { return q.normalized().toRotationMatrix(); }

/// nuScenes' points_in_box for one point: inside or on the faces of the box (centre, w l h, rotation).
bool point_in_box(const Eigen::Vector3d& p, const io::NuscenesAnnotation& box) {
  const Eigen::Matrix3d r = rotation_of(box.rotation);
  const double w = box.size.x(), l = box.size.y(), h = box.size.z();
  const auto corner = [&](double sx, double sy, double sz) {
    return Eigen::Vector3d(r * Eigen::Vector3d(l / 2 * sx, w / 2 * sy, h / 2 * sz) + box.translation);
  };
  const Eigen::Vector3d p1 = corner(1, 1, 1), px = corner(-1, 1, 1), py = corner(1, -1, 1), pz = corner(1, 1, -1);
  const Eigen::Vector3d i = px - p1, j = py - p1, k = pz - p1, v = p - p1;
  const double iv = i.dot(v), jv = j.dot(v), kv = k.dot(v);
  return 0 <= iv && iv <= i.dot(i) && 0 <= jv && jv <= j.dot(j) && 0 <= kv && kv <= k.dot(k);
}

bool is_bicycle_rack(const io::NuscenesAnnotation& a) { return a.category == "static_object.bicycle_rack"; }

/// filter_eval_boxes' rules for one box of a sample (`annotations` the sample's, or its bicycle racks).
bool kept(const Eigen::Vector3d& translation,
          std::string_view name,
          int num_pts,
          const io::NuscenesSample& sample,
          std::span<const io::NuscenesAnnotation> annotations) {
  const double ex = translation.x() - sample.ego.translation.x();
  const double ey = translation.y() - sample.ego.translation.y();
  if (!(std::sqrt(ex * ex + ey * ey) < class_range(name))) return false;
  if (num_pts == 0) return false;
  if (name == "bicycle" || name == "motorcycle") {
    for (const io::NuscenesAnnotation& a : annotations) {
      if (is_bicycle_rack(a) && point_in_box(translation, a)) return false;
    }
  }
  return true;
}

/// interpolate_tracks: gaps in each track filled linearly, boxes appended to the frames in the devkit's
/// order (frames in time order, tracks in order of first appearance).
void interpolate(Scene& scene, bool compat) {
  // Each track's frames and its box's place in each (indices: the boxes appended below do not move the
  // ones read, which are in other frames).
  struct Track {
    std::vector<std::size_t> frames;
    std::vector<std::size_t> boxes;
  };
  std::vector<Track> tracks;
  {
    std::unordered_map<std::string_view, std::size_t> slot;
    for (std::size_t k = 0; k < scene.frames.size(); ++k) {
      for (std::size_t i = 0; i < scene.frames[k].size(); ++i) {
        const auto [it, added] = slot.emplace(scene.frames[k][i].id, tracks.size());
        if (added) tracks.emplace_back();
        tracks[it->second].frames.push_back(k);
        tracks[it->second].boxes.push_back(i);
      }
    }
  }
  for (std::size_t k = 0; k < scene.frames.size(); ++k) {
    for (const Track& t : tracks) {
      if (!(t.frames.front() <= k && k <= t.frames.back())) continue;
      if (std::find(t.frames.begin(), t.frames.end(), k) != t.frames.end()) continue;
      const std::size_t right =
          static_cast<std::size_t>(std::upper_bound(t.frames.begin(), t.frames.end(), k) - t.frames.begin());
      const std::size_t left = right - 1;
      const std::int64_t tr = scene.timestamps[t.frames[right]], tl = scene.timestamps[t.frames[left]];
      const std::int64_t ts = scene.timestamps[k];
      // The devkit gives the right box the weight of the left one (issue #1141).
      const double ratio = compat ? static_cast<double>(tr - ts) / static_cast<double>(tr - tl)
                                  : static_cast<double>(ts - tl) / static_cast<double>(tr - tl);
      const FrameBox& a = scene.frames[t.frames[left]][t.boxes[left]];
      const FrameBox& b = scene.frames[t.frames[right]][t.boxes[right]];
      FrameBox box;
      for (int d = 0; d < 3; ++d) box.translation[d] = (1.0 - ratio) * a.translation[d] + ratio * b.translation[d];
      box.score = (1.0 - ratio) * a.score + ratio * b.score;
      box.id = b.id;
      box.cls = b.cls;
      scene.frames[k].push_back(std::move(box));
    }
  }
}

/// One GT object's events so far (MATCH and SWITCH count as tracked, MISS not), folded as they come: what
/// motmetrics' MT, ML, FRAG and the devkit's TID and LGD read from the object's event list, without keeping
/// the list.
struct ObjectTally {
  std::int64_t events = 0, tracked = 0, frag = 0, gap = 0;
  std::int64_t front = 0, back = 0;  ///< frames of its first and last event
  std::int64_t first_hit = -1;       ///< frame of its first tracked event
  std::int64_t last_hit = -1;        ///< last frame whose first event is tracked (the LGD's hits)
  bool previous_tracked = false;     ///< the last event was tracked
  bool pending_frag = false;         ///< tracked then not: a fragmentation if another tracked event comes

  void add(std::int64_t frame, bool is_tracked) noexcept {
    const bool new_frame = events == 0 || frame != back;
    if (events == 0) front = frame;
    ++events;
    back = frame;
    if (is_tracked) {
      ++tracked;
      if (first_hit < 0) first_hit = frame;
      frag += pending_frag;
      pending_frag = false;
      // The longest run of frames without a hit: a frame is a hit when its first event is tracked.
      if (new_frame) {
        gap = std::max(gap, last_hit < 0 ? frame - front : frame - last_hit - 1);
        last_hit = frame;
      }
    } else if (previous_tracked) {
      pending_frag = true;
    }
    previous_tracked = is_tracked;
  }
};

/// The figures of one threshold.
struct Counts {
  std::int64_t frames = 0, matches = 0, switches = 0, fp = 0, misses = 0;
  double distance_sum = 0.0;
  std::int64_t objects = 0, object_events = 0, mt = 0, ml = 0, frag = 0, tid_matched = 0;
  double tid = 0.0, lgd = 0.0;

  void add(const ObjectTally& o) noexcept {
    ++objects;
    object_events += o.events;
    const double ratio = static_cast<double>(o.tracked) / static_cast<double>(o.events);
    mt += ratio >= 0.8;
    ml += ratio < 0.2;
    if (o.tracked == 0) return;
    ++tid_matched;
    frag += o.frag;
    tid += static_cast<double>(o.first_hit - o.front) * 0.5;
    const std::int64_t trailing = o.last_hit < 0 ? o.back - o.front + 1 : o.back - o.last_hit;
    lgd += static_cast<double>(std::max(o.gap, trailing)) * 0.5;
  }
};

/// sklearn's euclidean_distances between the boxes' x-y centres: sqrt(max(0, -2 x.y + |x|^2 + |y|^2)).
double sklearn_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  const double xx = a.x() * a.x() + a.y() * a.y();
  const double yy = b.x() * b.x() + b.y() * b.y();
  double d = -2.0 * (a.x() * b.x() + a.y() * b.y());
  d += xx;
  d += yy;
  return std::sqrt(std::max(d, 0.0));
}

/// One class's boxes as the accumulator and TrackEval's metrics read them, built once for every threshold:
/// each box's ID as a small integer (equal IDs of a scene have equal keys, numbered in order of first
/// appearance as TrackEval relabels them; motmetrics hashes the ID strings instead), each prediction's
/// score, and each frame's pairs closer than the matching distance by either side's measure (the other
/// pairs are motmetrics' NaN at every threshold and TrackEval's similarity 0).
struct PreparedClass {
  struct Pair {
    int gt = 0, pred = 0;     ///< indices within the frame
    double distance = 0.0;    ///< sklearn's distance (the devkit's)
    double similarity = 0.0;  ///< 1 - hypot / threshold when positive (TrackEval's), else 0
    bool close = false;       ///< distance below the threshold: a pair for motmetrics
  };
  struct Frame {
    std::size_t gt = 0, pred = 0, pairs = 0;  ///< where its boxes and pairs start
    int gt_count = 0, pred_count = 0, pair_count = 0;
  };
  struct SceneSpan {
    std::size_t first_frame = 0, frame_count = 0;
    int object_keys = 0, hypothesis_keys = 0;
  };
  std::vector<int> oids, hids;
  std::vector<double> scores;
  std::vector<Pair> pairs;  ///< by frame, then by GT index, then by prediction index
  std::vector<Frame> frames;
  std::vector<SceneSpan> scenes;
};

PreparedClass prepare_class(const std::vector<Scene>& gt,
                            const std::vector<Scene>& pred,
                            int cls,
                            double distance_threshold) {
  PreparedClass out;
  std::unordered_map<std::string_view, int> gt_keys, pred_keys;
  std::vector<const FrameBox*> g, p;
  for (std::size_t s = 0; s < gt.size(); ++s) {
    gt_keys.clear();
    pred_keys.clear();
    out.scenes.push_back({out.frames.size(), gt[s].frames.size(), 0, 0});
    for (std::size_t k = 0; k < gt[s].frames.size(); ++k) {
      g.clear();
      p.clear();
      for (const FrameBox& b : gt[s].frames[k]) {
        if (b.cls == cls) g.push_back(&b);
      }
      for (const FrameBox& b : pred[s].frames[k]) {
        if (b.cls == cls) p.push_back(&b);
      }
      PreparedClass::Frame& f = out.frames.emplace_back();
      f.gt = out.oids.size();
      f.pred = out.hids.size();
      f.pairs = out.pairs.size();
      f.gt_count = static_cast<int>(g.size());
      f.pred_count = static_cast<int>(p.size());
      for (const FrameBox* b : g)
        out.oids.push_back(gt_keys.try_emplace(b->id, static_cast<int>(gt_keys.size())).first->second);
      for (const FrameBox* b : p) {
        out.hids.push_back(pred_keys.try_emplace(b->id, static_cast<int>(pred_keys.size())).first->second);
        out.scores.push_back(b->score);
      }
      for (std::size_t i = 0; i < g.size(); ++i) {
        for (std::size_t j = 0; j < p.size(); ++j) {
          const Eigen::Vector3d& a = g[i]->translation;
          const Eigen::Vector3d& b = p[j]->translation;
          const double v = sklearn_distance(a, b);
          const double h = std::hypot(a.x() - b.x(), a.y() - b.y());
          const double similarity = h < distance_threshold ? 1.0 - h / distance_threshold : 0.0;
          if (v < distance_threshold || similarity > 0.0) {
            out.pairs.push_back({static_cast<int>(i), static_cast<int>(j), v, similarity, v < distance_threshold});
          }
        }
      }
      f.pair_count = static_cast<int>(out.pairs.size() - f.pairs);
    }
    out.scenes.back().object_keys = static_cast<int>(gt_keys.size());
    out.scenes.back().hypothesis_keys = static_cast<int>(pred_keys.size());
  }
  return out;
}

/// py-motmetrics' MOTAccumulator over one scene (update() frame after frame), on interned IDs and a frame's
/// close pairs.
class Accumulator {
 public:
  using Pair = PreparedClass::Pair;

  /// A scene's events go to `counts`.
  void start_scene(Counts& counts, int object_keys, int hypothesis_keys) {
    counts_ = &counts;
    last_.assign(static_cast<std::size_t>(object_keys), -1);
    objects_.assign(static_cast<std::size_t>(object_keys), ObjectTally{});
    first_column_.assign(static_cast<std::size_t>(hypothesis_keys), -1);
  }

  void end_scene() {
    for (const ObjectTally& o : objects_) {
      if (o.events > 0) counts_->add(o);
    }
  }

  /// One frame: `oids` its GT keys, `hids` the kept predictions' keys, `pairs` the close pairs with `pred`
  /// the prediction's column among the kept ones (sorted by GT, then column). Appends the keys of the
  /// predictions matched (MATCH events) to `match_hids` when given.
  void update(std::span<const int> oids,
              std::span<const int> hids,
              std::span<const Pair> pairs,
              std::int64_t frame,
              std::vector<int>* match_hids) {
    const std::size_t no = oids.size(), nh = hids.size();
    om_.assign(no, 0);
    hm_.assign(nh, 0);
    const auto event = [&](std::size_t i, bool match, double dist) {
      objects_[static_cast<std::size_t>(oids[i])].add(frame, true);
      if (match) {
        ++counts_->matches;
      } else {
        ++counts_->switches;
      }
      counts_->distance_sum += dist;
    };
    if (!pairs.empty()) {
      // Each GT's pairs: row_[i], row_[i + 1] bound them.
      row_.assign(no + 1, 0);
      for (const Pair& q : pairs) ++row_[static_cast<std::size_t>(q.gt) + 1];
      for (std::size_t i = 0; i < no; ++i) row_[i + 1] += row_[i];
      // 1. Last pairs that are still valid: the first free column with the last prediction's key, if
      // that pair is close. Each key's columns in order: its first, then a chain.
      next_column_.resize(nh);
      for (std::size_t j = nh; j-- > 0;) {
        int& first = first_column_[static_cast<std::size_t>(hids[j])];
        next_column_[j] = first;
        first = static_cast<int>(j);
      }
      for (std::size_t i = 0; i < no; ++i) {
        int& last = last_[static_cast<std::size_t>(oids[i])];
        if (last < 0) continue;
        int column = first_column_[static_cast<std::size_t>(last)];
        while (column >= 0 && hm_[static_cast<std::size_t>(column)])
          column = next_column_[static_cast<std::size_t>(column)];
        if (column < 0) continue;
        const auto j = static_cast<std::size_t>(column);
        for (std::size_t q = row_[i]; q < row_[i + 1]; ++q) {
          if (static_cast<std::size_t>(pairs[q].pred) != j) continue;
          om_[i] = hm_[j] = 1;
          event(i, true, pairs[q].distance);
          if (match_hids != nullptr) match_hids->push_back(hids[j]);
          break;
        }
      }
      for (std::size_t j = 0; j < nh; ++j) first_column_[static_cast<std::size_t>(hids[j])] = -1;
      // 2. The rest by scipy's assignment over the pairs left. When no GT and no prediction has two of
      // them, every optimal assignment takes each (motmetrics' expensive edges make the assignment take
      // as many close pairs as it can), so the solver is needed only when some pairs share a side.
      left_.clear();
      row_degree_.assign(no, 0);
      col_degree_.assign(nh, 0);
      bool shared = false;
      for (const Pair& q : pairs) {
        const auto i = static_cast<std::size_t>(q.gt), j = static_cast<std::size_t>(q.pred);
        if (om_[i] || hm_[j]) continue;
        left_.push_back(q);
        shared = shared || ++row_degree_[i] > 1 || ++col_degree_[j] > 1;
      }
      const auto assign = [&](std::size_t i, std::size_t j, double dist) {
        int& last = last_[static_cast<std::size_t>(oids[i])];
        const bool is_switch = last >= 0 && last != hids[j];
        event(i, !is_switch, dist);
        if (!is_switch && match_hids != nullptr) match_hids->push_back(hids[j]);
        om_[i] = hm_[j] = 1;
        last = hids[j];
      };
      if (!shared) {
        for (const Pair& q : left_)
          assign(static_cast<std::size_t>(q.gt), static_cast<std::size_t>(q.pred), q.distance);
      } else {
        // motmetrics' matrix: the pairs left, NaN elsewhere, NaN replaced by a cost above any assignment
        // of close pairs.
        d_.assign(no * nh, kNaN);
        double c = 0.0;
        for (const Pair& q : left_) {
          d_[static_cast<std::size_t>(q.gt) * nh + static_cast<std::size_t>(q.pred)] = q.distance;
          c = std::max(c, std::abs(q.distance));
        }
        costs_ = d_;
        if (left_.size() < no * nh) {
          const double large = 2.0 * static_cast<double>(std::min(no, nh)) * (c + 1.0) + 1.0;
          for (double& v : costs_) {
            if (std::isnan(v)) v = large;
          }
        }
        row_to_col_.assign(no, -1);
        solver_.solve({costs_.data(), static_cast<int>(no), static_cast<int>(nh)}, false, row_to_col_);
        for (std::size_t i = 0; i < no; ++i) {
          if (row_to_col_[i] < 0) continue;
          const auto j = static_cast<std::size_t>(row_to_col_[i]);
          const double dist = d_[i * nh + j];
          if (!std::isnan(dist)) assign(i, j, dist);
        }
      }
    }
    // 3. Misses, 4. false positives.
    for (std::size_t i = 0; i < no; ++i) {
      if (om_[i]) continue;
      objects_[static_cast<std::size_t>(oids[i])].add(frame, false);
      ++counts_->misses;
    }
    for (std::size_t j = 0; j < nh; ++j) {
      if (!hm_[j]) ++counts_->fp;
    }
  }

 private:
  Counts* counts_ = nullptr;
  std::vector<int> last_;          // by object key: the prediction key it was last matched to, or -1
  std::vector<int> first_column_;  // by prediction key: its first column in the frame, or -1 (kept all -1)
  std::vector<int> next_column_;   // by column: the next column with its key, or -1
  std::vector<ObjectTally> objects_;
  std::vector<char> om_, hm_;
  std::vector<std::size_t> row_;
  std::vector<int> row_degree_, col_degree_;
  std::vector<Pair> left_;
  std::vector<double> d_, costs_;
  std::vector<int> row_to_col_;
  LinearAssignmentSolver solver_;
};

struct ClassData {
  std::vector<Scene> const* gt = nullptr;
  std::vector<Scene> const* pred = nullptr;
  int cls = 0;
};

/// accumulate_threshold at each of `thresholds` (NaN: all predictions, the scores of the predictions
/// matched appended to `scores` when given). Scene by scene, every threshold run on a scene while its
/// frames are in cache; each threshold's counts gather the scenes in order, as the devkit's do.
std::vector<Counts> accumulate(const PreparedClass& c,
                               std::span<const double> thresholds,
                               std::vector<double>* scores) {
  std::vector<Counts> counts(thresholds.size());
  Accumulator acc;
  std::vector<int> hids, column, matched;
  std::vector<PreparedClass::Pair> pairs;
  for (const PreparedClass::SceneSpan& scene : c.scenes) {
    for (std::size_t t = 0; t < thresholds.size(); ++t) {
      const double threshold = thresholds[t];
      const bool all = std::isnan(threshold);
      acc.start_scene(counts[t], scene.object_keys, scene.hypothesis_keys);
      std::int64_t frame = 0;
      for (std::size_t k = scene.first_frame; k < scene.first_frame + scene.frame_count; ++k) {
        const PreparedClass::Frame& f = c.frames[k];
        // The predictions kept at this threshold, each given its column.
        hids.clear();
        column.assign(static_cast<std::size_t>(f.pred_count), -1);
        for (int j = 0; j < f.pred_count; ++j) {
          const std::size_t at = f.pred + static_cast<std::size_t>(j);
          if (!(all || c.scores[at] >= threshold)) continue;
          column[static_cast<std::size_t>(j)] = static_cast<int>(hids.size());
          hids.push_back(c.hids[at]);
        }
        if (f.gt_count == 0 && hids.empty()) continue;
        pairs.clear();
        for (int q = 0; q < f.pair_count; ++q) {
          PreparedClass::Pair p = c.pairs[f.pairs + static_cast<std::size_t>(q)];
          p.pred = column[static_cast<std::size_t>(p.pred)];
          if (p.close && p.pred >= 0) pairs.push_back(p);
        }
        matched.clear();
        std::vector<int>* match_hids = all && scores != nullptr ? &matched : nullptr;
        acc.update({c.oids.data() + f.gt, static_cast<std::size_t>(f.gt_count)}, hids, pairs, frame, match_hids);
        if (match_hids != nullptr) {
          for (std::size_t j = 0; j < hids.size(); ++j) {
            if (std::find(matched.begin(), matched.end(), hids[j]) != matched.end()) {
              scores->push_back(c.scores[f.pred + j]);  // `all`: column j is prediction j
            }
          }
        }
        ++frame;
      }
      acc.end_scene();
      counts[t].frames += frame;
    }
  }
  return counts;
}

enum Metric : std::size_t {
  kConfidence,
  kRecallHypo,
  kFaf,
  kFn,
  kFp,
  kTp,
  kTid,
  kGt,
  kMota,
  kMl,
  kFrag,
  kMotar,
  kIds,
  kRecall,
  kMt,
  kMotp,
  kLgd
};

/// The MOT metrics of one threshold, by the indices of kNuscenesDetailMetrics (confidence and recall_hypo
/// left NaN).
std::array<double, kNuscenesDetailMetrics.size()> metrics_of(const Counts& c) {
  std::array<double, kNuscenesDetailMetrics.size()> m;
  m.fill(kNaN);
  const std::int64_t objects = c.object_events;
  const auto mt = static_cast<double>(c.mt), ml = static_cast<double>(c.ml), frag = static_cast<double>(c.frag);
  const double tid = c.tid, lgd = c.lgd;
  const std::int64_t tid_matched = c.tid_matched;
  const auto P = static_cast<double>(objects);
  const auto tp = static_cast<double>(c.matches);
  const double detections = tp + static_cast<double>(c.switches);
  m[kGt] = P;
  m[kTp] = tp;
  m[kFp] = static_cast<double>(c.fp);
  m[kFn] = static_cast<double>(c.misses);
  m[kIds] = static_cast<double>(c.switches);
  m[kFrag] = frag;
  m[kMt] = mt;
  m[kMl] = ml;
  m[kFaf] = static_cast<double>(c.fp) / static_cast<double>(c.frames) * 100;
  m[kRecall] = objects > 0 ? detections / P : kNaN;
  const double recall = tp / P;
  const double nominator = static_cast<double>(c.misses + c.switches + c.fp) - (1 - recall) * P;
  const double denominator = recall * P;
  m[kMotar] = denominator == 0 ? kNaN : std::max(0.0, 1 - nominator / denominator);
  m[kMota] = std::max(0.0, 1. - static_cast<double>(c.misses + c.switches + c.fp) / P);
  m[kMotp] = detections == 0 ? kNaN : c.distance_sum / detections;
  m[kTid] = tid_matched == 0 ? kNaN : tid / static_cast<double>(tid_matched);
  m[kLgd] = c.objects == 0 ? kNaN : (tid_matched == 0 ? kNaN : lgd / static_cast<double>(tid_matched));
  return m;
}

/// One scene of the class as TrackEval's input: IDs relabelled, similarity 1 - d / T for d < T.
MatchedSequence matched_scene(const PreparedClass& c, const PreparedClass::SceneSpan& scene) {
  MatchedSequence m;
  m.num_timesteps = static_cast<int>(scene.frame_count);
  m.num_gt_ids = scene.object_keys;
  m.num_tracker_ids = scene.hypothesis_keys;
  for (std::size_t k = scene.first_frame; k < scene.first_frame + scene.frame_count; ++k) {
    const PreparedClass::Frame& f = c.frames[k];
    const auto at = [](const std::vector<int>& v, std::size_t first, int n) {
      return std::vector<int>(v.begin() + static_cast<std::ptrdiff_t>(first),
                              v.begin() + static_cast<std::ptrdiff_t>(first) + n);
    };
    m.gt_ids.push_back(at(c.oids, f.gt, f.gt_count));
    m.tracker_ids.push_back(at(c.hids, f.pred, f.pred_count));
    SparseSimilarity& sim = m.similarity.emplace_back();
    sim.rows = f.gt_count;
    sim.cols = f.pred_count;
    sim.row_begin.assign(static_cast<std::size_t>(f.gt_count) + 1, 0);
    for (int q = 0; q < f.pair_count; ++q) {
      const PreparedClass::Pair& p = c.pairs[f.pairs + static_cast<std::size_t>(q)];
      if (p.similarity <= 0.0) continue;
      ++sim.row_begin[static_cast<std::size_t>(p.gt) + 1];
      sim.col.push_back(p.pred);
      sim.value.push_back(p.similarity);
    }
    for (int i = 0; i < f.gt_count; ++i)
      sim.row_begin[static_cast<std::size_t>(i) + 1] += sim.row_begin[static_cast<std::size_t>(i)];
    m.num_gt_dets += f.gt_count;
    m.num_tracker_dets += f.pred_count;
  }
  return m;
}

void add_hota_idf1(const PreparedClass& c, NuscenesClassResult& r) {
  std::vector<HotaResult> hotas;
  std::vector<IdentityResult> ids;
  for (const PreparedClass::SceneSpan& scene : c.scenes) {
    const MatchedSequence m = matched_scene(c, scene);
    hotas.push_back(hota(m));
    ids.push_back(identity(m, 1e-9));
  }
  const HotaResult h = combine_hota(hotas);
  const IdentityResult i = combine_identity(ids);
  r.HOTA = HotaResult::mean(h.HOTA);
  r.DetA = HotaResult::mean(h.DetA);
  r.AssA = HotaResult::mean(h.AssA);
  r.LocA = HotaResult::mean(h.LocA);
  r.IDF1 = i.IDF1;
  r.IDR = i.IDR;
  r.IDP = i.IDP;
}

NuscenesClassResult evaluate_class(const ClassData& c, std::string name, const NuscenesDevkitOptions& o) {
  NuscenesClassResult r;
  r.HOTA = r.DetA = r.AssA = r.LocA = r.IDF1 = r.IDR = r.IDP = kNaN;
  r.name = std::move(name);
  const auto n = static_cast<std::size_t>(o.num_thresholds);
  for (auto& v : r.details) v.assign(n, kNaN);
  r.label.fill(kNaN);
  std::int64_t gt_boxes = 0;
  for (const Scene& s : *c.gt) {
    for (const Frame& f : s.frames) {
      for (const FrameBox& b : f) gt_boxes += b.cls == c.cls;
    }
  }
  if (gt_boxes == 0) return r;  // every figure NaN
  const PreparedClass prepared = prepare_class(*c.gt, *c.pred, c.cls, o.distance_threshold_m);
  add_hota_idf1(prepared, r);
  // compute_thresholds
  std::vector<double> scores;
  (void)accumulate(prepared, std::array{kNaN}, &scores);
  std::vector<double> thresholds(n, kNaN), recalls(n, kNaN);
  if (!scores.empty()) {
    std::sort(scores.begin(), scores.end(), std::greater<>());
    std::vector<double> rec(scores.size());
    for (std::size_t i = 0; i < scores.size(); ++i) rec[i] = static_cast<double>(i + 1) / static_cast<double>(gt_boxes);
    const double max_recall = rec.back();
    const std::vector<double> grid = nuscenes_detail::recall_grid(o.min_recall, 1.0, o.num_thresholds);
    for (std::size_t k = 0; k < n; ++k) {
      const double t = grid[k] > max_recall ? kNaN : numpy_interp(grid[k], rec, scores, 0.0);
      thresholds[n - 1 - k] = t;  // reversed: from recall 1 down
      recalls[n - 1 - k] = grid[k];
    }
  }
  r.details[kConfidence] = thresholds;
  r.details[kRecallHypo] = recalls;
  // accumulate: each distinct threshold once, all in one walk over the scenes.
  std::vector<double> distinct;
  std::vector<std::size_t> which(n, 0);
  for (std::size_t t = 0; t < n; ++t) {
    if (std::isnan(thresholds[t])) continue;
    const auto at = std::find(distinct.begin(), distinct.end(), thresholds[t]);
    which[t] = static_cast<std::size_t>(at - distinct.begin());
    if (at == distinct.end()) distinct.push_back(thresholds[t]);
  }
  const std::vector<Counts> counts = accumulate(prepared, distinct, nullptr);
  const bool any = !distinct.empty();
  for (std::size_t t = 0; t < n; ++t) {
    if (std::isnan(thresholds[t])) continue;
    const auto figures = metrics_of(counts[which[t]]);
    for (std::size_t m = 0; m < r.details.size(); ++m) {
      if (m != kConfidence && m != kRecallHypo) r.details[m][t] = figures[m];
    }
  }
  if (!any) {
    // No threshold reached: the worst values.
    const auto set = [&](Metric m, double v) { r.details[m].assign(n, v); };
    set(kMotar, 0.0);
    set(kMota, 0.0);
    set(kMotp, o.distance_threshold_m);  // the worst MOTP is the matching distance (the devkit's 2 m at 2 m)
    set(kRecall, 0.0);
    set(kMt, 0.0);
    std::unordered_set<std::string_view> gt_ids;
    for (const Scene& s : *c.gt) {
      for (const Frame& f : s.frames) {
        for (const FrameBox& b : f) {
          if (b.cls == c.cls) gt_ids.insert(b.id);
        }
      }
    }
    set(kMl, static_cast<double>(gt_ids.size()));
    set(kFaf, 500);
    set(kGt, static_cast<double>(gt_boxes));
    set(kTp, 0.0);
    set(kFp, kNaN);
    set(kFn, static_cast<double>(gt_boxes));
    set(kIds, kNaN);
    set(kFrag, kNaN);
    set(kTid, 20);
    set(kLgd, 20);
  }
  // Label metrics: the point of best MOTA (np.nanargmax: the first), AMOTA / AMOTP over every point.
  const std::vector<double>& mota = r.details[kMota];
  std::size_t best = n;
  for (std::size_t t = 0; t < n; ++t) {
    if (std::isnan(mota[t])) continue;
    if (best == n || mota[t] > mota[best]) best = t;
  }
  const auto summary_index = [](std::string_view metric) {
    for (std::size_t i = 0; i < kNuscenesSummaryMetrics.size(); ++i) {
      if (kNuscenesSummaryMetrics[i] == metric) return i;
    }
    throw std::logic_error("unknown metric");
  };
  if (best != n) {
    for (std::size_t m = 0; m < kNuscenesDetailMetrics.size(); ++m) {
      if (m == kConfidence || m == kRecallHypo) continue;
      r.label[summary_index(kNuscenesDetailMetrics[m])] = r.details[m][best];
    }
  }
  const auto average = [&](Metric m, double worst) {
    std::vector<double> v = r.details[m];
    if (std::all_of(v.begin(), v.end(), [](double x) { return std::isnan(x); })) return kNaN;
    for (double& x : v) {
      if (std::isnan(x)) x = worst;
    }
    return numpy_sum(v) / static_cast<double>(v.size());
  };
  r.label[summary_index("amota")] = average(kMotar, 0.0);
  r.label[summary_index("amotp")] = average(kMotp, o.distance_threshold_m);
  return r;
}

}  // namespace

const std::vector<double>& NuscenesClassResult::detail(std::string_view metric) const {
  for (std::size_t i = 0; i < kNuscenesDetailMetrics.size(); ++i) {
    if (kNuscenesDetailMetrics[i] == metric) return details[i];
  }
  throw std::invalid_argument(fmt::format("no detail metric '{}'", metric));
}

double NuscenesClassResult::label_metric(std::string_view metric) const {
  for (std::size_t i = 0; i < kNuscenesSummaryMetrics.size(); ++i) {
    if (kNuscenesSummaryMetrics[i] == metric) return label[i];
  }
  throw std::invalid_argument(fmt::format("no summary metric '{}'", metric));
}

double NuscenesTrackingResult::mean(std::string_view metric) const {
  const bool summed = metric == "mt" || metric == "ml" || metric == "tp" || metric == "fp" || metric == "fn" ||
                      metric == "ids" || metric == "frag";
  std::vector<double> values;
  for (const NuscenesClassResult& c : classes) {
    const double v = c.label_metric(metric);
    if (!std::isnan(v)) values.push_back(v);
  }
  if (summed) return numpy_sum(values);  // np.nansum: NaN as 0
  if (values.empty()) return kNaN;
  return numpy_sum(values) / static_cast<double>(values.size());
}

namespace {

/// A float as Python's json module writes it: repr, NaN as NaN.
std::string py_float(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

std::string NuscenesTrackingResult::summary_json(double eval_time) const {
  std::string out = "{\n  \"label_metrics\": {";
  for (std::size_t m = 0; m < kNuscenesSummaryMetrics.size(); ++m) {
    out += fmt::format("{}\n    \"{}\": {{", m ? "," : "", kNuscenesSummaryMetrics[m]);
    for (std::size_t c = 0; c < classes.size(); ++c) {
      out += fmt::format("{}\n      \"{}\": {}", c ? "," : "", classes[c].name, py_float(classes[c].label[m]));
    }
    out += "\n    }";
  }
  out += fmt::format("\n  }},\n  \"eval_time\": {},\n", py_float(eval_time));
  // The devkit's config tracking_nips_2019, as it writes it.
  out += R"(  "cfg": {"tracking_names": ["bicycle", "bus", "car", "motorcycle", "pedestrian", "trailer", "truck"], )"
         R"("pretty_tracking_names": {"bicycle": "Bicycle", "bus": "Bus", "car": "Car", "motorcycle": "Motorcycle", )"
         R"("pedestrian": "Pedestrian", "trailer": "Trailer", "truck": "Truck"}, "tracking_colors": {"bicycle": "C9", )"
         R"("bus": "C2", "car": "C0", "motorcycle": "C6", "pedestrian": "C5", "trailer": "C3", "truck": "C1"}, )"
         R"("class_range": {"car": 50, "truck": 50, "bus": 50, "trailer": 50, "pedestrian": 40, "motorcycle": 40, )"
         R"("bicycle": 40}, "dist_fcn": "center_distance", "dist_th_tp": 2.0, "min_recall": 0.1, )"
         R"("max_boxes_per_sample": 500, "metric_worst": {"amota": 0.0, "amotp": 2.0, "recall": 0.0, "motar": 0.0, )"
         R"("mota": 0.0, "motp": 2.0, "mt": 0.0, "ml": -1.0, "faf": 500, "gt": -1, "tp": 0.0, "fp": -1.0, "fn": -1.0, )"
         R"("ids": -1.0, "frag": -1.0, "tid": 20, "lgd": 20}, "num_thresholds": 40},)"
         "\n";
  for (const char* m : kNuscenesSummaryMetrics) out += fmt::format("  \"{}\": {},\n", m, py_float(mean(m)));
  out += fmt::format("  \"meta\": {}\n}}\n", meta_json.empty() ? "{}" : meta_json);
  return out;
}

std::string NuscenesTrackingResult::details_json() const {
  std::string out = "{";
  for (std::size_t c = 0; c < classes.size(); ++c) {
    out += fmt::format("{}\n  \"{}\": {{", c ? "," : "", classes[c].name);
    for (std::size_t m = 0; m < kNuscenesDetailMetrics.size(); ++m) {
      out += fmt::format("{}\n    \"{}\": [", m ? "," : "", kNuscenesDetailMetrics[m]);
      const std::vector<double>& v = classes[c].details[m];
      for (std::size_t k = 0; k < v.size(); ++k) out += fmt::format("{}{}", k ? ", " : "", py_float(v[k]));
      out += "]";
    }
    out += "\n  }";
  }
  out += "\n}\n";
  return out;
}

std::string NuscenesTrackingResult::hota_idf1_json() const {
  std::string out = "{";
  for (std::size_t c = 0; c < classes.size(); ++c) {
    const NuscenesClassResult& r = classes[c];
    out += fmt::format(
        "{}\n  \"{}\": {{\"HOTA\": {}, \"DetA\": {}, \"AssA\": {}, \"LocA\": {}, \"IDF1\": {}, \"IDR\": {}, "
        "\"IDP\": {}}}",
        c ? "," : "", r.name, py_float(r.HOTA), py_float(r.DetA), py_float(r.AssA), py_float(r.LocA), py_float(r.IDF1),
        py_float(r.IDR), py_float(r.IDP));
  }
  out += "\n}\n";
  return out;
}

namespace {

/// The classes options.classes selects (every one when empty), as indices into kClasses in their order.
std::vector<std::size_t> selected_classes(const NuscenesDevkitOptions& o) {
  for (const std::string& name : o.classes) {
    if (std::find(kClasses.begin(), kClasses.end(), name) == kClasses.end()) {
      throw std::invalid_argument(fmt::format(
          "unknown nuScenes tracking class \"{}\" (bicycle, bus, car, motorcycle, pedestrian, trailer, truck)", name));
    }
    if (std::count(o.classes.begin(), o.classes.end(), name) > 1) {
      throw std::invalid_argument(fmt::format("class \"{}\" given twice", name));
    }
  }
  std::vector<std::size_t> selected;
  for (std::size_t c = 0; c < kClasses.size(); ++c) {
    if (o.classes.empty() || std::find(o.classes.begin(), o.classes.end(), kClasses[c]) != o.classes.end()) {
      selected.push_back(c);
    }
  }
  return selected;
}

}  // namespace

namespace {

/// Moves each box of `all` (scene s, every class) to its class's scenes; `slot` maps a class to its entry.
void distribute(Scene& all,
                std::size_t s,
                const std::array<int, kClasses.size()>& slot,
                std::vector<std::vector<Scene>>& by_class) {
  for (std::vector<Scene>& c : by_class) {
    c[s].timestamps = all.timestamps;
    c[s].frames.resize(all.frames.size());
  }
  for (std::size_t k = 0; k < all.frames.size(); ++k) {
    for (FrameBox& b : all.frames[k]) {
      const int at = slot[static_cast<std::size_t>(b.cls)];
      if (at >= 0) by_class[static_cast<std::size_t>(at)][s].frames[k].push_back(std::move(b));
    }
  }
  all = Scene();
}

std::array<int, kClasses.size()> slots_of(const std::vector<std::size_t>& classes) {
  std::array<int, kClasses.size()> slot;
  slot.fill(-1);
  for (std::size_t i = 0; i < classes.size(); ++i) slot[classes[i]] = static_cast<int>(i);
  return slot;
}

}  // namespace

NuscenesPreparedScenes prepare_nuscenes_ground_truth(const io::NuscenesDataset& dataset,
                                                     std::span<const io::NuscenesScene* const> scenes,
                                                     const NuscenesDevkitOptions& o) {
  NuscenesPreparedScenes out;
  out.classes = selected_classes(o);
  const auto slot = slots_of(out.classes);
  out.gt.assign(out.classes.size(), std::vector<Scene>(scenes.size()));
  out.bicycle_racks.resize(scenes.size());
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const io::NuscenesScene& scene = *scenes[s];
    Scene g;
    for (const io::NuscenesSample& sample : scene.samples) {
      g.timestamps.push_back(sample.timestamp_us);
      const auto annotations = dataset.annotations_of(sample);
      std::vector<io::NuscenesAnnotation>& racks = out.bicycle_racks[s].emplace_back();
      std::copy_if(annotations.begin(), annotations.end(), std::back_inserter(racks), is_bicycle_rack);
      Frame& gf = g.frames.emplace_back();
      for (const io::NuscenesAnnotation& a : annotations) {
        const std::string_view name = io::nuscenes_tracking_class(a.category);
        if (name.empty()) continue;
        if (!kept(a.translation, name, a.num_lidar_pts + a.num_radar_pts, sample, racks)) continue;
        gf.push_back({a.translation, a.instance_token, class_index(name), -1.0});
      }
    }
    interpolate(g, o.compat_interpolation);
    distribute(g, s, slot, out.gt);
  }
  return out;
}

void add_nuscenes_tracks(NuscenesPreparedScenes& prepared,
                         std::span<const io::NuscenesScene* const> scenes,
                         const io::NuscenesSubmission& tracks,
                         const NuscenesDevkitOptions& o) {
  if (prepared.bicycle_racks.size() != scenes.size()) {
    throw std::invalid_argument("add_nuscenes_tracks: the scenes are not those the ground truth was prepared on");
  }
  prepared.meta_json = tracks.meta_json;
  const auto slot = slots_of(prepared.classes);
  prepared.pred.assign(prepared.classes.size(), std::vector<Scene>(scenes.size()));
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const io::NuscenesScene& scene = *scenes[s];
    Scene p;
    for (std::size_t k = 0; k < scene.samples.size(); ++k) {
      const io::NuscenesSample& sample = scene.samples[k];
      p.timestamps.push_back(sample.timestamp_us);
      Frame& pf = p.frames.emplace_back();
      for (const io::NuscenesBox& b : tracks.boxes_of(sample.token)) {
        if (!kept(b.translation, b.name, b.num_pts, sample, prepared.bicycle_racks[s][k])) continue;
        pf.push_back({b.translation, b.tracking_id, class_index(b.name), b.score});
      }
    }
    // Scores and gaps over every class's boxes (a track's ID is its own across classes, as in the
    // devkit's create_tracks), then each box moved to its class's scenes.
    nuscenes_detail::average_track_scores(p);
    interpolate(p, o.compat_interpolation);
    distribute(p, s, slot, prepared.pred);
  }
}

NuscenesPreparedScenes prepare_nuscenes_scenes(const io::NuscenesDataset& dataset,
                                               std::span<const io::NuscenesScene* const> scenes,
                                               const io::NuscenesSubmission& tracks,
                                               const NuscenesDevkitOptions& o) {
  NuscenesPreparedScenes out = prepare_nuscenes_ground_truth(dataset, scenes, o);
  add_nuscenes_tracks(out, scenes, tracks, o);
  return out;
}

NuscenesTrackingResult evaluate_nuscenes_tracking(NuscenesPreparedScenes prepared, const NuscenesDevkitOptions& o) {
  (void)selected_classes(o);  // the options' classes checked as the first step did
  NuscenesTrackingResult result;
  result.meta_json = std::move(prepared.meta_json);
  // Classes are independent: `threads` workers take them largest first (by boxes); each result lands at
  // its class's place, so the output does not depend on the thread count. A class's boxes are freed when
  // it is done.
  const std::size_t n = prepared.classes.size();
  std::vector<std::uintmax_t> boxes(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto* side : {&prepared.gt[i], &prepared.pred[i]}) {
      for (const Scene& sc : *side) {
        for (const Frame& f : sc.frames) boxes[i] += f.size();
      }
    }
  }
  std::vector<NuscenesClassResult> classes(n);
  detail::parallel_for(detail::largest_first(boxes), o.threads, [&] {
    return [&](std::size_t i) {
      const std::size_t c = prepared.classes[i];
      const std::vector<Scene> gt = std::move(prepared.gt[i]), pred = std::move(prepared.pred[i]);
      classes[i] = evaluate_class({&gt, &pred, static_cast<int>(c)}, std::string(kClasses[c]), o);
    };
  });
  result.classes = std::move(classes);
  return result;
}

NuscenesTrackingResult evaluate_nuscenes_tracking(const io::NuscenesDataset& dataset,
                                                  std::span<const io::NuscenesScene* const> scenes,
                                                  const io::NuscenesSubmission& tracks,
                                                  const NuscenesDevkitOptions& o) {
  return evaluate_nuscenes_tracking(prepare_nuscenes_scenes(dataset, scenes, tracks, o), o);
}

namespace nuscenes_detail {

void average_track_scores(Scene& scene) {
  // The scores in the devkit's order (frames, then boxes) for its np.mean.
  std::unordered_map<std::string_view, std::vector<double>> by_id;
  for (const Frame& f : scene.frames) {
    for (const FrameBox& b : f) by_id[b.id].push_back(b.score);
  }
  std::unordered_map<std::string_view, double> mean;
  for (const auto& [id, v] : by_id) mean[id] = numpy_sum(v) / static_cast<double>(v.size());
  for (Frame& f : scene.frames) {
    for (FrameBox& b : f) b.score = mean.at(b.id);
  }
}

void fill_gaps(Scene& scene, bool compat) { interpolate(scene, compat); }

NuscenesClassResult evaluate_scenes(const std::vector<Scene>& gt,
                                    const std::vector<Scene>& pred,
                                    int cls,
                                    std::string name,
                                    const NuscenesDevkitOptions& options) {
  if (gt.size() != pred.size()) throw std::invalid_argument("evaluate_scenes: one prediction scene per GT scene");
  return evaluate_class({&gt, &pred, cls}, std::move(name), options);
}

}  // namespace nuscenes_detail

}  // namespace mot3d::eval
