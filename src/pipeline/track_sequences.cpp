#include "mot3d/pipeline/track_sequences.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include <fmt/format.h>

#include "mot3d/detail/parallel_for.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/track/smoother.hpp"

namespace mot3d {
namespace fs = std::filesystem;

SequenceDetections read_detection_source(const DetectionSource& source, const Dataset& dataset) {
  SequenceDetections seq;
  seq.name = source.name;
  const io::SeqmapEntry* range = source.range ? &*source.range : nullptr;
  if (range != nullptr) {
    seq.first_frame = range->first_frame;
    seq.end_frame = range->last_frame_plus_one;
  }
  for (const fs::path& p : source.files) {
    std::vector<io::FrameDetection> dets = io::read_ab3dmot_detections(p.string(), dataset);
    if (range != nullptr) {
      for (std::size_t i = 0; i < dets.size(); ++i) {
        if (dets[i].frame < range->first_frame || dets[i].frame >= range->last_frame_plus_one) {
          throw io::ParseError(
              p.string(), dets[i].line, 1,
              fmt::format("frame {} is outside the seqmap's range {}..{} for sequence {}", dets[i].frame,
                          range->first_frame, range->last_frame_plus_one - 1, source.name));
        }
      }
    }
    if (seq.detections.empty()) {
      seq.detections = std::move(dets);
    } else {
      std::vector<io::FrameDetection> merged;
      merged.reserve(seq.detections.size() + dets.size());
      std::merge(seq.detections.begin(), seq.detections.end(), dets.begin(), dets.end(), std::back_inserter(merged),
                 [](const auto& a, const auto& b) { return a.frame < b.frame; });
      seq.detections = std::move(merged);
    }
  }
  return seq;
}

std::vector<DetectionSource> list_detection_folders(const std::vector<fs::path>& folders,
                                                    const std::optional<std::vector<io::SeqmapEntry>>& seqmap) {
  if (folders.empty()) throw io::ParseError("<detections>", 0, 0, "no detection folder given");
  // sequence name -> files holding it, in folder order
  std::map<std::string, std::vector<fs::path>> files;
  std::vector<fs::path> seen;
  for (const fs::path& dir : folders) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw io::ParseError(dir.string(), 0, 0, "not a folder of detection files");
    const fs::path canonical = fs::weakly_canonical(dir, ec);
    if (std::find(seen.begin(), seen.end(), canonical) != seen.end()) {
      throw io::ParseError(dir.string(), 0, 0, "detection folder given twice (its detections would count twice)");
    }
    seen.push_back(canonical);
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".txt") files[e.path().stem().string()].push_back(e.path());
    }
    if (ec) throw io::ParseError(dir.string(), 0, 0, fmt::format("cannot list folder: {}", ec.message()));
  }
  for (auto& [name, paths] : files) std::sort(paths.begin(), paths.end());

  std::vector<DetectionSource> out;
  if (seqmap) {
    for (const io::SeqmapEntry& e : *seqmap) {
      if (!files.contains(e.name)) {
        throw io::ParseError((folders.front() / (e.name + ".txt")).string(), 0, 0,
                             "missing: the seqmap lists this sequence but no folder has its detection file");
      }
      out.push_back({e.name, files.at(e.name), e, 0});
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  } else {
    for (auto& [name, paths] : files) out.push_back({name, std::move(paths), std::nullopt, 0});
    if (out.empty()) throw io::ParseError(folders.front().string(), 0, 0, "no detection files (*.txt) found");
  }
  for (DetectionSource& s : out) {
    for (const fs::path& p : s.files) {
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(p, ec);
      if (!ec) s.bytes += size;
    }
  }
  return out;
}

std::vector<SequenceDetections> read_detection_folders(const std::vector<fs::path>& folders,
                                                       const Dataset& dataset,
                                                       const std::optional<std::vector<io::SeqmapEntry>>& seqmap,
                                                       int threads) {
  if (threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", threads));
  const std::vector<DetectionSource> sources = list_detection_folders(folders, seqmap);
  // Each sequence read on its own (its files merged frame by frame), largest first so no worker is left
  // with a big file at the end.
  std::vector<std::uintmax_t> bytes(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) bytes[i] = sources[i].bytes;
  const std::vector<std::size_t> order = detail::largest_first(bytes);
  std::vector<SequenceDetections> out(sources.size());
  detail::parallel_for(order, threads,
                       [&] { return [&](std::size_t i) { out[i] = read_detection_source(sources[i], dataset); }; });
  return out;
}

namespace {

/// Tracks one sequence with local IDs (1, 2, ... per class) on `trackers` (one per class, each reset here:
/// a worker keeps its trackers from sequence to sequence, so their buffers and gain memo stay warm, which
/// changes nothing in the tracks). Counts, per class, the tracks started and the distinct tracks reported.
struct ClassCounts {
  std::vector<std::int64_t> started;
  std::vector<std::int64_t> reported;
};

/// A sequence's per-class ID offsets when IDs run sequence-major: from `offset` (the tracks started in the
/// sequences before it) class after class; `offset` moves past the sequence's. The one rule both the
/// frontier of track_sequences_as_read and the numbering after the tracking follow.
std::vector<std::int64_t> sequence_major_offsets(const ClassCounts& counts, std::int64_t& offset) {
  std::vector<std::int64_t> base(counts.started.size());
  for (std::size_t c = 0; c < base.size(); ++c) {
    base[c] = offset;
    offset += counts.started[c];
  }
  return base;
}

ClassCounts track_one(const SequenceDetections& in,
                      const TrackRunOptions& options,
                      std::vector<Tracker>& trackers,
                      SequenceTracks& out) {
  const std::vector<ClassConfig>& classes = options.classes;
  out.name = in.name;
  for (Tracker& t : trackers) t.reset(1);
  ClassCounts counts{std::vector<std::int64_t>(classes.size(), 0), std::vector<std::int64_t>(classes.size(), 0)};
  if (!in.poses.empty() && !in.centre_motion.empty()) {
    throw std::invalid_argument(fmt::format("sequence {}: poses and centre motions, give one", in.name));
  }
  const bool whole_sequence = options.frame_range == FrameRange::kSequence;
  if (whole_sequence) {
    if (in.end_frame <= in.first_frame) {
      throw std::invalid_argument(fmt::format(
          "sequence {}: tracking every frame of the sequence needs its frame range (a seqmap, or poses)", in.name));
    }
    if (!in.detections.empty() &&
        (in.detections.front().frame < in.first_frame || in.detections.back().frame >= in.end_frame)) {
      throw std::invalid_argument(fmt::format("sequence {}: detections from frame {} to {}, outside its frames {}..{}",
                                              in.name, in.detections.front().frame, in.detections.back().frame,
                                              in.first_frame, in.end_frame - 1));
    }
  }
  if (in.detections.empty()) return counts;
  const int first = whole_sequence ? in.first_frame : in.detections.front().frame;
  const int last = whole_sequence ? in.end_frame - 1 : in.detections.back().frame;
  const auto frames_needed = static_cast<std::size_t>(last) + 1;
  for (const auto& [what, size] : {std::pair{"timestamps", in.timestamps.size()},
                                   {"poses", in.poses.size()},
                                   {"centre motions", in.centre_motion.size()}}) {
    if (size != 0 && size < frames_needed) {
      throw std::invalid_argument(
          fmt::format("sequence {}: {} for {} frames, but it is tracked up to frame {}", in.name, what, size, last));
    }
  }
  out.first_frame = first;
  out.frames = last - first + 1;
  // Each class's tracker runs from that class's first to its last detection frame (or over the whole
  // sequence), as a run of that class alone would (AB3DMOT tracks one class per run): its frame count, and so
  // its warm-up output rule, must not depend on which other classes share the run.
  constexpr int kNone = std::numeric_limits<int>::max();
  std::vector<int> class_first(classes.size(), kNone), class_last(classes.size(), -1);
  for (const io::FrameDetection& fd : in.detections) {
    for (std::size_t c = 0; c < classes.size(); ++c) {
      if (classes[c].object_class.id != fd.detection.class_id) continue;
      class_first[c] = std::min(class_first[c], fd.frame);
      class_last[c] = std::max(class_last[c], fd.frame);
    }
  }
  if (whole_sequence) {
    for (std::size_t c = 0; c < classes.size(); ++c) {
      if (class_last[c] < 0) continue;  // no detection: the release skips the file, so no tracker runs
      class_first[c] = first;
      class_last[c] = last;
    }
  }
  // The offline mode: each smoothed class's tracks, frame by frame from birth (by local ID), for the
  // smoother once the sequence is done.
  struct Life {
    int birth = 0;
    std::vector<SmootherFrame> frames;
  };
  std::vector<std::unordered_map<std::int64_t, Life>> lives(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    if (classes[c].config.offline_smoothing && !in.centre_motion.empty()) {
      throw std::invalid_argument(fmt::format(
          "class {}: offline_smoothing smooths under mot3d's ego compensation, not the 2022 release's centre motion",
          classes[c].object_class.name));
    }
  }
  std::vector<std::vector<Detection>> per_class(classes.size());
  // Reported tracks (coasting ones included) rarely outnumber the detections by a quarter: one allocation,
  // no regrowth copying (capacity never written costs no memory).
  out.objects.reserve(in.detections.size() + in.detections.size() / 4 + 64);
  std::size_t k = 0;
  for (int frame = first; frame <= last; ++frame) {
    for (auto& v : per_class) v.clear();
    for (; k < in.detections.size() && in.detections[k].frame == frame; ++k) {
      const Detection& d = in.detections[k].detection;
      for (std::size_t c = 0; c < classes.size(); ++c) {
        if (classes[c].object_class.id == d.class_id) per_class[c].push_back(d);
      }
    }
    FrameContext context;
    if (!in.timestamps.empty()) context.timestamp = in.timestamps[static_cast<std::size_t>(frame)];
    for (std::size_t c = 0; c < classes.size(); ++c) {
      if (frame < class_first[c] || frame > class_last[c]) continue;
      // The ego's motion since the tracker's previous frame (none on its first: it has no tracks yet).
      context.ego_motion.reset();
      context.centre_motion.reset();
      if (frame > class_first[c]) {
        const auto f = static_cast<std::size_t>(frame);
        if (!in.poses.empty()) context.ego_motion = in.poses[f].inverse() * in.poses[f - 1];
        if (!in.centre_motion.empty()) context.centre_motion = in.centre_motion[f];
      }
      for (const Track& t : trackers[c].update(per_class[c], context)) {
        out.objects.push_back(TrackedObject::of(frame, static_cast<int>(c), t));
      }
      if (!classes[c].config.offline_smoothing) continue;
      const TrackerConfig& config = classes[c].config;
      double step = 1.0;
      if (config.time_aware && !in.timestamps.empty() && frame > class_first[c]) {
        const auto f = static_cast<std::size_t>(frame);
        step = (in.timestamps[f] - in.timestamps[f - 1]) / config.frame_period;
      }
      for (const Track& t : trackers[c].live_tracks()) {
        Life& life = lives[c][t.id];
        if (life.frames.empty()) life.birth = frame;
        SmootherFrame& f = life.frames.emplace_back();
        if (t.time_since_update == 0)
          f.measurement = Eigen::Vector3d(t.detection.box.x, t.detection.box.y, t.detection.box.z);
        f.step = step;
        f.ego_motion = context.ego_motion;
      }
    }
  }
  for (std::size_t c = 0; c < classes.size(); ++c) {
    if (lives[c].empty()) continue;
    std::unordered_map<std::int64_t, std::vector<Eigen::Vector3d>> smoothed;
    for (const auto& [id, life] : lives[c]) smoothed.emplace(id, smooth_centres(life.frames, classes[c].config.noise));
    for (TrackedObject& o : out.objects) {
      if (o.class_index != static_cast<int>(c)) continue;
      const Eigen::Vector3d& p = smoothed.at(o.id).at(static_cast<std::size_t>(o.frame - lives[c].at(o.id).birth));
      o.box.x = p.x();
      o.box.y = p.y();
      o.box.z = p.z();
    }
  }
  // Local IDs run 1..started, so one flag an ID counts the distinct ones reported.
  std::vector<std::vector<char>> seen(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    counts.started[c] = trackers[c].next_id() - 1;
    seen[c].assign(static_cast<std::size_t>(counts.started[c]) + 1, 0);
  }
  for (const TrackedObject& o : out.objects) {
    char& flag = seen[static_cast<std::size_t>(o.class_index)][static_cast<std::size_t>(o.id)];
    counts.reported[static_cast<std::size_t>(o.class_index)] += flag == 0;
    flag = 1;
  }
  return counts;
}

/// The tracking of count sequences, whatever their source: the worker that takes sequence i gets it from
/// get(i, scratch) (a sequence held elsewhere, or one read into the worker's `scratch`) and calls
/// done(i, scratch) once it is tracked. With `busiest`, tracking_seconds is the busiest worker's time in the
/// trackers; else the wall time of the whole tracking. `final` as track_sequences_as_read's.
template <typename Get, typename Done>
TrackRunResult track_all(std::size_t count,
                         std::span<const std::uintmax_t> weight,
                         Get&& get,
                         Done&& done,
                         const TrackRunOptions& options,
                         bool busiest,
                         const std::function<void(std::size_t, SequenceTracks&)>& final = {}) {
  if (options.classes.empty()) throw std::invalid_argument("no class to track");
  if (options.threads < 1)
    throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", options.threads));
  for (const ClassConfig& c : options.classes) validate(c.config);

  using Clock = std::chrono::steady_clock;
  TrackRunResult result;
  result.sequences.resize(count);
  std::vector<ClassCounts> counts(count);
  const auto t0 = Clock::now();
  // Heaviest first: a long sequence started last would leave the other workers idle. Results land by index,
  // so the order of work changes nothing in them.
  // One worker takes them in index order, which lets the frontier below pass each as soon as it is tracked.
  std::vector<std::size_t> order(count);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (options.threads > 1) order = detail::largest_first(weight);
  std::vector<Clock::duration> busy(static_cast<std::size_t>(options.threads), Clock::duration::zero());
  std::atomic<std::size_t> workers{0};
  // Sequence-major IDs are final for a sequence once every sequence before it is tracked: the frontier moves
  // over the tracked ones in index order, giving each its IDs' offset (what the numbering below gives it).
  const bool early = final && options.id_order == IdOrder::kSequenceMajor;
  std::mutex frontier_mutex;
  std::size_t frontier = 0;
  std::int64_t frontier_offset = 0;
  std::vector<char> tracked(count, 0);
  const auto advance = [&](std::size_t i) {
    std::vector<std::pair<std::size_t, std::vector<std::int64_t>>> ready;
    {
      const std::lock_guard lock(frontier_mutex);
      tracked[i] = 1;
      for (; frontier < count && tracked[frontier] != 0; ++frontier) {
        ready.emplace_back(frontier, sequence_major_offsets(counts[frontier], frontier_offset));
      }
    }
    // Outside the lock: each sequence is made final by the one worker that moved the frontier past it.
    for (const auto& [k, base] : ready) {
      for (TrackedObject& o : result.sequences[k].objects) o.id += base[static_cast<std::size_t>(o.class_index)];
      final(k, result.sequences[k]);
    }
  };
  detail::parallel_for(order, options.threads, [&] {
    std::vector<Tracker> trackers;
    trackers.reserve(options.classes.size());
    for (const ClassConfig& c : options.classes) trackers.emplace_back(c.config, 1);
    Clock::duration& mine = busy[workers++];
    return [&, trackers = std::move(trackers), scratch = SequenceDetections()](std::size_t i) mutable {
      const SequenceDetections& in = get(i, scratch);
      // Built apart and moved in: neighbouring results share cache lines, and a worker appending to its
      // vector would keep stealing them from the other workers.
      SequenceTracks tracks;
      const auto start = Clock::now();
      counts[i] = track_one(in, options, trackers, tracks);
      mine += Clock::now() - start;
      result.sequences[i] = std::move(tracks);
      done(i, scratch);
      if (early) advance(i);
    };
  });
  result.tracking_seconds =
      std::chrono::duration<double>(busiest ? *std::max_element(busy.begin(), busy.end()) : Clock::now() - t0).count();

  // Run-wide IDs: offset each (sequence, class) block by the tracks started before it in options.id_order.
  // The blocks' IDs are disjoint, so the distinct tracks of the run are the sum of each block's.
  std::int64_t offset = 0;
  std::vector<std::vector<std::int64_t>> base(count, std::vector<std::int64_t>(options.classes.size()));
  if (options.id_order == IdOrder::kClassMajor) {
    for (std::size_t c = 0; c < options.classes.size(); ++c) {
      for (std::size_t i = 0; i < count; ++i) {
        base[i][c] = offset;
        offset += counts[i].started[c];
      }
    }
  } else {
    for (std::size_t i = 0; i < count; ++i) base[i] = sequence_major_offsets(counts[i], offset);
  }
  for (std::size_t i = 0; i < count; ++i) {
    for (std::size_t c = 0; c < options.classes.size(); ++c) {
      result.sequences[i].ids_used += counts[i].started[c];
      result.tracks += counts[i].reported[c];
    }
  }
  for (const SequenceTracks& s : result.sequences) result.frames += s.frames;
  if (early) return result;  // every sequence was made final as the frontier passed it
  detail::parallel_for(order, options.threads, [&] {
    return [&](std::size_t i) {
      for (TrackedObject& o : result.sequences[i].objects) {
        o.id += base[i][static_cast<std::size_t>(o.class_index)];
      }
      if (final) final(i, result.sequences[i]);
    };
  });
  return result;
}

/// Each sequence's detection count: the weight of its work.
std::vector<std::uintmax_t> detection_counts(const std::vector<SequenceDetections>& sequences) {
  std::vector<std::uintmax_t> sizes(sequences.size());
  for (std::size_t i = 0; i < sequences.size(); ++i) sizes[i] = sequences[i].detections.size();
  return sizes;
}

}  // namespace

TrackRunResult track_sequences(const std::vector<SequenceDetections>& sequences, const TrackRunOptions& options) {
  return track_all(
      sequences.size(), detection_counts(sequences),
      [&](std::size_t i, SequenceDetections&) -> const SequenceDetections& { return sequences[i]; },
      [](std::size_t, SequenceDetections&) {}, options, false);
}

TrackRunResult track_sequences_releasing(std::vector<SequenceDetections>& sequences, const TrackRunOptions& options) {
  // Each worker touches its own sequence's detections alone.
  return track_all(
      sequences.size(), detection_counts(sequences),
      [&](std::size_t i, SequenceDetections&) -> const SequenceDetections& { return sequences[i]; },
      [&](std::size_t i, SequenceDetections&) { std::vector<io::FrameDetection>().swap(sequences[i].detections); },
      options, false);
}

TrackRunResult track_sequences_as_read(std::size_t count,
                                       std::span<const std::uintmax_t> weight,
                                       const std::function<SequenceDetections(std::size_t)>& load,
                                       const std::function<void(std::size_t, const SequenceDetections&)>& seen,
                                       const TrackRunOptions& options,
                                       const std::function<void(std::size_t, SequenceTracks&)>& final) {
  if (weight.size() != count) {
    throw std::invalid_argument(fmt::format("{} weights for {} sequences", weight.size(), count));
  }
  return track_all(
      count, weight,
      [&](std::size_t i, SequenceDetections& scratch) -> const SequenceDetections& {
        scratch = load(i);
        seen(i, scratch);
        return scratch;
      },
      // The sequence's detections go now, and their memory serves the next sequence read.
      [](std::size_t, SequenceDetections& scratch) { scratch = SequenceDetections(); }, options, true, final);
}

namespace {

void format_into(fmt::memory_buffer& buf, const SequenceTracks& sequence, const std::vector<ClassConfig>& classes) {
  buf.clear();
  buf.reserve(sequence.objects.size() * 160);  // a row is about 150 bytes: no regrowth copies
  for (const TrackedObject& o : sequence.objects) {
    io::append_kitti_result(buf, o.frame, o.id, classes.at(o.class_index).object_class.name, o.box, o.score, o.alpha,
                            o.bbox_2d);
  }
}

}  // namespace

std::string format_kitti_results(const SequenceTracks& sequence, const std::vector<ClassConfig>& classes) {
  fmt::memory_buffer buf;
  format_into(buf, sequence, classes);
  return fmt::to_string(buf);
}

KittiResultsWriter::KittiResultsWriter(fs::path out_dir, std::vector<ClassConfig> classes, std::size_t count)
    : data_dir_(out_dir / "data"), classes_(std::move(classes)), files_(count) {
  // The folders that are not there yet: a run that fails removes them again, as it found them.
  std::error_code ec;
  for (fs::path d = data_dir_; !d.empty() && !fs::exists(d, ec); d = d.parent_path()) {
    created_.push_back(d);
    if (d == d.parent_path()) break;
  }
}

KittiResultsWriter::~KittiResultsWriter() {
  if (committed_) return;
  files_.clear();  // each removes its file written aside
  std::error_code ignored;
  for (const fs::path& d : created_) fs::remove(d, ignored);  // an empty folder only
}

void KittiResultsWriter::write(std::size_t i, const SequenceTracks& sequence) {
  fmt::memory_buffer buf;
  format_into(buf, sequence, classes_);
  auto file = std::make_unique<io::AtomicFileWriter>(data_dir_ / (sequence.name + ".txt"));
  file->write(std::string_view(buf.data(), buf.size()));
  file->close();
  files_.at(i) = std::move(file);
}

void KittiResultsWriter::commit() {
  for (std::unique_ptr<io::AtomicFileWriter>& f : files_) {
    if (f) f->commit();
  }
  committed_ = true;
}

void write_kitti_results(const TrackRunResult& result,
                         const std::vector<ClassConfig>& classes,
                         const fs::path& out_dir,
                         int threads) {
  if (threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", threads));
  std::vector<std::uintmax_t> sizes(result.sequences.size());
  for (std::size_t i = 0; i < sizes.size(); ++i) sizes[i] = result.sequences[i].objects.size();
  const std::vector<std::size_t> order = detail::largest_first(sizes);
  detail::parallel_for(order, threads, [&] {
    return [&, buf = fmt::memory_buffer()](std::size_t i) mutable {  // written from in place: no copy of the text
      const SequenceTracks& s = result.sequences[i];
      format_into(buf, s, classes);
      io::write_file_atomic(out_dir / "data" / (s.name + ".txt"), std::string_view(buf.data(), buf.size()));
    };
  });
}

}  // namespace mot3d
