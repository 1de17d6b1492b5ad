#include "mot3d/eval/kitti_eval.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "candidate_pairs.hpp"
#include "lower.hpp"
#include "mot3d/assign/linear_assignment.hpp"
#include "mot3d/geometry/overlap.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::eval {
namespace {

constexpr double kMaxCost = 1e9;  // the devkit's cost of a pair that cannot match

using detail::lower;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The first pass's threshold: every trajectory. The reference uses -10000, so a trajectory whose mean
/// score is lower is never evaluated there; the default mode takes any finite score.
double first_pass_threshold(const EvalOptions& o) {
  return o.compat == Compat::kAb3dmot2020 ? -10000.0 : -std::numeric_limits<double>::infinity();
}

/// 2D box overlap: IoU, or (a_only) the fraction of a's area inside b, as the devkit's boxoverlap.
double overlap_2d(const std::array<double, 4>& a, const std::array<double, 4>& b, bool a_only) {
  const double w = std::min(a[2], b[2]) - std::max(a[0], b[0]);
  const double h = std::min(a[3], b[3]) - std::max(a[1], b[1]);
  if (w <= 0.0 || h <= 0.0) return 0.0;
  const double inter = w * h;
  const double area_a = (a[2] - a[0]) * (a[3] - a[1]);
  const double area_b = (b[2] - b[0]) * (b[3] - b[1]);
  if (a_only) return area_a != 0.0 ? inter / area_a : 0.0;
  const double uni = area_a + area_b - inter;
  return uni != 0.0 ? inter / uni : 0.0;
}

struct GtBox {
  int traj = 0;
  bool ignorable = false;
  const io::KittiObject* row = nullptr;  // for locate_errors
};
struct TrkBox {
  int track = 0;
  bool ignorable = false;  // ignored when unmatched
  const io::KittiObject* row = nullptr;
};
struct Candidate {
  int gt = 0;   // index into gt_
  int trk = 0;  // index into trk_
  double cost = 0.0;
};
struct Frame {
  int sequence = 0;  // index into the sequences evaluated
  int gt_begin = 0, gt_end = 0;
  int trk_begin = 0, trk_end = 0;
  int cand_begin = 0, cand_end = 0;
};
struct Sequence {
  int frame_begin = 0, frame_end = 0;
  int traj_begin = 0, traj_end = 0;
};

/// The class's data laid out flat for repeated passes.
class Evaluator {
 public:
  Evaluator(const std::vector<EvalSequence>& seqs, const EvalClass& cls, const EvalOptions& o) : o_(o) {
    for (const EvalSequence& s : seqs) add_sequence(s, cls);
    gt_sequence_.resize(gt_.size());
    for (const Frame& f : frames_)
      std::fill(gt_sequence_.begin() + f.gt_begin, gt_sequence_.begin() + f.gt_end, f.sequence);
    traj_boxes_.resize(gt_.size());
    traj_offsets_.assign(n_traj_ + 1, 0);
    for (const GtBox& g : gt_) ++traj_offsets_[g.traj + 1];
    for (int t = 0; t < n_traj_; ++t) traj_offsets_[t + 1] += traj_offsets_[t];
    std::vector<int> fill(traj_offsets_.begin(), traj_offsets_.end() - 1);
    for (int i = 0; i < static_cast<int>(gt_.size()); ++i) traj_boxes_[fill[gt_[i].traj]++] = i;  // frame order
    // Confidence: the mean of the raw scores, summed left to right as the reference does.
    confidence_.resize(track_scores_.size());
    for (std::size_t t = 0; t < track_scores_.size(); ++t) confidence_[t] = naive_mean(track_scores_[t]);
    valid_.assign(trk_.size(), 0);
  }

  bool has_tracks() const { return tracker_trajectories_ > 0; }

  /// Where the next passes record each error they count (nullptr: nowhere).
  void record_errors(std::vector<ErrorEvent>* events) { events_ = events; }

  /// One pass at `threshold`; appends the TPs' confidences to `scores` when given.
  ClearMetrics run(double threshold, double recall_point, std::vector<double>* scores) {
    if (o_.compat == Compat::kAb3dmot2020 && passes_ > 0) {
      // The reference replaced every box's score by its track's mean; each pass averages those copies again.
      for (std::size_t t = 0; t < confidence_.size(); ++t) {
        double sum = 0.0;
        for (std::size_t k = 0; k < track_scores_[t].size(); ++k) sum += confidence_[t];
        confidence_[t] = sum / static_cast<double>(track_scores_[t].size());
      }
    }
    ++passes_;
    if (o_.compat != Compat::kAb3dmot2020) std::fill(valid_.begin(), valid_.end(), 0);

    ClearMetrics m;
    m.threshold = threshold;
    m.recall_point = recall_point;
    double total_overlap = 0.0;
    double modp_sum = 0.0;
    gt_match_.assign(gt_.size(), -1);
    for (const Frame& f : frames_) {
      const int n_gt = f.gt_end - f.gt_begin;
      int n_trk = 0;
      for (int j = f.trk_begin; j < f.trk_end; ++j) n_trk += active(j, threshold);
      m.gt_objects += n_gt;
      m.tracker_objects += n_trk;
      const int matched = associate(f, threshold);
      // Per-frame counts (the devkit's tmptp / tmpfp / tmpfn and their ignored parts).
      int ignored_trk = 0;
      for (int j = f.trk_begin; j < f.trk_end; ++j) {
        if (active(j, threshold) && trk_[j].ignorable && !valid_[j]) ++ignored_trk;
      }
      int ignored_fn = 0, ignored_tp = 0;
      double frame_overlap = 0.0;
      for (int i = f.gt_begin; i < f.gt_end; ++i) {
        if (gt_match_[i] >= 0) {
          const double sim = 1.0 - match_cost_[i];
          total_overlap += sim;
          if (scores != nullptr) scores->push_back(confidence_[trk_[match_box_[i]].track]);
          if (gt_[i].ignorable) {
            ++ignored_tp;
          } else {
            frame_overlap += sim;
          }
        } else if (gt_[i].ignorable) {
          ++ignored_fn;
        }
      }
      if (events_ != nullptr) record_frame_errors(f, threshold);
      m.TP += matched;
      m.ITP += ignored_tp;
      m.FN += n_gt - matched - ignored_fn;
      m.IFN += ignored_fn;
      m.FP += n_trk - matched - ignored_trk;
      m.ignored_gt += ignored_fn + ignored_tp;
      m.ignored_tracker += ignored_trk;
      const int tp_counted = matched - ignored_tp;
      modp_sum += tp_counted != 0 ? frame_overlap / tp_counted : 1.0;
    }
    m.frames = total_frames_;
    trajectory_metrics(m);
    const double n_gt = static_cast<double>(m.gt_objects - m.ignored_gt);
    m.tracker_trajectories = tracker_trajectories_;
    m.gt_trajectories = n_traj_;
    // Undefined figures (a zero denominator) are NaN; see ClearMetrics.
    m.recall = m.TP + m.FN == 0 ? kNaN : static_cast<double>(m.TP) / static_cast<double>(m.TP + m.FN);
    m.precision = m.TP + m.FP == 0 ? kNaN : static_cast<double>(m.TP) / static_cast<double>(m.FP + m.TP);
    if (std::isnan(m.recall) || std::isnan(m.precision)) {
      m.F1 = kNaN;
    } else {
      m.F1 = m.recall + m.precision == 0.0 ? 0.0 : 2.0 * (m.precision * m.recall) / (m.precision + m.recall);
    }
    m.FAR = total_frames_ == 0 ? kNaN : static_cast<double>(m.FP) / static_cast<double>(total_frames_);
    const double errors = static_cast<double>(m.FN + m.FP + m.IDS);
    if (n_gt == 0.0) {
      m.MOTA = m.MODA = m.sMOTA = m.MOTAL = m.recall = kNaN;
    } else {
      m.MOTA = 1.0 - errors / n_gt;
      m.MODA = 1.0 - static_cast<double>(m.FN + m.FP) / n_gt;
      m.sMOTA = std::min(1.0, std::max(0.0, 1.0 - (errors - (1.0 - recall_point) * n_gt) / (recall_point * n_gt)));
      m.MOTAL = m.IDS == 0 ? m.MOTA
                           : 1.0 - (static_cast<double>(m.FN + m.FP) + std::log10(static_cast<double>(m.IDS))) / n_gt;
    }
    m.MOTP = m.TP == 0 ? kNaN : total_overlap / static_cast<double>(m.TP);
    m.MODP = m.TP == 0 || total_frames_ == 0 ? kNaN : modp_sum / static_cast<double>(total_frames_);
    m.num_gt = m.TP + m.FN;
    return m;
  }

 private:
  static double naive_mean(const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  }

  bool active(int trk_box, double threshold) const { return !(confidence_[trk_[trk_box].track] < threshold); }

  void record(ErrorKind kind, const Frame& f, const io::KittiObject& row) const {
    events_->push_back({kind, static_cast<std::size_t>(f.sequence), row.frame, row.track_id, row.box, &row});
  }
  void record(ErrorKind kind, int gt_box) const {
    const io::KittiObject& row = *gt_[gt_box].row;
    events_->push_back({kind, static_cast<std::size_t>(gt_sequence_[gt_box]), row.frame, row.track_id, row.box, &row});
  }

  /// The frame's false positives and misses, as run() counts them: an active tracker box is a false positive
  /// unless matched in this pass or ignored (ignorable and never valid); a GT box is a miss unless matched
  /// or ignorable.
  void record_frame_errors(const Frame& f, double threshold) {
    hit_.assign(static_cast<std::size_t>(f.trk_end - f.trk_begin), 0);
    for (int i = f.gt_begin; i < f.gt_end; ++i) {
      if (gt_match_[i] >= 0) hit_[static_cast<std::size_t>(match_box_[i] - f.trk_begin)] = 1;
    }
    for (int j = f.trk_begin; j < f.trk_end; ++j) {
      if (!active(j, threshold) || hit_[static_cast<std::size_t>(j - f.trk_begin)]) continue;
      if (trk_[j].ignorable && !valid_[j]) continue;
      record(ErrorKind::kFalsePositive, f, *trk_[j].row);
    }
    for (int i = f.gt_begin; i < f.gt_end; ++i) {
      if (gt_match_[i] < 0 && !gt_[i].ignorable) record(ErrorKind::kMiss, f, *gt_[i].row);
    }
  }

  void add_sequence(const EvalSequence& s, const EvalClass& cls) {
    Sequence seq;
    seq.frame_begin = static_cast<int>(frames_.size());
    seq.traj_begin = n_traj_;
    total_frames_ += s.n_frames;
    const int last_plus_one = s.first_frame + s.n_frames - 1;
    const auto frame_index = [&](const io::KittiObject& o, const std::string& file) {
      if (o.frame < s.first_frame || o.frame >= last_plus_one) {
        throw io::ParseError(file, o.line, 1,
                             fmt::format("frame {} is outside sequence {}'s range {}..{} in the seqmap", o.frame,
                                         s.name, s.first_frame, last_plus_one - 1));
      }
      return o.frame - s.first_frame;
    };
    std::vector<std::vector<const io::KittiObject*>> gt(s.n_frames), dc(s.n_frames), trk(s.n_frames);
    std::map<std::int64_t, int> gt_traj;
    for (const io::KittiObject& o : s.ground_truth) {
      const std::string type = lower(o.type);
      const bool of_class = type == cls.type || (!cls.neighbour.empty() && type == cls.neighbour);
      if (type == "dontcare") {
        dc[frame_index(o, s.gt_file)].push_back(&o);
      } else if (of_class && is_gt_object_id(o.track_id)) {
        gt[frame_index(o, s.gt_file)].push_back(&o);
        if (!gt_traj.contains(o.track_id)) gt_traj.emplace(o.track_id, n_traj_++);
      }
    }
    std::map<std::int64_t, int> track_index;
    std::set<std::pair<int, std::int64_t>> seen;
    for (const io::KittiObject& o : s.tracks) {
      const std::string type = lower(o.type);
      if (type != cls.type && (cls.neighbour.empty() || type != cls.neighbour)) continue;
      const int k = frame_index(o, s.results_file);
      if (!seen.emplace(o.frame, o.track_id).second) {
        throw io::ParseError(s.results_file, o.line, 0,
                             fmt::format("track id {} appears twice in frame {}", o.track_id, o.frame));
      }
      trk[k].push_back(&o);
      auto [it, inserted] = track_index.emplace(o.track_id, static_cast<int>(track_scores_.size()));
      if (inserted) track_scores_.emplace_back();
      track_scores_[it->second].push_back(o.score.value_or(-1.0));
    }
    tracker_trajectories_ += static_cast<std::int64_t>(track_index.size());

    for (int k = 0; k < s.n_frames; ++k) {
      Frame f;
      f.sequence = static_cast<int>(sequences_.size());
      f.gt_begin = static_cast<int>(gt_.size());
      for (const io::KittiObject* g : gt[k]) {
        const bool ignorable = g->occluded > o_.max_occlusion || static_cast<int>(g->truncated) > o_.max_truncation ||
                               (!cls.neighbour.empty() && lower(g->type) == cls.neighbour);
        gt_.push_back({gt_traj.at(g->track_id), ignorable, g});
      }
      f.gt_end = static_cast<int>(gt_.size());
      f.trk_begin = static_cast<int>(trk_.size());
      for (const io::KittiObject* t : trk[k]) {
        bool ignorable = (!cls.neighbour.empty() && lower(t->type) == cls.neighbour) ||
                         std::abs(t->bbox_2d[1] - t->bbox_2d[3]) <= o_.min_height;
        for (std::size_t d = 0; !ignorable && d < dc[k].size(); ++d) {
          ignorable = overlap_2d(t->bbox_2d, dc[k][d]->bbox_2d, true) > 0.5;
        }
        trk_.push_back({track_index.at(t->track_id), ignorable, t});
      }
      f.trk_end = static_cast<int>(trk_.size());
      f.cand_begin = static_cast<int>(cand_.size());
      add_candidates(gt[k], trk[k], f.gt_begin, f.trk_begin);
      f.cand_end = static_cast<int>(cand_.size());
      frames_.push_back(f);
    }
    seq.frame_end = static_cast<int>(frames_.size());
    seq.traj_end = n_traj_;
    sequences_.push_back(seq);
  }

  /// The pairs of a frame that can match, GT by GT, each GT's tracker boxes in order. In the 3D modes a
  /// BEV grid over the tracker boxes offers each GT only the boxes within reach (footprints that may touch,
  /// or the distance threshold), so a frame costs its candidate pairs, not GT x tracker boxes.
  void add_candidates(const std::vector<const io::KittiObject*>& gts,
                      const std::vector<const io::KittiObject*>& trks,
                      int gt_begin,
                      int trk_begin) {
    const auto push = [&](std::size_t i, std::size_t j) {
      const double c = cost(*gts[i], *trks[j]);
      if (c < kMaxCost) cand_.push_back({gt_begin + static_cast<int>(i), trk_begin + static_cast<int>(j), c});
    };
    candidates_.visit(gts, trks, o_, push, [](std::size_t) {});
  }

  /// 1 - overlap (IoU modes) or distance / threshold, or kMaxCost when the pair cannot match.
  double cost(const io::KittiObject& g, const io::KittiObject& t) const {
    switch (o_.mode) {
      case MatchMode::kIou3d: {
        if (!may_overlap_bev(g.box, t.box)) return kMaxCost;
        const double c = 1.0 - iou_3d(g.box, t.box);
        return c <= 1.0 - o_.threshold ? c : kMaxCost;
      }
      case MatchMode::kIou2d: {
        const double c = 1.0 - overlap_2d(g.bbox_2d, t.bbox_2d, false);
        return c <= 1.0 - o_.threshold ? c : kMaxCost;
      }
      case MatchMode::kDistance: {
        const double c = centre_distance_bev(g.box, t.box) / o_.threshold;
        return c < 1.0 ? c : kMaxCost;
      }
    }
    return kMaxCost;
  }

  /// Optimal GT-to-tracker assignment of one frame over the active boxes (the devkit's Munkres on 1 - overlap
  /// with 1e9 for impossible pairs: most matches first, then least cost). Pairs that can match form
  /// connected components that no optimal assignment links, so each is solved on its own: a lone pair
  /// directly, a larger one as a dense problem over its own rows and columns. Fills gt_match_, match_cost_,
  /// match_box_ and valid_; returns the number of matches.
  int associate(const Frame& f, double threshold) {
    const int ng = f.gt_end - f.gt_begin;
    const int nt = f.trk_end - f.trk_begin;
    parent_.resize(static_cast<std::size_t>(ng + nt));
    std::iota(parent_.begin(), parent_.end(), 0);
    edges_.clear();
    for (int c = f.cand_begin; c < f.cand_end; ++c) {
      if (!active(cand_[c].trk, threshold)) continue;
      edges_.push_back(c);
      const int a = root(cand_[c].gt - f.gt_begin), b = root(ng + cand_[c].trk - f.trk_begin);
      if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
    if (edges_.empty()) return 0;
    if (match_cost_.size() < gt_.size()) {
      match_cost_.resize(gt_.size());
      match_box_.resize(gt_.size());
    }
    // Edges grouped by component (stable: each group keeps the frame's candidate order).
    edge_root_.resize(edges_.size());
    for (std::size_t e = 0; e < edges_.size(); ++e) edge_root_[e] = root(cand_[edges_[e]].gt - f.gt_begin);
    group_.resize(edges_.size());
    std::iota(group_.begin(), group_.end(), 0);
    std::stable_sort(group_.begin(), group_.end(), [&](int a, int b) { return edge_root_[a] < edge_root_[b]; });
    int matched = 0;
    for (std::size_t begin = 0; begin < group_.size();) {
      std::size_t end = begin + 1;
      while (end < group_.size() && edge_root_[group_[end]] == edge_root_[group_[begin]]) ++end;
      matched += end - begin == 1 ? take(cand_[edges_[group_[begin]]]) : solve_component(begin, end);
      begin = end;
    }
    return matched;
  }

  int root(int i) {
    while (parent_[static_cast<std::size_t>(i)] != i) {
      parent_[static_cast<std::size_t>(i)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(i)])];
      i = parent_[static_cast<std::size_t>(i)];
    }
    return i;
  }

  int take(const Candidate& c) {
    gt_match_[c.gt] = trk_[c.trk].track;
    match_cost_[c.gt] = c.cost;
    match_box_[c.gt] = c.trk;
    valid_[c.trk] = 1;
    return 1;
  }

  /// The component of edges group_[begin, end) as a dense problem over its rows and columns, ascending.
  int solve_component(std::size_t begin, std::size_t end) {
    rows_.clear();
    cols_.clear();
    for (std::size_t e = begin; e < end; ++e) {
      rows_.push_back(cand_[edges_[group_[e]]].gt);
      cols_.push_back(cand_[edges_[group_[e]]].trk);
    }
    std::sort(rows_.begin(), rows_.end());
    rows_.erase(std::unique(rows_.begin(), rows_.end()), rows_.end());
    std::sort(cols_.begin(), cols_.end());
    cols_.erase(std::unique(cols_.begin(), cols_.end()), cols_.end());
    const int nr = static_cast<int>(rows_.size());
    const int nc = static_cast<int>(cols_.size());
    dense_.assign(static_cast<std::size_t>(nr) * nc, kMaxCost);
    for (std::size_t e = begin; e < end; ++e) {
      const Candidate& c = cand_[edges_[group_[e]]];
      const int r = static_cast<int>(std::lower_bound(rows_.begin(), rows_.end(), c.gt) - rows_.begin());
      const int k = static_cast<int>(std::lower_bound(cols_.begin(), cols_.end(), c.trk) - cols_.begin());
      dense_[static_cast<std::size_t>(r) * nc + k] = c.cost;
    }
    row_to_col_.resize(nr);
    solver_.solve({dense_.data(), nr, nc}, /*maximize=*/false, row_to_col_);
    int matched = 0;
    for (int r = 0; r < nr; ++r) {
      const int k = row_to_col_[r];
      if (k < 0) continue;
      const double c = dense_[static_cast<std::size_t>(r) * nc + k];
      if (!(c < kMaxCost)) continue;
      matched += take({rows_[r], cols_[k], c});
    }
    return matched;
  }

  /// MT / PT / ML, ID switches and fragmentations over every GT trajectory (the devkit's rules).
  void trajectory_metrics(ClearMetrics& m) const {
    std::int64_t mt = 0, pt = 0, ml = 0, ignored_traj = 0;
    for (int t = 0; t < n_traj_; ++t) {
      const int begin = traj_offsets_[t];
      const int n = traj_offsets_[t + 1] - begin;
      const auto id = [&](int k) { return gt_match_[traj_boxes_[begin + k]]; };
      const auto ign = [&](int k) { return gt_[traj_boxes_[begin + k]].ignorable; };
      int n_ign = 0;
      bool any_match = false;
      for (int k = 0; k < n; ++k) {
        n_ign += ign(k);
        any_match |= id(k) != -1;
      }
      if (n_ign == n) {
        ++ignored_traj;
        continue;
      }
      if (!any_match) {
        ++ml;
        continue;
      }
      int last_id = id(0);
      int tracked = id(0) >= 0 ? 1 : 0;
      int f = 0;
      for (f = 1; f < n; ++f) {
        if (ign(f)) {
          last_id = -1;
          continue;
        }
        if (last_id != id(f) && last_id != -1 && id(f) != -1 && id(f - 1) != -1) {
          ++m.IDS;
          if (events_ != nullptr) record(ErrorKind::kIdSwitch, traj_boxes_[begin + f]);
        }
        if (f < n - 1 && id(f - 1) != id(f) && last_id != -1 && id(f) != -1 && id(f + 1) != -1) {
          ++m.FRAG;
          if (events_ != nullptr) record(ErrorKind::kFragmentation, traj_boxes_[begin + f]);
        }
        if (id(f) != -1) {
          ++tracked;
          last_id = id(f);
        }
      }
      f = n - 1;  // the devkit checks the last frame once more after its loop
      if (n > 1 && id(f - 1) != id(f) && last_id != -1 && id(f) != -1 && !ign(f)) {
        ++m.FRAG;
        if (events_ != nullptr) record(ErrorKind::kFragmentation, traj_boxes_[begin + f]);
      }
      const double ratio = tracked / static_cast<double>(n - n_ign);
      if (ratio > 0.8) {
        ++mt;
      } else if (ratio < 0.2) {
        ++ml;
      } else {
        ++pt;
      }
    }
    const std::int64_t counted = n_traj_ - ignored_traj;
    if (counted > 0) {
      m.MT = static_cast<double>(mt) / static_cast<double>(counted);
      m.PT = static_cast<double>(pt) / static_cast<double>(counted);
      m.ML = static_cast<double>(ml) / static_cast<double>(counted);
    } else {
      m.MT = m.PT = m.ML = kNaN;
    }
  }

  EvalOptions o_;
  std::vector<GtBox> gt_;
  std::vector<TrkBox> trk_;
  std::vector<Candidate> cand_;
  std::vector<Frame> frames_;
  std::vector<Sequence> sequences_;
  int n_traj_ = 0;
  std::int64_t tracker_trajectories_ = 0;
  std::int64_t total_frames_ = 0;
  std::vector<int> traj_offsets_, traj_boxes_;
  std::vector<std::vector<double>> track_scores_;
  std::vector<double> confidence_;
  std::vector<char> valid_;
  int passes_ = 0;
  std::vector<ErrorEvent>* events_ = nullptr;
  std::vector<int> gt_sequence_;  // per GT box: its sequence (for errors found per trajectory)
  std::vector<char> hit_;
  // per-pass scratch
  std::vector<int> gt_match_, match_box_;
  std::vector<double> match_cost_;
  std::vector<int> rows_, cols_, row_to_col_;
  std::vector<int> parent_, edges_, edge_root_, group_;
  detail::CandidatePairs candidates_;  // candidate search while loading
  std::vector<double> dense_;
  LinearAssignmentSolver solver_;
};

}  // namespace

double default_threshold(MatchMode mode) noexcept {
  switch (mode) {
    case MatchMode::kIou3d:
      return 0.25;
    case MatchMode::kIou2d:
      return 0.5;
    case MatchMode::kDistance:
      return 2.0;
  }
  return 0.25;
}

std::vector<std::pair<double, double>> recall_thresholds(std::vector<double> scores,
                                                         std::int64_t num_gt,
                                                         int recall_points) {
  std::sort(scores.begin(), scores.end(), std::greater<>());
  std::vector<std::pair<double, double>> out;
  if (num_gt <= 0) return out;
  const double n_gt = static_cast<double>(num_gt);
  const std::size_t n = scores.size();
  double current = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double l_recall = static_cast<double>(i + 1) / n_gt;
    const double r_recall = i + 1 < n ? static_cast<double>(i + 2) / n_gt : l_recall;
    if ((r_recall - current) < (current - l_recall) && i + 1 < n) continue;
    out.emplace_back(scores[i], current);
    current += 1.0 / static_cast<double>(recall_points);
  }
  if (!out.empty()) out.erase(out.begin());  // the zero-recall point
  return out;
}

void validate(const EvalOptions& o) {
  if (!std::isfinite(o.threshold) || !(o.threshold > 0.0) || (o.mode != MatchMode::kDistance && o.threshold > 1.0)) {
    throw std::invalid_argument(fmt::format(
        "evaluation threshold must be in (0, 1] for IoU matching and a positive distance in metres for distance "
        "matching, got {}",
        o.threshold));
  }
  if (o.recall_points < 1)
    throw std::invalid_argument(fmt::format("recall_points must be at least 1, got {}", o.recall_points));
  if (o.max_truncation < 0 || o.max_occlusion < 0 || !std::isfinite(o.min_height)) {
    throw std::invalid_argument("max_truncation and max_occlusion must be >= 0 and min_height finite");
  }
}

namespace {

/// evaluate_class's passes; the last one (the best-MOTA threshold, or `final_threshold` when given)
/// records its errors into `events` when given.
ClassResult evaluate(const std::vector<EvalSequence>& sequences,
                     const EvalClass& cls,
                     const EvalOptions& o,
                     std::optional<double> final_threshold,
                     std::vector<ErrorEvent>* events) {
  validate(o);
  for (const EvalSequence& s : sequences) check_type_words(s);
  Evaluator ev(sequences, cls, o);
  ClassResult r;
  r.cls = cls;
  r.has_tracks = ev.has_tracks();
  std::vector<double> scores;
  const double first = first_pass_threshold(o);
  if (events != nullptr) ev.record_errors(events);
  const ClearMetrics all = ev.run(first, 1.0, &scores);
  ev.record_errors(nullptr);
  r.has_ground_truth = all.gt_objects - all.ignored_gt > 0;
  if (!r.has_ground_truth) {  // nothing to recall: the integral metrics are undefined, the counts stand
    r.best = all;
    r.sAMOTA = r.AMOTA = r.AMOTP = kNaN;
    if (events != nullptr && final_threshold) {  // another threshold than the one pass asked for
      events->clear();
      ev.record_errors(events);
      r.best = ev.run(*final_threshold, 1.0, nullptr);
    }
    return r;
  }
  if (events != nullptr) events->clear();
  double best_mota = 0.0;
  double best_threshold = first;
  double s_sum = 0.0, mota_sum = 0.0, motp_sum = 0.0;
  for (const auto& [threshold, recall] : recall_thresholds(scores, all.num_gt, o.recall_points)) {
    ClearMetrics m = ev.run(threshold, recall, nullptr);
    s_sum += m.sMOTA;
    mota_sum += m.MOTA;
    motp_sum += std::isnan(m.MOTP) ? 0.0 : m.MOTP;  // a pass without a true positive adds 0
    if (m.MOTA > best_mota) {
      best_mota = m.MOTA;
      best_threshold = threshold;
    }
    r.curve.push_back(m);
  }
  ev.record_errors(events);
  r.best = ev.run(final_threshold.value_or(best_threshold), 1.0, nullptr);
  const double k = static_cast<double>(o.recall_points);
  r.sAMOTA = s_sum / k;
  r.AMOTA = mota_sum / k;
  r.AMOTP = motp_sum / k;
  return r;
}

}  // namespace

ClassResult evaluate_class(const std::vector<EvalSequence>& sequences, const EvalClass& cls, const EvalOptions& o) {
  return evaluate(sequences, cls, o, std::nullopt, nullptr);
}

LocatedErrors locate_errors(const std::vector<EvalSequence>& sequences,
                            const EvalClass& cls,
                            const EvalOptions& options,
                            std::optional<double> threshold) {
  LocatedErrors out;
  const ClassResult r = evaluate(sequences, cls, options, threshold, &out.events);
  out.metrics = r.best;
  return out;
}

void check_type_words(const EvalSequence& s) {
  for (const io::KittiObject& o : s.ground_truth) {
    if (!is_known_type(o.type)) {
      throw io::ParseError(s.gt_file, o.line, 3, fmt::format("unknown object type \"{}\"", o.type));
    }
  }
  for (const io::KittiObject& o : s.tracks) {
    if (!is_known_type(o.type) || lower(o.type) == "dontcare") {
      throw io::ParseError(s.results_file, o.line, 3,
                           fmt::format("unknown object type \"{}\" in tracking results", o.type));
    }
  }
}

}  // namespace mot3d::eval
