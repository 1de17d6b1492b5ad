#include "mot3d/pipeline/nuscenes_eval.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"

namespace mot3d {

NuscenesEvalRun run_nuscenes_evaluation(const NuscenesEvalRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (r.out) {
    std::vector<std::filesystem::path> inputs = io::nuscenes_table_paths(r.dataroot, r.version);
    inputs.push_back(r.dataroot);
    inputs.push_back(r.results);
    io::refuse_overwriting_inputs("--out", *r.out, inputs);
    for (const char* file : {"metrics_summary.json", "metrics_details.json", "metrics_hota_idf1.json"}) {
      io::refuse_overwriting_inputs("--out", *r.out / file, inputs);
    }
  }
  if (r.threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", r.threads));
  NuscenesEvalRun run;
  eval::NuscenesDevkitOptions options;
  options.compat_interpolation = r.compat_devkit;
  options.classes = r.classes;
  options.threads = r.threads;
  eval::NuscenesPreparedScenes prepared;
  {
    // With a second thread the submission is read while the tables are; its error, if any, is reported
    // only after the dataset's and the split's, as a one-thread run would.
    std::optional<io::NuscenesSubmission> early;
    std::exception_ptr early_error;
    std::jthread reader;
    if (r.threads > 1) {
      reader = std::jthread([&] {
        try {
          early = io::read_nuscenes_submission(r.results, io::NuscenesSubmissionKind::kTracking);
        } catch (...) {
          early_error = std::current_exception();
        }
      });
    }
    io::NuscenesDataset dataset = io::read_nuscenes_dataset(r.dataroot, r.version);
    const std::vector<const io::NuscenesScene*> scenes = io::scenes_in_split(dataset, r.split);
    std::size_t annotations = 0;
    for (const io::NuscenesScene* scene : scenes) {
      for (const io::NuscenesSample& sample : scene->samples) annotations += sample.annotation_count;
    }
    if (annotations == 0) {
      throw std::invalid_argument(fmt::format(
          "{} {}: the split's {} scenes hold no annotation (sample_annotation.json has none of them): there is no "
          "ground truth to evaluate against (the test split's annotations are not public)",
          r.version, r.split, scenes.size()));
    }
    prepared = eval::prepare_nuscenes_ground_truth(dataset, scenes, options);
    // The annotations are done with (the ground truth holds what the evaluation reads of them): freed
    // before the submission is read, so the two are not held at once. Only the samples are read from here.
    std::vector<io::NuscenesAnnotation>().swap(dataset.annotations);
    if (reader.joinable()) reader.join();
    if (early_error) std::rethrow_exception(early_error);
    const io::NuscenesSubmission tracks =
        early ? std::move(*early) : io::read_nuscenes_submission(r.results, io::NuscenesSubmissionKind::kTracking);
    io::check_submission_covers(tracks, r.results, dataset, scenes);
    run.scenes = scenes.size();
    for (const io::NuscenesScene* s : scenes) run.samples += s->samples.size();
    eval::add_nuscenes_tracks(prepared, scenes, tracks, options);
  }  // the dataset and the submission freed: the evaluation holds only the boxes it reads
  run.result = eval::evaluate_nuscenes_tracking(std::move(prepared), options);
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.out) {
    std::filesystem::create_directories(*r.out);
    io::write_file_atomic(*r.out / "metrics_summary.json", run.result.summary_json(run.seconds));
    io::write_file_atomic(*r.out / "metrics_details.json", run.result.details_json());
    io::write_file_atomic(*r.out / "metrics_hota_idf1.json", run.result.hota_idf1_json());
  }
  return run;
}

namespace {

std::string figure(double v, int decimals) {
  return std::isnan(v) ? std::string("n/a") : fmt::format("{:.{}f}", v, decimals);
}

}  // namespace

std::string nuscenes_eval_table(const NuscenesEvalRequest& r, const NuscenesEvalRun& run) {
  std::string out;
  out +=
      fmt::format("mot3d eval: nuScenes {} {}, {} scenes, {} samples, {} interpolation, {:.3f} s\n", r.version, r.split,
                  run.scenes, run.samples, r.compat_devkit ? "the devkit's (compat)" : "correct", run.seconds);
  out += fmt::format("{:<11} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5} {:>5} {:>6} {:>6}\n", "class",
                     "AMOTA", "AMOTP", "RECALL", "MOTAR", "MOTA", "MOTP", "GT", "FP", "IDS", "FRAG", "TID", "LGD");
  const auto row = [&](const std::string& name, const auto& get) {
    out +=
        fmt::format("{:<11} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>5} {:>5} {:>6} {:>6}\n", name,
                    figure(get("amota"), 3), figure(get("amotp"), 3), figure(get("recall"), 3), figure(get("motar"), 3),
                    figure(get("mota"), 3), figure(get("motp"), 3), figure(get("gt"), 0), figure(get("fp"), 0),
                    figure(get("ids"), 0), figure(get("frag"), 0), figure(get("tid"), 2), figure(get("lgd"), 2));
  };
  for (const auto& c : run.result.classes) row(c.name, [&](const char* m) { return c.label_metric(m); });
  row("mean", [&](const char* m) { return run.result.mean(m); });
  out += fmt::format(
      "{:<11} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}  (TrackEval's definitions, similarity 1 - d / 2 m)\n", "class",
      "HOTA", "DetA", "AssA", "LocA", "IDF1", "IDR", "IDP");
  for (const auto& c : run.result.classes) {
    out +=
        fmt::format("{:<11} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}\n", c.name, figure(c.HOTA, 3), figure(c.DetA, 3),
                    figure(c.AssA, 3), figure(c.LocA, 3), figure(c.IDF1, 3), figure(c.IDR, 3), figure(c.IDP, 3));
  }
  return out;
}

}  // namespace mot3d
