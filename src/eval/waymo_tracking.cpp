#include "mot3d/eval/waymo_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/detail/parallel_for.hpp"
#include "mot3d/geometry/box3d.hpp"
#include "mot3d/geometry/overlap.hpp"

namespace mot3d::eval {

float waymo_score_cutoff(int i) noexcept { return i >= 100 ? 1.0f : static_cast<float>(i * 0.01); }

std::string ostream_float(float v) {
  // std::ostream's default: %g with 6 significant digits, of the float's value.
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%g", static_cast<double>(v));
  return std::string(buf, static_cast<std::size_t>(std::max(n, 0)));
}

// ---- input -----------------------------------------------------------------------------------------------

WaymoEvalBox WaymoEvalBox::of(const io::WaymoObject& o) noexcept {
  WaymoEvalBox e;
  e.center_x = o.center_x;
  e.center_y = o.center_y;
  e.center_z = o.center_z;
  e.length = o.length;
  e.width = o.width;
  e.height = o.height;
  e.heading = o.heading;
  e.score = o.score;
  e.type = o.type;
  e.tracking_difficulty = static_cast<std::int8_t>(o.tracking_difficulty);
  e.overlap_with_nlz = o.overlap_with_nlz;
  return e;
}

void WaymoEvalInput::add_ground_truth(const io::WaymoObject& box) { add(box, true); }
void WaymoEvalInput::add_prediction(const io::WaymoObject& box) { add(box, false); }

void WaymoEvalInput::add(const io::WaymoObject& o, bool ground_truth) {
  auto [cit, new_context] = context_of_.try_emplace(o.context_name, builders_.size());
  if (new_context) builders_.emplace_back().context.name = o.context_name;
  Builder& b = builders_[cit->second];
  auto [fit, new_frame] = b.frame_of.try_emplace(o.timestamp_micros, b.context.frames.size());
  if (new_frame) b.context.frames.emplace_back().timestamp_micros = o.timestamp_micros;
  WaymoEvalFrame& frame = b.context.frames[fit->second];
  auto& ids = ground_truth ? b.gt_id : b.pred_id;
  auto& names = ground_truth ? b.context.ground_truth_ids : b.context.prediction_ids;
  auto [iit, new_id] = ids.try_emplace(o.id, static_cast<std::int32_t>(names.size()));
  if (new_id) names.push_back(o.id);
  WaymoEvalBox e = WaymoEvalBox::of(o);
  e.id = iit->second;
  (ground_truth ? frame.ground_truth : frame.predictions).push_back(e);
  ++(ground_truth ? b.context.ground_truth_boxes : b.context.prediction_boxes);
}

std::vector<WaymoContext> WaymoEvalInput::finish() && {
  std::vector<WaymoContext> out;
  out.reserve(builders_.size());
  for (Builder& b : builders_) {
    std::sort(b.context.frames.begin(), b.context.frames.end(),
              [](const WaymoEvalFrame& x, const WaymoEvalFrame& y) { return x.timestamp_micros < y.timestamp_micros; });
    out.push_back(std::move(b.context));
  }
  builders_.clear();
  context_of_.clear();
  // std::map<std::string, ...> order, as the official tool's: bytewise.
  std::sort(out.begin(), out.end(), [](const WaymoContext& x, const WaymoContext& y) { return x.name < y.name; });
  return out;
}

// ---- the metrics -----------------------------------------------------------------------------------------

namespace {

constexpr int kTypes = 4;          // VEHICLE, PEDESTRIAN, SIGN, CYCLIST
constexpr int kShardsPerType = 4;  // the type's own, then its three range bins
constexpr std::array<float, 5> kIouThreshold{0.0f, 0.7f, 0.5f, 0.5f, 0.5f};  // by Label.Type

int range_bin(const WaymoEvalBox& b) noexcept {
  const double r = std::sqrt(b.center_x * b.center_x + b.center_y * b.center_y + b.center_z * b.center_z);
  return r < 30.0 ? 0 : r < 50.0 ? 1 : 2;
}

Box3D as_box3d(const WaymoEvalBox& b) noexcept {
  return io::box_from_waymo(b.center_x, b.center_y, b.center_z, b.length, b.width, b.height, b.heading);
}

/// The official 3D IoU, as the float it keeps: 0 for a size of 1 cm or less.
float waymo_iou(const WaymoEvalBox& a, const WaymoEvalBox& b) noexcept {
  constexpr double kMinBoxDim = 1e-2;
  if (a.length <= kMinBoxDim || a.width <= kMinBoxDim || a.height <= kMinBoxDim || b.length <= kMinBoxDim ||
      b.width <= kMinBoxDim || b.height <= kMinBoxDim) {
    return 0.0f;
  }
  return static_cast<float>(iou_3d(as_box3d(a), as_box3d(b)));
}

struct Edge {
  int p = 0, g = 0;  // indices in the shard frame's pred and gt lists
  float iou = 0.0f;
  int weight = 0;  // round(IoU x 1e6), the official matching weight
};

/// One frame's boxes of one shard: the ground truth in file order, the predictions by score, highest first
/// (so that a cutoff keeps a prefix of them), and the pairs that can match, by prediction
/// (edge_begin[p] .. edge_begin[p + 1]).
struct ShardFrame {
  std::vector<std::int32_t> gt_id;
  std::vector<std::int8_t> gt_level2;  // 1 when LEVEL_2
  int gt_level2_count = 0;
  std::vector<std::int32_t> pred_id;
  std::vector<int> pred_rank;  // the prediction's place in the file's order of the shard frame
  std::vector<char> pred_nlz;
  bool repeats = false;                              // some track ID is on two predictions
  std::array<int, kWaymoScoreCutoffs> active_end{};  // predictions at or above each cutoff
  std::vector<Edge> edges;
  std::vector<int> edge_begin;
};

/// The counts of one shard at one cutoff in one context, both levels.
struct ShardCounts {
  std::int64_t matches = 0, fps = 0, mismatches = 0;
  std::int64_t misses[2] = {0, 0}, objects_gt[2] = {0, 0};
  double cost = 0.0;
};

/// A context's counts: [type][shard][cutoff].
using ContextCounts = std::vector<ShardCounts>;
std::size_t counts_index(int type, int shard, int cutoff) {
  return (static_cast<std::size_t>(type) * kShardsPerType + static_cast<std::size_t>(shard)) * kWaymoScoreCutoffs +
         static_cast<std::size_t>(cutoff);
}

/// A counted error of one type's own shard at LEVEL_2, as the evaluator finds it: the box is the type's
/// `index`-th ground-truth box (a miss) or prediction (the others) of the frame, in file order.
struct RecordedError {
  std::size_t frame = 0;
  WaymoErrorKind kind = WaymoErrorKind::kMiss;
  int type = 0;  // 0 .. kTypes - 1
  int index = 0;
};

class ContextEvaluator {
 public:
  /// With `record`, the errors of each type's own shard at LEVEL_2 at cutoff record_cutoff[type] are
  /// appended to it as they are counted.
  void record(std::vector<RecordedError>* out, const std::array<int, kTypes>& cutoff) {
    recorded_ = out;
    record_cutoff_ = cutoff;
  }

  ContextCounts evaluate(const WaymoContext& c) {
    ContextCounts counts(static_cast<std::size_t>(kTypes) * kShardsPerType * kWaymoScoreCutoffs);
    const std::size_t n_gt = c.ground_truth_ids.size(), n_pd = c.prediction_ids.size();
    gt_local_.assign(n_gt, -1);
    seen_.assign(n_pd, 0);
    keeper_.assign(n_pd, -1);
    for (int k = 0; k < kWaymoScoreCutoffs; ++k) cutoffs_[static_cast<std::size_t>(k)] = waymo_score_cutoff(k);
    token_ = 0;
    std::vector<std::vector<ShardFrame>> frames(kShardsPerType, std::vector<ShardFrame>(c.frames.size()));
    for (int t = 0; t < kTypes; ++t) {
      const auto type = static_cast<io::WaymoType>(t + 1);
      for (std::size_t f = 0; f < c.frames.size(); ++f) build_frames(c, c.frames[f], type, frames, f);
      for (int s = 0; s < kShardsPerType; ++s) {
        gt_to_pd_.assign(n_gt * kWaymoScoreCutoffs, -1);
        pd_to_gt_.assign(n_pd * kWaymoScoreCutoffs, -1);
        for (std::size_t f = 0; f < c.frames.size(); ++f) {
          const ShardFrame& sf = frames[static_cast<std::size_t>(s)][f];
          if (s == 0) check_unique_gt(c, c.frames[f], sf, type);
          for (std::size_t g = 0; g < sf.gt_id.size(); ++g)
            gt_local_[static_cast<std::size_t>(sf.gt_id[g])] = static_cast<int>(g);
          pmatch_.resize(std::max(pmatch_.size(), sf.pred_id.size()));
          active_.resize(std::max(active_.size(), sf.pred_id.size()));
          gmatch_.resize(std::max(gmatch_.size(), sf.gt_id.size()));
          const int recorded_k = recorded_ != nullptr && s == 0 ? record_cutoff_[static_cast<std::size_t>(t)] : -1;
          for (int k = 0; k < kWaymoScoreCutoffs; ++k) {
            const int np = sf.active_end[static_cast<std::size_t>(k)];
            recording_ = k == recorded_k;
            record_frame_ = f;
            record_type_ = t;
            if (np == 0) {  // no prediction at this cutoff or above: nothing matches, the state stays
              for (; k < kWaymoScoreCutoffs; ++k) {
                recording_ = k == recorded_k;
                count_unmatched(sf, counts[counts_index(t, s, k)]);
              }
              break;
            }
            step(sf, k, np, counts[counts_index(t, s, k)]);
          }
          recording_ = false;
          for (const std::int32_t id : sf.gt_id) gt_local_[static_cast<std::size_t>(id)] = -1;
        }
      }
    }
    return counts;
  }

 private:
  /// The frame's boxes of `type`, its pairs that can match, and their split into the range shards.
  void build_frames(const WaymoContext&,
                    const WaymoEvalFrame& frame,
                    io::WaymoType type,
                    std::vector<std::vector<ShardFrame>>& frames,
                    std::size_t f) {
    gts_.clear();
    pds_.clear();
    for (std::size_t i = 0; i < frame.ground_truth.size(); ++i) {
      if (frame.ground_truth[i].type == type) gts_.push_back(&frame.ground_truth[i]);
    }
    for (std::size_t i = 0; i < frame.predictions.size(); ++i) {
      if (frame.predictions[i].type == type) pds_.push_back(&frame.predictions[i]);
    }
    const float threshold = kIouThreshold[static_cast<std::size_t>(type)];
    // Each box's circumscribed radius in the ground plane: pairs farther apart cannot overlap.
    radius_.resize(gts_.size());
    for (std::size_t g = 0; g < gts_.size(); ++g) radius_[g] = 0.5 * std::hypot(gts_[g]->length, gts_[g]->width);
    all_edges_.clear();
    for (std::size_t p = 0; p < pds_.size(); ++p) {
      const WaymoEvalBox& pd = *pds_[p];
      const double rp = 0.5 * std::hypot(pd.length, pd.width);
      for (std::size_t g = 0; g < gts_.size(); ++g) {
        const WaymoEvalBox& gt = *gts_[g];
        const double dx = pd.center_x - gt.center_x, dy = pd.center_y - gt.center_y;
        const double reach = rp + radius_[g];
        if (dx * dx + dy * dy > reach * reach * (1.0 + 1e-9)) continue;
        const float iou = waymo_iou(pd, gt);
        if (iou < threshold) continue;
        all_edges_.push_back(
            Edge{static_cast<int>(p), static_cast<int>(g), iou, static_cast<int>(std::round(iou * 1000000.0f))});
      }
    }
    gt_bin_.resize(gts_.size());
    pd_bin_.resize(pds_.size());
    for (std::size_t g = 0; g < gts_.size(); ++g) gt_bin_[g] = range_bin(*gts_[g]);
    for (std::size_t p = 0; p < pds_.size(); ++p) pd_bin_[p] = range_bin(*pds_[p]);
    for (int s = 0; s < kShardsPerType; ++s) {
      ShardFrame& sf = frames[static_cast<std::size_t>(s)][f];
      const int bin = s - 1;  // -1: the type's own shard, every box
      sf = ShardFrame{};
      gt_map_.assign(gts_.size(), -1);
      pd_map_.assign(pds_.size(), -1);
      for (std::size_t g = 0; g < gts_.size(); ++g) {
        if (bin >= 0 && gt_bin_[g] != bin) continue;
        gt_map_[g] = static_cast<int>(sf.gt_id.size());
        sf.gt_id.push_back(gts_[g]->id);
        const bool l2 = gts_[g]->tracking_difficulty == 2;
        sf.gt_level2.push_back(static_cast<std::int8_t>(l2));
        sf.gt_level2_count += l2 ? 1 : 0;
      }
      // The shard's predictions in file order, then ordered by score (highest first, file order on ties).
      order_.clear();
      for (std::size_t p = 0; p < pds_.size(); ++p) {
        if (bin >= 0 && pd_bin_[p] != bin) continue;
        order_.push_back(static_cast<int>(p));
      }
      std::stable_sort(order_.begin(), order_.end(), [&](int a, int b) {
        return pds_[static_cast<std::size_t>(a)]->score > pds_[static_cast<std::size_t>(b)]->score;
      });
      rank_of_.assign(pds_.size(), -1);
      {
        int rank = 0;
        for (std::size_t p = 0; p < pds_.size(); ++p) {
          if (bin < 0 || pd_bin_[p] == bin) rank_of_[p] = rank++;
        }
      }
      for (const int p : order_) {
        pd_map_[static_cast<std::size_t>(p)] = static_cast<int>(sf.pred_id.size());
        sf.pred_id.push_back(pds_[static_cast<std::size_t>(p)]->id);
        sf.pred_rank.push_back(rank_of_[static_cast<std::size_t>(p)]);
        sf.pred_nlz.push_back(static_cast<char>(pds_[static_cast<std::size_t>(p)]->overlap_with_nlz));
      }
      for (int k = 0, end = static_cast<int>(order_.size()); k < kWaymoScoreCutoffs; ++k) {
        while (end > 0 && !(pds_[static_cast<std::size_t>(order_[static_cast<std::size_t>(end) - 1])]->score >=
                            cutoffs_[static_cast<std::size_t>(k)])) {
          --end;
        }
        sf.active_end[static_cast<std::size_t>(k)] = end;
      }
      if (sf.pred_id.size() > 1) {
        ids_ = sf.pred_id;
        std::sort(ids_.begin(), ids_.end());
        sf.repeats = std::adjacent_find(ids_.begin(), ids_.end()) != ids_.end();
      }
      sf.edge_begin.assign(sf.pred_id.size() + 1, 0);
      for (const Edge& e : all_edges_) {
        const int p = pd_map_[static_cast<std::size_t>(e.p)], g = gt_map_[static_cast<std::size_t>(e.g)];
        if (p < 0 || g < 0) continue;
        ++sf.edge_begin[static_cast<std::size_t>(p) + 1];
      }
      std::partial_sum(sf.edge_begin.begin(), sf.edge_begin.end(), sf.edge_begin.begin());
      sf.edges.resize(static_cast<std::size_t>(sf.edge_begin.back()));
      fill_.assign(sf.edge_begin.begin(), sf.edge_begin.end() - 1);
      for (const Edge& e : all_edges_) {
        const int p = pd_map_[static_cast<std::size_t>(e.p)], g = gt_map_[static_cast<std::size_t>(e.g)];
        if (p < 0 || g < 0) continue;
        sf.edges[static_cast<std::size_t>(fill_[static_cast<std::size_t>(p)]++)] = Edge{p, g, e.iou, e.weight};
      }
    }
  }

  static void check_unique_gt(const WaymoContext& c,
                              const WaymoEvalFrame& frame,
                              const ShardFrame& sf,
                              io::WaymoType type) {
    if (sf.gt_id.size() < 2) return;
    std::vector<std::int32_t> ids = sf.gt_id;
    std::sort(ids.begin(), ids.end());
    const auto dup = std::adjacent_find(ids.begin(), ids.end());
    if (dup == ids.end()) return;
    throw std::invalid_argument(fmt::format(
        "context {}, frame {}: two ground-truth {} boxes with the ID \"{}\" (an object's ID must be unique in its "
        "frame; the official tool aborts here)",
        c.name, frame.timestamp_micros, io::waymo_type_name(type), c.ground_truth_ids[static_cast<std::size_t>(*dup)]));
  }

  void note(WaymoErrorKind kind, int index) {
    recorded_->push_back(RecordedError{record_frame_, kind, record_type_, index});
  }

  /// The counts of a frame with no prediction at the cutoff: every ground-truth box unmatched.
  void count_unmatched(const ShardFrame& sf, ShardCounts& out) {
    const auto ng = static_cast<std::int64_t>(sf.gt_id.size());
    if (recording_) {
      for (std::size_t g = 0; g < sf.gt_id.size(); ++g) note(WaymoErrorKind::kMiss, static_cast<int>(g));
    }
    out.misses[0] += ng - sf.gt_level2_count;
    out.objects_gt[0] += ng - sf.gt_level2_count;
    out.misses[1] += ng;
    out.objects_gt[1] += ng;
  }

  /// One frame of one (shard, cutoff) sequence: the predictions kept are a prefix of the frame's, np long.
  void step(const ShardFrame& sf, int k, int np, ShardCounts& out) {
    const std::size_t ng = sf.gt_id.size();
    const auto n = static_cast<std::size_t>(np);
    std::fill_n(pmatch_.begin(), n, -1);
    std::fill_n(gmatch_.begin(), ng, -1);
    if (!sf.repeats) {
      std::fill_n(active_.begin(), n, 1);
    } else {
      // Of predictions sharing a track ID, the first in file order is kept; the others are dropped, not counted.
      ++token_;
      std::fill_n(active_.begin(), n, 0);
      for (std::size_t p = 0; p < n; ++p) {
        const auto id = static_cast<std::size_t>(sf.pred_id[p]);
        if (seen_[id] != token_) {
          seen_[id] = token_;
          keeper_[id] = static_cast<int>(p);
          active_[p] = 1;
        } else if (const auto q = static_cast<std::size_t>(keeper_[id]); sf.pred_rank[p] < sf.pred_rank[q]) {
          active_[q] = 0;
          active_[p] = 1;
          keeper_[id] = static_cast<int>(p);
        }
      }
    }
    int matches = 0, level2_matched = 0;
    // Last frame's pairs that can still match.
    for (std::size_t p = 0; p < n; ++p) {
      if (active_[p] == 0) continue;
      const std::int32_t gid = pd_to_gt_[slot(sf.pred_id[p], k)];
      if (gid < 0) continue;
      const int g = gt_local_[static_cast<std::size_t>(gid)];
      if (g < 0) continue;
      for (int e = sf.edge_begin[p]; e < sf.edge_begin[p + 1]; ++e) {
        if (sf.edges[static_cast<std::size_t>(e)].g != g) continue;
        pmatch_[p] = g;
        gmatch_[static_cast<std::size_t>(g)] = static_cast<int>(p);
        out.cost += 1.0 - static_cast<double>(sf.edges[static_cast<std::size_t>(e)].iou);
        ++matches;
        level2_matched += sf.gt_level2[static_cast<std::size_t>(g)];
        break;
      }
    }
    // The rest: maximum total weight over the pairs left.
    fresh_.clear();
    assign_rest(sf, np, fresh_);
    int mismatches = 0;
    for (const Edge& e : fresh_) {
      const std::int32_t pid = sf.pred_id[static_cast<std::size_t>(e.p)], gid = sf.gt_id[static_cast<std::size_t>(e.g)];
      out.cost += 1.0 - static_cast<double>(e.iou);
      ++matches;
      level2_matched += sf.gt_level2[static_cast<std::size_t>(e.g)];
      const std::int32_t last_pd = gt_to_pd_[slot(gid, k)];
      const std::int32_t last_gt = pd_to_gt_[slot(pid, k)];
      const int switched = (last_pd >= 0 && last_pd != pid ? 1 : 0) +
                           (last_gt >= 0 && gt_local_[static_cast<std::size_t>(last_gt)] < 0 ? 1 : 0);
      mismatches += switched;
      for (int i = 0; recording_ && i < switched; ++i) {
        note(WaymoErrorKind::kMismatch, sf.pred_rank[static_cast<std::size_t>(e.p)]);
      }
    }
    // The state: a track taken from a ground-truth object that is not matched in this frame evicts it.
    evicted_.clear();
    for (const Edge& e : fresh_) {
      const std::int32_t pid = sf.pred_id[static_cast<std::size_t>(e.p)], gid = sf.gt_id[static_cast<std::size_t>(e.g)];
      const std::int32_t last_gt = pd_to_gt_[slot(pid, k)];
      if (last_gt < 0 || last_gt == gid) continue;
      const int local = gt_local_[static_cast<std::size_t>(last_gt)];
      if (local < 0 || gmatch_[static_cast<std::size_t>(local)] < 0) evicted_.push_back(last_gt);
    }
    for (const Edge& e : fresh_) {
      const std::int32_t pid = sf.pred_id[static_cast<std::size_t>(e.p)], gid = sf.gt_id[static_cast<std::size_t>(e.g)];
      const std::int32_t last_pd = gt_to_pd_[slot(gid, k)];
      if (last_pd >= 0 && last_pd != pid) pd_to_gt_[slot(last_pd, k)] = -1;
    }
    for (const std::int32_t gid : evicted_) gt_to_pd_[slot(gid, k)] = -1;
    for (const Edge& e : fresh_) {
      const std::int32_t pid = sf.pred_id[static_cast<std::size_t>(e.p)], gid = sf.gt_id[static_cast<std::size_t>(e.g)];
      gt_to_pd_[slot(gid, k)] = pid;
      pd_to_gt_[slot(pid, k)] = gid;
    }
    int fps = 0;
    for (std::size_t p = 0; p < n; ++p) {
      if (active_[p] != 0 && pmatch_[p] < 0 && sf.pred_nlz[p] == 0) {
        ++fps;
        if (recording_) note(WaymoErrorKind::kFalsePositive, sf.pred_rank[p]);
      }
    }
    if (recording_) {
      for (std::size_t g = 0; g < ng; ++g) {
        if (gmatch_[g] < 0) note(WaymoErrorKind::kMiss, static_cast<int>(g));
      }
    }
    const int unmatched = static_cast<int>(ng) - matches;
    const int unmatched_level2 = sf.gt_level2_count - level2_matched;
    out.matches += matches;
    out.fps += fps;
    out.mismatches += mismatches;
    out.misses[0] += unmatched - unmatched_level2;  // LEVEL_1: LEVEL_2 misses not counted
    out.objects_gt[0] += static_cast<std::int64_t>(ng) - unmatched_level2;
    out.misses[1] += unmatched;
    out.objects_gt[1] += static_cast<std::int64_t>(ng);
  }

  /// Matches the active, unmatched predictions to the unmatched ground truth by maximum total weight;
  /// appends the pairs taken to `taken` and marks them in pmatch_ / gmatch_.
  void assign_rest(const ShardFrame& sf, int np, std::vector<Edge>& taken) {
    left_.clear();
    for (int i = 0, end = sf.edge_begin[static_cast<std::size_t>(np)]; i < end; ++i) {
      const Edge& e = sf.edges[static_cast<std::size_t>(i)];
      if (active_[static_cast<std::size_t>(e.p)] != 0 && pmatch_[static_cast<std::size_t>(e.p)] < 0 &&
          gmatch_[static_cast<std::size_t>(e.g)] < 0) {
        left_.push_back(e);
      }
    }
    if (left_.empty()) return;
    // When no box is in two pairs, every pair is taken (the only maximum).
    pdeg_.assign(static_cast<std::size_t>(np), 0);
    gdeg_.assign(sf.gt_id.size(), 0);
    bool simple = true;
    for (const Edge& e : left_) {
      if (++pdeg_[static_cast<std::size_t>(e.p)] > 1 || ++gdeg_[static_cast<std::size_t>(e.g)] > 1) simple = false;
    }
    if (!simple) {
      solve_dense(sf, np);
    } else {
      for (const Edge& e : left_) take(e, taken);
      return;
    }
    for (const Edge& e : left_) {
      if (chosen_[static_cast<std::size_t>(&e - left_.data())] != 0) take(e, taken);
    }
  }

  void take(const Edge& e, std::vector<Edge>& taken) {
    pmatch_[static_cast<std::size_t>(e.p)] = e.g;
    gmatch_[static_cast<std::size_t>(e.g)] = e.p;
    taken.push_back(e);
  }

  /// Maximum-weight assignment over left_'s boxes (a pair not in left_ weighs 0); chosen_[i] for left_[i].
  void solve_dense(const ShardFrame& sf, int np) {
    rows_.assign(static_cast<std::size_t>(np), -1);
    cols_.assign(sf.gt_id.size(), -1);
    int nr = 0, nc = 0;
    for (const Edge& e : left_) {
      if (rows_[static_cast<std::size_t>(e.p)] < 0) rows_[static_cast<std::size_t>(e.p)] = nr++;
      if (cols_[static_cast<std::size_t>(e.g)] < 0) cols_[static_cast<std::size_t>(e.g)] = nc++;
    }
    weights_.assign(static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc), 0.0);
    for (const Edge& e : left_) {
      weights_[static_cast<std::size_t>(rows_[static_cast<std::size_t>(e.p)]) * static_cast<std::size_t>(nc) +
               static_cast<std::size_t>(cols_[static_cast<std::size_t>(e.g)])] = e.weight;
    }
    row_to_col_.assign(static_cast<std::size_t>(nr), -1);
    solver_.solve(MatrixView{weights_.data(), nr, nc}, true, row_to_col_);
    chosen_.assign(left_.size(), 0);
    for (std::size_t i = 0; i < left_.size(); ++i) {
      const Edge& e = left_[i];
      chosen_[i] = row_to_col_[static_cast<std::size_t>(rows_[static_cast<std::size_t>(e.p)])] ==
                           cols_[static_cast<std::size_t>(e.g)]
                       ? 1
                       : 0;
    }
  }

  std::vector<RecordedError>* recorded_ = nullptr;
  std::array<int, kTypes> record_cutoff_{};
  bool recording_ = false;  // the current (type, shard, cutoff) is recorded
  std::size_t record_frame_ = 0;
  int record_type_ = 0;
  std::vector<int> gt_local_;  // by ground-truth ID: its index in the current shard frame, or -1
  std::vector<int> seen_;      // by prediction ID: the token of the last step that saw it
  std::vector<int> keeper_;    // by prediction ID: the box kept for it in that step
  std::array<float, kWaymoScoreCutoffs> cutoffs_{};
  std::vector<int> order_, rank_of_, fill_;
  std::vector<std::int32_t> ids_;
  int token_ = 0;
  // The matching state of each cutoff's sequence in the shard: the last match of each ID (-1 for none), the
  // cutoffs of one ID side by side (a frame visits the same IDs at every cutoff).
  std::vector<std::int32_t> gt_to_pd_, pd_to_gt_;
  static std::size_t slot(std::int32_t id, int k) noexcept {
    return static_cast<std::size_t>(id) * kWaymoScoreCutoffs + static_cast<std::size_t>(k);
  }
  std::vector<const WaymoEvalBox*> gts_, pds_;
  std::vector<double> radius_;
  std::vector<int> gt_bin_, pd_bin_, gt_map_, pd_map_;
  std::vector<Edge> all_edges_, left_, fresh_;
  std::vector<char> active_, chosen_;
  std::vector<int> pmatch_, gmatch_, pdeg_, gdeg_, rows_, cols_, row_to_col_;
  std::vector<std::int32_t> evicted_;
  std::vector<double> weights_;
  LinearAssignmentSolver solver_;
};

std::string range_name(int bin) {
  constexpr std::array<std::string_view, 3> kNames{"[0, 30)", "[30, 50)", "[50, +inf)"};
  return std::string(kNames[static_cast<std::size_t>(bin)]);
}

/// ToTrackingMetrics: the figures at the cutoff of highest MOTA, computed in float as the official tool does.
void choose_cutoff(WaymoBreakdown& b) {
  b.cutoff = -1;
  for (int k = 0; k < kWaymoScoreCutoffs; ++k) {
    const WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(k)];
    if (m.num_objects_gt == 0) continue;
    const auto gt = static_cast<float>(static_cast<std::int32_t>(m.num_objects_gt));
    const float miss = static_cast<float>(static_cast<std::int32_t>(m.num_misses)) / gt;
    const float fp = static_cast<float>(static_cast<std::int32_t>(m.num_fps)) / gt;
    const float mismatch = static_cast<float>(static_cast<std::int32_t>(m.num_mismatches)) / gt;
    const auto mota = static_cast<float>(1.0 - static_cast<double>(miss + fp + mismatch));
    if (b.mota < mota) {  // the lower cutoff on a tie
      b.mota = mota;
      b.motp = m.num_matches > 0
                   ? static_cast<float>(m.matching_cost / static_cast<double>(static_cast<std::int32_t>(m.num_matches)))
                   : 0.0f;
      b.miss = miss;
      b.mismatch = mismatch;
      b.fp = fp;
      b.score_cutoff = waymo_score_cutoff(k);
      b.cutoff = k;
    }
  }
}

}  // namespace

std::vector<WaymoBreakdown> evaluate_waymo_tracking(std::span<const WaymoContext> contexts,
                                                    const WaymoTrackingOptions& options) {
  std::vector<ContextCounts> per_context(contexts.size());
  std::vector<std::uintmax_t> weight(contexts.size());
  for (std::size_t i = 0; i < contexts.size(); ++i) {
    weight[i] = static_cast<std::uintmax_t>(contexts[i].ground_truth_boxes + contexts[i].prediction_boxes);
  }
  const std::vector<std::size_t> order = detail::largest_first(weight);
  detail::parallel_for(order, std::max(1, options.threads), [&] {
    return [&, evaluator = ContextEvaluator()](std::size_t i) mutable {
      per_context[i] = evaluator.evaluate(contexts[i]);
    };
  });

  std::vector<WaymoBreakdown> out;
  out.reserve(kWaymoBreakdowns);
  const auto add_line = [&](int type, int shard, int level) {
    WaymoBreakdown& b = out.emplace_back();
    b.type = static_cast<io::WaymoType>(type + 1);
    b.range = shard - 1;
    b.level = level;
    b.name = shard == 0 ? fmt::format("OBJECT_TYPE_{}_LEVEL_{}", io::waymo_type_name(b.type), level)
                        : fmt::format("RANGE_{}_{}_LEVEL_{}", io::waymo_type_name(b.type), range_name(b.range), level);
    // MergeTrackingMeasurement: the contexts' counts added in context order.
    for (const ContextCounts& counts : per_context) {
      for (int k = 0; k < kWaymoScoreCutoffs; ++k) {
        const ShardCounts& s = counts[counts_index(type, shard, k)];
        WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(k)];
        m.num_objects_gt += s.objects_gt[level - 1];
        m.num_matches += s.matches;
        m.num_misses += s.misses[level - 1];
        m.num_fps += s.fps;
        m.num_mismatches += s.mismatches;
        m.matching_cost += s.cost;
      }
    }
    choose_cutoff(b);
  };
  for (int t = 0; t < kTypes; ++t) {
    for (const int level : {1, 2}) add_line(t, 0, level);
  }
  for (int t = 0; t < kTypes; ++t) {
    for (int r = 0; r < 3; ++r) {
      for (const int level : {1, 2}) add_line(t, r + 1, level);
    }
  }
  return out;
}

std::vector<WaymoError> locate_waymo_errors(const WaymoContext& context, std::span<const WaymoBreakdown> breakdowns) {
  std::array<int, kTypes> cutoff{};
  for (const WaymoBreakdown& b : breakdowns) {
    if (b.range < 0 && b.level == 2 && b.type != io::WaymoType::kUnknown) {
      cutoff[static_cast<std::size_t>(b.type) - 1] = std::max(b.cutoff, 0);
    }
  }
  std::vector<RecordedError> recorded;
  ContextEvaluator evaluator;
  evaluator.record(&recorded, cutoff);
  (void)evaluator.evaluate(context);
  std::vector<WaymoError> out;
  out.reserve(recorded.size());
  std::vector<const WaymoEvalBox*> of_type;
  for (const RecordedError& r : recorded) {
    const WaymoEvalFrame& frame = context.frames[r.frame];
    const auto type = static_cast<io::WaymoType>(r.type + 1);
    const std::vector<WaymoEvalBox>& boxes = r.kind == WaymoErrorKind::kMiss ? frame.ground_truth : frame.predictions;
    int seen = 0;
    for (const WaymoEvalBox& b : boxes) {
      if (b.type != type) continue;
      if (seen++ == r.index) {
        out.push_back(WaymoError{r.frame, r.kind, &b});
        break;
      }
    }
  }
  return out;
}

namespace {

/// One context's boxes of `type` as HOTA's and IDF1's input (see WaymoIdentityFigures).
MatchedSequence identity_sequence(const WaymoContext& c, io::WaymoType type, float cutoff) {
  MatchedSequence m;
  m.name = c.name;
  m.num_timesteps = static_cast<int>(c.frames.size());
  std::unordered_map<std::int32_t, int> gt_index, pd_index;
  const float threshold = kIouThreshold[static_cast<std::size_t>(type)];
  std::vector<const WaymoEvalBox*> gts, pds;
  std::vector<std::int32_t> seen;
  for (const WaymoEvalFrame& f : c.frames) {
    gts.clear();
    pds.clear();
    seen.clear();
    for (const WaymoEvalBox& g : f.ground_truth) {
      if (g.type == type) gts.push_back(&g);
    }
    for (const WaymoEvalBox& p : f.predictions) {
      if (p.type != type || !(p.score >= cutoff)) continue;
      if (std::find(seen.begin(), seen.end(), p.id) != seen.end()) continue;  // a repeated track ID
      seen.push_back(p.id);
      if (p.overlap_with_nlz &&
          std::none_of(gts.begin(), gts.end(), [&](const WaymoEvalBox* g) { return waymo_iou(p, *g) >= threshold; })) {
        continue;
      }
      pds.push_back(&p);
    }
    std::vector<int>& gi = m.gt_ids.emplace_back();
    std::vector<int>& pi = m.tracker_ids.emplace_back();
    for (const WaymoEvalBox* g : gts)
      gi.push_back(gt_index.try_emplace(g->id, static_cast<int>(gt_index.size())).first->second);
    for (const WaymoEvalBox* p : pds)
      pi.push_back(pd_index.try_emplace(p->id, static_cast<int>(pd_index.size())).first->second);
    SparseSimilarity& sim = m.similarity.emplace_back();
    sim.rows = static_cast<int>(gts.size());
    sim.cols = static_cast<int>(pds.size());
    for (const WaymoEvalBox* g : gts) {
      for (std::size_t j = 0; j < pds.size(); ++j) {
        const float iou = waymo_iou(*pds[j], *g);
        if (iou > 0.0f) {
          sim.col.push_back(static_cast<int>(j));
          sim.value.push_back(static_cast<double>(iou));
        }
      }
      sim.row_begin.push_back(static_cast<int>(sim.col.size()));
    }
    m.num_gt_dets += static_cast<std::int64_t>(gts.size());
    m.num_tracker_dets += static_cast<std::int64_t>(pds.size());
  }
  m.num_gt_ids = static_cast<int>(gt_index.size());
  m.num_tracker_ids = static_cast<int>(pd_index.size());
  return m;
}

}  // namespace

std::vector<WaymoIdentityFigures> waymo_hota_idf1(std::span<const WaymoContext> contexts,
                                                  std::span<const WaymoBreakdown> breakdowns,
                                                  const WaymoTrackingOptions& options) {
  std::vector<WaymoIdentityFigures> out(kTypes);
  for (int t = 0; t < kTypes; ++t) {
    WaymoIdentityFigures& f = out[static_cast<std::size_t>(t)];
    f.type = static_cast<io::WaymoType>(t + 1);
    for (const WaymoBreakdown& b : breakdowns) {
      if (b.type == f.type && b.range < 0 && b.level == 2 && b.cutoff >= 0) f.score_cutoff = b.score_cutoff;
    }
  }
  // [context][type]
  std::vector<std::array<HotaResult, kTypes>> hotas(contexts.size());
  std::vector<std::array<IdentityResult, kTypes>> ids(contexts.size());
  std::vector<std::array<std::int64_t, 2 * kTypes>> counts(contexts.size());
  std::vector<std::uintmax_t> weight(contexts.size());
  for (std::size_t i = 0; i < contexts.size(); ++i) {
    weight[i] = static_cast<std::uintmax_t>(contexts[i].ground_truth_boxes + contexts[i].prediction_boxes);
  }
  const std::vector<std::size_t> order = detail::largest_first(weight);
  detail::parallel_for(order, std::max(1, options.threads), [&] {
    return [&](std::size_t i) {
      for (int t = 0; t < kTypes; ++t) {
        const WaymoIdentityFigures& f = out[static_cast<std::size_t>(t)];
        const MatchedSequence m = identity_sequence(contexts[i], f.type, f.score_cutoff);
        hotas[i][static_cast<std::size_t>(t)] = hota(m);
        ids[i][static_cast<std::size_t>(t)] = identity(m, kIouThreshold[static_cast<std::size_t>(f.type)]);
        counts[i][static_cast<std::size_t>(2 * t)] = m.num_gt_dets;
        counts[i][static_cast<std::size_t>(2 * t + 1)] = m.num_tracker_dets;
      }
    };
  });
  for (int t = 0; t < kTypes; ++t) {
    std::vector<HotaResult> h;
    std::vector<IdentityResult> d;
    WaymoIdentityFigures& f = out[static_cast<std::size_t>(t)];
    for (std::size_t i = 0; i < contexts.size(); ++i) {
      h.push_back(hotas[i][static_cast<std::size_t>(t)]);
      d.push_back(ids[i][static_cast<std::size_t>(t)]);
      f.ground_truth_boxes += counts[i][static_cast<std::size_t>(2 * t)];
      f.prediction_boxes += counts[i][static_cast<std::size_t>(2 * t + 1)];
    }
    f.hota = combine_hota(h);
    f.identity = combine_identity(d);
  }
  return out;
}

std::string waymo_official_printout(std::span<const WaymoBreakdown> breakdowns) {
  std::string out = "\n";
  for (const WaymoBreakdown& b : breakdowns) {
    out += fmt::format("{}: [MOTA {}] [MOTP {}] [Miss {}] [Mismatch {}] [FP {}]\n", b.name, ostream_float(b.mota),
                       ostream_float(b.motp), ostream_float(b.miss), ostream_float(b.mismatch), ostream_float(b.fp));
  }
  return out;
}

}  // namespace mot3d::eval
