// mot3d tune on KITTI-format data: the seqmap's sequences read once (KittiSubset), each configuration's
// tracks evaluated as `mot3d eval` evaluates them (sAMOTA at 3D IoU 0.25, HOTA).

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "kitti_subset.hpp"
#include "mot3d/eval/evaluation.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "tune_data.hpp"

namespace mot3d::detail {
namespace {

class KittiTuneData final : public TuneData {
 public:
  KittiTuneData(KittiSubset subset, eval::EvalOptions options)
      : subset_(std::move(subset)), options_(std::move(options)) {}

  std::vector<std::string> names() const override { return subset_.names(); }

  std::unique_ptr<TuneData> pick(std::size_t first, std::size_t step) const override {
    return std::make_unique<KittiTuneData>(subset_.pick(first, step), options_);
  }

  TuneScore score(std::span<const ClassConfig* const> config_of_sequence) const override {
    const auto groups = group_by_config(config_of_sequence);
    std::vector<std::vector<io::KittiObject>> rows(subset_.detections.size());
    if (groups.size() == 1) rows = track_rows(*groups.front().first, subset_);  // no copy of the detections
    for (const auto& [cc, members] : groups.size() == 1 ? decltype(groups){} : groups) {
      KittiSubset part;
      for (const std::size_t i : members) part.detections.push_back(subset_.detections[i]);
      std::vector<std::vector<io::KittiObject>> tracked = track_rows(*cc, part);
      for (std::size_t k = 0; k < members.size(); ++k) rows[members[k]] = std::move(tracked[k]);
    }
    const eval::EvalClass cls = eval::eval_class(config_of_sequence.front()->object_class.name);
    const std::vector<eval::EvalSequence> sequences = with_tracks(subset_.truth, std::move(rows));
    const eval::ClassResult kitti = eval::evaluate_class(sequences, cls, options_);
    const eval::FamilyResult families = eval::evaluate_families(sequences, cls, options_);
    TuneScore s;
    s.primary = 100.0 * kitti.sAMOTA;
    s.hota = 100.0 * eval::HotaResult::mean(families.combined.hota.HOTA);
    return s;
  }

 private:
  KittiSubset subset_;
  eval::EvalOptions options_;
};

}  // namespace

std::unique_ptr<TuneData> kitti_tune_data(const TuneRequest& r, const Preset& preset) {
  eval::EvalOptions options;
  if (r.compat) {
    if (*r.compat != "ab3dmot-2020") throw std::invalid_argument(fmt::format("unknown compat \"{}\"", *r.compat));
    options.compat = eval::Compat::kAb3dmot2020;
  }
  if (r.detections.empty()) throw std::invalid_argument("tuning on KITTI-format data needs a detection folder");
  if (r.ground_truth.empty()) throw std::invalid_argument("tuning on KITTI-format data needs the label folder");
  if (r.seqmap.empty()) throw std::invalid_argument("tuning on KITTI-format data needs a seqmap");
  const std::vector<io::SeqmapEntry> seqmap = io::read_seqmap(r.seqmap.string());
  if (seqmap.empty()) throw std::invalid_argument(fmt::format("{}: no sequence to tune on", r.seqmap.string()));
  if (r.folds == 2 && seqmap.size() < 2) throw std::invalid_argument("two folds need at least two sequences");
  KittiSubset all = read_kitti_subset(r.detections, *preset.dataset, r.ground_truth, seqmap, r.threads);
  if (all.detections.empty()) {
    throw std::invalid_argument("no detection file of the seqmap's sequences in the detection folders");
  }
  TrackRequest poses;
  poses.poses = r.poses;
  poses.oxts = r.oxts;
  poses.calib = r.calib;
  attach_poses(all.detections, poses);
  return std::make_unique<KittiTuneData>(std::move(all), options);
}

std::vector<std::pair<const ClassConfig*, std::vector<std::size_t>>> group_by_config(
    std::span<const ClassConfig* const> config_of_sequence) {
  std::vector<std::pair<const ClassConfig*, std::vector<std::size_t>>> groups;
  for (std::size_t i = 0; i < config_of_sequence.size(); ++i) {
    auto g =
        std::find_if(groups.begin(), groups.end(), [&](const auto& x) { return x.first == config_of_sequence[i]; });
    if (g == groups.end()) g = groups.insert(groups.end(), {config_of_sequence[i], {}});
    g->second.push_back(i);
  }
  return groups;
}

}  // namespace mot3d::detail
