#include "mot3d/pipeline/evaluate_folders.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d {
namespace fs = std::filesystem;

std::vector<eval::EvalSequence> read_eval_folders(const fs::path& gt_dir,
                                                  const fs::path& results_dir,
                                                  const std::optional<std::vector<io::SeqmapEntry>>& seqmap) {
  std::error_code ec;
  if (!fs::is_directory(gt_dir, ec)) throw io::ParseError(gt_dir.string(), 0, 0, "not a folder of ground-truth files");
  if (!fs::is_directory(results_dir, ec)) throw io::ParseError(results_dir.string(), 0, 0, "not a folder of results");
  const fs::path res = fs::is_directory(results_dir / "data", ec) ? results_dir / "data" : results_dir;

  std::vector<io::SeqmapEntry> entries;
  if (seqmap) {
    entries = *seqmap;
  } else {
    for (const fs::directory_entry& e : fs::directory_iterator(gt_dir)) {
      if (e.is_regular_file() && e.path().extension() == ".txt") entries.push_back({e.path().stem().string(), 0, 0});
    }
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
    if (entries.empty()) throw io::ParseError(gt_dir.string(), 0, 0, "no ground-truth files (*.txt) found");
  }
  std::vector<eval::EvalSequence> out;
  std::size_t with_results = 0;
  for (const io::SeqmapEntry& e : entries) {
    eval::EvalSequence s;
    s.name = e.name;
    s.gt_file = (gt_dir / (e.name + ".txt")).string();
    s.results_file = (res / (e.name + ".txt")).string();
    if (!fs::is_regular_file(s.gt_file, ec)) throw io::ParseError(s.gt_file, 0, 0, "missing ground-truth file");
    s.ground_truth = io::read_kitti_tracking(s.gt_file);
    if (fs::exists(s.results_file, ec)) {
      s.tracks = io::read_kitti_tracking(s.results_file);
      ++with_results;
    }
    if (seqmap) {
      s.first_frame = e.first_frame;
      s.n_frames = e.last_frame_plus_one - e.first_frame + 1;  // the devkit counts one frame more
    } else {
      int last = -1;
      for (const auto& o : s.ground_truth) last = std::max(last, o.frame);
      for (const auto& o : s.tracks) last = std::max(last, o.frame);
      s.first_frame = 0;
      s.n_frames = last + 2;
    }
    out.push_back(std::move(s));
  }
  if (!out.empty() && with_results == 0) {
    throw io::ParseError(res.string(), 0, 0,
                         fmt::format("no results file for any of the {} sequences (looked for {}, ...): is this the "
                                     "folder `mot3d track --out` wrote?",
                                     out.size(), out.front().results_file));
  }
  return out;
}

}  // namespace mot3d
