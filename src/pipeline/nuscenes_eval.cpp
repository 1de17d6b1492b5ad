#include "mot3d/pipeline/nuscenes_eval.hpp"

#include <chrono>

#include "mot3d/io/atomic_file.hpp"

namespace mot3d {

NuscenesEvalRun run_nuscenes_evaluation(const NuscenesEvalRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::NuscenesDataset dataset = io::read_nuscenes_dataset(r.dataroot, r.version);
  const std::vector<const io::NuscenesScene*> scenes = io::scenes_in_split(dataset, r.split);
  const io::NuscenesSubmission tracks = io::read_nuscenes_submission(r.results, io::NuscenesSubmissionKind::kTracking);
  io::check_submission_covers(tracks, r.results, dataset, scenes);
  NuscenesEvalRun run;
  eval::NuscenesDevkitOptions options;
  options.compat_interpolation = r.compat_devkit;
  run.result = eval::evaluate_nuscenes_tracking(dataset, scenes, tracks, options);
  run.scenes = scenes.size();
  for (const io::NuscenesScene* s : scenes) run.samples += s->samples.size();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.out) {
    std::filesystem::create_directories(*r.out);
    io::write_file_atomic(*r.out / "metrics_summary.json", run.result.summary_json(run.seconds));
    io::write_file_atomic(*r.out / "metrics_details.json", run.result.details_json());
    io::write_file_atomic(*r.out / "metrics_hota_idf1.json", run.result.hota_idf1_json());
  }
  return run;
}

}  // namespace mot3d
