#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <cairo.h>
#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"

namespace mot3d::report {
namespace {

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

/// A "nice" tick step for a range: 1, 2 or 5 times a power of ten, about five ticks.
double tick_step(double range) {
  const double raw = range / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * p) return m * p;
  }
  return 10.0 * p;
}

}  // namespace

void write_png(const LinePlot& plot, const std::filesystem::path& path) {
  constexpr int kW = 720, kH = 480;
  constexpr double kLeft = 80, kRight = 24, kTop = 44, kBottom = 60;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, kW, kH);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);

  double y_max = 1.0;
  if (!plot.unit_y) {
    y_max = 0.0;
    for (double v : plot.y) y_max = std::max(y_max, v);
    if (y_max <= 0.0) y_max = 1.0;
    const double step = tick_step(y_max);
    y_max = std::ceil(y_max / step) * step;
  }
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  const auto px = [&](double x) { return kLeft + std::clamp(x, 0.0, 1.0) * pw; };
  const auto py = [&](double y) { return kTop + ph - std::clamp(y / y_max, 0.0, 1.0) * ph; };

  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  cairo_set_line_width(cr, 1.0);
  // Grid and ticks.
  const double y_step = plot.unit_y ? 0.2 : tick_step(y_max);
  for (int i = 0; i <= 5; ++i) {
    const double x = 0.2 * i;
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, px(x), kTop);
    cairo_line_to(cr, px(x), kTop + ph);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = fmt::format("{:.1f}", x);
    cairo_move_to(cr, px(x) - 10, kTop + ph + 18);
    cairo_show_text(cr, label.c_str());
  }
  for (double y = 0.0; y <= y_max * (1 + 1e-9); y += y_step) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, kLeft, py(y));
    cairo_line_to(cr, kLeft + pw, py(y));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = plot.unit_y ? fmt::format("{:.1f}", y) : fmt::format("{:g}", y);
    cairo_text_extents_t ext;
    cairo_text_extents(cr, label.c_str(), &ext);
    cairo_move_to(cr, kLeft - 8 - ext.width, py(y) + 4);
    cairo_show_text(cr, label.c_str());
  }
  // Axes.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, kLeft, kTop, pw, ph);
  cairo_stroke(cr);
  // The curve; past the last recall reached it drops to 0, as in the paper's figures.
  cairo_set_source_rgb(cr, 0.12, 0.35, 0.75);
  cairo_set_line_width(cr, 2.2);
  for (std::size_t i = 0; i < plot.x.size(); ++i) {
    if (i == 0) {
      cairo_move_to(cr, px(plot.x[i]), py(plot.y[i]));
    } else {
      cairo_line_to(cr, px(plot.x[i]), py(plot.y[i]));
    }
  }
  if (!plot.x.empty() && plot.x.back() < 1.0 && plot.unit_y) {
    cairo_line_to(cr, px(plot.x.back()), py(0.0));
    cairo_line_to(cr, px(1.0), py(0.0));
  }
  cairo_stroke(cr);
  // Best point for MOTA-like curves.
  if (plot.unit_y && !plot.y.empty()) {
    const auto it = std::max_element(plot.y.begin(), plot.y.end());
    const std::size_t k = static_cast<std::size_t>(it - plot.y.begin());
    cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
    cairo_arc(cr, px(plot.x[k]), py(*it), 5, 0, 2 * M_PI);
    cairo_fill(cr);
    const std::string label = fmt::format("{:.2f}", *it * 100);
    cairo_move_to(cr, px(plot.x[k]) - 18, py(*it) - 10);
    cairo_show_text(cr, label.c_str());
  }
  // Labels.
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 16);
  cairo_move_to(cr, kLeft, 28);
  cairo_show_text(cr, plot.title.c_str());
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, kLeft + pw / 2 - 20, kH - 16);
  cairo_show_text(cr, plot.x_label.c_str());
  cairo_save(cr);
  cairo_move_to(cr, 22, kTop + ph / 2 + 20);
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, plot.y_label.c_str());
  cairo_restore(cr);

  std::string png;
  const cairo_status_t st = cairo_surface_write_to_png_stream(surface, append_bytes, &png);
  cairo_destroy(cr);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(fmt::format("{}: cannot encode PNG: {}", path.string(), cairo_status_to_string(st)));
  io::write_file_atomic(path, png);
}

}  // namespace mot3d::report
