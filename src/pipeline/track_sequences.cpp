#include "mot3d/pipeline/track_sequences.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <thread>
#include <unordered_set>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d {
namespace fs = std::filesystem;

std::vector<SequenceDetections> read_detection_folders(const std::vector<fs::path>& folders,
                                                       const Dataset& dataset,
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

  std::vector<std::pair<std::string, const io::SeqmapEntry*>> wanted;
  if (seqmap) {
    for (const io::SeqmapEntry& e : *seqmap) {
      if (!files.contains(e.name)) {
        throw io::ParseError((folders.front() / (e.name + ".txt")).string(), 0, 0,
                             "missing: the seqmap lists this sequence but no folder has its detection file");
      }
      wanted.emplace_back(e.name, &e);
    }
    std::sort(wanted.begin(), wanted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  } else {
    for (const auto& [name, paths] : files) wanted.emplace_back(name, nullptr);
    if (wanted.empty()) throw io::ParseError(folders.front().string(), 0, 0, "no detection files (*.txt) found");
  }

  std::vector<SequenceDetections> out;
  out.reserve(wanted.size());
  for (const auto& [name, range] : wanted) {
    SequenceDetections seq{name, {}};
    for (const fs::path& p : files.at(name)) {
      std::vector<io::FrameDetection> dets = io::read_ab3dmot_detections(p.string(), dataset);
      if (range != nullptr) {
        for (std::size_t i = 0; i < dets.size(); ++i) {
          if (dets[i].frame < range->first_frame || dets[i].frame >= range->last_frame_plus_one) {
            throw io::ParseError(p.string(), dets[i].line, 1,
                                 fmt::format("frame {} is outside the seqmap's range {}..{} for sequence {}",
                                             dets[i].frame, range->first_frame, range->last_frame_plus_one - 1, name));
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
    out.push_back(std::move(seq));
  }
  return out;
}

namespace {

/// Tracks one sequence with local IDs (1, 2, ... per class); returns the tracks each class started.
std::vector<std::int64_t> track_one(const SequenceDetections& in,
                                    const std::vector<ClassConfig>& classes,
                                    SequenceTracks& out) {
  out.name = in.name;
  std::vector<Tracker> trackers;
  trackers.reserve(classes.size());
  for (const ClassConfig& c : classes) trackers.emplace_back(c.config, 1);
  std::vector<std::int64_t> started(classes.size(), 0);
  if (in.detections.empty()) return started;
  const int first = in.detections.front().frame;
  const int last = in.detections.back().frame;
  out.first_frame = first;
  out.frames = last - first + 1;
  // Each class's tracker runs from that class's first to its last detection frame, as a run of that class
  // alone would (AB3DMOT tracks one class per run): its frame count, and so its warm-up output rule, must
  // not depend on which other classes share the run.
  constexpr int kNone = std::numeric_limits<int>::max();
  std::vector<int> class_first(classes.size(), kNone), class_last(classes.size(), -1);
  for (const io::FrameDetection& fd : in.detections) {
    for (std::size_t c = 0; c < classes.size(); ++c) {
      if (classes[c].object_class.id != fd.detection.class_id) continue;
      class_first[c] = std::min(class_first[c], fd.frame);
      class_last[c] = std::max(class_last[c], fd.frame);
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
    for (std::size_t c = 0; c < classes.size(); ++c) {
      if (frame < class_first[c] || frame > class_last[c]) continue;
      for (const Track& t : trackers[c].update(per_class[c])) {
        out.objects.push_back(TrackedObject{frame, t.id, static_cast<int>(c), t});
      }
    }
  }
  for (std::size_t c = 0; c < classes.size(); ++c) started[c] = trackers[c].next_id() - 1;
  return started;
}

}  // namespace

TrackRunResult track_sequences(const std::vector<SequenceDetections>& sequences, const TrackRunOptions& options) {
  if (options.classes.empty()) throw std::invalid_argument("no class to track");
  if (options.threads < 1)
    throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", options.threads));
  for (const ClassConfig& c : options.classes) validate(c.config);

  TrackRunResult result;
  result.sequences.resize(sequences.size());
  std::vector<std::vector<std::int64_t>> started(sequences.size());
  const auto t0 = std::chrono::steady_clock::now();
  // Longest first (by detections): a long sequence started last would leave the other workers idle.
  // Results land by index, so the order of work changes nothing in them.
  std::vector<std::size_t> order(sequences.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return sequences[a].detections.size() > sequences[b].detections.size();
  });
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t k = next++; k < order.size(); k = next++) {
      const std::size_t i = order[k];
      // Built apart and moved in: neighbouring results share cache lines, and a worker appending to its
      // vector would keep stealing them from the other workers.
      SequenceTracks tracks;
      started[i] = track_one(sequences[i], options.classes, tracks);
      result.sequences[i] = std::move(tracks);
    }
  };
  const int n_threads =
      static_cast<int>(std::min<std::size_t>(options.threads, std::max<std::size_t>(1, sequences.size())));
  if (n_threads == 1) {
    work();
  } else {
    std::vector<std::jthread> pool;
    for (int t = 0; t < n_threads; ++t) pool.emplace_back(work);
  }
  result.tracking_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // Run-wide IDs: offset each (sequence, class) block by the tracks started before it.
  std::int64_t offset = 0;
  std::unordered_set<std::int64_t> ids;
  for (std::size_t i = 0; i < sequences.size(); ++i) {
    std::vector<std::int64_t> base(options.classes.size());
    for (std::size_t c = 0; c < options.classes.size(); ++c) {
      base[c] = offset;
      offset += started[i][c];
      result.sequences[i].ids_used += started[i][c];
    }
    for (TrackedObject& o : result.sequences[i].objects) {
      o.id += base[o.class_index];
      o.track.id = o.id;
      ids.insert(o.id);
    }
    result.frames += result.sequences[i].frames;
  }
  result.tracks = static_cast<std::int64_t>(ids.size());
  return result;
}

namespace {

void format_into(fmt::memory_buffer& buf, const SequenceTracks& sequence, const std::vector<ClassConfig>& classes) {
  buf.clear();
  buf.reserve(sequence.objects.size() * 160);  // a row is about 150 bytes: no regrowth copies
  for (const TrackedObject& o : sequence.objects) {
    io::append_kitti_result(buf, o.frame, o.id, classes.at(o.class_index).object_class.name, o.track);
  }
}

}  // namespace

std::string format_kitti_results(const SequenceTracks& sequence, const std::vector<ClassConfig>& classes) {
  fmt::memory_buffer buf;
  format_into(buf, sequence, classes);
  return fmt::to_string(buf);
}

void write_kitti_results(const TrackRunResult& result,
                         const std::vector<ClassConfig>& classes,
                         const fs::path& out_dir) {
  fmt::memory_buffer buf;  // written from in place: no copy of a whole file's text
  for (const SequenceTracks& s : result.sequences) {
    format_into(buf, s, classes);
    io::write_file_atomic(out_dir / "data" / (s.name + ".txt"), std::string_view(buf.data(), buf.size()));
  }
}

}  // namespace mot3d
