#include "kitti_subset.hpp"

#include <algorithm>

#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/pipeline/track_run.hpp"

namespace mot3d::detail {

std::vector<std::string> KittiSubset::names() const {
  std::vector<std::string> out;
  for (const auto& s : detections) out.push_back(s.name);
  return out;
}

KittiSubset KittiSubset::pick(std::size_t first, std::size_t step) const {
  KittiSubset out;
  for (std::size_t i = first; i < detections.size(); i += step) {
    out.detections.push_back(detections[i]);
    out.truth.push_back(truth[i]);
  }
  return out;
}

KittiSubset read_kitti_subset(const std::vector<std::filesystem::path>& folders,
                              const Dataset& dataset,
                              const std::filesystem::path& gt_dir,
                              const std::vector<io::SeqmapEntry>& seqmap,
                              int threads) {
  KittiSubset all;
  all.detections = read_detection_folders(folders, dataset, seqmap, threads);
  // The seqmap's order, not the names': folds pick every other entry of the seqmap as the user wrote it.
  const auto rank = [&](const SequenceDetections& s) {
    return std::find_if(seqmap.begin(), seqmap.end(), [&](const auto& x) { return x.name == s.name; }) - seqmap.begin();
  };
  std::stable_sort(all.detections.begin(), all.detections.end(),
                   [&](const SequenceDetections& a, const SequenceDetections& b) { return rank(a) < rank(b); });
  for (const SequenceDetections& s : all.detections) {
    const auto e = std::find_if(seqmap.begin(), seqmap.end(), [&](const auto& x) { return x.name == s.name; });
    eval::EvalSequence es;
    es.name = s.name;
    es.gt_file = (gt_dir / (s.name + ".txt")).string();
    es.results_file = s.name;
    es.first_frame = e->first_frame;
    es.n_frames = e->last_frame_plus_one - e->first_frame + 1;  // as the devkit counts (evaluate_folders)
    es.ground_truth = io::read_kitti_tracking(es.gt_file);
    all.truth.push_back(std::move(es));
  }
  return all;
}

std::vector<std::vector<io::KittiObject>> track_rows(const ClassConfig& cc, const KittiSubset& subset) {
  TrackRunOptions options;
  options.classes = {cc};
  const TrackRunResult run = track_sequences(subset.detections, options);
  std::vector<std::vector<io::KittiObject>> out(run.sequences.size());
  for (std::size_t i = 0; i < run.sequences.size(); ++i) {
    out[i] = io::parse_kitti_tracking(format_kitti_results(run.sequences[i], options.classes), run.sequences[i].name);
  }
  return out;
}

std::vector<eval::EvalSequence> with_tracks(std::vector<eval::EvalSequence> truth,
                                            std::vector<std::vector<io::KittiObject>> rows) {
  for (std::size_t i = 0; i < truth.size() && i < rows.size(); ++i) truth[i].tracks = std::move(rows[i]);
  return truth;
}

}  // namespace mot3d::detail
