#include "mot3d/report/waymo_report.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <fmt/format.h>

#include "html.hpp"
#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/waymo.hpp"
#include "plot.hpp"

namespace mot3d::report {
namespace {

using detail::escape;

/// A box in the viewer's plane: its x to the right and z forward, so the vehicle frame's forward (x) is
/// up and its left (y) is left; a heading h (counter-clockwise from forward) is the viewer's -h - pi/2.
ViewerBox viewer_box(const eval::WaymoEvalBox& b, std::int64_t id) {
  return {id,
          -b.center_y,
          b.center_x,
          b.length,
          b.width,
          -b.heading - 0.5 * std::numbers::pi,
          std::string(io::waymo_type_name(b.type))};
}

eval::ErrorKind viewer_kind(eval::WaymoErrorKind k) {
  switch (k) {
    case eval::WaymoErrorKind::kMiss:
      return eval::ErrorKind::kMiss;
    case eval::WaymoErrorKind::kFalsePositive:
      return eval::ErrorKind::kFalsePositive;
    case eval::WaymoErrorKind::kMismatch:
      break;
  }
  return eval::ErrorKind::kIdSwitch;
}

/// The line's MOTA at cutoff k, as a double (0 where it has no ground truth).
double mota_at(const eval::WaymoBreakdown& b, std::size_t k) {
  const eval::WaymoCounts& m = b.per_cutoff[k];
  if (m.num_objects_gt == 0) return 0.0;
  return 1.0 - static_cast<double>(m.num_misses + m.num_fps + m.num_mismatches) / static_cast<double>(m.num_objects_gt);
}

std::string pct(double v) { return std::isfinite(v) ? fmt::format("{:.2f}", 100.0 * v) : std::string("n/a"); }

}  // namespace

std::vector<SequenceView> waymo_views(std::span<const eval::WaymoContext> contexts,
                                      std::span<const eval::WaymoBreakdown> breakdowns) {
  std::vector<SequenceView> views;
  views.reserve(contexts.size());
  for (const eval::WaymoContext& c : contexts) {
    SequenceView v;
    v.name = c.name;
    v.about =
        "Bird's-eye view of each frame's vehicle frame (forward up, left to the left, the ego vehicle at the "
        "origin, a 10 m grid): the predictions as tracks, every type's ground truth dashed. Errors as each type's "
        "LEVEL_2 line counts them, at its chosen score cutoff (0.00 for a line without one); mismatches are "
        "marked as ID switches. Frame k is the context's k-th timestamp.";
    // The predictions' own track IDs when every one is a decimal number, else their order of appearance.
    std::vector<std::int64_t> shown(c.prediction_ids.size());
    for (std::size_t i = 0; i < shown.size(); ++i) {
      const std::string& s = c.prediction_ids[i];
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), shown[i]);
      if (ec != std::errc() || end != s.data() + s.size() || s.empty()) {
        for (std::size_t k = 0; k < shown.size(); ++k) shown[k] = static_cast<std::int64_t>(k);
        break;
      }
    }
    const auto track_id = [&](const eval::WaymoEvalBox& b) { return shown[static_cast<std::size_t>(b.id)]; };
    v.frames.resize(c.frames.size());
    for (std::size_t f = 0; f < c.frames.size(); ++f) {
      ViewerFrame& out = v.frames[f];
      out.frame = static_cast<int>(f);
      for (const eval::WaymoEvalBox& b : c.frames[f].predictions) {
        if (b.type != io::WaymoType::kUnknown) out.tracks.push_back(viewer_box(b, track_id(b)));
      }
      for (const eval::WaymoEvalBox& b : c.frames[f].ground_truth) {
        if (b.type != io::WaymoType::kUnknown) out.ground_truth.push_back(viewer_box(b, b.id));
      }
    }
    for (const eval::WaymoError& e : eval::locate_waymo_errors(c, breakdowns)) {
      const std::int64_t id = e.kind == eval::WaymoErrorKind::kMiss ? e.box->id : track_id(*e.box);
      v.frames[e.frame].errors.push_back({viewer_kind(e.kind), viewer_box(*e.box, id)});
    }
    views.push_back(std::move(v));
  }
  return views;
}

void add_waymo_detections(std::vector<SequenceView>& views,
                          std::span<const eval::WaymoContext> contexts,
                          const std::filesystem::path& detections) {
  std::unordered_map<std::string, std::size_t> view_of;
  std::vector<std::unordered_map<std::int64_t, std::size_t>> frame_of(contexts.size());
  for (std::size_t i = 0; i < contexts.size() && i < views.size(); ++i) {
    views[i].has_detections = true;
    view_of.emplace(contexts[i].name, i);
    for (std::size_t f = 0; f < contexts[i].frames.size(); ++f) {
      frame_of[i].emplace(contexts[i].frames[f].timestamp_micros, f);
    }
  }
  io::for_each_waymo_object(detections, [&](io::WaymoObject&& o, std::size_t) {
    if (o.type == io::WaymoType::kUnknown) return;
    const auto v = view_of.find(o.context_name);
    if (v == view_of.end()) return;
    const auto f = frame_of[v->second].find(o.timestamp_micros);
    if (f == frame_of[v->second].end()) return;
    views[v->second].frames[f->second].detections.push_back(viewer_box(eval::WaymoEvalBox::of(o), -1));
  });
}

void waymo_html_report(std::span<const eval::WaymoBreakdown> breakdowns,
                       std::span<const eval::WaymoIdentityFigures> identity,
                       const std::string& headline,
                       const std::filesystem::path& dir,
                       const std::string& title,
                       const std::vector<std::string>& viewer_pages) {
  // The plots: each type's MOTA against the cutoff at both levels, and its LEVEL_2 error rates.
  std::vector<std::string> images;
  std::vector<double> cutoffs(eval::kWaymoScoreCutoffs);
  for (int k = 0; k < eval::kWaymoScoreCutoffs; ++k) cutoffs[static_cast<std::size_t>(k)] = eval::waymo_score_cutoff(k);
  for (const eval::WaymoBreakdown& l1 : breakdowns) {
    if (l1.range >= 0 || l1.level != 1) continue;
    const eval::WaymoBreakdown* l2 = nullptr;
    for (const eval::WaymoBreakdown& b : breakdowns) {
      if (b.type == l1.type && b.range < 0 && b.level == 2) l2 = &b;
    }
    if (l2 == nullptr) continue;
    const std::string type(io::waymo_type_name(l1.type));
    Plot mota{fmt::format("MOTA - score cutoff ({})", type), "score cutoff", "MOTA (below 0 drawn at 0)", {}, true, {}};
    Plot errors{fmt::format("LEVEL_2 errors per ground-truth box - score cutoff ({})", type),
                "score cutoff",
                "per ground-truth box",
                {},
                false,
                {}};
    for (const eval::WaymoBreakdown* b : {&l1, l2}) {
      Series s{fmt::format("LEVEL_{}", b->level), cutoffs, {}, false, false, true, {}};
      for (std::size_t k = 0; k < cutoffs.size(); ++k) s.y.push_back(mota_at(*b, k));
      mota.series.push_back(std::move(s));
    }
    const auto rate = [&](const char* name, auto count) {
      Series s{name, cutoffs, {}, false, false, false, {}};
      for (const eval::WaymoCounts& m : l2->per_cutoff) {
        s.y.push_back(m.num_objects_gt > 0 ? static_cast<double>(count(m)) / static_cast<double>(m.num_objects_gt)
                                           : 0.0);
      }
      errors.series.push_back(std::move(s));
    };
    rate("Miss", [](const eval::WaymoCounts& m) { return m.num_misses; });
    rate("FP", [](const eval::WaymoCounts& m) { return m.num_fps; });
    rate("Mismatch", [](const eval::WaymoCounts& m) { return m.num_mismatches; });
    for (auto& [name, plot] :
         {std::pair<std::string, Plot*>{type + "_mota.png", &mota}, {type + "_errors.png", &errors}}) {
      write_png(*plot, dir / name);
      images.push_back(name);
    }
  }

  fmt::memory_buffer out;
  auto o = std::back_inserter(out);
  fmt::format_to(o, "{}", detail::page_start(title));
  fmt::format_to(o,
                 "<p class=\"note\">{}. The official Waymo tracking metrics (3D IoU at least 0.7 for vehicles, 0.5 "
                 "for the others; each line at the score cutoff of its highest MOTA); HOTA and IDF1 in 3D on the "
                 "LEVEL_2 line's predictions.</p>\n<h2>Lines</h2>\n<table>\n",
                 escape(headline));
  fmt::format_to(o,
                 "<tr><th>breakdown</th><th>MOTA</th><th>MOTP</th><th>Miss</th><th>Mismatch</th><th>FP</th>"
                 "<th>cutoff</th><th>gt</th><th>matches</th><th>misses</th><th>fps</th><th>mismatches</th></tr>\n");
  for (const eval::WaymoBreakdown& b : breakdowns) {
    if (b.cutoff < 0) {
      fmt::format_to(
          o,
          "<tr><th>{}</th><td colspan=\"11\">no cutoff with a MOTA above 0 (the official tool prints 0s)</td></tr>\n",
          escape(b.name));
      continue;
    }
    const eval::WaymoCounts& m = b.per_cutoff[static_cast<std::size_t>(b.cutoff)];
    fmt::format_to(o,
                   "<tr><th>{}</th><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td>"
                   "<td>{:.2f}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                   escape(b.name), b.mota, b.motp, b.miss, b.mismatch, b.fp, b.score_cutoff, m.num_objects_gt,
                   m.num_matches, m.num_misses, m.num_fps, m.num_mismatches);
  }
  fmt::format_to(o, "</table>\n");
  if (!identity.empty()) {
    fmt::format_to(o,
                   "<h2>HOTA and IDF1</h2>\n<table>\n<tr><th>type</th><th>cutoff</th><th>HOTA</th><th>DetA</th>"
                   "<th>AssA</th><th>LocA</th><th>IDF1</th><th>IDR</th><th>IDP</th><th>gt</th></tr>\n");
    for (const eval::WaymoIdentityFigures& f : identity) {
      const eval::HotaResult& h = f.hota;
      fmt::format_to(o,
                     "<tr><th>{}</th><td>{:.2f}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "<td>{}</td><td>{}</td></tr>\n",
                     io::waymo_type_name(f.type), f.score_cutoff, pct(eval::HotaResult::mean(h.HOTA)),
                     pct(eval::HotaResult::mean(h.DetA)), pct(eval::HotaResult::mean(h.AssA)),
                     pct(eval::HotaResult::mean(h.LocA)), pct(f.identity.IDF1), pct(f.identity.IDR),
                     pct(f.identity.IDP), f.ground_truth_boxes);
    }
    fmt::format_to(o, "</table>\n<p class=\"note\">Percentages; n/a: undefined for the data.</p>\n");
  }
  if (!viewer_pages.empty()) {
    fmt::format_to(o,
                   "<h2>Frames</h2>\n<p>Step through each context in bird's-eye view (forward up), with every miss, "
                   "false positive and mismatch the types' LEVEL_2 lines count marked on its frame (mismatches "
                   "as ID switches):</p>\n<p class=\"viewers\">");
    for (const std::string& p : viewer_pages) {
      fmt::format_to(o, "<a href=\"{}\">{}</a> ", escape(p), escape(std::filesystem::path(p).stem().string()));
    }
    fmt::format_to(o, "</p>\n");
  }
  fmt::format_to(o, "<h2>Score cutoffs</h2>\n<div class=\"plots\">\n");
  for (const std::string& i : images) fmt::format_to(o, "<img src=\"{0}\" alt=\"{0}\">\n", escape(i));
  fmt::format_to(o, "</div>\n<p class=\"note\">Made by mot3d eval --format waymo.</p>\n</body></html>\n");
  io::write_file_atomic(dir / "index.html", fmt::to_string(out));
}

}  // namespace mot3d::report
