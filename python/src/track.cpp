// Bindings of track (Tracker, presets) and the batch tracking pipeline.

#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "mot3d/io/config_yaml.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/track_sequences.hpp"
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

class PyTracker {
 public:
  PyTracker(const TrackerConfig& config, std::int64_t first_id) : tracker_(config, first_id), first_id_(first_id) {}

  TrackResult update(const py::object& boxes_obj,
                     const py::object& scores_obj,
                     const py::object& info_obj,
                     const std::string& box_order) {
    const bool hwl = hwl_order(box_order);
    const DoubleArray boxes = DoubleArray::ensure(boxes_obj);
    if (!boxes) throw py::value_error("boxes must be a real-valued array of shape (N, 7)");
    const bool empty_1d = boxes.ndim() == 1 && boxes.shape(0) == 0;
    const py::ssize_t n = empty_1d ? 0 : require_rows(boxes, 7, "boxes");
    std::optional<DoubleArray> scores, info;
    if (!scores_obj.is_none()) {
      scores = DoubleArray::ensure(scores_obj);
      if (!*scores || scores->ndim() != 1 || scores->shape(0) != n) {
        throw py::value_error(fmt::format("scores must have shape ({},)", n));
      }
    }
    if (!info_obj.is_none()) {
      info = DoubleArray::ensure(info_obj);
      if (!*info || info->ndim() != 2 || info->shape(0) != n)
        throw py::value_error(fmt::format("info must have shape ({}, K)", n));
      if (info_cols_ >= 0 && info->shape(1) != info_cols_) {
        throw py::value_error(fmt::format("info must keep its {} columns, got {}", info_cols_, info->shape(1)));
      }
      info_cols_ = static_cast<int>(info->shape(1));
    }
    dets_.resize(static_cast<std::size_t>(n));
    const double* b = n > 0 ? boxes.data() : nullptr;
    for (py::ssize_t i = 0; i < n; ++i) {
      const double* r = b + 7 * i;
      Detection& d = dets_[static_cast<std::size_t>(i)];
      d.box = hwl ? Box3D{r[3], r[4], r[5], r[6], r[2], r[1], r[0]} : Box3D{r[0], r[1], r[2], r[3], r[4], r[5], r[6]};
      d.score = scores ? scores->data()[i] : 1.0;
      d.tag = i;
      if (!is_valid(d.box) || !std::isfinite(d.score)) {
        throw py::value_error(fmt::format("detection {} is not finite or has a negative size (boxes row {})", i, i));
      }
    }
    std::span<const Track> out;
    {
      py::gil_scoped_release release;
      out = tracker_.update(dets_);
    }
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
    // Remember the info rows of this frame's matched detections.
    if (info) {
      for (const Track& t : tracker_.live_tracks()) {
        if (t.time_since_update == 0 && t.detection.tag >= 0) {
          const double* row = info->data() + t.detection.tag * info_cols_;
          info_[t.id].assign(row, row + info_cols_);
        }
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
    tracker_.reset(first_id_);
    info_.clear();
  }

  py::list tracks() const {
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

  const Tracker& tracker() const { return tracker_; }

 private:
  void prune_info() {
    if (info_.size() <= 2 * tracker_.live_tracks().size() + 16) return;
    std::unordered_map<std::int64_t, std::vector<double>> kept;
    for (const Track& t : tracker_.live_tracks()) {
      if (auto it = info_.find(t.id); it != info_.end()) kept.emplace(t.id, std::move(it->second));
    }
    info_ = std::move(kept);
  }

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
                       std::optional<py::dict> noise, std::int64_t first_id) {
             if (first_id < 1) throw py::value_error("first_id must be positive");
             return PyTracker(make_config(preset, category, metric, threshold, algorithm, min_hits, max_age,
                                          orientation_correction, angular_velocity, noise),
                              first_id);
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
l, w, h); float32 or float64, any strides. scores: (N,) (default 1). info: (N, K) rows carried to the
tracks they feed. Returns a TrackResult (ids, boxes in the same order, scores, info). The GIL is released
while the C++ tracker runs. Raises ValueError for a wrong shape or a NaN, infinite or negative-size box.
)doc")
      .def("reset", &PyTracker::reset, "Forgets every track and the frame count; IDs restart at first_id.")
      .def_property_readonly("tracks", &PyTracker::tracks,
                             "Live tracks as dicts: id, box (hwlxyzr), velocity, state, covariance, hits, "
                             "time_since_update, age, status, score.")
      .def_property_readonly("frame_count", [](const PyTracker& t) { return t.tracker().frame_count(); })
      .def_property_readonly("next_id", [](const PyTracker& t) { return t.tracker().next_id(); })
      .def_property_readonly("config", [](const PyTracker& t) {
        const TrackerConfig& c = t.tracker().config();
        py::dict d;
        d["metric"] = std::string(to_string(c.metric));
        d["threshold"] = c.threshold;
        d["algorithm"] = std::string(to_string(c.algorithm));
        d["min_hits"] = c.min_hits;
        d["max_age"] = c.max_age;
        d["orientation_correction"] = c.orientation_correction;
        d["angular_velocity"] = c.angular_velocity;
        return d;
      });

  m.def(
      "presets",
      [] {
        py::dict out;
        for (const Preset& p : builtin_presets()) {
          py::dict classes;
          for (const ClassConfig& c : p.classes) {
            py::dict d;
            d["metric"] = std::string(to_string(c.config.metric));
            d["threshold"] = c.config.threshold;
            d["algorithm"] = std::string(to_string(c.config.algorithm));
            d["min_hits"] = c.config.min_hits;
            d["max_age"] = c.config.max_age;
            classes[py::str(std::string(c.object_class.name))] = d;
          }
          out[py::str(p.name)] = classes;
        }
        return out;
      },
      "The built-in presets: {name: {class: settings}}.");

  m.def(
      "_track_sequences",
      [](const std::vector<std::filesystem::path>& dets, const std::filesystem::path& out,
         const std::string& preset_name, const std::optional<std::string>& config,
         const std::vector<std::string>& classes, int threads, const std::optional<std::string>& seqmap_path) {
        const Preset preset = [&] {
          if (config) return io::read_tracker_config(*config);
          const Preset* p = find_preset(preset_name);
          if (p == nullptr) throw py::value_error(fmt::format("unknown preset \"{}\"", preset_name));
          return *p;
        }();
        TrackRunOptions options;
        options.threads = threads;
        if (classes.empty()) {
          options.classes = preset.classes;
        } else {
          for (const std::string& n : classes) {
            const ClassConfig* c = preset.find(n);
            if (c == nullptr)
              throw py::value_error(fmt::format("class \"{}\" is not configured by {}", n, preset.name));
            options.classes.push_back(*c);
          }
        }
        py::gil_scoped_release release;
        std::optional<std::vector<io::SeqmapEntry>> seqmap;
        if (seqmap_path) seqmap = io::read_seqmap(*seqmap_path);
        const auto seqs = read_detection_folders(dets, *preset.dataset, seqmap);
        const TrackRunResult r = track_sequences(seqs, options);
        write_kitti_results(r, options.classes, out);
        py::gil_scoped_acquire acquire;
        py::dict d;
        d["sequences"] = r.sequences.size();
        d["frames"] = r.frames;
        d["tracks"] = r.tracks;
        d["tracking_seconds"] = r.tracking_seconds;
        d["fps"] = r.tracking_seconds > 0 ? static_cast<double>(r.frames) / r.tracking_seconds : 0.0;
        py::list per_seq;
        for (const SequenceTracks& s : r.sequences) {
          py::dict e;
          e["name"] = s.name;
          e["frames"] = s.frames;
          e["ids_used"] = s.ids_used;
          per_seq.append(e);
        }
        d["per_sequence"] = per_seq;
        return d;
      },
      py::arg("dets"), py::arg("out"), py::arg("preset"), py::arg("config"), py::arg("classes"), py::arg("threads"),
      py::arg("seqmap"));
}

}  // namespace mot3d::python
