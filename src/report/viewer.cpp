#include "mot3d/report/viewer.hpp"

#include <algorithm>
#include <map>
#include <span>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "../eval/lower.hpp"
#include "html.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/detections.hpp"
#include "mot3d/track/presets.hpp"
#include "viewer_page.hpp"  // generated from viewer_page.html

namespace mot3d::report {
namespace {

using detail::escape;
using eval::detail::lower;

ViewerBox box_of(const io::KittiObject& o) {
  return {o.track_id, o.box.x, o.box.z, o.box.l, o.box.w, o.box.yaw, o.type};
}

/// The template with each placeholder replaced where the template has it, in one pass: what a value holds
/// (a title or a path with "@DATA@" in it) is never taken for a placeholder.
std::string fill_template(std::string_view page,
                          std::span<const std::pair<std::string_view, std::string_view>> values) {
  std::string out;
  out.reserve(page.size() + 4096);
  std::size_t i = 0;
  while (i < page.size()) {
    const std::size_t at = page.find('@', i);
    if (at == std::string_view::npos) break;
    bool replaced = false;
    for (const auto& [key, value] : values) {
      if (page.substr(at, key.size()) == key) {
        out.append(page.substr(i, at - i));
        out.append(value);
        i = at + key.size();
        replaced = true;
        break;
      }
    }
    if (!replaced) {
      out.append(page.substr(i, at + 1 - i));
      i = at + 1;
    }
  }
  out.append(page.substr(std::min(i, page.size())));
  return out;
}

void replace_all(std::string& s, std::string_view what, std::string_view with) {
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + with.size())) {
    s.replace(at, what.size(), with);
  }
}

}  // namespace

std::vector<SequenceView> build_views(const std::vector<eval::EvalSequence>& sequences,
                                      const std::vector<eval::EvalClass>& classes,
                                      const std::vector<eval::LocatedErrors>& errors) {
  std::vector<SequenceView> views;
  const auto of_classes = [&](std::string_view type) {
    const std::string t = lower(type);
    return std::any_of(classes.begin(), classes.end(), [&](const eval::EvalClass& c) {
      return t == c.type || (!c.neighbour.empty() && t == c.neighbour);
    });
  };
  for (const eval::EvalSequence& s : sequences) {
    SequenceView v;
    v.name = s.name;
    // The devkit's frame count is one more than the range; the viewer shows the range itself.
    const int n = std::max(0, s.n_frames - 1);
    v.frames.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) v.frames[static_cast<std::size_t>(k)].frame = s.first_frame + k;
    const auto at = [&](int frame) -> ViewerFrame* {
      const int k = frame - s.first_frame;
      return k >= 0 && k < n ? &v.frames[static_cast<std::size_t>(k)] : nullptr;
    };
    for (const io::KittiObject& o : s.tracks) {
      if (ViewerFrame* f = at(o.frame); f != nullptr && of_classes(o.type)) f->tracks.push_back(box_of(o));
    }
    for (const io::KittiObject& o : s.ground_truth) {
      if (ViewerFrame* f = at(o.frame); f != nullptr && o.track_id >= 0 && of_classes(o.type)) {
        f->ground_truth.push_back(box_of(o));
      }
    }
    views.push_back(std::move(v));
  }
  for (const eval::LocatedErrors& located : errors) {
    for (const eval::ErrorEvent& e : located.events) {
      SequenceView& v = views.at(e.sequence);
      const int k = e.frame - sequences[e.sequence].first_frame;
      if (k < 0 || k >= static_cast<int>(v.frames.size())) continue;
      v.frames[static_cast<std::size_t>(k)].errors.push_back(
          {e.kind, {e.id, e.box.x, e.box.z, e.box.l, e.box.w, e.box.yaw, e.row != nullptr ? e.row->type : ""}});
    }
  }
  return views;
}

void add_detections(std::vector<SequenceView>& views,
                    const std::filesystem::path& dir,
                    const std::vector<eval::EvalClass>& classes) {
  for (SequenceView& v : views) {
    v.has_detections = true;
    const std::filesystem::path file = dir / (v.name + ".txt");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec) || v.frames.empty()) continue;
    const int first = v.frames.front().frame;
    for (const io::FrameDetection& d : io::read_ab3dmot_detections(file.string(), kitti_dataset())) {
      const ObjectClass* c = kitti_dataset().find(d.detection.class_id);
      const int k = d.frame - first;
      if (c == nullptr || k < 0 || k >= static_cast<int>(v.frames.size())) continue;
      const std::string type = lower(c->name);
      if (std::none_of(classes.begin(), classes.end(), [&](const eval::EvalClass& e) { return e.type == type; }))
        continue;
      const Box3D& b = d.detection.box;
      v.frames[static_cast<std::size_t>(k)].detections.push_back({-1, b.x, b.z, b.l, b.w, b.yaw, std::string(c->name)});
    }
  }
}

std::string viewer_page(const SequenceView& view, const std::string& title, const std::string& index) {
  nlohmann::json frames = nlohmann::json::array();
  const auto row = [](const ViewerBox& b) { return nlohmann::json{b.id, b.x, b.z, b.l, b.w, b.yaw, b.cls}; };
  for (const ViewerFrame& f : view.frames) {
    nlohmann::json t = nlohmann::json::array(), g = nlohmann::json::array(), e = nlohmann::json::array(),
                   d = nlohmann::json::array();
    for (const ViewerBox& b : f.tracks) t.push_back(row(b));
    for (const ViewerBox& b : f.ground_truth) g.push_back(row(b));
    for (const ViewerBox& b : f.detections) d.push_back(row(b));
    for (const ViewerError& x : f.errors) {
      e.push_back({static_cast<int>(x.kind), x.box.id, x.box.x, x.box.z, x.box.l, x.box.w, x.box.yaw});
    }
    frames.push_back(
        {{"f", f.frame}, {"t", std::move(t)}, {"g", std::move(g)}, {"d", std::move(d)}, {"e", std::move(e)}});
  }
  std::string data =
      nlohmann::json{{"sequence", view.name}, {"has_detections", view.has_detections}, {"frames", std::move(frames)}}
          .dump();
  replace_all(data, "</", "<\\/");  // nothing in the data can close its script element
  const std::string t = escape(title), i = escape(index);
  constexpr std::string_view kKittiAbout =
      "Bird's-eye view (x to the right, z forward, the ego\nvehicle at the origin, a 10 m grid). Errors as the "
      "evaluation counts them for its class rows: at each class's\nbest-MOTA score threshold over all the sequences.";
  const std::string_view about = view.about.empty() ? kKittiAbout : std::string_view(view.about);
  const std::pair<std::string_view, std::string_view> values[] = {
      {"@TITLE@", t}, {"@INDEX@", i}, {"@ABOUT@", about}, {"@DATA@", data}};
  return fill_template(detail::kViewerPage, values);
}

std::vector<std::string> write_viewer_pages(const std::vector<SequenceView>& views,
                                            const std::filesystem::path& dir,
                                            const std::string& title) {
  std::vector<std::string> pages;
  for (const SequenceView& v : views) {
    const std::string rel = fmt::format("sequences/{}.html", v.name);
    io::write_file_atomic(dir / rel, viewer_page(v, fmt::format("{}: sequence {}", title, v.name), "../index.html"));
    pages.push_back(rel);
  }
  return pages;
}

}  // namespace mot3d::report
