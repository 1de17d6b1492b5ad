#include "plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "../render/graphics_libs.hpp"
#include "mot3d/io/atomic_file.hpp"

namespace mot3d::report {
namespace {

namespace gfx = render::gfx;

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

constexpr std::array<std::array<double, 3>, 6> kColours{{{0.12, 0.35, 0.75},
                                                         {0.85, 0.35, 0.10},
                                                         {0.15, 0.60, 0.25},
                                                         {0.55, 0.25, 0.70},
                                                         {0.60, 0.45, 0.10},
                                                         {0.10, 0.55, 0.60}}};

}  // namespace

void write_png(const Plot& plot, const std::filesystem::path& path) {
  constexpr int kW = 720, kH = 480;
  constexpr double kLeft = 80, kRight = 24, kTop = 44, kBottom = 60;
  cairo_surface_t* surface = gfx::cairo_image_surface_create(CAIRO_FORMAT_ARGB32, kW, kH);
  cairo_t* cr = gfx::cairo_create(surface);
  gfx::cairo_set_source_rgb(cr, 1, 1, 1);
  gfx::cairo_paint(cr);

  // An axis from 0 to 1, or to the data's largest value rounded up to a tick.
  const auto axis_max = [&](bool unit, auto values_of) {
    if (unit) return 1.0;
    double m = 0.0;
    for (const Series& s : plot.series) {
      for (double v : values_of(s)) m = std::max(m, v);
    }
    if (m <= 0.0) m = 1.0;
    return std::ceil(m / tick_step(m)) * tick_step(m);
  };
  const double y_max = axis_max(plot.unit_y, [](const Series& s) -> const std::vector<double>& { return s.y; });
  const double x_max = axis_max(plot.unit_x, [](const Series& s) -> const std::vector<double>& { return s.x; });
  const double pw = kW - kLeft - kRight, ph = kH - kTop - kBottom;
  const auto px = [&](double x) { return kLeft + std::clamp(x / x_max, 0.0, 1.0) * pw; };
  const auto py = [&](double y) { return kTop + ph - std::clamp(y / y_max, 0.0, 1.0) * ph; };

  gfx::cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  gfx::cairo_set_font_size(cr, 13);
  gfx::cairo_set_line_width(cr, 1.0);
  const double x_step = plot.unit_x ? 0.2 : tick_step(x_max);
  for (double x = 0.0; x <= x_max * (1 + 1e-9); x += x_step) {
    gfx::cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    gfx::cairo_move_to(cr, px(x), kTop);
    gfx::cairo_line_to(cr, px(x), kTop + ph);
    gfx::cairo_stroke(cr);
    gfx::cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = plot.unit_x ? fmt::format("{:.1f}", x) : fmt::format("{:g}", x);
    gfx::cairo_move_to(cr, px(x) - 10, kTop + ph + 18);
    gfx::cairo_show_text(cr, label.c_str());
  }
  const double y_step = plot.unit_y ? 0.2 : tick_step(y_max);
  for (double y = 0.0; y <= y_max * (1 + 1e-9); y += y_step) {
    gfx::cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    gfx::cairo_move_to(cr, kLeft, py(y));
    gfx::cairo_line_to(cr, kLeft + pw, py(y));
    gfx::cairo_stroke(cr);
    gfx::cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    const std::string label = plot.unit_y ? fmt::format("{:.1f}", y) : fmt::format("{:g}", y);
    cairo_text_extents_t ext;
    gfx::cairo_text_extents(cr, label.c_str(), &ext);
    gfx::cairo_move_to(cr, kLeft - 8 - ext.width, py(y) + 4);
    gfx::cairo_show_text(cr, label.c_str());
  }
  // Iso-HOTA curves y = h^2 / x.
  for (double h : plot.iso_hota) {
    gfx::cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
    const double dashes[] = {4.0, 4.0};
    gfx::cairo_set_dash(cr, dashes, 2, 0);
    bool started = false;
    for (int i = 0; i <= 200; ++i) {
      const double x = h * h + (1.0 - h * h) * i / 200.0;
      const double y = h * h / x;
      if (!started) {
        gfx::cairo_move_to(cr, px(x), py(y));
        started = true;
      } else {
        gfx::cairo_line_to(cr, px(x), py(y));
      }
    }
    gfx::cairo_stroke(cr);
    gfx::cairo_set_dash(cr, nullptr, 0, 0);
    const std::string label = fmt::format("HOTA {:.1f}", h);
    gfx::cairo_move_to(cr, px(1.0) - 62, py(h * h) - 4);
    gfx::cairo_show_text(cr, label.c_str());
  }
  gfx::cairo_set_source_rgb(cr, 0, 0, 0);
  gfx::cairo_rectangle(cr, kLeft, kTop, pw, ph);
  gfx::cairo_stroke(cr);

  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const Series& s = plot.series[k];
    const auto& c = kColours[k % kColours.size()];
    gfx::cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    // Undefined values (NaN: a figure the data leaves undefined) are not drawn; a line breaks there.
    const auto defined = [&](std::size_t i) { return std::isfinite(s.x[i]) && std::isfinite(s.y[i]); };
    if (s.points) {
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!defined(i)) continue;
        gfx::cairo_arc(cr, px(s.x[i]), py(s.y[i]), 4.5, 0, 2 * std::numbers::pi);
        gfx::cairo_fill(cr);
        if (i < s.labels.size()) {
          gfx::cairo_move_to(cr, px(s.x[i]) + 6, py(s.y[i]) - 4);
          gfx::cairo_show_text(cr, s.labels[i].c_str());
        }
      }
    } else {
      gfx::cairo_set_line_width(cr, 2.2);
      bool pen_down = false;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        if (!defined(i)) {
          pen_down = false;
        } else if (!pen_down) {
          gfx::cairo_move_to(cr, px(s.x[i]), py(s.y[i]));
          pen_down = true;
        } else {
          gfx::cairo_line_to(cr, px(s.x[i]), py(s.y[i]));
        }
      }
      if (s.drop_to_zero && pen_down && s.x.back() < 1.0) {
        gfx::cairo_line_to(cr, px(s.x.back()), py(0.0));
        gfx::cairo_line_to(cr, px(1.0), py(0.0));
      }
      gfx::cairo_stroke(cr);
      gfx::cairo_set_line_width(cr, 1.0);
    }
    if (s.mark_max && std::any_of(s.y.begin(), s.y.end(), [](double v) { return std::isfinite(v); })) {
      const auto it = std::max_element(s.y.begin(), s.y.end(), [](double a, double b) {
        return !std::isfinite(a) || (std::isfinite(b) && a < b);  // undefined values never win
      });
      const std::size_t i = static_cast<std::size_t>(it - s.y.begin());
      gfx::cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
      gfx::cairo_arc(cr, px(s.x[i]), py(*it), 5, 0, 2 * std::numbers::pi);
      gfx::cairo_fill(cr);
      const std::string label = fmt::format("{:.2f}", *it * 100);
      gfx::cairo_move_to(cr, px(s.x[i]) - 18, py(*it) - 10);
      gfx::cairo_show_text(cr, label.c_str());
    }
  }
  // The legend, in the corner of the plot area that covers the fewest data points (the points of every
  // series and the midpoints of their lines), top left on a tie; on a light box so a line under it stays
  // readable beside it.
  std::vector<std::size_t> named;
  double legend_w = 0.0;
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    if (plot.series.size() < 2 || plot.series[k].name.empty()) continue;
    named.push_back(k);
    cairo_text_extents_t e;
    gfx::cairo_text_extents(cr, plot.series[k].name.c_str(), &e);
    legend_w = std::max(legend_w, e.x_advance + 40.0);
  }
  if (!named.empty()) {
    const double legend_h = 18.0 * static_cast<double>(named.size()) + 8.0;
    const std::array<std::array<double, 2>, 4> corners = {{{kLeft + 6, kTop + 6},
                                                           {kLeft + pw - 6 - legend_w, kTop + 6},
                                                           {kLeft + pw - 6 - legend_w, kTop + ph - 6 - legend_h},
                                                           {kLeft + 6, kTop + ph - 6 - legend_h}}};
    std::size_t best = 0;
    long best_count = std::numeric_limits<long>::max();
    for (std::size_t c = 0; c < corners.size(); ++c) {
      const double x0 = corners[c][0], y0 = corners[c][1];
      long count = 0;
      const auto inside = [&](double x, double y) {
        return x >= x0 && x <= x0 + legend_w && y >= y0 && y <= y0 + legend_h;
      };
      for (const Series& s : plot.series) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
          if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
          count += inside(px(s.x[i]), py(s.y[i]));
          if (i + 1 < s.x.size() && std::isfinite(s.x[i + 1]) && std::isfinite(s.y[i + 1])) {
            count += inside(0.5 * (px(s.x[i]) + px(s.x[i + 1])), 0.5 * (py(s.y[i]) + py(s.y[i + 1])));
          }
        }
      }
      if (count < best_count) {
        best_count = count;
        best = c;
      }
    }
    const double x0 = corners[best][0], y0 = corners[best][1];
    gfx::cairo_set_source_rgba(cr, 1, 1, 1, 0.85);
    gfx::cairo_rectangle(cr, x0, y0, legend_w, legend_h);
    gfx::cairo_fill(cr);
    double legend_y = y0 + 18;
    for (const std::size_t k : named) {
      const auto& c = kColours[k % kColours.size()];
      gfx::cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      gfx::cairo_rectangle(cr, x0 + 6, legend_y - 9, 14, 10);
      gfx::cairo_fill(cr);
      gfx::cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      gfx::cairo_move_to(cr, x0 + 26, legend_y);
      gfx::cairo_show_text(cr, plot.series[k].name.c_str());
      legend_y += 18;
    }
  }
  gfx::cairo_set_source_rgb(cr, 0, 0, 0);
  gfx::cairo_set_font_size(cr, 16);
  gfx::cairo_move_to(cr, kLeft, 28);
  gfx::cairo_show_text(cr, plot.title.c_str());
  gfx::cairo_set_font_size(cr, 14);
  gfx::cairo_move_to(cr, kLeft + pw / 2 - 20, kH - 16);
  gfx::cairo_show_text(cr, plot.x_label.c_str());
  gfx::cairo_save(cr);
  gfx::cairo_move_to(cr, 22, kTop + ph / 2 + 20);
  gfx::cairo_rotate(cr, -std::numbers::pi / 2);
  gfx::cairo_show_text(cr, plot.y_label.c_str());
  gfx::cairo_restore(cr);

  std::string png;
  const cairo_status_t st = gfx::cairo_surface_write_to_png_stream(surface, append_bytes, &png);
  gfx::cairo_destroy(cr);
  gfx::cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(fmt::format("{}: cannot encode PNG: {}", path.string(), gfx::cairo_status_to_string(st)));
  }
  io::write_file_atomic(path, png);
}

}  // namespace mot3d::report
