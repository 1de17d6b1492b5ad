#include "mot3d/pipeline/waymo_track.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/poses.hpp"
#include "mot3d/io/waymo.hpp"

namespace mot3d {
namespace {

/// A context's detections as read, before the frames are known.
struct ContextInput {
  std::string name;
  std::vector<io::FrameDetection> detections;  // frame holds nothing yet
  std::vector<std::int64_t> times;             // each detection's timestamp
  std::vector<std::int64_t> frame_times;       // the frames, ascending
};

}  // namespace

WaymoTrackInput read_waymo_track_input(const std::filesystem::path& detections,
                                       const std::optional<std::filesystem::path>& poses) {
  // The detections, by context (in name order, as the metrics take them).
  std::map<std::string, ContextInput> by_context;
  const std::string file = detections.string();
  ContextInput* last = nullptr;  // a context's boxes mostly come together: one lookup a run of them
  io::for_each_waymo_object(detections, [&](io::WaymoObject&& o, std::size_t index) {
    if (o.type == io::WaymoType::kUnknown) return;
    if (last == nullptr || last->name != o.context_name) {
      auto [it, fresh] = by_context.try_emplace(o.context_name);
      if (fresh) it->second.name = o.context_name;
      last = &it->second;
    }
    io::FrameDetection fd;
    fd.detection.box = io::box_from_waymo(o);
    fd.detection.score = o.score;
    fd.detection.class_id = static_cast<int>(o.type);
    fd.detection.tag = static_cast<std::int64_t>(index);
    if (const std::string e = detection_error(fd.detection); !e.empty()) {
      throw io::ParseError(file, 0, 0, fmt::format("box {}: {}", index, e));
    }
    last->detections.push_back(std::move(fd));
    last->times.push_back(o.timestamp_micros);
  });

  WaymoTrackInput input;
  input.sequences.reserve(by_context.size());
  for (auto& [name, c] : by_context) {
    SequenceDetections seq;
    seq.name = name;
    std::vector<std::int64_t> times;
    if (poses) {
      const std::filesystem::path pose_file = *poses / (name + ".txt");
      std::error_code ec;
      if (!std::filesystem::is_regular_file(pose_file, ec)) {
        throw io::ParseError(pose_file.string(), 0, 0,
                             fmt::format("no pose file for context {} (of {}); every context needs one", name, file));
      }
      const std::vector<io::TimedPose> read = io::read_waymo_poses(pose_file.string());
      seq.poses.reserve(read.size());
      for (const io::TimedPose& p : read) {
        times.push_back(p.timestamp_micros);
        RigidTransform world_from_sensor = p.world_from_vehicle;
        world_from_sensor.rotation = p.world_from_vehicle.rotation * io::waymo_axes().transpose();
        seq.poses.push_back(world_from_sensor);
      }
      seq.end_frame = static_cast<int>(read.size());
    } else {
      times = c.times;
      std::sort(times.begin(), times.end());
      times.erase(std::unique(times.begin(), times.end()), times.end());
    }
    for (std::size_t i = 0; i < c.detections.size(); ++i) {
      const auto at = std::lower_bound(times.begin(), times.end(), c.times[i]);
      if (at == times.end() || *at != c.times[i]) {
        throw io::ParseError(file, 0, 0,
                             fmt::format("box {} (context {}) is at {} us, a time {}/{}.txt has no pose for",
                                         c.detections[i].detection.tag, name, c.times[i], poses->string(), name));
      }
      c.detections[i].frame = static_cast<int>(at - times.begin());
    }
    std::stable_sort(c.detections.begin(), c.detections.end(),
                     [](const io::FrameDetection& a, const io::FrameDetection& b) { return a.frame < b.frame; });
    seq.detections = std::move(c.detections);
    seq.timestamps.reserve(times.size());
    for (const std::int64_t t : times) seq.timestamps.push_back(static_cast<double>(t - times.front()) * 1e-6);
    input.sequences.push_back(std::move(seq));
    input.frame_times.push_back(std::move(times));
    std::vector<std::int64_t>().swap(c.times);
  }
  return input;
}

void for_each_waymo_track(const WaymoTrackInput& input,
                          const TrackRunResult& result,
                          const std::vector<ClassConfig>& classes,
                          const std::function<void(const io::WaymoObject&)>& fn) {
  io::WaymoObject o;
  for (std::size_t q = 0; q < result.sequences.size(); ++q) {
    o.context_name = input.sequences[q].name;
    for (const TrackedObject& t : result.sequences[q].objects) {
      o.timestamp_micros = input.frame_times[q].at(static_cast<std::size_t>(t.frame));
      io::set_waymo_box(o, t.box);
      o.type = static_cast<io::WaymoType>(classes.at(static_cast<std::size_t>(t.class_index)).object_class.id);
      o.id = fmt::format("{}", t.id);
      o.score = static_cast<float>(t.score);
      fn(o);
    }
  }
}

TrackSummary run_waymo_tracking(const WaymoTrackRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const Preset preset = resolve_dataset_preset(r.preset, r.config, waymo_dataset(), "waymo", "the Waymo Open Dataset");
  TrackSummary s = start_summary(preset, r.classes, r.association, r.threads);
  std::vector<std::filesystem::path> inputs{r.detections};
  if (r.poses) inputs.push_back(*r.poses);
  if (r.config) inputs.push_back(*r.config);
  io::refuse_overwriting_inputs("the tracks", r.out, inputs);

  WaymoTrackInput input = read_waymo_track_input(r.detections, r.poses);
  s.warnings = setting_warnings(input.sequences, s.classes, preset);
  TrackRunOptions options;
  options.classes = s.classes;
  options.threads = r.threads;
  s.result = track_sequences_releasing(input.sequences, options);  // for_each_waymo_track needs the names alone

  // Written in pieces: a validation set's tracks are a few hundred MB, which need not be held whole.
  constexpr std::size_t kPiece = std::size_t{4} << 20;
  io::AtomicFileWriter file(r.out);
  std::string piece;
  piece.reserve(kPiece + 4096);
  for_each_waymo_track(input, s.result, s.classes, [&](const io::WaymoObject& o) {
    io::append_waymo_object(piece, o);
    if (piece.size() >= kPiece) {
      file.write(piece);
      piece.clear();
    }
  });
  file.write(piece);
  file.commit();
  s.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace mot3d
