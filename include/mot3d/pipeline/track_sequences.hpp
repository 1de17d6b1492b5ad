#pragma once
/// \file
/// Batch tracking of whole sequences: detection folders in, KITTI tracking results out. This is what
/// `mot3d track` and the Python module's track_sequences() run; it sits above io and track.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mot3d/geometry/rigid_transform.hpp"
#include "mot3d/io/detections.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/track/presets.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d {

namespace io {
class AtomicFileWriter;
}

/// All detections of one sequence, frames non-decreasing, with what its frames bring besides.
struct SequenceDetections {
  std::string name;
  std::vector<io::FrameDetection> detections;
  /// Empty, or the time of every frame 0..last (seconds): handed to the trackers (TrackerConfig::time_aware).
  std::vector<double> timestamps;
  /// Empty, or world_from_sensor of every frame 0..last: the trackers get the ego's motion between
  /// consecutive frames from it (FrameContext::ego_motion), and keep reporting in each frame's sensor frame.
  std::vector<RigidTransform> poses;
  /// Empty, or AB3DMOT 2022's ego compensation of every frame 0..last (io::read_ab3dmot_2022_centre_motion):
  /// handed to the trackers as FrameContext::centre_motion. At most one of poses and centre_motion.
  std::vector<AffineTransform> centre_motion;
  /// The sequence's frames, first..end-1, when known (the seqmap's range; else, once poses are attached,
  /// 0..poses-1): what FrameRange::kSequence tracks. end 0: unknown.
  int first_frame = 0;
  int end_frame = 0;
};

/// Reads the detection files of one or more folders (`<sequence>.txt` each). Files of the same sequence in
/// several folders (say one folder per class) are merged frame by frame. With a seqmap only its sequences
/// are read, each must have a file in at least one folder, and every frame must lie in its range.
/// Sequences come back sorted by name. ParseError for every bad input (missing folder, missing file,
/// malformed line, frame outside the seqmap). `threads` workers read sequences side by side; the result,
/// and the error reported when several files are bad (the first by sequence name), do not depend on it.
[[nodiscard]] std::vector<SequenceDetections> read_detection_folders(
    const std::vector<std::filesystem::path>& folders,
    const Dataset& dataset,
    const std::optional<std::vector<io::SeqmapEntry>>& seqmap,
    int threads = 1);

/// A sequence of detection folders, found but not yet read: its files, in folder order, and its seqmap range.
struct DetectionSource {
  std::string name;
  std::vector<std::filesystem::path> files;
  std::optional<io::SeqmapEntry> range;  ///< the seqmap's entry, when there is a seqmap
  std::uintmax_t bytes = 0;              ///< the files' size (the order of work: largest first)
};

/// read_detection_folders() before it reads: the sequences, sorted by name, with the same checks of the folders
/// and the seqmap (a file's own lines are read_detection_source's).
[[nodiscard]] std::vector<DetectionSource> list_detection_folders(
    const std::vector<std::filesystem::path>& folders, const std::optional<std::vector<io::SeqmapEntry>>& seqmap);

/// Reads one sequence of list_detection_folders(): its files merged frame by frame, each frame checked against
/// its range. ParseError for a bad line or a frame outside the range.
[[nodiscard]] SequenceDetections read_detection_source(const DetectionSource& source, const Dataset& dataset);

/// One reported track in one frame, with its run-wide ID: what the writers need of the Track that
/// Tracker::update reported, in half its size (a run holds every row of every sequence until they are
/// written, and on KITTI val Car the Track's own 320 bytes a row were 12 MB of fresh pages).
struct TrackedObject {
  int frame = 0;
  int class_index = 0;  ///< index into the run's class list
  std::int64_t id = 0;
  Box3D box;                                           ///< Track::box (offline_smoothing: the smoothed centre)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< Track::velocity, metres per frame
  double score = 0.0;                                  ///< Track::score
  // Of the detection most recently matched to the track (Track::detection):
  double alpha = -10.0;                           ///< its KITTI observation angle
  std::array<double, 4> bbox_2d{-1, -1, -1, -1};  ///< its image box
  std::int64_t tag = -1;                          ///< its Detection::tag
  int time_since_update = 0;                      ///< Track::time_since_update: 0 when matched in this frame
  TrackStatus status = TrackStatus::kTentative;   ///< Track::status

  /// The row of `track`, reported in `frame` by the tracker of class `class_index`.
  [[nodiscard]] static TrackedObject of(int frame, int class_index, const Track& track) noexcept {
    TrackedObject o;
    o.frame = frame;
    o.class_index = class_index;
    o.id = track.id;
    o.box = track.box;
    o.velocity = track.velocity;
    o.score = track.score;
    o.alpha = track.detection.alpha;
    o.bbox_2d = track.detection.bbox_2d;
    o.tag = track.detection.tag;
    o.time_since_update = track.time_since_update;
    o.status = track.status;
    return o;
  }
};

/// The tracks of one sequence, frame by frame (classes in the run's order within a frame).
struct SequenceTracks {
  std::string name;
  int first_frame = 0;        ///< first frame with a detection of any class (0 and frames 0 when there is none)
  int frames = 0;             ///< frames tracked: last - first + 1
  std::int64_t ids_used = 0;  ///< IDs allocated in this sequence (reported or not), all classes
  std::vector<TrackedObject> objects;
};

/// Which frames a class's tracker runs over in a sequence.
enum class FrameRange {
  /// From the class's first to its last detection in the sequence (frames without detections between
  /// included): a class's tracks do not depend on the sequence's length or its other classes, as in the
  /// AB3DMOT 2020 release. The default.
  kDetections,
  /// Every frame of the sequence (SequenceDetections::first_frame..end_frame-1), the warm-up counted from
  /// its first, and tracks coasting past the last detection reported: the AB3DMOT 2022 release's range.
  /// A class without detections in the sequence is not run.
  kSequence,
};

/// How a run's IDs follow one another.
enum class IdOrder {
  kSequenceMajor,  ///< sequence by sequence, the classes in order within each (one run of all classes)
  kClassMajor,     ///< class by class, the sequences in order within each (the 2022 release: a class a pass)
};

struct TrackRunOptions {
  std::vector<ClassConfig> classes;  ///< classes to track, in this order; detections of others are ignored
  int threads = 1;                   ///< worker threads (>= 1); results do not depend on it
  FrameRange frame_range = FrameRange::kDetections;
  IdOrder id_order = IdOrder::kSequenceMajor;
};

struct TrackRunResult {
  std::vector<SequenceTracks> sequences;
  std::int64_t frames = 0;        ///< frames tracked, all sequences
  std::int64_t tracks = 0;        ///< distinct track IDs reported
  double tracking_seconds = 0.0;  ///< wall time of the tracking alone (no file I/O)
};

/// Tracks every sequence with one Tracker per class over options.frame_range (by default from the class's
/// first to its last detection frame), so a class's tracks are the same whether it runs alone or with
/// others, as in AB3DMOT, which tracks one class per run. IDs are unique over the whole run and numbered as
/// if the sequences and classes ran one after another in options.id_order (so a run equals AB3DMOT's, whose
/// ID counter spans sequences), whatever the thread count. std::invalid_argument for kSequence on a
/// sequence whose range is unknown or does not hold its detections, and for poses or centre motions that
/// do not cover the frames tracked.
[[nodiscard]] TrackRunResult track_sequences(const std::vector<SequenceDetections>& sequences,
                                             const TrackRunOptions& options);

/// track_sequences() that frees each sequence's detections as soon as it is tracked (its name, poses and
/// the rest stay), so that a large run does not hold all its detections and all its tracks at once: the
/// tracks of the sequences done reuse the memory of their detections.
[[nodiscard]] TrackRunResult track_sequences_releasing(std::vector<SequenceDetections>& sequences,
                                                       const TrackRunOptions& options);

/// track_sequences() over `count` sequences that are read as they are tracked: the worker that takes sequence i
/// (heaviest `weight` first) gets it from load(i), hands it to seen(i, sequence) (a tally for the run's
/// warnings, say) and drops its detections once tracked, so that a run holds one sequence's detections a worker
/// rather than all of them, and reading overlaps tracking on several threads. `final(i, tracks)`, when given,
/// is called once for each sequence as soon as its rows carry their run-wide IDs (with IdOrder::kSequenceMajor
/// once every sequence before it is tracked, so its rows can be written and dropped while the run goes on;
/// with kClassMajor once all are); it may empty the rows (the result then keeps the sequence's counts). The
/// result equals track_sequences() over the loaded sequences; an error (of load, seen, final or the tracking)
/// is that of the lowest index. tracking_seconds is the busiest worker's time in the trackers alone.
[[nodiscard]] TrackRunResult track_sequences_as_read(
    std::size_t count,
    std::span<const std::uintmax_t> weight,
    const std::function<SequenceDetections(std::size_t)>& load,
    const std::function<void(std::size_t, const SequenceDetections&)>& seen,
    const TrackRunOptions& options,
    const std::function<void(std::size_t, SequenceTracks&)>& final = {});

/// The KITTI tracking result file of one sequence (io::append_kitti_result rows).
[[nodiscard]] std::string format_kitti_results(const SequenceTracks& sequence, const std::vector<ClassConfig>& classes);

/// The KITTI result files of a run, written one sequence at a time (say as track_sequences_as_read's `final`):
/// each `<out_dir>/data/<sequence>.txt` is written aside, complete, and commit() puts them all in place.
/// Destroyed without a commit (an error on the way), it removes what it wrote, the folders it made included,
/// and replaces nothing.
class KittiResultsWriter {
 public:
  KittiResultsWriter(std::filesystem::path out_dir, std::vector<ClassConfig> classes, std::size_t count);
  ~KittiResultsWriter();
  KittiResultsWriter(const KittiResultsWriter&) = delete;
  KittiResultsWriter& operator=(const KittiResultsWriter&) = delete;

  /// Writes sequence i's file aside (std::runtime_error naming it on failure). Distinct i may be written from
  /// several threads at once.
  void write(std::size_t i, const SequenceTracks& sequence);
  /// Puts every file written in place, in index order.
  void commit();

 private:
  std::filesystem::path data_dir_;
  std::vector<ClassConfig> classes_;
  std::vector<std::unique_ptr<io::AtomicFileWriter>> files_;
  std::vector<std::filesystem::path> created_;  ///< the folders that were not there, innermost first
  bool committed_ = false;
};

/// Writes `<out_dir>/data/<sequence>.txt` for every sequence, each atomically, on `threads` workers.
void write_kitti_results(const TrackRunResult& result,
                         const std::vector<ClassConfig>& classes,
                         const std::filesystem::path& out_dir,
                         int threads = 1);

}  // namespace mot3d
