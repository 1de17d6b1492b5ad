// mot3d tune on the Waymo Open Dataset: the detections (with poses) and the ground truth read once, each
// configuration's tracks scored with the official metrics' rules (the type's MOTA at LEVEL_2) and HOTA in
// 3D on the same matching, as `mot3d eval --format waymo --table` prints them.

#include <algorithm>
#include <map>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/eval/waymo_tracking.hpp"
#include "mot3d/io/waymo.hpp"
#include "mot3d/pipeline/waymo_track.hpp"
#include "tune_data.hpp"

namespace mot3d::detail {
namespace {

/// One context: its detections as a sequence (none when the detections have no box in it) and its
/// ground truth, every type.
struct TuneContext {
  std::string name;
  SequenceDetections detections;
  std::vector<std::int64_t> frame_times;
  std::vector<io::WaymoObject> ground_truth;
};

class WaymoTuneData final : public TuneData {
 public:
  WaymoTuneData(std::shared_ptr<const std::vector<TuneContext>> all, std::vector<std::size_t> members)
      : all_(std::move(all)), members_(std::move(members)) {
    // The tracker input of the whole subset once, so that a configuration tracking every context reads it
    // without a copy.
    for (const std::size_t c : members_) {
      whole_.sequences.push_back((*all_)[c].detections);
      whole_.frame_times.push_back((*all_)[c].frame_times);
    }
  }

  std::vector<std::string> names() const override {
    std::vector<std::string> out;
    for (const std::size_t c : members_) out.push_back((*all_)[c].name);
    return out;
  }

  std::unique_ptr<TuneData> pick(std::size_t first, std::size_t step) const override {
    std::vector<std::size_t> picked;
    for (std::size_t i = first; i < members_.size(); i += step) picked.push_back(members_[i]);
    return std::make_unique<WaymoTuneData>(all_, std::move(picked));
  }

  TuneScore score(std::span<const ClassConfig* const> config_of_sequence) const override {
    const ClassConfig& first = *config_of_sequence.front();
    const auto type = static_cast<io::WaymoType>(first.object_class.id);
    eval::WaymoEvalInput input;
    for (const std::size_t c : members_) {
      for (const io::WaymoObject& o : (*all_)[c].ground_truth) {
        if (o.type == type) input.add_ground_truth(o);
      }
    }
    const auto add = [&](const io::WaymoObject& o) { input.add_prediction(o); };
    const auto groups = group_by_config(config_of_sequence);
    for (const auto& [cc, sequences] : groups) {
      TrackRunOptions options;
      options.classes = {*cc};
      if (groups.size() == 1) {
        for_each_waymo_track(whole_, track_sequences(whole_.sequences, options), options.classes, add);
        continue;
      }
      WaymoTrackInput part;
      for (const std::size_t i : sequences) {
        part.sequences.push_back(whole_.sequences[i]);
        part.frame_times.push_back(whole_.frame_times[i]);
      }
      for_each_waymo_track(part, track_sequences(part.sequences, options), options.classes, add);
    }
    const std::vector<eval::WaymoContext> contexts = std::move(input).finish();
    const std::vector<eval::WaymoBreakdown> lines = eval::evaluate_waymo_tracking(contexts);
    const std::vector<eval::WaymoIdentityFigures> identity = eval::waymo_hota_idf1(contexts, lines);
    TuneScore s;
    for (const eval::WaymoBreakdown& b : lines) {
      if (b.type == type && b.range < 0 && b.level == 2) s.primary = 100.0 * static_cast<double>(b.mota);
    }
    for (const eval::WaymoIdentityFigures& f : identity) {
      if (f.type == type) s.hota = 100.0 * eval::HotaResult::mean(f.hota.HOTA);
    }
    return s;
  }

 private:
  std::shared_ptr<const std::vector<TuneContext>> all_;
  std::vector<std::size_t> members_;  // into *all_
  WaymoTrackInput whole_;             // members_' sequences, index for index
};

}  // namespace

std::unique_ptr<TuneData> waymo_tune_data(const TuneRequest& r) {
  if (r.detections.size() != 1) {
    throw std::invalid_argument(fmt::format(
        "tuning on Waymo data takes one detections file (a serialized Objects), got {}", r.detections.size()));
  }
  if (r.ground_truth.empty()) throw std::invalid_argument("tuning on Waymo data needs the ground truth (--gt)");
  if (!r.seqmap.empty()) {
    throw std::invalid_argument("tuning on Waymo data takes every context of the ground truth: no seqmap");
  }
  if (r.oxts || r.calib) throw std::invalid_argument("tuning on Waymo data takes --poses, not KITTI oxts or calib");
  if (r.compat) throw std::invalid_argument(fmt::format("compat \"{}\" is for KITTI-format data", *r.compat));

  std::map<std::string, TuneContext> by_name;
  std::size_t boxes = 0;
  io::for_each_waymo_object(r.ground_truth, [&](io::WaymoObject&& o, std::size_t) {
    ++boxes;
    if (o.type == io::WaymoType::kUnknown) return;
    TuneContext& c = by_name[o.context_name];
    c.name = o.context_name;
    c.ground_truth.push_back(std::move(o));
  });
  if (by_name.empty()) {
    throw std::invalid_argument(fmt::format("{}: no ground-truth box{}: there is nothing to tune against",
                                            r.ground_truth.string(), boxes == 0 ? "" : " of a known type"));
  }
  WaymoTrackInput input = read_waymo_track_input(r.detections.front(), r.poses);
  for (std::size_t q = 0; q < input.sequences.size(); ++q) {
    const auto it = by_name.find(input.sequences[q].name);
    if (it == by_name.end()) {
      throw std::invalid_argument(
          fmt::format("{}: context {} is not in the ground truth {} (detections of another "
                      "split or set?)",
                      r.detections.front().string(), input.sequences[q].name, r.ground_truth.string()));
    }
    it->second.detections = std::move(input.sequences[q]);
    it->second.frame_times = std::move(input.frame_times[q]);
  }
  auto all = std::make_shared<std::vector<TuneContext>>();
  for (auto& [name, c] : by_name) {
    if (c.detections.name.empty()) c.detections.name = name;  // a context without detections tracks nothing
    all->push_back(std::move(c));
  }
  if (r.folds == 2 && all->size() < 2) throw std::invalid_argument("two folds need at least two contexts");
  std::vector<std::size_t> members(all->size());
  for (std::size_t i = 0; i < members.size(); ++i) members[i] = i;
  return std::make_unique<WaymoTuneData>(std::move(all), std::move(members));
}

}  // namespace mot3d::detail
