#include "mot3d/render/canvas.hpp"

#include <stdexcept>
#include <utility>

#include <cairo.h>
#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"

namespace mot3d::render {

Canvas::Canvas(cairo_surface_t* surface, const std::string& what) : surface_(surface) {
  if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = cairo_status_to_string(cairo_surface_status(surface_));
    cairo_surface_destroy(surface_);
    surface_ = nullptr;
    throw std::runtime_error(fmt::format("{}: {}", what, why));
  }
  cr_ = cairo_create(surface_);
  width_ = cairo_image_surface_get_width(surface_);
  height_ = cairo_image_surface_get_height(surface_);
}

Canvas::Canvas(int width, int height, unsigned rgb) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw std::invalid_argument(fmt::format("a picture of {} x {} pixels (each side must be 1..16384)", width, height));
  }
  *this = Canvas(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), "cannot make a picture");
  cairo_set_source_rgb(cr_, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0, (rgb & 0xFF) / 255.0);
  cairo_paint(cr_);
}

Canvas Canvas::from_png(const std::filesystem::path& path) {
  // cairo reports a missing file and a broken PNG alike; say which.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(fmt::format("{}: no such image", path.string()));
  return Canvas(cairo_image_surface_create_from_png(path.c_str()),
                fmt::format("{}: not a readable PNG", path.string()));
}

Canvas::Canvas(const Canvas& other) : Canvas(other.width_, other.height_) { paste(other, 0, 0); }

Canvas& Canvas::operator=(const Canvas& other) {
  if (this != &other) *this = Canvas(other);
  return *this;
}

Canvas::Canvas(Canvas&& other) noexcept
    : surface_(std::exchange(other.surface_, nullptr)),
      cr_(std::exchange(other.cr_, nullptr)),
      width_(other.width_),
      height_(other.height_) {}

Canvas& Canvas::operator=(Canvas&& other) noexcept {
  if (this != &other) {
    this->~Canvas();
    surface_ = std::exchange(other.surface_, nullptr);
    cr_ = std::exchange(other.cr_, nullptr);
    width_ = other.width_;
    height_ = other.height_;
  }
  return *this;
}

Canvas::~Canvas() {
  if (cr_ != nullptr) cairo_destroy(cr_);
  if (surface_ != nullptr) cairo_surface_destroy(surface_);
  cr_ = nullptr;
  surface_ = nullptr;
}

void Canvas::paste(const Canvas& other, double x, double y, double scale) {
  cairo_save(cr_);
  cairo_translate(cr_, x, y);
  cairo_scale(cr_, scale, scale);
  cairo_set_source_surface(cr_, other.surface_, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr_), scale == 1.0 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  cairo_paint(cr_);
  cairo_restore(cr_);
}

std::string Canvas::png() const {
  cairo_surface_flush(surface_);
  std::string out;
  const auto sink = [](void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
  };
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface_, sink, &out);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(fmt::format("cannot encode a PNG: {}", cairo_status_to_string(status)));
  }
  return out;
}

void Canvas::write_png(const std::filesystem::path& path) const { io::write_file_atomic(path, png()); }

}  // namespace mot3d::render
