#include "mot3d/pipeline/track_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/config_yaml.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/poses.hpp"

namespace mot3d {

Preset resolve_preset(const std::optional<std::string>& preset_name,
                      const std::optional<std::filesystem::path>& config_path) {
  if (preset_name && config_path) throw std::invalid_argument("give a preset or a config, not both");
  if (config_path) return io::read_tracker_config(config_path->string());
  const std::string name = preset_name.value_or("kitti-2020");
  const Preset* p = find_preset(name);
  if (p == nullptr) {
    std::string known;
    for (const Preset& k : builtin_presets()) known += fmt::format("{}{}", known.empty() ? "" : ", ", k.name);
    throw std::invalid_argument(fmt::format("unknown preset \"{}\" (known: {})", name, known));
  }
  return *p;
}

std::vector<ClassConfig> select_classes(const Preset& preset, const std::vector<std::string>& names) {
  std::vector<ClassConfig> out;
  if (names.empty()) {
    out = preset.classes;
  } else {
    for (const std::string& n : names) {
      const ClassConfig* c = preset.find(n);
      if (c == nullptr) {
        std::string known;
        for (const ClassConfig& k : preset.classes)
          known += fmt::format("{}{}", known.empty() ? "" : ", ", k.object_class.name);
        throw std::invalid_argument(
            fmt::format("class \"{}\" is not configured by {} (it has: {})", n, preset.name, known));
      }
      for (const ClassConfig& o : out) {
        if (o.object_class.id == c->object_class.id)
          throw std::invalid_argument(fmt::format("class \"{}\" given twice", n));
      }
      out.push_back(*c);
    }
  }
  for (const ClassConfig& c : out) {
    try {
      validate(c.config);
    } catch (const std::invalid_argument& e) {
      const std::string what = fmt::format("class {}: {}", c.object_class.name, e.what());
      if (c.source.file.empty()) throw std::invalid_argument(what);
      throw io::ParseError(c.source.file, c.source.line, c.source.column, what);
    }
  }
  return out;
}

double TrackSummary::fps() const noexcept {
  return result.tracking_seconds > 0 ? static_cast<double>(result.frames) / result.tracking_seconds : 0.0;
}

std::string TrackSummary::class_list() const {
  std::string s;
  for (const ClassConfig& c : classes) s += fmt::format("{}{}", s.empty() ? "" : ",", c.object_class.name);
  return s;
}

std::string TrackSummary::to_json() const {
  const nlohmann::json j = {{"sequences", result.sequences.size()},
                            {"frames", result.frames},
                            {"tracks", result.tracks},
                            {"tracking_seconds", result.tracking_seconds},
                            {"fps", fps()},
                            {"total_seconds", total_seconds},
                            {"preset", preset},
                            {"classes", class_list()},
                            {"threads", threads}};
  return j.dump(2) + "\n";
}

void DetectionTally::add(const SequenceDetections& sequence, const std::vector<ClassConfig>& classes) {
  per_class.resize(classes.size());
  timestamps = timestamps || !sequence.timestamps.empty();
  // Every class in one pass over the detections (a Waymo run has millions).
  for (const io::FrameDetection& d : sequence.detections) {
    for (std::size_t i = 0; i < classes.size(); ++i) {
      if (d.detection.class_id != classes[i].object_class.id) continue;
      const TrackerConfig& k = classes[i].config;
      Class& c = per_class[i];
      ++c.n;
      const double score = d.detection.score;
      c.lo = std::min(c.lo, score);
      c.hi = std::max(c.hi, score);
      c.below_floor += score < k.score_floor;
      c.below_stage += score < k.two_stage_score;
      c.with_velocity += d.detection.velocity.has_value();
    }
  }
}

void DetectionTally::merge(const DetectionTally& other) {
  per_class.resize(std::max(per_class.size(), other.per_class.size()));
  for (std::size_t i = 0; i < other.per_class.size(); ++i) {
    Class& c = per_class[i];
    const Class& o = other.per_class[i];
    c.n += o.n;
    c.below_floor += o.below_floor;
    c.below_stage += o.below_stage;
    c.with_velocity += o.with_velocity;
    c.lo = std::min(c.lo, o.lo);
    c.hi = std::max(c.hi, o.hi);
  }
  timestamps = timestamps || other.timestamps;
}

std::vector<std::string> setting_warnings(const std::vector<SequenceDetections>& sequences,
                                          const std::vector<ClassConfig>& classes,
                                          const Preset& preset) {
  DetectionTally tally;
  tally.per_class.resize(classes.size());
  for (const SequenceDetections& s : sequences) tally.add(s, classes);
  return setting_warnings(tally, classes, preset);
}

std::vector<std::string> setting_warnings(const DetectionTally& tally,
                                          const std::vector<ClassConfig>& classes,
                                          const Preset& preset) {
  if (tally.per_class.size() != classes.size() && !tally.per_class.empty()) {
    throw std::invalid_argument(
        fmt::format("a tally of {} classes for a run of {}", tally.per_class.size(), classes.size()));
  }
  std::vector<std::string> out;
  const std::string scale =
      preset.score_scale.empty() ? std::string() : fmt::format(" ({} assumes {})", preset.name, preset.score_scale);
  const bool timestamps = tally.timestamps;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const ClassConfig& c = classes[i];
    const TrackerConfig& k = c.config;
    const DetectionTally::Class none;
    const auto [n, below_floor, below_stage, with_velocity, lo, hi] =
        tally.per_class.empty() ? none : tally.per_class[i];
    const std::string_view name = c.object_class.name;
    if (n > 0 && std::isfinite(k.score_floor) && (below_floor == n || below_floor == 0)) {
      out.push_back(fmt::format("{}: score_floor {} {} of its {} detections (scores {:.3g}..{:.3g}){}", name,
                                k.score_floor, below_floor == n ? "drops every one" : "drops none", n, lo, hi, scale));
    }
    if (n > 0 && std::isfinite(k.two_stage_score) && (below_stage == n || below_stage == 0)) {
      out.push_back(fmt::format(
          "{}: two_stage_score {} puts every one of its {} detections (scores {:.3g}..{:.3g}) in the {} stage{}{}",
          name, k.two_stage_score, n, lo, hi, below_stage == n ? "second" : "first",
          below_stage == n ? ", which starts no track: no track will be reported" : "", scale));
    }
    if (k.time_aware && !timestamps) {
      out.push_back(
          fmt::format("{}: time_aware has no timestamps to use (these files carry none): every frame is "
                      "one step of the motion model",
                      name));
    }
    if (k.detection_velocity && n > 0 && with_velocity == 0) {
      out.push_back(
          fmt::format("{}: detection_velocity has no velocity to fuse: none of its {} detections has one", name, n));
    }
  }
  return out;
}

namespace {

/// Whether `r` asks for poses, its pose arguments checked (std::invalid_argument).
bool asks_for_poses(const TrackRequest& r) {
  if (r.poses && r.oxts) throw std::invalid_argument("give poses or oxts, not both");
  if (r.oxts && !r.calib) throw std::invalid_argument("oxts poses need the calibration folder (calib)");
  if (r.calib && !r.oxts) throw std::invalid_argument("a calibration folder is only used with oxts");
  if (r.compat == "ab3dmot-2022" && r.poses) {
    throw std::invalid_argument(
        "compat ab3dmot-2022 compensates the ego's motion the release's way, from oxts: give oxts and calib, not "
        "pose files");
  }
  return r.poses || r.oxts;
}

}  // namespace

void attach_poses(SequenceDetections& seq, const TrackRequest& r) {
  if (!asks_for_poses(r)) return;
  const bool release_2022 = r.compat == "ab3dmot-2022";
  const std::filesystem::path file = (r.poses ? *r.poses : *r.oxts) / (seq.name + ".txt");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw io::ParseError(file.string(), 0, 0, fmt::format("missing: no pose file for sequence {}", seq.name));
  }
  std::size_t count = 0;
  if (r.poses) {
    seq.poses = io::read_poses(file.string());
    count = seq.poses.size();
  } else if (release_2022) {
    seq.centre_motion = io::read_ab3dmot_2022_centre_motion(file.string(), (*r.calib / (seq.name + ".txt")).string());
    count = seq.centre_motion.size();
  } else {
    seq.poses = io::read_oxts_poses(file.string(), (*r.calib / (seq.name + ".txt")).string());
    count = seq.poses.size();
  }
  const std::size_t needed =
      std::max(seq.detections.empty() ? 0 : static_cast<std::size_t>(seq.detections.back().frame) + 1,
               static_cast<std::size_t>(std::max(seq.end_frame, 0)));
  if (count < needed) {
    throw io::ParseError(
        file.string(), 0, 0,
        fmt::format(
            "{} poses, but sequence {} {} up to frame {}", count, seq.name,
            seq.end_frame > 0 && static_cast<std::size_t>(seq.end_frame) == needed ? "has frames" : "has detections",
            needed - 1));
  }
  if (seq.end_frame <= seq.first_frame) {
    seq.first_frame = 0;
    seq.end_frame = static_cast<int>(count);
  }
}

void attach_poses(std::vector<SequenceDetections>& sequences, const TrackRequest& r) {
  if (!asks_for_poses(r)) return;
  for (SequenceDetections& seq : sequences) attach_poses(seq, r);
}

TrackSummary start_summary(const Preset& preset,
                           const std::vector<std::string>& classes,
                           const std::optional<Association>& association,
                           int threads) {
  if (threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", threads));
  TrackSummary s;
  s.preset = preset.name;
  s.classes = select_classes(preset, classes);
  if (association) {
    for (ClassConfig& c : s.classes) c.config.association = *association;
  }
  s.threads = threads;
  return s;
}

Preset resolve_dataset_preset(const std::optional<std::string>& preset_name,
                              const std::optional<std::filesystem::path>& config,
                              const Dataset& dataset,
                              std::string_view default_preset,
                              std::string_view dataset_title) {
  Preset preset = resolve_preset(
      config ? std::nullopt : std::optional<std::string>(preset_name.value_or(std::string(default_preset))), config);
  if (preset.dataset != &dataset) {
    throw std::invalid_argument(
        fmt::format("preset {} is for {}, not {}", preset.name, preset.dataset->name, dataset_title));
  }
  return preset;
}

TrackSummary run_tracking(const TrackRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (r.threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", r.threads));
  if (r.compat &&
      std::find(std::begin(kTrackCompatModes), std::end(kTrackCompatModes), *r.compat) == std::end(kTrackCompatModes)) {
    throw std::invalid_argument(fmt::format("unknown compat mode \"{}\" (known: ab3dmot-2022)", *r.compat));
  }
  const Preset preset = resolve_preset(r.preset, r.config);
  TrackSummary s = start_summary(preset, r.classes, r.association, r.threads);
  {
    std::vector<std::filesystem::path> inputs = r.detections;
    for (const auto& p : {r.config, r.seqmap, r.poses, r.oxts, r.calib}) {
      if (p) inputs.push_back(*p);
    }
    io::refuse_overwriting_inputs("the results folder", r.out / "data", inputs);
  }
  std::optional<std::vector<io::SeqmapEntry>> seqmap;
  if (r.seqmap) seqmap = io::read_seqmap(r.seqmap->string());
  const std::vector<DetectionSource> sources = list_detection_folders(r.detections, seqmap);
  (void)asks_for_poses(r);  // a bad combination is refused before anything is read
  TrackRunOptions options;
  options.classes = s.classes;
  options.threads = r.threads;
  if (r.compat == "ab3dmot-2022") {
    options.frame_range = FrameRange::kSequence;
    options.id_order = IdOrder::kClassMajor;
  }
  // Each sequence is read, given its poses and tallied on the worker that tracks it, then dropped: the run
  // holds one sequence's detections a worker, not all of them. Every input is still checked before anything
  // is written, and the error reported is that of the first sequence by name, as a serial run reports it.
  std::vector<std::uintmax_t> bytes(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) bytes[i] = sources[i].bytes;
  // Each sequence's result file is written aside as soon as its IDs are final, and its rows dropped; the files
  // are put in place together once every sequence is tracked.
  std::vector<DetectionTally> tallies(sources.size());
  KittiResultsWriter results(r.out, s.classes, sources.size());
  s.result = track_sequences_as_read(
      sources.size(), bytes,
      [&](std::size_t i) {
        SequenceDetections seq = read_detection_source(sources[i], *preset.dataset);
        attach_poses(seq, r);
        return seq;
      },
      [&](std::size_t i, const SequenceDetections& seq) { tallies[i].add(seq, s.classes); }, options,
      [&](std::size_t i, SequenceTracks& tracks) {
        results.write(i, tracks);
        std::vector<TrackedObject>().swap(tracks.objects);
      });
  results.commit();
  DetectionTally tally;
  tally.per_class.resize(s.classes.size());
  for (const DetectionTally& t : tallies) tally.merge(t);
  s.warnings = setting_warnings(tally, s.classes, preset);
  s.total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace mot3d
