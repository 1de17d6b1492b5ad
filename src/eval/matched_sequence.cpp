#include "mot3d/eval/matched_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

#include "candidate_pairs.hpp"
#include "lower.hpp"
#include "mot3d/assign/sparse_assignment.hpp"
#include "mot3d/geometry/overlap.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::eval {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();  // numpy's finfo('float').eps

using detail::lower;

/// TrackEval's box IoU (x0 y0 x1 y1, no +1 pixel), or with `ioa` intersection over a's area.
double box_iou_2d(const std::array<double, 4>& a, const std::array<double, 4>& b, bool ioa) {
  const double inter = std::max(std::min(a[2], b[2]) - std::max(a[0], b[0]), 0.0) *
                       std::max(std::min(a[3], b[3]) - std::max(a[1], b[1]), 0.0);
  const double area_a = (a[2] - a[0]) * (a[3] - a[1]);
  if (ioa) return area_a > kEps ? inter / area_a : 0.0;
  const double area_b = (b[2] - b[0]) * (b[3] - b[1]);
  const double uni = area_a + area_b - inter;
  if (area_a <= kEps || area_b <= kEps || uni <= kEps) return 0.0;
  return inter / uni;
}

double similarity(const io::KittiObject& g, const io::KittiObject& t, const EvalOptions& o) {
  switch (o.mode) {
    case MatchMode::kIou2d:
      return box_iou_2d(g.bbox_2d, t.bbox_2d, false);
    case MatchMode::kIou3d:
      return iou_3d(g.box, t.box);
    case MatchMode::kDistance:
      return std::max(0.0, 1.0 - centre_distance_bev(g.box, t.box) / o.threshold);
  }
  return 0.0;
}

/// The positive similarities of a timestep's GT x tracker boxes, GT by GT, over the pairs that can overlap
/// (every other pair has similarity 0).
void similarities(const std::vector<const io::KittiObject*>& g,
                  const std::vector<const io::KittiObject*>& k,
                  const EvalOptions& o,
                  detail::CandidatePairs& candidates,
                  SparseSimilarity& out) {
  out.rows = static_cast<int>(g.size());
  out.cols = static_cast<int>(k.size());
  out.row_begin.assign(1, 0);
  out.col.clear();
  out.value.clear();
  const auto push = [&](std::size_t i, std::size_t j) {
    const double v = similarity(*g[i], *k[j], o);
    if (v > 0.0) {
      out.col.push_back(static_cast<int>(j));
      out.value.push_back(v);
    }
  };
  candidates.visit(g, k, o, push, [&](std::size_t) { out.row_begin.push_back(static_cast<int>(out.col.size())); });
}

}  // namespace

double SparseSimilarity::operator()(int i, int j) const noexcept {
  const int e = find(i, j);
  return e < 0 ? 0.0 : value[static_cast<std::size_t>(e)];
}

int SparseSimilarity::find(int i, int j) const noexcept {
  const auto first = col.begin() + row_begin[static_cast<std::size_t>(i)];
  const auto last = col.begin() + row_begin[static_cast<std::size_t>(i) + 1];
  const auto it = std::lower_bound(first, last, j);
  return it != last && *it == j ? static_cast<int>(it - col.begin()) : -1;
}

SparseSimilarity SparseSimilarity::from_dense(int rows, int cols, const std::vector<double>& dense) {
  SparseSimilarity s;
  s.rows = rows;
  s.cols = cols;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      const double v =
          dense[static_cast<std::size_t>(i) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(j)];
      if (v > 0.0) {
        s.col.push_back(j);
        s.value.push_back(v);
      }
    }
    s.row_begin.push_back(static_cast<int>(s.col.size()));
  }
  return s;
}

std::string trackeval_distractor(const EvalClass& cls) {
  if (cls.name == "car") return "van";
  if (cls.name == "pedestrian") return "person";
  return "";
}

double similarity_threshold(const EvalOptions& o) noexcept {
  return o.mode == MatchMode::kDistance ? 1e-9 : o.threshold;
}

MatchedSequence preprocess_kitti(const EvalSequence& s, const EvalClass& cls, const EvalOptions& o) {
  const int timesteps = s.n_frames - 1;  // EvalSequence counts the devkit's extra frame
  const std::string distractor = trackeval_distractor(cls);
  const auto index_of = [&](const io::KittiObject& r, const std::string& file) {
    const int k = r.frame - s.first_frame;
    if (k < 0 || k >= timesteps) {
      throw io::ParseError(file, r.line, 1,
                           fmt::format("frame {} is outside sequence {}'s range {}..{} in the seqmap", r.frame, s.name,
                                       s.first_frame, s.first_frame + timesteps - 1));
    }
    return k;
  };
  std::vector<std::vector<const io::KittiObject*>> gt(timesteps), dc(timesteps), trk(timesteps);
  for (const io::KittiObject& r : s.ground_truth) {
    const std::string type = lower(r.type);
    if (type == "dontcare") {
      dc[index_of(r, s.gt_file)].push_back(&r);
    } else if ((type == cls.type || (!distractor.empty() && type == distractor)) && is_gt_object_id(r.track_id)) {
      gt[index_of(r, s.gt_file)].push_back(&r);
    }
  }
  for (const io::KittiObject& r : s.tracks) {
    if (lower(r.type) == cls.type) trk[index_of(r, s.results_file)].push_back(&r);  // any integer ID
  }

  MatchedSequence out;
  out.name = s.name;
  out.num_timesteps = timesteps;
  out.gt_ids.resize(timesteps);
  out.tracker_ids.resize(timesteps);
  out.similarity.resize(timesteps);
  const double match_threshold = similarity_threshold(o);
  SparseAssignmentSolver solver;
  SparseSimilarity sim, scores;
  detail::CandidatePairs candidates;
  std::vector<int> row_to_col, col_map;
  std::vector<std::int64_t> raw_gt_ids, raw_trk_ids;
  std::vector<std::vector<std::int64_t>> kept_gt(timesteps), kept_trk(timesteps);
  for (int t = 0; t < timesteps; ++t) {
    const auto& g = gt[t];
    const auto& k = trk[t];
    const std::size_t ng = g.size(), nk = k.size();
    std::set<std::int64_t> seen;
    for (const auto* r : k) {
      if (!seen.insert(r->track_id).second) {
        throw io::ParseError(s.results_file, r->line, 0,
                             fmt::format("track id {} appears twice in frame {}", r->track_id, r->frame));
      }
    }
    similarities(g, k, o, candidates, sim);
    std::vector<char> remove(nk, 0), matched(nk, 0);
    if (ng > 0 && nk > 0) {
      // TrackEval zeroes the similarities below the threshold and solves the dense problem: the same
      // problem on the entries left, solved exactly as the dense solver would.
      scores.rows = sim.rows;
      scores.cols = sim.cols;
      scores.row_begin.assign(1, 0);
      scores.col.clear();
      scores.value.clear();
      for (int i = 0; i < sim.rows; ++i) {
        for (int e = sim.row_begin[i]; e < sim.row_begin[i + 1]; ++e) {
          if (sim.value[e] < match_threshold - kEps) continue;
          scores.col.push_back(sim.col[e]);
          scores.value.push_back(sim.value[e]);
        }
        scores.row_begin.push_back(static_cast<int>(scores.col.size()));
      }
      row_to_col.assign(ng, -1);
      solver.solve({scores.rows, scores.cols, scores.row_begin, scores.col, scores.value}, /*maximize=*/true,
                   row_to_col);
      for (std::size_t i = 0; i < ng; ++i) {
        const int j = row_to_col[i];
        if (j < 0 || !(scores(static_cast<int>(i), j) > 0.0 + kEps)) continue;
        matched[static_cast<std::size_t>(j)] = 1;
        const bool distracting = (!distractor.empty() && lower(g[i]->type) == distractor) ||
                                 g[i]->occluded > o.max_occlusion ||
                                 static_cast<int>(g[i]->truncated) > o.max_truncation;
        if (distracting) remove[static_cast<std::size_t>(j)] = 1;
      }
    }
    for (std::size_t j = 0; j < nk; ++j) {
      if (matched[j]) continue;
      const auto& b = k[j]->bbox_2d;
      bool drop = b[3] - b[1] <= o.min_height + kEps;
      for (std::size_t d = 0; !drop && d < dc[t].size(); ++d)
        drop = box_iou_2d(b, dc[t][d]->bbox_2d, true) > 0.5 + kEps;
      if (drop) remove[j] = 1;
    }
    col_map.assign(nk, -1);
    int kept_cols = 0;
    for (std::size_t j = 0; j < nk; ++j) {
      if (!remove[j]) {
        col_map[j] = kept_cols++;
        kept_trk[t].push_back(k[j]->track_id);
      }
    }
    SparseSimilarity& simt = out.similarity[t];
    simt.cols = kept_cols;
    for (std::size_t i = 0; i < ng; ++i) {
      const bool keep = g[i]->occluded <= o.max_occlusion && static_cast<int>(g[i]->truncated) <= o.max_truncation &&
                        lower(g[i]->type) == cls.type;
      if (!keep) continue;
      kept_gt[t].push_back(g[i]->track_id);
      for (int e = sim.row_begin[i]; e < sim.row_begin[i + 1]; ++e) {
        const int c = col_map[static_cast<std::size_t>(sim.col[e])];
        if (c < 0) continue;
        simt.col.push_back(c);
        simt.value.push_back(sim.value[e]);
      }
      simt.row_begin.push_back(static_cast<int>(simt.col.size()));
      ++simt.rows;
    }
    raw_gt_ids.insert(raw_gt_ids.end(), kept_gt[t].begin(), kept_gt[t].end());
    raw_trk_ids.insert(raw_trk_ids.end(), kept_trk[t].begin(), kept_trk[t].end());
  }
  // Contiguous IDs in ascending order of the originals (np.unique).
  const auto relabel = [&](std::vector<std::int64_t>& all, const std::vector<std::vector<std::int64_t>>& per_t,
                           std::vector<std::vector<int>>& dst) {
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    for (int t = 0; t < timesteps; ++t) {
      for (const std::int64_t id : per_t[t]) {
        dst[t].push_back(static_cast<int>(std::lower_bound(all.begin(), all.end(), id) - all.begin()));
      }
    }
    return static_cast<int>(all.size());
  };
  out.num_gt_ids = relabel(raw_gt_ids, kept_gt, out.gt_ids);
  out.num_tracker_ids = relabel(raw_trk_ids, kept_trk, out.tracker_ids);
  for (int t = 0; t < timesteps; ++t) {
    out.num_gt_dets += static_cast<std::int64_t>(out.gt_ids[t].size());
    out.num_tracker_dets += static_cast<std::int64_t>(out.tracker_ids[t].size());
  }
  return out;
}

}  // namespace mot3d::eval
