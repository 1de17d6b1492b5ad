// Bindings of the evaluation: one call into pipeline/eval_run.hpp, the same figures as `mot3d eval --json`.

#include <optional>
#include <string>
#include <vector>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "mot3d/pipeline/eval_run.hpp"
#include "mot3d/pipeline/nuscenes_eval.hpp"

namespace mot3d::python {

void bind_eval(py::module_& m) {
  m.def(
      "_evaluate_json",
      [](const std::filesystem::path& gt, const std::filesystem::path& results,
         const std::optional<std::filesystem::path>& seqmap, const std::vector<std::string>& classes,
         const std::optional<std::string>& mode, std::optional<double> threshold,
         const std::optional<std::string>& compat, bool per_sequence, const std::string& protocol) {
        EvalRequest r;
        r.gt_dir = gt;
        r.results_dir = results;
        r.seqmap = seqmap;
        r.classes = classes;
        if (protocol == "nuscenes") {
          r.protocol = EvalProtocol::kNuscenes;
        } else if (protocol != "kitti") {
          throw py::value_error("protocol must be \"kitti\" or \"nuscenes\", got \"" + protocol + "\"");
        }
        r.mode = mode;
        r.threshold = threshold;
        r.compat = compat;
        r.per_sequence = per_sequence;
        py::gil_scoped_release release;
        return eval_json(run_evaluation(r), per_sequence);  // options checked before any file is read
      },
      py::arg("gt"), py::arg("results"), py::arg("seqmap"), py::arg("classes"), py::arg("mode"), py::arg("threshold"),
      py::arg("compat"), py::arg("per_sequence"), py::arg("protocol"));
  m.def(
      "_evaluate_nuscenes",
      [](const std::filesystem::path& dataroot, const std::filesystem::path& results, const std::string& version,
         const std::string& split, const std::optional<std::string>& compat,
         const std::optional<std::filesystem::path>& out, int threads) {
        if (threads < 1) throw py::value_error("threads must be at least 1, got " + std::to_string(threads));
        NuscenesEvalRequest r;
        r.dataroot = dataroot;
        r.results = results;
        r.version = version;
        r.split = split;
        if (compat && *compat != "nuscenes-devkit") {
          throw py::value_error("compat must be \"nuscenes-devkit\" or None, got \"" + *compat + "\"");
        }
        r.compat_devkit = compat.has_value();
        r.out = out;
        r.threads = threads;
        py::gil_scoped_release release;
        const NuscenesEvalRun run = run_nuscenes_evaluation(r);
        return std::pair{run.result.summary_json(run.seconds), run.result.hota_idf1_json()};
      },
      py::arg("dataroot"), py::arg("results"), py::arg("version"), py::arg("split"), py::arg("compat"), py::arg("out"),
      py::arg("threads"));
}

}  // namespace mot3d::python
