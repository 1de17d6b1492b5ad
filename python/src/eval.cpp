// Bindings of the evaluation: evaluate folders, get the same figures as `mot3d eval --json`.

#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "mot3d/eval/evaluation.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "mot3d/report/eval_report.hpp"

namespace mot3d::python {
namespace {

/// The evaluation classes by name; std::invalid_argument (ValueError in Python) for an unknown one.
std::vector<eval::EvalClass> classes_of(const std::vector<std::string>& names) {
  std::vector<eval::EvalClass> out;
  for (const std::string& c : names) out.push_back(eval::kitti_eval_class(c));
  return out;
}

std::vector<eval::EvalSequence> load(const std::filesystem::path& gt,
                                     const std::filesystem::path& results,
                                     const std::optional<std::string>& seqmap_path) {
  std::optional<std::vector<io::SeqmapEntry>> seqmap;
  if (seqmap_path) seqmap = io::read_seqmap(*seqmap_path);
  return read_eval_folders(gt, results, seqmap);
}

}  // namespace

void bind_eval(py::module_& m) {
  m.def(
      "_evaluate_json",
      [](const std::filesystem::path& gt, const std::filesystem::path& results,
         const std::optional<std::string>& seqmap_path, const std::vector<std::string>& classes,
         const std::string& mode, std::optional<double> threshold, const std::optional<std::string>& compat,
         bool per_sequence) {
        eval::EvalOptions o;
        if (mode == "3d") {
          o.mode = eval::MatchMode::kIou3d;
        } else if (mode == "2d") {
          o.mode = eval::MatchMode::kIou2d;
        } else if (mode == "dist") {
          o.mode = eval::MatchMode::kDistance;
        } else {
          throw py::value_error(fmt::format("unknown mode \"{}\" (3d, 2d, dist)", mode));
        }
        o.threshold = threshold ? *threshold : eval::default_threshold(o.mode);
        if (compat) {
          if (*compat != "ab3dmot-2020")
            throw py::value_error(fmt::format("unknown compat \"{}\" (ab3dmot-2020)", *compat));
          o.compat = eval::Compat::kAb3dmot2020;
        }
        const std::vector<eval::EvalClass> cls = classes_of(classes);  // checked before any file is read
        py::gil_scoped_release release;
        const std::vector<eval::EvalSequence> seqs = load(gt, results, seqmap_path);
        std::vector<eval::ClassEvaluation> out;
        for (const auto& c : cls) out.push_back(eval::evaluate_all(seqs, c, o, per_sequence));
        return report::to_json(out, o, per_sequence);
      },
      py::arg("gt"), py::arg("results"), py::arg("seqmap"), py::arg("classes"), py::arg("mode"), py::arg("threshold"),
      py::arg("compat"), py::arg("per_sequence"));
  m.def(
      "_evaluate_nuscenes_json",
      [](const std::filesystem::path& gt, const std::filesystem::path& results,
         const std::optional<std::string>& seqmap_path, const std::vector<std::string>& classes,
         std::optional<double> distance) {
        eval::NuscenesOptions o;
        if (distance) {
          if (!(*distance > 0.0)) throw py::value_error("the distance threshold must be positive");
          o.distance_threshold_m = *distance;
        }
        const std::vector<eval::EvalClass> cls = classes_of(classes);  // checked before any file is read
        py::gil_scoped_release release;
        const std::vector<eval::EvalSequence> seqs = load(gt, results, seqmap_path);
        std::vector<eval::NuscenesResult> out;
        for (const auto& c : cls) out.push_back(eval::evaluate_nuscenes(seqs, c, o));
        return report::nuscenes_json(out, o);
      },
      py::arg("gt"), py::arg("results"), py::arg("seqmap"), py::arg("classes"), py::arg("distance"));
}

}  // namespace mot3d::python
