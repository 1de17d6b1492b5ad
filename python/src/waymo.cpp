// Bindings of the Waymo Open Dataset formats: Objects files as columns of numpy arrays, and the TFRecord
// conversion.

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "mot3d/io/waymo.hpp"
#include "mot3d/pipeline/waymo_convert.hpp"
#include "mot3d/pipeline/waymo_eval.hpp"
#include "mot3d/pipeline/waymo_track.hpp"

namespace mot3d::python {
namespace {

/// An Objects file's boxes as columns: `boxes` (N, 7) center_x, center_y, center_z, length, width,
/// height, heading; `context_name`, `id` lists of str; the rest 1-D arrays.
py::dict read_objects(const std::filesystem::path& path) {
  std::vector<io::WaymoObject> objects;
  {
    py::gil_scoped_release unlocked;
    objects = io::read_waymo_objects(path);
  }
  const auto n = static_cast<py::ssize_t>(objects.size());
  py::array_t<double> boxes({n, py::ssize_t{7}});
  py::array_t<std::int64_t> timestamp(n);
  py::array_t<std::int32_t> type(n), tracking(n), detection(n), points(n);
  py::array_t<float> score(n);
  py::array_t<bool> nlz(n);
  py::list context, id;
  auto b = boxes.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const io::WaymoObject& o = objects[static_cast<std::size_t>(i)];
    const double row[7] = {o.center_x, o.center_y, o.center_z, o.length, o.width, o.height, o.heading};
    for (py::ssize_t k = 0; k < 7; ++k) b(i, k) = row[k];
    timestamp.mutable_at(i) = o.timestamp_micros;
    type.mutable_at(i) = static_cast<std::int32_t>(o.type);
    tracking.mutable_at(i) = o.tracking_difficulty;
    detection.mutable_at(i) = o.detection_difficulty;
    points.mutable_at(i) = o.num_lidar_points;
    score.mutable_at(i) = o.score;
    nlz.mutable_at(i) = o.overlap_with_nlz;
    context.append(o.context_name);
    id.append(o.id);
  }
  py::dict out;
  out["context_name"] = context;
  out["timestamp_micros"] = timestamp;
  out["boxes"] = boxes;
  out["type"] = type;
  out["id"] = id;
  out["score"] = score;
  out["overlap_with_nlz"] = nlz;
  out["tracking_difficulty"] = tracking;
  out["detection_difficulty"] = detection;
  out["num_lidar_points"] = points;
  return out;
}

void write_objects(const std::filesystem::path& path,
                   const std::vector<std::string>& context,
                   const py::object& timestamp_obj,
                   const py::object& boxes_obj,
                   const py::object& type_obj,
                   const std::vector<std::string>& id,
                   const py::object& score_obj,
                   const py::object& nlz_obj,
                   const py::object& tracking_obj,
                   const py::object& detection_obj,
                   const py::object& points_obj) {
  const DoubleArray boxes = real_array(boxes_obj, "boxes");
  const py::ssize_t n = require_rows(boxes, 7, "boxes");
  const auto column = [&](const py::object& obj, const char* what) {
    DoubleArray a = real_array(obj, what);
    if (a.ndim() != 1 || a.shape(0) != n) throw py::value_error(fmt::format("{} must have {} entries", what, n));
    return a;
  };
  const DoubleArray timestamp = column(timestamp_obj, "timestamp_micros"), type = column(type_obj, "type"),
                    score = column(score_obj, "score"), nlz = column(nlz_obj, "overlap_with_nlz"),
                    tracking = column(tracking_obj, "tracking_difficulty"),
                    detection = column(detection_obj, "detection_difficulty"),
                    points = column(points_obj, "num_lidar_points");
  if (static_cast<py::ssize_t>(context.size()) != n || static_cast<py::ssize_t>(id.size()) != n) {
    throw py::value_error(fmt::format("context_name and id must have {} entries", n));
  }
  std::vector<io::WaymoObject> objects(static_cast<std::size_t>(n));
  const auto b = boxes.unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    io::WaymoObject& o = objects[static_cast<std::size_t>(i)];
    o.context_name = context[static_cast<std::size_t>(i)];
    o.id = id[static_cast<std::size_t>(i)];
    o.timestamp_micros = static_cast<std::int64_t>(timestamp.at(i));
    o.center_x = b(i, 0);
    o.center_y = b(i, 1);
    o.center_z = b(i, 2);
    o.length = b(i, 3);
    o.width = b(i, 4);
    o.height = b(i, 5);
    o.heading = b(i, 6);
    o.type = static_cast<io::WaymoType>(static_cast<int>(type.at(i)));
    o.score = static_cast<float>(score.at(i));
    o.overlap_with_nlz = nlz.at(i) != 0.0;
    o.tracking_difficulty = static_cast<int>(tracking.at(i));
    o.detection_difficulty = static_cast<int>(detection.at(i));
    o.num_lidar_points = static_cast<int>(points.at(i));
  }
  // What the readers refuse is refused before anything is written.
  const std::string bytes = io::serialize_waymo_objects(objects);
  (void)io::parse_waymo_objects(bytes, path.string());
  py::gil_scoped_release unlocked;
  io::write_waymo_objects(path, objects);
}

py::dict convert(const std::vector<std::filesystem::path>& tfrecords,
                 const std::filesystem::path& out,
                 const std::optional<std::filesystem::path>& poses) {
  WaymoConvertRequest r;
  r.tfrecords = tfrecords;
  r.out = out;
  r.poses = poses;
  WaymoConvertSummary s;
  {
    py::gil_scoped_release unlocked;
    s = convert_waymo_tfrecords(r);
  }
  py::dict d;
  d["files"] = s.files;
  d["frames"] = s.frames;
  d["contexts"] = s.contexts;
  d["boxes"] = s.boxes;
  return d;
}

}  // namespace

void bind_waymo(py::module_& m) {
  m.def("_read_waymo_objects", &read_objects, py::arg("path"));
  m.def("_write_waymo_objects", &write_objects, py::arg("path"), py::arg("context_name"), py::arg("timestamp_micros"),
        py::arg("boxes"), py::arg("type"), py::arg("id"), py::arg("score"), py::arg("overlap_with_nlz"),
        py::arg("tracking_difficulty"), py::arg("detection_difficulty"), py::arg("num_lidar_points"));
  m.def("_convert_waymo", &convert, py::arg("tfrecords"), py::arg("out"), py::arg("poses"));
  m.def(
      "_evaluate_waymo",
      [](const std::filesystem::path& gt, const std::filesystem::path& results, bool compat_waymo,
         const std::optional<std::filesystem::path>& json, int threads) {
        WaymoEvalRequest r;
        r.ground_truth = gt;
        r.results = results;
        r.compat_waymo = compat_waymo;
        r.json = json;
        r.threads = threads;
        r.identity = true;
        std::string text, printout;
        {
          py::gil_scoped_release release;
          const WaymoEvalRun run = run_waymo_evaluation(r);
          text = waymo_eval_json(run);
          printout = eval::waymo_official_printout(run.breakdowns);
        }
        return py::make_tuple(text, printout);
      },
      py::arg("gt"), py::arg("results"), py::arg("compat_waymo"), py::arg("json"), py::arg("threads"));
  m.def(
      "_track_waymo",
      [](const std::filesystem::path& detections, const std::filesystem::path& out,
         const std::optional<std::filesystem::path>& poses, const std::optional<std::string>& preset,
         const std::optional<std::filesystem::path>& config, const std::vector<std::string>& classes, int threads) {
        WaymoTrackRequest r;
        r.detections = detections;
        r.out = out;
        r.poses = poses;
        r.preset = preset;
        r.config = config;
        r.classes = classes;
        r.threads = threads;
        std::string summary;
        {
          py::gil_scoped_release release;
          summary = run_waymo_tracking(r).to_json();
        }
        return py::module_::import("json").attr("loads")(summary);
      },
      py::arg("detections"), py::arg("out"), py::arg("poses"), py::arg("preset"), py::arg("config"), py::arg("classes"),
      py::arg("threads"));
}

}  // namespace mot3d::python
