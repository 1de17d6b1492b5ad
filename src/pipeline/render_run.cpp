#include "mot3d/pipeline/render_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>

#include <fmt/format.h>

#include "../eval/lower.hpp"
#include "mot3d/detail/parallel_for.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/detections.hpp"
#include "mot3d/io/kitti_calib.hpp"
#include "mot3d/io/kitti_tracking.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/seqmap.hpp"
#include "mot3d/pipeline/evaluate_folders.hpp"
#include "mot3d/render/draw.hpp"
#include "mot3d/render/video.hpp"
#include "mot3d/track/presets.hpp"

namespace mot3d {
namespace fs = std::filesystem;

namespace {

using eval::detail::lower;

/// One sequence's inputs, read and checked before any drawing.
struct SequenceInput {
  std::string name;
  int first = 0, last = -1;  // frames to draw, inclusive
  int last_seen = -1;        // the last frame with a box (last may stop earlier: max_frames)
  std::map<int, render::FrameScene> frames;
  std::optional<io::KittiCalib> calib;
  fs::path image_dir;
};

void require_folder(const fs::path& p, const char* what) {
  std::error_code ec;
  if (!fs::is_directory(p, ec)) throw io::ParseError(p.string(), 0, 0, fmt::format("not a folder of {}", what));
}

SequenceInput read_sequence(const RenderRequest& r,
                            const fs::path& results_file,
                            const std::string& name,
                            const std::optional<io::SeqmapEntry>& range,
                            const std::set<std::string>& classes) {
  SequenceInput s;
  s.name = name;
  const auto wanted = [&](std::string_view type) { return classes.empty() || classes.contains(lower(type)); };
  for (const io::KittiObject& o : io::read_kitti_tracking(results_file.string())) {
    if (!wanted(o.type)) continue;
    render::FrameScene& f = s.frames[o.frame];
    f.tracks.push_back({o.box, o.track_id, fmt::format("{} {}", o.track_id, o.type)});
  }
  if (r.gt) {
    const fs::path file = *r.gt / (name + ".txt");
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw io::ParseError(file.string(), 0, 0, "missing ground-truth file");
    for (const io::KittiObject& o : io::read_kitti_tracking(file.string())) {
      if (o.track_id < 0 || !wanted(o.type)) continue;  // DontCare regions, other classes
      s.frames[o.frame].ground_truth.push_back({o.box, o.track_id, o.type});
    }
  }
  if (r.detections) {
    const fs::path file = *r.detections / (name + ".txt");
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      for (const io::FrameDetection& d : io::read_ab3dmot_detections(file.string(), kitti_dataset())) {
        const ObjectClass* c = kitti_dataset().find(d.detection.class_id);
        if (c == nullptr || !wanted(c->name)) continue;
        s.frames[d.frame].detections.push_back({d.detection.box, -1, std::string(c->name)});
      }
    }
  }
  if (range) {
    s.first = range->first_frame;
    s.last = range->last_frame_plus_one - 1;
  } else if (!s.frames.empty()) {
    s.first = s.frames.begin()->first;
    s.last = s.frames.rbegin()->first;
  }
  if (r.calib) {
    const fs::path file = *r.calib / (name + ".txt");
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      s.calib = io::read_kitti_calib(file.string());
    } else if (r.images) {
      throw io::ParseError(file.string(), 0, 0,
                           fmt::format("missing calibration file: sequence {}'s camera images need its P2", name));
    }
  }
  if (s.last - s.first + 1 > kMaxRenderedFrames && r.max_frames == 0) {
    throw io::ParseError(results_file.string(), 0, 0,
                         fmt::format("sequence {} spans frames {}..{}, more than the {} frames a sequence render draws "
                                     "(every frame of the span, empty ones too): give --max-frames or a seqmap range",
                                     name, s.first, s.last, kMaxRenderedFrames));
  }
  s.last_seen = s.last;
  if (r.max_frames > 0) s.last = std::min(s.last, s.first + r.max_frames - 1);
  if (r.images && s.calib) {
    s.image_dir = *r.images / name;
    // Every image to be drawn on is decoded now, whole, so that a truncated or corrupt one is found before
    // any frame is written rather than half-way through.
    for (int frame = s.first; frame <= s.last; ++frame) {
      const fs::path image = s.image_dir / fmt::format("{:06d}.png", frame);
      std::error_code ec;
      if (!fs::is_regular_file(image, ec)) continue;
      std::ifstream in(image, std::ios::binary);
      char head[8] = {};
      in.read(head, sizeof head);
      if (in.gcount() != 8 || std::string_view(head, 8) != std::string_view("\x89PNG\r\n\x1a\n", 8)) {
        throw io::ParseError(image.string(), 0, 0, "not a PNG image (the camera images must be PNG files)");
      }
      try {
        (void)render::Canvas::from_png(image);
      } catch (const std::runtime_error&) {
        throw io::ParseError(image.string(), 0, 0, "a PNG that does not decode (truncated or corrupt)");
      }
    }
  }
  return s;
}

/// Marks on each frame the errors the evaluation counts: each class (those asked for, or every evaluable
/// class in the results) evaluated over the sequences drawn, with eval::locate_errors.
void add_errors(const RenderRequest& r,
                const fs::path& results,
                const std::map<std::string, std::optional<io::SeqmapEntry>>& wanted,
                std::vector<SequenceInput>& inputs,
                RenderSummary& summary) {
  eval::validate(r.eval);
  std::optional<std::vector<io::SeqmapEntry>> seqmap;
  if (r.seqmap) {
    seqmap.emplace();
    for (const auto& [name, range] : wanted) seqmap->push_back(*range);
  } else {
    seqmap.emplace();  // as `mot3d eval` without a seqmap: every frame up to the last one seen
    for (const SequenceInput& s : inputs) seqmap->push_back({s.name, 0, std::max(s.last_seen, 0) + 1});
  }
  const std::vector<eval::EvalSequence> seqs = read_eval_folders(*r.gt, results, seqmap);
  std::vector<std::string> names = r.classes;
  if (names.empty()) {
    std::set<std::string> present;
    for (const eval::EvalSequence& s : seqs) {
      for (const io::KittiObject& o : s.tracks) present.insert(lower(o.type));
    }
    for (const std::string_view c : eval::eval_class_names()) {
      if (present.contains(eval::eval_class(c).type)) names.emplace_back(c);
    }
  }
  std::map<std::string, std::size_t> input_of;
  for (std::size_t i = 0; i < inputs.size(); ++i) input_of[inputs[i].name] = i;
  for (const std::string& name : names) {
    const eval::EvalClass cls = eval::eval_class(name);
    const eval::LocatedErrors located = eval::locate_errors(seqs, cls, r.eval, r.score_threshold);
    summary.evaluated.emplace_back(cls.name, located.metrics);
    for (const eval::ErrorEvent& e : located.events) {
      SequenceInput& in = inputs[input_of.at(seqs[e.sequence].name)];
      if (e.frame < in.first || e.frame > in.last) continue;
      in.frames[e.frame].errors.push_back({static_cast<render::ErrorMark>(e.kind), e.box, e.id});
    }
  }
}

}  // namespace

RenderSummary run_render(const RenderRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  if (r.max_frames < 0)
    throw std::invalid_argument(fmt::format("max_frames must be 0 (all) or more, got {}", r.max_frames));
  if (r.trail < 0) throw std::invalid_argument(fmt::format("trail must be 0 or more frames, got {}", r.trail));
  if (r.fps < 1 || r.fps > 240) throw std::invalid_argument(fmt::format("fps must be in 1..240, got {}", r.fps));
  if (r.threads < 1) throw std::invalid_argument(fmt::format("threads must be at least 1, got {}", r.threads));
  if (r.images && !r.calib) {
    throw std::invalid_argument("camera images need --calib (the P2 of each sequence) to place the boxes");
  }
  const render::BevRenderer bev(r.view);  // checks the view
  require_folder(r.results, "tracking results");
  std::error_code ec;
  const fs::path res = fs::is_directory(r.results / "data", ec) ? r.results / "data" : r.results;
  if (r.gt) require_folder(*r.gt, "ground-truth labels");
  if (r.calib) require_folder(*r.calib, "calibration files");
  if (r.images) require_folder(*r.images, "camera images");
  if (r.detections) require_folder(*r.detections, "detections");
  std::set<std::string> classes;
  for (const std::string& c : r.classes) classes.insert(eval::eval_class(c).type);  // unknown names: refused

  // Which sequences: the seqmap's, those asked for, or every results file.
  std::map<std::string, std::optional<io::SeqmapEntry>> wanted;
  if (r.seqmap) {
    for (const io::SeqmapEntry& e : io::read_seqmap(r.seqmap->string())) wanted[e.name] = e;
  } else {
    for (const fs::directory_entry& e : fs::directory_iterator(res)) {
      if (e.is_regular_file() && e.path().extension() == ".txt") wanted[e.path().stem().string()] = std::nullopt;
    }
  }
  if (!r.sequences.empty()) {
    std::map<std::string, std::optional<io::SeqmapEntry>> only;
    for (const std::string& s : r.sequences) {
      if (!wanted.contains(s)) throw std::invalid_argument(fmt::format("sequence {} is not in {}", s, res.string()));
      only[s] = wanted[s];
    }
    wanted = std::move(only);
  }
  if (wanted.empty()) throw io::ParseError(res.string(), 0, 0, "no results files (*.txt) to draw");
  {
    // Each sequence's folder is emptied of an earlier run's frames before it is drawn: no input may live there.
    std::vector<fs::path> in_files{r.results, res};
    for (const auto& p : {r.gt, r.calib, r.images, r.detections, r.seqmap}) {
      if (p) in_files.push_back(*p);
    }
    io::refuse_overwriting_inputs("--out", r.out, in_files);
    for (const auto& [name, range] : wanted) io::refuse_overwriting_inputs("--out", r.out / name, in_files, true);
  }
  std::vector<SequenceInput> inputs;
  for (const auto& [name, range] : wanted) {
    const fs::path file = res / (name + ".txt");
    if (!fs::is_regular_file(file, ec)) throw io::ParseError(file.string(), 0, 0, "missing results file");
    inputs.push_back(read_sequence(r, file, name, range, classes));
  }

  RenderSummary summary;
  summary.sequences = inputs.size();
  const bool mark_errors = r.gt && r.errors;
  if (mark_errors) add_errors(r, res, wanted, inputs, summary);
  std::size_t total = 0;
  for (const SequenceInput& s : inputs) total += static_cast<std::size_t>(std::max(0, s.last - s.first + 1));
  std::optional<fs::path> ffmpeg;
  if (r.video) {
    ffmpeg = render::find_ffmpeg();
    if (!ffmpeg) summary.video_note = "ffmpeg is not installed (Debian: apt-get install ffmpeg): frames only, no video";
  } else {
    summary.video_note = "video not asked for";
  }

  std::mutex mutex;  // guards the counts and the progress callback
  std::size_t done = 0;
  std::vector<std::size_t> order(inputs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  detail::parallel_for(order, r.threads, [&] {
    // The side-by-side picture's bird's-eye view is drawn at the camera picture's height (not scaled down,
    // which would shrink its labels): one renderer for that height, made on the first camera frame.
    std::optional<render::BevRenderer> side;
    return [&, canvas = render::Canvas(r.view.width, r.view.height), side](std::size_t i) mutable {
      const SequenceInput& s = inputs[i];
      const fs::path dir = r.out / s.name;
      // Only this run's frames: what an earlier run wrote here would join the video and the folders.
      for (const char* old : {"bev", "camera", "combined"}) fs::remove_all(dir / old);
      fs::remove(dir / "bev.mp4");
      fs::create_directories(dir / "bev");
      render::Trails trails(r.trail);
      std::size_t cameras = 0;
      std::array<std::int64_t, 4> drawn{};
      for (int frame = s.first; frame <= s.last; ++frame) {
        const auto it = s.frames.find(frame);
        render::FrameScene scene = it != s.frames.end() ? it->second : render::FrameScene{};
        scene.frame = frame;
        trails.add(scene);
        render::Layers layers;
        layers.errors = mark_errors;
        for (const render::SceneError& e : scene.errors) ++drawn[static_cast<std::size_t>(e.kind)];
        bev.draw(scene, trails, layers, canvas);
        canvas.write_png(dir / "bev" / fmt::format("{:06d}.png", frame));
        const fs::path image = s.image_dir / fmt::format("{:06d}.png", frame);
        if (s.calib && fs::is_regular_file(image)) {
          render::Canvas camera = render::Canvas::from_png(image);
          render::draw_camera(camera, s.calib->P2, scene, layers);
          fs::create_directories(dir / "camera");
          fs::create_directories(dir / "combined");
          camera.write_png(dir / "camera" / fmt::format("{:06d}.png", frame));
          // Side by side: the camera picture, then the bird's-eye view at its height.
          if (!side || side->view().height != camera.height()) {
            render::BevView v = r.view;
            v.height = camera.height();
            v.width = std::max(
                1, static_cast<int>(std::lround(static_cast<double>(r.view.width) * v.height / r.view.height)));
            side.emplace(v);
          }
          const render::Canvas beside = side->draw(scene, trails, layers);
          render::Canvas both(camera.width() + beside.width(), camera.height());
          both.paste(camera, 0, 0);
          both.paste(beside, camera.width(), 0);
          both.write_png(dir / "combined" / fmt::format("{:06d}.png", frame));
          ++cameras;
        }
        const std::lock_guard lock(mutex);
        ++done;
        if (r.progress) r.progress(done, total);
      }
      bool made = false;
      if (ffmpeg && s.last >= s.first) {
        render::encode_video(*ffmpeg, dir / "bev", s.first, r.fps, dir / "bev.mp4");
        made = true;
      }
      const std::lock_guard lock(mutex);
      summary.frames += static_cast<std::size_t>(std::max(0, s.last - s.first + 1));
      summary.camera_frames += cameras;
      summary.videos += made;
      for (std::size_t k = 0; k < 4; ++k) summary.errors_drawn[k] += drawn[k];
    };
  });
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace mot3d
