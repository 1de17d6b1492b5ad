// Bindings of track (Tracker, presets) and the batch tracking pipeline.

#include <array>
#include <initializer_list>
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
#include "mot3d/pipeline/nuscenes_track.hpp"
#include "mot3d/pipeline/track_run.hpp"
#include "mot3d/track/config_fields.hpp"
#include "mot3d/track/presets.hpp"
#include "mot3d/track/tracker.hpp"

namespace mot3d::python {
namespace {

bool hwl_order(const std::string& s) {
  if (s == "hwlxyzr" || s == "h,w,l,x,y,z,rot_y") return true;
  if (s == "xyzylwh" || s == "x,y,z,yaw,l,w,h") return false;
  throw py::value_error(fmt::format("box_order must be \"hwlxyzr\" or \"xyzylwh\", got \"{}\"", s));
}

/// What Tracker.update returns: numpy arrays over the tracks reported in the frame. Plain objects, not
/// py::array_t: a default py::array_t is an empty array made by numpy, three of them for every result.
struct TrackResult {
  py::object ids;     // int64 (M,)
  py::object boxes;   // float64 (M, 7)
  py::object scores;  // float64 (M,)
  py::object info;    // float64 (M, K), or None when no info was ever given
  py::ssize_t size = 0;
};

const char* status_name(TrackStatus s) {
  return s == TrackStatus::kTentative ? "tentative" : s == TrackStatus::kConfirmed ? "confirmed" : "coasting";
}

/// A new C-contiguous numpy array of T, made without the heap-allocated shape and stride vectors of
/// py::array_t's constructors (a third of Tracker.update's binding cost went to such small allocations).
template <typename T>
py::array_t<T> new_array(std::initializer_list<py::ssize_t> shape) {
  auto& api = py::detail::npy_api::get();
  std::array<Py_intptr_t, 2> dims{};
  std::copy(shape.begin(), shape.end(), dims.begin());
  // PyArray_NewFromDescr steals the descriptor reference PyArray_DescrFromType returns.
  PyObject* descr = api.PyArray_DescrFromType_(py::detail::npy_format_descriptor<T>::value);
  if (descr == nullptr) throw py::error_already_set();
  PyObject* a = api.PyArray_NewFromDescr_(api.PyArray_Type_, descr, static_cast<int>(shape.size()), dims.data(),
                                          nullptr, nullptr, 0, nullptr);
  if (a == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::array_t<T>>(a);
}

/// The Python type's name, for messages.
std::string type_name(const py::handle& v) { return py::str(py::type::of(v).attr("__name__")).cast<std::string>(); }

/// An int argument that is an int (not a bool, which Python counts as one, nor a float); nullopt for None.
std::optional<int> strict_int(const py::object& v, const char* name) {
  if (v.is_none()) return std::nullopt;
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) {
    throw py::type_error(fmt::format("{} must be an int, got {}", name, type_name(v)));
  }
  const auto x = v.cast<long long>();
  if (x < INT32_MIN || x > INT32_MAX) throw py::value_error(fmt::format("{} is out of range: {}", name, x));
  return static_cast<int>(x);
}

/// A real-number argument that is an int or a float (not a bool); nullopt for None.
std::optional<double> strict_real(const py::object& v, const char* name) {
  if (v.is_none()) return std::nullopt;
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))) {
    throw py::type_error(fmt::format("{} must be a number, got {}", name, type_name(v)));
  }
  return v.cast<double>();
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
                     const std::string& box_order,
                     const py::object& velocities_obj,
                     const py::object& timestamp_obj,
                     const py::object& ego_motion_obj) {
    const std::optional<double> timestamp = strict_real(timestamp_obj, "timestamp");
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
    std::optional<DoubleArray> velocities;
    if (!velocities_obj.is_none()) {
      velocities = real_array(velocities_obj, "velocities");
      if (velocities->ndim() != 2 || velocities->shape(0) != n || velocities->shape(1) != 2)
        throw py::value_error(fmt::format("velocities must have shape ({}, 2): (vx, vz) in m/s", n));
    }
    FrameContext context;
    context.timestamp = timestamp;
    if (!ego_motion_obj.is_none()) {
      const DoubleArray m = real_array(ego_motion_obj, "ego_motion");
      if (m.ndim() != 2 || (m.shape(0) != 3 && m.shape(0) != 4) || m.shape(1) != 4)
        throw py::value_error("ego_motion must be a (3, 4) or (4, 4) matrix: current_from_previous");
      if (m.shape(0) == 4 && !(m.at(3, 0) == 0.0 && m.at(3, 1) == 0.0 && m.at(3, 2) == 0.0 && m.at(3, 3) == 1.0)) {
        throw py::value_error(fmt::format("ego_motion's last row must be 0 0 0 1 (a rigid transform), got {} {} {} {}",
                                          m.at(3, 0), m.at(3, 1), m.at(3, 2), m.at(3, 3)));
      }
      RigidTransform t;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) t.rotation(r, c) = m.at(r, c);
        t.translation(r) = m.at(r, 3);
      }
      context.ego_motion = t;
    }
    const auto lock = acquire();
    if (info && info_cols_ >= 0 && info->shape(1) != info_cols_) {
      throw py::value_error(fmt::format("info must keep its {} columns, got {}", info_cols_, info->shape(1)));
    }
    load(n > 0 ? boxes.data() : nullptr, n, scores ? scores->data() : nullptr, hwl);
    if (velocities) {
      for (py::ssize_t i = 0; i < n; ++i) {
        const Eigen::Vector2d v(velocities->at(i, 0), velocities->at(i, 1));
        if (!v.allFinite()) throw py::value_error(fmt::format("velocities row {}: must be finite", i));
        dets_[static_cast<std::size_t>(i)].velocity = v;
      }
    }
    const std::span<const Track> out = run(context);
    if (info) info_cols_ = static_cast<int>(info->shape(1));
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
    TrackResult res = result(out, hwl);
    prune_info();
    return res;
  }

  /// Tracker.update's entry from Python (a METH_FASTCALL method, see bind_track): the common call, float64
  /// C-contiguous boxes and scores and no info ever, is read here straight from its arguments; any other
  /// is handed to `_update` (update() above, through pybind11), which reads every form and raises every
  /// argument error. The two share load(), run() and result(): the same checks and the same tracks.
  static PyObject* fast_update(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) noexcept;

 private:
  /// The frame's detections from (n, 7) boxes; ValueError naming the row for a box the tracker refuses.
  void load(const double* b, py::ssize_t n, const double* scores, bool hwl) {
    dets_.resize(static_cast<std::size_t>(n));
    for (py::ssize_t i = 0; i < n; ++i) {
      const double* r = b + 7 * i;
      Detection& d = dets_[static_cast<std::size_t>(i)];
      d.box = hwl ? Box3D{r[3], r[4], r[5], r[6], r[2], r[1], r[0]} : Box3D{r[0], r[1], r[2], r[3], r[4], r[5], r[6]};
      d.score = scores != nullptr ? scores[i] : 1.0;
      d.tag = i;
      const std::string problem = detection_error(d);
      if (!problem.empty()) throw py::value_error(fmt::format("boxes row {}: {}", i, problem));
    }
  }

  /// The C++ tracker on the loaded frame, with the GIL released.
  std::span<const Track> run(const FrameContext& context = {}) {
    py::gil_scoped_release release;
    return tracker_.update(dets_, context);
  }

  /// The reported tracks as numpy arrays (info from info_ when info was ever given).
  TrackResult result(std::span<const Track> out, bool hwl) const {
    const auto m = static_cast<py::ssize_t>(out.size());
    auto ids_array = new_array<std::int64_t>({m});
    auto boxes_array = new_array<double>({m, 7});
    auto scores_array = new_array<double>({m});
    std::int64_t* ids = ids_array.mutable_data();
    double* ob = boxes_array.mutable_data();
    double* os = scores_array.mutable_data();
    TrackResult res{std::move(ids_array), std::move(boxes_array), std::move(scores_array), py::none(), m};
    double* oi = nullptr;
    if (info_cols_ >= 0) {
      auto arr = new_array<double>({m, static_cast<py::ssize_t>(info_cols_)});
      oi = arr.mutable_data();
      res.info = std::move(arr);
    }
    for (py::ssize_t k = 0; k < m; ++k) {
      const Track& t = out[static_cast<std::size_t>(k)];
      ids[k] = t.id;
      const Box3D& x = t.box;
      const std::array<double, 7> row = hwl ? std::array<double, 7>{x.h, x.w, x.l, x.x, x.y, x.z, x.yaw}
                                            : std::array<double, 7>{x.x, x.y, x.z, x.yaw, x.l, x.w, x.h};
      std::copy(row.begin(), row.end(), ob + 7 * k);
      os[k] = t.score;
      if (oi != nullptr) {
        const auto it = info_.find(t.id);
        for (int c = 0; c < info_cols_; ++c) {
          oi[k * info_cols_ + c] = it != info_.end() ? it->second[static_cast<std::size_t>(c)] : std::nan("");
        }
      }
    }
    return res;
  }

 public:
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
      d["score"] = t.score;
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

namespace fast {

/// `obj` as float64 data when it is an aligned, C-contiguous, native-order float64 ndarray of `nd`
/// dimensions (the shape is left to the caller); nullptr for anything else, including non-arrays.
const Py_intptr_t* float64_dims(PyObject* obj, int nd, const double** data) {
  const auto& api = py::detail::npy_api::get();
  if (!api.PyArray_Check_(obj)) return nullptr;
  const auto* a = py::detail::array_proxy(obj);
  constexpr int kFlags = py::detail::npy_api::NPY_ARRAY_C_CONTIGUOUS_ | py::detail::npy_api::NPY_ARRAY_ALIGNED_;
  if (a->nd != nd || (a->flags & kFlags) != kFlags) return nullptr;
  static PyObject* const float64 = py::dtype::of<double>().release().ptr();  // kept for the process
  if (a->descr != float64 && !api.PyArray_EquivTypes_(a->descr, float64)) return nullptr;
  *data = reinterpret_cast<const double*>(a->data);
  return a->dimensions;
}

/// update()'s parameter for keyword `name`: 0 boxes, 1 scores, 2 info, 3 box_order; -1 for another.
int parameter(PyObject* name) {
  static const std::array<PyObject*, 4> interned = {
      PyUnicode_InternFromString("boxes"), PyUnicode_InternFromString("scores"), PyUnicode_InternFromString("info"),
      PyUnicode_InternFromString("box_order")};
  for (std::size_t k = 0; k < interned.size(); ++k) {
    if (name == interned[k]) return static_cast<int>(k);  // keywords in calls are interned: the usual match
  }
  for (std::size_t k = 0; k < interned.size(); ++k) {
    if (PyUnicode_Check(name) && PyUnicode_Compare(name, interned[k]) == 0) return static_cast<int>(k);
  }
  PyErr_Clear();
  return -1;
}

/// Sets the Python error for the exception being handled, as pybind11's dispatcher does.
void set_python_error() noexcept {
  try {
    throw;
  } catch (py::error_already_set& e) {
    e.restore();
  } catch (const py::builtin_exception& e) {
    e.set_error();
  } catch (...) {
    if (py::detail::apply_exception_translators(py::detail::get_local_internals().registered_exception_translators))
      return;
    if (py::detail::apply_exception_translators(py::detail::get_internals().registered_exception_translators)) return;
    PyErr_SetString(PyExc_SystemError, "mot3d: an exception escaped Tracker.update");
  }
}

}  // namespace fast

PyObject* PyTracker::fast_update(PyObject* self, PyObject* const* args, Py_ssize_t nargs, PyObject* kwnames) noexcept {
  const auto general = [&]() -> PyObject* {
    PyObject* method = PyObject_GetAttrString(self, "_update");
    if (method == nullptr) return nullptr;
    PyObject* r = PyObject_Vectorcall(method, args, static_cast<std::size_t>(nargs), kwnames);
    Py_DECREF(method);
    return r;
  };
  try {
    // pybind11's records of the two classes, found once: each lookup hashes the type's mangled name.
    static const py::detail::type_info* const tracker_type = py::detail::get_type_info(typeid(PyTracker));
    static const py::detail::type_info* const result_type = py::detail::get_type_info(typeid(TrackResult));
    // `self` is a Tracker (CPython checks it before calling a method descriptor), perhaps one made by
    // Tracker.__new__ or a subclass whose __init__ never built the C++ object.
    const py::detail::value_and_holder vh =
        reinterpret_cast<py::detail::instance*>(self)->get_value_and_holder(tracker_type, false);
    if (!vh || !vh.holder_constructed()) {
      PyErr_SetString(PyExc_TypeError, "this Tracker was never initialised: Tracker.__init__ was not called");
      return nullptr;
    }
    // The arguments as update(boxes, scores=None, info=None, box_order="hwlxyzr") binds them.
    std::array<PyObject*, 4> arg{};
    if (nargs > 4) return general();
    for (Py_ssize_t k = 0; k < nargs; ++k) arg[static_cast<std::size_t>(k)] = args[k];
    const Py_ssize_t n_kw = kwnames != nullptr ? PyTuple_GET_SIZE(kwnames) : 0;
    for (Py_ssize_t k = 0; k < n_kw; ++k) {
      const int p = fast::parameter(PyTuple_GET_ITEM(kwnames, k));
      if (p < 0 || arg[static_cast<std::size_t>(p)] != nullptr) return general();  // its TypeError
      arg[static_cast<std::size_t>(p)] = args[nargs + k];
    }
    const auto given = [&](int p) {
      return arg[static_cast<std::size_t>(p)] != nullptr && arg[static_cast<std::size_t>(p)] != Py_None;
    };
    if (arg[0] == nullptr || given(2)) return general();
    bool hwl = true;
    if (arg[3] != nullptr) {
      if (!PyUnicode_Check(arg[3])) return general();
      if (PyUnicode_CompareWithASCIIString(arg[3], "xyzylwh") == 0) {
        hwl = false;
      } else if (PyUnicode_CompareWithASCIIString(arg[3], "hwlxyzr") != 0) {
        return general();
      }
    }
    const double* boxes = nullptr;
    const Py_intptr_t* dims = fast::float64_dims(arg[0], 2, &boxes);
    if (dims == nullptr || dims[1] != 7) return general();
    const py::ssize_t n = dims[0];
    const double* scores = nullptr;
    if (given(1)) {
      const Py_intptr_t* sd = fast::float64_dims(arg[1], 1, &scores);
      if (sd == nullptr || sd[0] != n) return general();
    }
    PyTracker& t = *vh.value_ptr<PyTracker>();
    TrackResult res;
    {
      auto lock = t.acquire();
      if (t.info_cols_ >= 0 || !t.info_.empty()) {
        lock.unlock();  // info was given before: its rows follow the tracks, which update() keeps
        return general();
      }
      t.load(boxes, n, scores, hwl);
      res = t.result(t.run(), hwl);
    }
    const auto move = [](const void* p) -> void* {
      return new TrackResult(std::move(*static_cast<TrackResult*>(const_cast<void*>(p))));
    };
    return py::detail::type_caster_generic::cast(&res, py::return_value_policy::move, py::handle(), result_type,
                                                 nullptr, move)
        .ptr();
  } catch (...) {
    fast::set_python_error();
    return nullptr;
  }
}

TrackerConfig make_config(const std::optional<std::string>& preset,
                          const std::optional<std::string>& category,
                          const std::optional<std::string>& metric,
                          const std::optional<double>& threshold,
                          const std::optional<std::string>& algorithm,
                          const std::optional<int>& min_hits,
                          const std::optional<int>& max_age,
                          const std::optional<bool>& orientation_correction,
                          const std::optional<bool>& angular_velocity,
                          const std::optional<py::dict>& noise,
                          const py::kwargs& fields) {
  TrackerConfig c;
  if (preset || category) {
    // A category alone is one of the default preset's classes (kitti-2020, whose settings are the defaults).
    const std::string name = preset.value_or("kitti-2020");
    const Preset* p = find_preset(name);
    if (p == nullptr) throw py::value_error(fmt::format("unknown preset \"{}\"", name));
    if (!category) throw py::value_error(fmt::format("preset \"{}\" needs a category (the class name)", name));
    const ClassConfig* cc = p->find(*category);
    if (cc == nullptr) {
      std::string known;
      for (const ClassConfig& k : p->classes)
        known += fmt::format("{}{}", known.empty() ? "" : ", ", k.object_class.name);
      throw py::value_error(fmt::format("preset \"{}\" has no category \"{}\" (it has: {})", name, *category, known));
    }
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
        throw py::value_error(fmt::format("noise[\"{}\"] must be a number, got {}", key, type_name(v)));
      }
      *f = v.cast<double>();
    }
  }
  // Every other field of the config table by its name (two_stage_score=1.0, time_aware=True, ...).
  for (const auto& [k, v] : fields) {
    const std::string key = py::str(k);
    const ConfigField* f = find_config_field(key);
    if (f == nullptr || key.starts_with("noise.")) {
      throw py::type_error(fmt::format("unknown keyword argument \"{}\" (not a tracker config field)", key));
    }
    std::string text;
    if (py::isinstance<py::bool_>(v)) {
      text = v.cast<bool>() ? "true" : "false";
    } else if (py::isinstance<py::int_>(v)) {
      text = std::string(py::str(v));
    } else if (py::isinstance<py::float_>(v)) {
      text = fmt::format("{}", v.cast<double>());
    } else if (py::isinstance<py::str>(v)) {
      text = v.cast<std::string>();
    } else {
      throw py::value_error(fmt::format("{} must be {}, got {}", key, f->type, type_name(v)));
    }
    if (const std::string e = set_config_field(c, key, text); !e.empty()) throw py::value_error(e);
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
  // The rest of the config table, typed.
  for (const ConfigField& f : config_fields()) {
    if (f.name.starts_with("noise.") || d.contains(std::string(f.name))) continue;
    const std::string text = config_field_text(c, f.name);
    const std::string key(f.name);
    if (f.type == "a number") {
      d[key.c_str()] = py::float_(py::str(text == "inf" ? "inf" : text == "-inf" ? "-inf" : text));
    } else if (f.type == "an integer") {
      d[key.c_str()] = py::int_(std::stoi(text));
    } else if (f.type == "true or false") {
      d[key.c_str()] = text == "true";
    } else {
      d[key.c_str()] = text;
    }
  }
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

/// Tracker.update's docstring, with the signature line CPython's inspect reads from a C method.
constexpr char kUpdateDoc[] =
    R"doc(update($self, /, boxes, scores=None, info=None, box_order='hwlxyzr', *, velocities=None, timestamp=None, ego_motion=None)
--

Processes one frame; call it for every frame, with an empty (0, 7) array when there is nothing.

boxes: (N, 7) real array, AB3DMOT's order h, w, l, x, y, z, rot_y (box_order="xyzylwh" for x, y, z, yaw,
l, w, h); float or integer dtype, any strides (booleans and complex numbers are refused). scores: (N,)
(default 1). info: (N, K) rows carried to the tracks they feed: TrackResult.info holds, per track, the row
of its last matched detection, NaN when that detection's frame came without info. velocities: (N, 2), the
detector's ground velocity (vx, vz) in m/s (used with detection_velocity). timestamp: the frame's time in
seconds (used with time_aware). ego_motion: (3, 4) or (4, 4), the sensor's motion since the previous frame
as current_from_previous [R | t]; each track's prediction is moved by it. Returns a TrackResult
(ids, boxes in the same order, scores, info). The GIL is released while the C++ tracker runs; calls on
one Tracker from several threads are safe and take turns. Raises ValueError naming the row and field for
a wrong shape, a NaN or infinite value or a size that is not positive (as the file readers do), and
OverflowError when the track IDs would run out.
)doc";

void bind_track(py::module_& m) {
  py::class_<TrackResult>(m, "TrackResult", "The tracks reported in one frame, as numpy arrays (M rows).")
      .def_readonly("ids", &TrackResult::ids, "int64 (M,): positive track IDs")
      .def_readonly("boxes", &TrackResult::boxes, "float64 (M, 7): boxes in the box_order of the update")
      .def_readonly("scores", &TrackResult::scores, "float64 (M,): score of each track's last matched detection")
      .def_readonly("info", &TrackResult::info,
                    "float64 (M, K): info row of each track's last matched detection, or None")
      .def("__len__", [](const TrackResult& r) { return r.size; })
      .def("__repr__", [](const TrackResult& r) { return fmt::format("TrackResult({} tracks)", r.size); });

  py::class_<PyTracker> tracker(m, "Tracker", R"doc(
AB3DMOT's online 3D multi-object tracker for one object class.

Tracker(preset="kitti-2020", category="Car") takes a preset's settings for a class; keyword arguments set
or override every field: metric ("iou_3d", "giou_3d", "iou_bev", "giou_bev", "dist_3d", "dist_bev",
"mahalanobis", "ro_gdiou_bev"), threshold (IoU-like: minimum affinity; distances: maximum, metres), algorithm ("hungarian",
"greedy"), min_hits, max_age (frames), orientation_correction, angular_velocity, noise (dict of variances),
first_id, and any other field of the tracker config by its name (two_stage_score=1.0, score_decay=2.0,
min_report_score=0.0, score_floor, nms_threshold, nms_scale, back_predict, aligned_overlap, size_window, heading_window, offline_smoothing (batch runs only), min_track_score, time_aware, frame_period,
detection_velocity, velocity_variance, association; see `mot3d presets --preset P`).
Boxes are in the KITTI camera frame (x right, y down, z forward; (x, y, z) the bottom centre).
)doc");
  tracker
      .def(py::init([](std::optional<std::string> preset, std::optional<std::string> category,
                       std::optional<std::string> metric, const py::object& threshold,
                       std::optional<std::string> algorithm, const py::object& min_hits, const py::object& max_age,
                       std::optional<bool> orientation_correction, std::optional<bool> angular_velocity,
                       std::optional<py::dict> noise, const py::object& first_id, const py::kwargs& fields) {
             if (py::isinstance<py::bool_>(first_id) || !py::isinstance<py::int_>(first_id)) {
               throw py::type_error(fmt::format("first_id must be an int, got {}", type_name(first_id)));
             }
             return std::make_unique<PyTracker>(
                 make_config(preset, category, metric, strict_real(threshold, "threshold"), algorithm,
                             strict_int(min_hits, "min_hits"), strict_int(max_age, "max_age"), orientation_correction,
                             angular_velocity, noise, fields),
                 checked_first_id(first_id.cast<py::int_>()));
           }),
           py::arg("preset") = py::none(), py::arg("category") = py::none(), py::kw_only(),
           py::arg("metric") = py::none(), py::arg("threshold") = py::none(), py::arg("algorithm") = py::none(),
           py::arg("min_hits") = py::none(), py::arg("max_age") = py::none(),
           py::arg("orientation_correction") = py::none(), py::arg("angular_velocity") = py::none(),
           py::arg("noise") = py::none(), py::arg("first_id") = 1)
      .def("_update", &PyTracker::update, py::arg("boxes"), py::arg("scores") = py::none(),
           py::arg("info") = py::none(), py::arg("box_order") = "hwlxyzr", py::kw_only(),
           py::arg("velocities") = py::none(), py::arg("timestamp") = py::none(), py::arg("ego_motion") = py::none(),
           "update() for every argument form (update() hands it what it does not read)")
      .def("reset", &PyTracker::reset, "Forgets every track and the frame count; IDs restart at first_id.")
      .def_property_readonly("tracks", &PyTracker::tracks,
                             "Live tracks as dicts: id, box (hwlxyzr), velocity, state, covariance, hits, "
                             "time_since_update, age, status, score.")
      .def_property_readonly("frame_count", &PyTracker::frame_count)
      .def_property_readonly("next_id", &PyTracker::next_id)
      .def_property_readonly(
          "config", [](const PyTracker& t) { return config_dict(t.config()); },
          "Every setting: metric, threshold, algorithm, min_hits, max_age, orientation_correction, "
          "angular_velocity, noise (dict of variances), and every other field of the config table.");
  // update() as a C method taking its arguments as CPython passes them (vectorcall), not through pybind11's
  // dispatcher: that took 2 of the 3 microseconds a KITTI frame spent in the binding.
  static PyMethodDef update_def = {"update",
                                   reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)()>(&PyTracker::fast_update)),
                                   METH_FASTCALL | METH_KEYWORDS, kUpdateDoc};
  PyObject* update = PyDescr_NewMethod(reinterpret_cast<PyTypeObject*>(tracker.ptr()), &update_def);
  if (update == nullptr) throw py::error_already_set();
  py::setattr(tracker, "update", py::reinterpret_steal<py::object>(update));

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
         const std::vector<std::string>& classes, int threads, const std::optional<std::filesystem::path>& seqmap,
         const std::optional<std::filesystem::path>& poses, const std::optional<std::filesystem::path>& oxts,
         const std::optional<std::filesystem::path>& calib, const std::optional<std::string>& compat) {
        TrackRequest r;
        r.detections = dets;
        r.out = out;
        r.preset = preset;
        r.config = config;
        r.classes = classes;
        r.threads = threads;
        r.seqmap = seqmap;
        r.poses = poses;
        r.oxts = oxts;
        r.calib = calib;
        r.compat = compat;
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
      py::arg("seqmap"), py::arg("poses"), py::arg("oxts"), py::arg("calib"), py::arg("compat"));
  m.def(
      "_track_nuscenes",
      [](const std::filesystem::path& dataroot, const std::filesystem::path& detections,
         const std::filesystem::path& out, const std::string& version, const std::string& split,
         const std::optional<std::string>& preset, const std::optional<std::filesystem::path>& config,
         const std::vector<std::string>& classes, int threads) {
        NuscenesTrackRequest r;
        r.dataroot = dataroot;
        r.detections = detections;
        r.out = out;
        r.version = version;
        r.split = split;
        r.preset = preset;
        r.config = config;
        r.classes = classes;
        r.threads = threads;
        std::string summary;
        {
          py::gil_scoped_release release;
          summary = run_nuscenes_tracking(r).to_json();
        }
        return py::module_::import("json").attr("loads")(summary);
      },
      py::arg("dataroot"), py::arg("detections"), py::arg("out"), py::arg("version"), py::arg("split"),
      py::arg("preset"), py::arg("config"), py::arg("classes"), py::arg("threads"));
}

}  // namespace mot3d::python
