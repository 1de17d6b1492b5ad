// Bindings of track (Tracker, presets) and the batch tracking pipeline.

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/track/presets.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d::python {
namespace {

bool hwl_order(const std::string& s) {
  if (s == "hwlxyzr" || s == "h,w,l,x,y,z,rot_y") return true;
  if (s == "xyzylwh" || s == "x,y,z,yaw,l,w,h") return false;
  throw py::value_error(fmt::format("box_order must be \"hwlxyzr\" or \"xyzylwh\", got \"{}\"", s));
}

/// What Tracker.update returns: numpy arrays over the tracks reported in the frame.
struct TrackResult {
  py::array_t<std::int64_t> ids;
  py::array_t<double> boxes;
  py::array_t<double> scores;
  py::object info;  // (M, K) float64 array, or None when no info was ever given
};

const char* status_name(TrackStatus s) {
  return s == TrackStatus::kTentative ? "tentative" : s == TrackStatus::kConfirmed ? "confirmed" : "coasting";
}

/// The Python Tracker. Thread-safe: every method takes the tracker's lock, and waits for it with the GIL
/// released, so one thread's update() (which releases the GIL while the C++ tracker runs) and another
/// thread's call on the same tracker take turns instead of racing or deadlocking. Calls on one tracker
/// are therefore serialised; different trackers run in parallel.
class PyTracker {
 public:
  PyTracker(const TrackerConfig& config, std::int64_t first_id) : tracker_(config, first_id), first_id_(first_id) {}

  TrackResult update(const py::object& boxes_obj,
                     const py::object& scores_obj,
                     const py::object& info_obj,
                     const std::string& box_order) {
    const bool hwl = hwl_order(box_order);
    const DoubleArray boxes = real_array(boxes_obj, "boxes");
    const bool empty_1d = boxes.ndim() == 1 && boxes.shape(0) == 0;
    const py::ssize_t n = empty_1d ? 0 : require_rows(boxes, 7, "boxes");
    std::optional<DoubleArray> scores, info;
    if (!scores_obj.is_none()) {
      scores = real_array(scores_obj, "scores");
      if (scores->ndim() != 1 || scores->shape(0) != n)
        throw py::value_error(fmt::format("scores must have shape ({},)", n));
    }
    if (!info_obj.is_none()) {
      info = real_array(info_obj, "info");
      if (info->ndim() != 2 || info->shape(0) != n)
        throw py::value_error(fmt::format("info must have shape ({}, K)", n));
    }
    const auto lock = acquire();
    if (info && info_cols_ >= 0 && info->shape(1) != info_cols_) {
      throw py::value_error(fmt::format("info must keep its {} columns, got {}", info_cols_, info->shape(1)));
    }
    dets_.resize(static_cast<std::size_t>(n));
    const double* b = n > 0 ? boxes.data() : nullptr;
    for (py::ssize_t i = 0; i < n; ++i) {
      const double* r = b + 7 * i;
      Detection& d = dets_[static_cast<std::size_t>(i)];
      d.box = hwl ? Box3D{r[3], r[4], r[5], r[6], r[2], r[1], r[0]} : Box3D{r[0], r[1], r[2], r[3], r[4], r[5], r[6]};
      d.score = scores ? scores->data()[i] : 1.0;
      d.tag = i;
      const std::string problem = detection_error(d);
      if (!problem.empty()) throw py::value_error(fmt::format("boxes row {}: {}", i, problem));
    }
    std::span<const Track> out;
    {
      py::gil_scoped_release release;
      out = tracker_.update(dets_);
    }
    if (info) info_cols_ = static_cast<int>(info->shape(1));
    const auto m = static_cast<py::ssize_t>(out.size());
    TrackResult res;
    res.ids = py::array_t<std::int64_t>(m);
    res.boxes = py::array_t<double>({m, py::ssize_t{7}});
    res.scores = py::array_t<double>(m);
    std::int64_t* ids = res.ids.mutable_data();
    double* ob = res.boxes.mutable_data();
    double* os = res.scores.mutable_data();
    double* oi = nullptr;
    if (info_cols_ >= 0) {
      py::array_t<double> arr({m, static_cast<py::ssize_t>(info_cols_)});
      oi = arr.mutable_data();
      res.info = arr;
    } else {
      res.info = py::none();
    }
    // The info row of each track's last matched detection: this frame's row for the tracks matched now
    // (none, so NaN later, when this frame came without info).
    for (const Track& t : info || !info_.empty() ? tracker_.live_tracks() : std::span<const Track>{}) {
      if (t.time_since_update != 0 || t.detection.tag < 0) continue;
      if (info) {
        const double* row = info->data() + t.detection.tag * info_cols_;
        info_[t.id].assign(row, row + info_cols_);
      } else {
        info_.erase(t.id);
      }
    }
    for (py::ssize_t k = 0; k < m; ++k) {
      const Track& t = out[static_cast<std::size_t>(k)];
      ids[k] = t.id;
      const Box3D& x = t.box;
      const std::array<double, 7> row = hwl ? std::array<double, 7>{x.h, x.w, x.l, x.x, x.y, x.z, x.yaw}
                                            : std::array<double, 7>{x.x, x.y, x.z, x.yaw, x.l, x.w, x.h};
      std::copy(row.begin(), row.end(), ob + 7 * k);
      os[k] = t.detection.score;
      if (oi != nullptr) {
        const auto it = info_.find(t.id);
        for (int c = 0; c < info_cols_; ++c) {
          oi[k * info_cols_ + c] = it != info_.end() ? it->second[static_cast<std::size_t>(c)] : std::nan("");
        }
      }
    }
    prune_info();
    return res;
  }

  void reset() {
    const auto lock = acquire();
    tracker_.reset(first_id_);
    info_.clear();
  }

  py::list tracks() const {
    const auto lock = acquire();
    py::list out;
    const auto live = tracker_.live_tracks();
    for (std::size_t i = 0; i < live.size(); ++i) {
      const Track& t = live[i];
      py::dict d;
      d["id"] = t.id;
      d["box"] = py::array_t<double>(
          7, std::array<double, 7>{t.box.h, t.box.w, t.box.l, t.box.x, t.box.y, t.box.z, t.box.yaw}.data());
      d["velocity"] = py::array_t<double>(3, t.velocity.data());
      const Eigen::VectorXd x = tracker_.state(i);
      const Eigen::MatrixXd p = tracker_.covariance(i);
      d["state"] = py::array_t<double>(x.size(), x.data());
      py::array_t<double> cov({p.rows(), p.cols()});
      for (Eigen::Index r = 0; r < p.rows(); ++r) {
        for (Eigen::Index c = 0; c < p.cols(); ++c) cov.mutable_data()[r * p.cols() + c] = p(r, c);
      }
      d["covariance"] = cov;
      d["hits"] = t.hits;
      d["time_since_update"] = t.time_since_update;
      d["age"] = t.age;
      d["status"] = status_name(t.status);
      d["score"] = t.detection.score;
      out.append(d);
    }
    return out;
  }

  int frame_count() const {
    const auto lock = acquire();
    return tracker_.frame_count();
  }
  std::int64_t next_id() const {
    const auto lock = acquire();
    return tracker_.next_id();
  }
  TrackerConfig config() const {
    const auto lock = acquire();
    return tracker_.config();
  }

 private:
  /// The tracker's lock, waited for without the GIL (a thread holding the lock may need the GIL back).
  std::unique_lock<std::mutex> acquire() const {
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    if (!lock.try_lock()) {
      py::gil_scoped_release release;
      lock.lock();
    }
    return lock;
  }

  void prune_info() {
    if (info_.size() <= 2 * tracker_.live_tracks().size() + 16) return;
    std::unordered_map<std::int64_t, std::vector<double>> kept;
    for (const Track& t : tracker_.live_tracks()) {
      if (auto it = info_.find(t.id); it != info_.end()) kept.emplace(t.id, std::move(it->second));
    }
    info_ = std::move(kept);
  }

  mutable std::mutex mutex_;  // guards everything below
  Tracker tracker_;
  std::int64_t first_id_;
  std::vector<Detection> dets_;
  std::unordered_map<std::int64_t, std::vector<double>> info_;
  int info_cols_ = -1;
};

TrackerConfig make_config(const std::optional<std::string>& preset,
                          const std::optional<std::string>& category,
                          const std::optional<std::string>& metric,
                          const std::optional<double>& threshold,
                          const std::optional<std::string>& algorithm,
                          const std::optional<int>& min_hits,
                          const std::optional<int>& max_age,
                          const std::optional<bool>& orientation_correction,
                          const std::optional<bool>& angular_velocity,
                          const std::optional<py::dict>& noise) {
  TrackerConfig c;
  if (preset) {
    const Preset* p = find_preset(*preset);
    if (p == nullptr) throw py::value_error(fmt::format("unknown preset \"{}\"", *preset));
    if (!category) throw py::value_error(fmt::format("preset \"{}\" needs a category (the class name)", *preset));
    const ClassConfig* cc = p->find(*category);
    if (cc == nullptr) throw py::value_error(fmt::format("preset \"{}\" has no category \"{}\"", *preset, *category));
    c = cc->config;
  }
  if (metric) {
    const auto v = parse_affinity_metric(*metric);
    if (!v) throw py::value_error(fmt::format("unknown metric \"{}\"", *metric));
    c.metric = *v;
  }
  if (threshold) c.threshold = *threshold;
  if (algorithm) {
    const auto v = parse_match_algorithm(*algorithm);
    if (!v) throw py::value_error(fmt::format("unknown algorithm \"{}\" (hungarian, greedy)", *algorithm));
    c.algorithm = *v;
  }
  if (min_hits) c.min_hits = *min_hits;
  if (max_age) c.max_age = *max_age;
  if (orientation_correction) c.orientation_correction = *orientation_correction;
  if (angular_velocity) c.angular_velocity = *angular_velocity;
  if (noise) {
    for (const auto& [k, v] : *noise) {
      const std::string key = py::str(k);
      double* f = key == "initial_variance"            ? &c.noise.initial_variance
                  : key == "initial_velocity_variance" ? &c.noise.initial_velocity_variance
                  : key == "process_variance"          ? &c.noise.process_variance
                  : key == "process_velocity_variance" ? &c.noise.process_velocity_variance
                  : key == "measurement_variance"      ? &c.noise.measurement_variance
                                                       : nullptr;
      if (f == nullptr) throw py::value_error(fmt::format("unknown noise field \"{}\"", key));
      if (!py::isinstance<py::float_>(v) && !(py::isinstance<py::int_>(v) && !py::isinstance<py::bool_>(v))) {
        throw py::value_error(fmt::format("noise[\"{}\"] must be a number, got {}", key,
                                          std::string(py::str(py::type::of(v).attr("__name__")))));
      }
      *f = v.cast<double>();
    }
  }
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
  return c;
}

py::dict config_dict(const TrackerConfig& c) {
  py::dict d;
  d["metric"] = std::string(to_string(c.metric));
  d["threshold"] = c.threshold;
  d["algorithm"] = std::string(to_string(c.algorithm));
  d["min_hits"] = c.min_hits;
  d["max_age"] = c.max_age;
  d["orientation_correction"] = c.orientation_correction;
  d["angular_velocity"] = c.angular_velocity;
  py::dict n;
  n["initial_variance"] = c.noise.initial_variance;
  n["initial_velocity_variance"] = c.noise.initial_velocity_variance;
  n["process_variance"] = c.noise.process_variance;
  n["process_velocity_variance"] = c.noise.process_velocity_variance;
  n["measurement_variance"] = c.noise.measurement_variance;
  d["noise"] = n;
  return d;
}

/// first_id as an int64 in 1..kMaxTrackId; ValueError otherwise (a Python int may be any size).
std::int64_t checked_first_id(const py::int_& first_id) {
  const py::int_ lo(1), hi(kMaxTrackId);
  if (first_id < lo || first_id > hi) {
    throw py::value_error(fmt::format("first_id must be in 1..{}, got {}", kMaxTrackId,
                                      py::str(static_cast<const py::handle&>(first_id)).cast<std::string>()));
  }
  return first_id.cast<std::int64_t>();
}

}  // namespace

void bind_track(py::module_& m) {
  py::class_<TrackResult>(m, "TrackResult", "The tracks reported in one frame, as numpy arrays (M rows).")
      .def_readonly("ids", &TrackResult::ids, "int64 (M,): positive track IDs")
      .def_readonly("boxes", &TrackResult::boxes, "float64 (M, 7): boxes in the box_order of the update")
      .def_readonly("scores", &TrackResult::scores, "float64 (M,): score of each track's last matched detection")
      .def_readonly("info", &TrackResult::info,
                    "float64 (M, K): info row of each track's last matched detection, or None")
      .def("__len__", [](const TrackResult& r) { return r.ids.size(); })
      .def("__repr__", [](const TrackResult& r) { return fmt::format("TrackResult({} tracks)", r.ids.size()); });

  py::class_<PyTracker>(m, "Tracker", R"doc(
AB3DMOT's online 3D multi-object tracker for one object class.

Tracker(preset="kitti-2020", category="Car") takes a preset's settings for a class; keyword arguments set
or override every field: metric ("iou_3d", "giou_3d", "iou_bev", "giou_bev", "dist_3d", "dist_bev",
"mahalanobis"), threshold (IoU-like: minimum affinity; distances: maximum, metres), algorithm ("hungarian",
"greedy"), min_hits, max_age (frames), orientation_correction, angular_velocity, noise (dict of variances),
first_id. Boxes are in the KITTI camera frame (x right, y down, z forward; (x, y, z) the bottom centre).
)doc")
      .def(py::init([](std::optional<std::string> preset, std::optional<std::string> category,
                       std::optional<std::string> metric, std::optional<double> threshold,
                       std::optional<std::string> algorithm, std::optional<int> min_hits, std::optional<int> max_age,
                       std::optional<bool> orientation_correction, std::optional<bool> angular_velocity,
                       std::optional<py::dict> noise, const py::int_& first_id) {
             return std::make_unique<PyTracker>(make_config(preset, category, metric, threshold, algorithm, min_hits,
                                                            max_age, orientation_correction, angular_velocity, noise),
                                                checked_first_id(first_id));
           }),
           py::arg("preset") = py::none(), py::arg("category") = py::none(), py::kw_only(),
           py::arg("metric") = py::none(), py::arg("threshold") = py::none(), py::arg("algorithm") = py::none(),
           py::arg("min_hits") = py::none(), py::arg("max_age") = py::none(),
           py::arg("orientation_correction") = py::none(), py::arg("angular_velocity") = py::none(),
           py::arg("noise") = py::none(), py::arg("first_id") = 1)
      .def("update", &PyTracker::update, py::arg("boxes"), py::arg("scores") = py::none(), py::arg("info") = py::none(),
           py::arg("box_order") = "hwlxyzr", R"doc(
Processes one frame; call it for every frame, with an empty (0, 7) array when there is nothing.

boxes: (N, 7) real array, AB3DMOT's order h, w, l, x, y, z, rot_y (box_order="xyzylwh" for x, y, z, yaw,
l, w, h); float or integer dtype, any strides (booleans and complex numbers are refused). scores: (N,)
(default 1). info: (N, K) rows carried to the tracks they feed: TrackResult.info holds, per track, the row
of its last matched detection, NaN when that detection's frame came without info. Returns a TrackResult
(ids, boxes in the same order, scores, info). The GIL is released while the C++ tracker runs; calls on
one Tracker from several threads are safe and take turns. Raises ValueError naming the row and field for
a wrong shape, a NaN or infinite value or a size that is not positive (as the file readers do), and
OverflowError when the track IDs would run out.
)doc")
      .def("reset", &PyTracker::reset, "Forgets every track and the frame count; IDs restart at first_id.")
      .def_property_readonly("tracks", &PyTracker::tracks,
                             "Live tracks as dicts: id, box (hwlxyzr), velocity, state, covariance, hits, "
                             "time_since_update, age, status, score.")
      .def_property_readonly("frame_count", &PyTracker::frame_count)
      .def_property_readonly("next_id", &PyTracker::next_id)
      .def_property_readonly(
          "config", [](const PyTracker& t) { return config_dict(t.config()); },
          "Every setting: metric, threshold, algorithm, min_hits, max_age, orientation_correction, "
          "angular_velocity, noise (dict of variances).");

  m.def(
      "presets",
      [] {
        py::dict out;
        for (const Preset& p : builtin_presets()) {
          py::dict classes;
          for (const ClassConfig& c : p.classes)
            classes[py::str(std::string(c.object_class.name))] = config_dict(c.config);
          out[py::str(p.name)] = classes;
        }
        return out;
      },
      "The built-in presets: {name: {class: settings}}.");

  m.def(
      "_track_sequences",
      [](const std::vector<std::filesystem::path>& dets, const std::filesystem::path& out,
         const std::optional<std::string>& preset, const std::optional<std::filesystem::path>& config,
         const std::vector<std::string>& classes, int threads, const std::optional<std::filesystem::path>& seqmap) {
        TrackRequest r;
        r.detections = dets;
        r.out = out;
        r.preset = preset;
        r.config = config;
        r.classes = classes;
        r.threads = threads;
        r.seqmap = seqmap;
        std::optional<TrackSummary> s;
        {
          py::gil_scoped_release release;
          s = run_tracking(r);
        }
        py::dict d = py::module_::import("json").attr("loads")(s->to_json());
        py::list per_seq;
        for (const SequenceTracks& q : s->result.sequences) {
          py::dict e;
          e["name"] = q.name;
          e["frames"] = q.frames;
          e["ids_used"] = q.ids_used;
          per_seq.append(e);
        }
        d["per_sequence"] = per_seq;
        return d;
      },
      py::arg("dets"), py::arg("out"), py::arg("preset"), py::arg("config"), py::arg("classes"), py::arg("threads"),
      py::arg("seqmap"));
}

}  // namespace mot3d::python
