#include "mot3d/render/draw.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "graphics_libs.hpp"

namespace mot3d::render {
namespace {

void set_colour(cairo_t* cr, unsigned rgb, double alpha = 1.0) {
  gfx::cairo_set_source_rgba(cr, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0, (rgb & 0xFF) / 255.0,
                             alpha);
}

void set_font(cairo_t* cr, double size, bool bold = false) {
  gfx::cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                              bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  gfx::cairo_set_font_size(cr, size);
}

/// A label on a filled tag (the track's colour), its bottom-left corner at (x, y), kept inside the picture.
void tag(cairo_t* cr, const std::string& text, double x, double y, unsigned rgb, double width, double height) {
  cairo_text_extents_t e;
  gfx::cairo_text_extents(cr, text.c_str(), &e);
  const double pad = 2.0, w = e.x_advance + 2 * pad, h = e.height + 2 * pad;
  x = std::clamp(x, 0.0, std::max(0.0, width - w));
  y = std::clamp(y, h, height);
  set_colour(cr, rgb, 0.85);
  gfx::cairo_rectangle(cr, x, y - h, w, h);
  gfx::cairo_fill(cr);
  gfx::cairo_set_source_rgb(cr, 1, 1, 1);
  gfx::cairo_move_to(cr, x + pad - e.x_bearing, y - pad);
  gfx::cairo_show_text(cr, text.c_str());
}

constexpr unsigned kDetection = 0x8A8F98;  // neutral grey
constexpr unsigned kTruth = 0x111111;      // near black, dashed

void footprint(cairo_t* cr, const BevView& v, const Box3D& b) {
  const std::array<PointBev, 4> c = corners_bev(b);
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d p = v.to_pixel(c[i].x(), c[i].y());
    if (i == 0) {
      gfx::cairo_move_to(cr, p.x(), p.y());
    } else {
      gfx::cairo_line_to(cr, p.x(), p.y());
    }
  }
  gfx::cairo_close_path(cr);
}

void draw_grid(cairo_t* cr, const BevView& v) {
  // Metric grid every 10 m, range rings every 10 m around the ego, labelled along the forward axis.
  gfx::cairo_set_line_width(cr, 1.0);
  set_colour(cr, 0xE4E7EB);
  for (double x = std::ceil(v.x_min / 10.0) * 10.0; x <= v.x_max; x += 10.0) {
    const Eigen::Vector2d a = v.to_pixel(x, v.z_min), b = v.to_pixel(x, v.z_max);
    gfx::cairo_move_to(cr, a.x(), a.y());
    gfx::cairo_line_to(cr, b.x(), b.y());
  }
  for (double z = std::ceil(v.z_min / 10.0) * 10.0; z <= v.z_max; z += 10.0) {
    const Eigen::Vector2d a = v.to_pixel(v.x_min, z), b = v.to_pixel(v.x_max, z);
    gfx::cairo_move_to(cr, a.x(), a.y());
    gfx::cairo_line_to(cr, b.x(), b.y());
  }
  gfx::cairo_stroke(cr);
  const Eigen::Vector2d o = v.to_pixel(0, 0);
  const double reach = std::hypot(std::max(-v.x_min, v.x_max), std::max(-v.z_min, v.z_max));
  set_colour(cr, 0xB8C0CA);
  for (double r = 10.0; r <= reach; r += 10.0) {
    gfx::cairo_new_sub_path(cr);
    gfx::cairo_arc(cr, o.x(), o.y(), r * v.scale(), 0, 2 * std::numbers::pi);
  }
  gfx::cairo_stroke(cr);
  set_font(cr, 11);
  set_colour(cr, 0x6B7480);
  for (double r = 10.0; r <= reach; r += 10.0) {
    if (r > v.z_max) break;
    const Eigen::Vector2d p = v.to_pixel(0, r);
    gfx::cairo_move_to(cr, p.x() + 3, p.y() - 3);
    gfx::cairo_show_text(cr, fmt::format("{:.0f} m", r).c_str());
  }
  // The ego vehicle: a car-sized wedge at the origin, pointing forward.
  const double s = v.scale();
  set_colour(cr, 0x222222);
  gfx::cairo_move_to(cr, o.x(), o.y() - 2.4 * s);
  gfx::cairo_line_to(cr, o.x() + 0.9 * s, o.y() + 1.6 * s);
  gfx::cairo_line_to(cr, o.x() - 0.9 * s, o.y() + 1.6 * s);
  gfx::cairo_close_path(cr);
  gfx::cairo_fill(cr);
  // Scale and axes note.
  set_font(cr, 12);
  set_colour(cr, 0x4A525C);
  gfx::cairo_move_to(cr, 8, v.height - 8);
  gfx::cairo_show_text(cr, "bird's-eye view, 10 m grid");
}

/// The four error marks with this frame's count of each, in a box at the top left.
void legend(cairo_t* cr, const FrameScene& scene) {
  std::array<int, 4> n{};
  for (const SceneError& e : scene.errors) ++n[static_cast<std::size_t>(e.kind)];
  set_font(cr, 12, true);
  const double x0 = 8, y0 = 8, row = 17, w = 118;
  gfx::cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
  gfx::cairo_rectangle(cr, x0, y0, w, 4 * row + 8);
  gfx::cairo_fill(cr);
  for (std::size_t k = 0; k < 4; ++k) {
    const auto kind = static_cast<ErrorMark>(k);
    const double y = y0 + 4 + row * static_cast<double>(k);
    set_colour(cr, error_colour(kind));
    gfx::cairo_rectangle(cr, x0 + 6, y + 3, 12, 10);
    gfx::cairo_fill(cr);
    gfx::cairo_set_source_rgb(cr, 0.12, 0.14, 0.16);
    gfx::cairo_move_to(cr, x0 + 24, y + 13);
    gfx::cairo_show_text(cr, fmt::format("{} {}", error_name(kind), n[k]).c_str());
  }
}

/// A mark centred on (x, y), `r` pixels across: an X for a false positive, a ring for a miss... as the legend.
void error_glyph(cairo_t* cr, ErrorMark kind, double x, double y, double r) {
  set_colour(cr, error_colour(kind));
  gfx::cairo_set_line_width(cr, 2.5);
  switch (kind) {
    case ErrorMark::kFalsePositive:
      gfx::cairo_move_to(cr, x - r, y - r);
      gfx::cairo_line_to(cr, x + r, y + r);
      gfx::cairo_move_to(cr, x + r, y - r);
      gfx::cairo_line_to(cr, x - r, y + r);
      break;
    case ErrorMark::kMiss:
      gfx::cairo_new_sub_path(cr);
      gfx::cairo_arc(cr, x, y, r, 0, 2 * std::numbers::pi);
      break;
    case ErrorMark::kIdSwitch:  // two arrows swapping: a square rotated, with its centre crossed
      gfx::cairo_rectangle(cr, x - r, y - r, 2 * r, 2 * r);
      break;
    case ErrorMark::kFragmentation:
      gfx::cairo_move_to(cr, x, y - r);
      gfx::cairo_line_to(cr, x + r, y);
      gfx::cairo_line_to(cr, x, y + r);
      gfx::cairo_line_to(cr, x - r, y);
      gfx::cairo_close_path(cr);
      break;
  }
  gfx::cairo_stroke(cr);
}

}  // namespace

unsigned error_colour(ErrorMark kind) noexcept {
  switch (kind) {
    case ErrorMark::kFalsePositive:
      return 0xE0242F;
    case ErrorMark::kMiss:
      return 0xF08C00;
    case ErrorMark::kIdSwitch:
      return 0xC2187E;
    case ErrorMark::kFragmentation:
      return 0x1565C0;
  }
  return 0;
}

const char* error_name(ErrorMark kind) noexcept {
  switch (kind) {
    case ErrorMark::kFalsePositive:
      return "FP";
    case ErrorMark::kMiss:
      return "FN";
    case ErrorMark::kIdSwitch:
      return "IDS";
    case ErrorMark::kFragmentation:
      return "FRAG";
  }
  return "";
}

unsigned colour_of(std::int64_t id) noexcept {
  // Hue by the golden angle; saturation and value alternate a little so neighbours differ in more than hue.
  const double h = std::fmod(static_cast<double>(id < 0 ? -id : id) * 0.6180339887498949, 1.0) * 6.0;
  const double s = id % 3 == 0 ? 0.85 : id % 3 == 1 ? 0.7 : 0.95;
  const double v = id % 2 == 0 ? 0.88 : 0.75;
  const int k = static_cast<int>(h) % 6;
  const double f = h - std::floor(h), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  double r = v, g = t, b = p;
  switch (k) {
    case 1:
      r = q, g = v, b = p;
      break;
    case 2:
      r = p, g = v, b = t;
      break;
    case 3:
      r = p, g = q, b = v;
      break;
    case 4:
      r = t, g = p, b = v;
      break;
    case 5:
      r = v, g = p, b = q;
      break;
    default:
      break;
  }
  const auto byte = [](double c) { return static_cast<unsigned>(std::lround(std::clamp(c, 0.0, 1.0) * 255.0)); };
  return byte(r) << 16 | byte(g) << 8 | byte(b);
}

void Trails::add(const FrameScene& scene) {
  for (const SceneBox& t : scene.tracks) {
    auto& path = paths_[t.id];
    path.emplace_back(t.box.x, t.box.z);
    while (static_cast<int>(path.size()) > length_) path.pop_front();
    last_seen_[t.id] = scene.frame;
  }
  for (auto it = last_seen_.begin(); it != last_seen_.end();) {
    if (scene.frame - it->second >= length_) {
      paths_.erase(it->first);
      it = last_seen_.erase(it);
    } else {
      ++it;
    }
  }
}

BevRenderer::BevRenderer(const BevView& view) : view_(view), background_(view.width, view.height, 0xFAFBFC) {
  if (!(view.x_max > view.x_min) || !(view.z_max > view.z_min)) {
    throw std::invalid_argument("a bird's-eye view needs x_max > x_min and z_max > z_min");
  }
  draw_grid(background_.context(), view_);
}

Canvas BevRenderer::draw(const FrameScene& scene, const Trails& trails, const Layers& layers) const {
  Canvas out(view_.width, view_.height);
  draw(scene, trails, layers, out);
  return out;
}

void BevRenderer::draw(const FrameScene& scene, const Trails& trails, const Layers& layers, Canvas& out) const {
  if (out.width() != view_.width || out.height() != view_.height) {
    throw std::invalid_argument("the canvas is not the bird's-eye view's size");
  }
  out.paste(background_, 0, 0);
  cairo_t* cr = out.context();
  gfx::cairo_save(cr);
  gfx::cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (layers.ground_truth) {
    static const double dash[] = {5.0, 3.0};
    gfx::cairo_set_dash(cr, dash, 2, 0);
    gfx::cairo_set_line_width(cr, 1.5);
    set_colour(cr, kTruth);
    for (const SceneBox& g : scene.ground_truth) footprint(cr, view_, g.box);
    gfx::cairo_stroke(cr);
    gfx::cairo_set_dash(cr, nullptr, 0, 0);
  }
  if (layers.detections) {
    gfx::cairo_set_line_width(cr, 1.0);
    set_colour(cr, kDetection);
    for (const SceneBox& d : scene.detections) footprint(cr, view_, d.box);
    gfx::cairo_stroke(cr);
  }
  if (layers.trails) {
    gfx::cairo_set_line_width(cr, 2.0);
    gfx::cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    for (const auto& [id, path] : trails.paths()) {
      if (path.size() < 2) continue;
      set_colour(cr, colour_of(id), 0.55);
      for (std::size_t i = 0; i < path.size(); ++i) {
        const Eigen::Vector2d p = view_.to_pixel(path[i].x(), path[i].y());
        if (i == 0) {
          gfx::cairo_move_to(cr, p.x(), p.y());
        } else {
          gfx::cairo_line_to(cr, p.x(), p.y());
        }
      }
      gfx::cairo_stroke(cr);
    }
  }
  if (layers.tracks) {
    set_font(cr, 11, true);
    for (const SceneBox& t : scene.tracks) {
      const unsigned c = colour_of(t.id);
      footprint(cr, view_, t.box);
      set_colour(cr, c, 0.35);
      gfx::cairo_fill_preserve(cr);
      set_colour(cr, c);
      gfx::cairo_set_line_width(cr, 2.0);
      gfx::cairo_stroke(cr);
      // Heading: from the centre to the middle of the front edge (the box's +x side).
      const Eigen::Vector2d centre = view_.to_pixel(t.box.x, t.box.z);
      const double hx = t.box.x + 0.5 * t.box.l * std::cos(t.box.yaw);
      const double hz = t.box.z - 0.5 * t.box.l * std::sin(t.box.yaw);
      const Eigen::Vector2d head = view_.to_pixel(hx, hz);
      gfx::cairo_move_to(cr, centre.x(), centre.y());
      gfx::cairo_line_to(cr, head.x(), head.y());
      set_colour(cr, 0x1F2328, 0.9);  // dark on the light fill: which way it faces
      gfx::cairo_set_line_width(cr, 1.5);
      gfx::cairo_stroke(cr);
      tag(cr, fmt::format("{}", t.id), centre.x() + 6, centre.y() - 6, c, view_.width, view_.height);
    }
  }
  if (layers.errors && !scene.errors.empty()) {
    for (const SceneError& e : scene.errors) {
      footprint(cr, view_, e.box);
      set_colour(cr, error_colour(e.kind));
      gfx::cairo_set_line_width(cr, 3.0);
      gfx::cairo_stroke(cr);
      const Eigen::Vector2d c = view_.to_pixel(e.box.x, e.box.z);
      error_glyph(cr, e.kind, c.x(), c.y(), std::max(7.0, 0.5 * e.box.l * view_.scale() + 4.0));
    }
  }
  if (layers.errors) legend(cr, scene);
  gfx::cairo_restore(cr);
}

void draw_camera(Canvas& image, const Eigen::Matrix<double, 3, 4>& P, const FrameScene& scene, const Layers& layers) {
  cairo_t* cr = image.context();
  const double w = image.width(), h = image.height();
  std::array<Segment, 12> seg;
  const auto stroke_box = [&](const Box3D& b) {
    const int n = project_box(b, P, w, h, seg);
    for (int i = 0; i < n; ++i) {
      gfx::cairo_move_to(cr, seg[static_cast<std::size_t>(i)].a.x(), seg[static_cast<std::size_t>(i)].a.y());
      gfx::cairo_line_to(cr, seg[static_cast<std::size_t>(i)].b.x(), seg[static_cast<std::size_t>(i)].b.y());
    }
    return n;
  };
  gfx::cairo_save(cr);
  gfx::cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  if (layers.detections) {
    gfx::cairo_set_line_width(cr, 1.0);
    set_colour(cr, 0xE8EAED, 0.8);
    for (const SceneBox& d : scene.detections) stroke_box(d.box);
    gfx::cairo_stroke(cr);
  }
  if (layers.ground_truth) {
    static const double dash[] = {6.0, 4.0};
    gfx::cairo_set_dash(cr, dash, 2, 0);
    gfx::cairo_set_line_width(cr, 1.5);
    set_colour(cr, 0xFFFFFF);
    for (const SceneBox& g : scene.ground_truth) stroke_box(g.box);
    gfx::cairo_stroke(cr);
    gfx::cairo_set_dash(cr, nullptr, 0, 0);
  }
  if (layers.tracks) {
    set_font(cr, 12, true);
    for (const SceneBox& t : scene.tracks) {
      const unsigned c = colour_of(t.id);
      set_colour(cr, c);
      gfx::cairo_set_line_width(cr, 2.0);
      const int n = stroke_box(t.box);  // `seg` keeps these edges for the label below
      if (n == 0) continue;
      gfx::cairo_stroke(cr);
      // The front face crossed (corners 0, 1, 5, 4 lie at +l/2): which way the box faces.
      const std::array<Eigen::Vector3d, 8> k = corners_3d(t.box);
      gfx::cairo_set_line_width(cr, 1.0);
      Segment s;
      if (project_segment(k[0], k[5], P, w, h, s)) {
        gfx::cairo_move_to(cr, s.a.x(), s.a.y());
        gfx::cairo_line_to(cr, s.b.x(), s.b.y());
      }
      if (project_segment(k[1], k[4], P, w, h, s)) {
        gfx::cairo_move_to(cr, s.a.x(), s.a.y());
        gfx::cairo_line_to(cr, s.b.x(), s.b.y());
      }
      gfx::cairo_stroke(cr);
      // The label above the box's highest seen point.
      double top = h, left = w;
      for (int i = 0; i < n; ++i) {
        for (const Eigen::Vector2d& p : {seg[static_cast<std::size_t>(i)].a, seg[static_cast<std::size_t>(i)].b}) {
          if (p.y() < top) top = p.y(), left = p.x();
        }
      }
      tag(cr, t.label.empty() ? fmt::format("{}", t.id) : t.label, left, top - 2, c, w, h);
    }
  }
  if (layers.errors) {
    for (const SceneError& e : scene.errors) {
      set_colour(cr, error_colour(e.kind));
      gfx::cairo_set_line_width(cr, 3.5);
      const int n = stroke_box(e.box);
      gfx::cairo_stroke(cr);
      if (n == 0) continue;
      // The mark at the centre of the box's seen edges, sized by their extent.
      Eigen::Vector2d lo(w, h), hi(0, 0);
      for (int i = 0; i < n; ++i) {
        for (const Eigen::Vector2d& p : {seg[static_cast<std::size_t>(i)].a, seg[static_cast<std::size_t>(i)].b}) {
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
      }
      const Eigen::Vector2d mid = 0.5 * (lo + hi);
      error_glyph(cr, e.kind, mid.x(), mid.y(), std::clamp(0.2 * (hi - lo).minCoeff(), 6.0, 30.0));
    }
    legend(cr, scene);
  }
  gfx::cairo_restore(cr);
}

}  // namespace mot3d::render
