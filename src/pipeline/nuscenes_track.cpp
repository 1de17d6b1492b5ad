#include "mot3d/pipeline/nuscenes_track.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d {

std::vector<SequenceDetections> nuscenes_sequences(std::span<const io::NuscenesScene* const> scenes,
                                                   const io::NuscenesSubmission& detections,
                                                   const std::filesystem::path& file) {
  const Dataset& dataset = nuscenes_dataset();
  std::vector<SequenceDetections> out;
  out.reserve(scenes.size());
  for (const io::NuscenesScene* scene : scenes) {
    SequenceDetections seq;
    seq.name = scene->name;
    for (std::size_t k = 0; k < scene->samples.size(); ++k) {
      const auto boxes = detections.boxes_of(scene->samples[k].token);
      for (const io::NuscenesBox& b : boxes) {
        const ObjectClass* c = dataset.find(b.name);
        if (c == nullptr) continue;  // a detection-only class
        io::FrameDetection fd;
        fd.frame = static_cast<int>(k);
        fd.detection.box = io::box_from_nuscenes(b.translation, b.size, io::nuscenes_yaw(b.rotation));
        fd.detection.score = b.score;
        if (b.velocity.allFinite()) fd.detection.velocity = Eigen::Vector2d(b.velocity.x(), b.velocity.y());
        fd.detection.class_id = c->id;
        fd.detection.tag = static_cast<std::int64_t>(&b - detections.boxes.data());
        if (const std::string e = detection_error(fd.detection); !e.empty()) {
          throw io::ParseError(file.string(), 0, 0,
                               fmt::format("box {} (sample '{}'): {}", fd.detection.tag, b.sample_token, e));
        }
        seq.detections.push_back(std::move(fd));
      }
    }
    seq.timestamps.reserve(scene->samples.size());
    for (const io::NuscenesSample& sample : scene->samples) {
      seq.timestamps.push_back(static_cast<double>(sample.timestamp_us) * 1e-6);
    }
    out.push_back(std::move(seq));
  }
  return out;
}

namespace {

void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      out += fmt::format("\\u{:04x}", c);
    } else {
      out += ch;
    }
  }
  out += '"';
}

/// Seconds between key frames around sample k (the next one, or the one before for the last).
double key_frame_spacing(const io::NuscenesScene& scene, std::size_t k) {
  const auto& s = scene.samples;
  if (s.size() < 2) return 0.5;  // nuScenes' 2 Hz
  const std::size_t a = k + 1 < s.size() ? k : k - 1;
  const double dt = static_cast<double>(s[a + 1].timestamp_us - s[a].timestamp_us) * 1e-6;
  return dt > 0 ? dt : 0.5;
}

}  // namespace

std::string format_nuscenes_tracking(const TrackRunResult& result,
                                     const std::vector<ClassConfig>& classes,
                                     std::span<const io::NuscenesScene* const> scenes,
                                     const std::string& meta_json) {
  if (result.sequences.size() != scenes.size()) {
    throw std::invalid_argument("format_nuscenes_tracking: one sequence of tracks per scene");
  }
  std::string out = "{\"meta\": ";
  out += meta_json.empty() ? "{}" : meta_json;
  out += ", \"results\": {";
  bool first_sample = true;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const io::NuscenesScene& scene = *scenes[s];
    const SequenceTracks& tracks = result.sequences[s];
    std::size_t next = 0;  // objects are frame by frame
    for (std::size_t k = 0; k < scene.samples.size(); ++k) {
      if (!first_sample) out += ", ";
      first_sample = false;
      append_json_string(out, scene.samples[k].token);
      out += ": [";
      const double spacing = key_frame_spacing(scene, k);
      bool first_box = true;
      for (; next < tracks.objects.size() && tracks.objects[next].frame <= static_cast<int>(k); ++next) {
        const TrackedObject& o = tracks.objects[next];
        if (o.frame != static_cast<int>(k)) continue;
        const io::NuscenesGeometry g = io::nuscenes_from_box(o.box);
        // The filter's velocity is per step: a frame, or frame_period seconds when it predicts by time.
        const TrackerConfig& config = classes.at(static_cast<std::size_t>(o.class_index)).config;
        const double dt = config.time_aware ? config.frame_period : spacing;
        std::string name(classes.at(static_cast<std::size_t>(o.class_index)).object_class.name);
        for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (!first_box) out += ", ";
        first_box = false;
        out += "{\"sample_token\": ";
        append_json_string(out, scene.samples[k].token);
        out += fmt::format(
            ", \"translation\": [{}, {}, {}], \"size\": [{}, {}, {}], \"rotation\": [{}, {}, {}, {}], \"velocity\": "
            "[{}, {}], \"tracking_id\": \"{}\", \"tracking_name\": \"{}\", \"tracking_score\": {}}}",
            g.centre.x(), g.centre.y(), g.centre.z(), g.size_wlh.x(), g.size_wlh.y(), g.size_wlh.z(),
            g.rotation.w() + 0.0, g.rotation.x() + 0.0, g.rotation.y() + 0.0, g.rotation.z() + 0.0,  // no -0
            o.velocity.x() / dt + 0.0, o.velocity.z() / dt + 0.0, o.id, name, o.score);
      }
      out += "]";
    }
  }
  out += "}}\n";
  return out;
}

TrackSummary run_nuscenes_tracking(const NuscenesTrackRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const Preset preset = resolve_dataset_preset(r.preset, r.config, nuscenes_dataset(), "nuscenes-2022", "nuScenes");
  TrackSummary s = start_summary(preset, r.classes, r.association, r.threads);
  std::vector<std::filesystem::path> inputs = io::nuscenes_table_paths(r.dataroot, r.version);
  inputs.push_back(r.detections);
  if (r.config) inputs.push_back(*r.config);
  io::refuse_overwriting_inputs("the tracking submission", r.out, inputs);
  const io::NuscenesDataset dataset = io::read_nuscenes_dataset(r.dataroot, r.version);
  const std::vector<const io::NuscenesScene*> scenes = io::scenes_in_split(dataset, r.split);
  const io::NuscenesSubmission detections =
      io::read_nuscenes_submission(r.detections, io::NuscenesSubmissionKind::kDetection);
  io::check_submission_covers(detections, r.detections, dataset, scenes);
  std::vector<SequenceDetections> sequences = nuscenes_sequences(scenes, detections, r.detections);
  s.warnings = setting_warnings(sequences, s.classes, preset);
  TrackRunOptions options;
  options.classes = s.classes;
  options.threads = r.threads;
  s.result = track_sequences(sequences, options);
  io::write_file_atomic(r.out, format_nuscenes_tracking(s.result, s.classes, scenes, detections.meta_json));
  s.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace mot3d
