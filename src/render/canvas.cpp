#include "mot3d/render/canvas.hpp"

#include <bit>
#include <csetjmp>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "graphics_libs.hpp"
#include "mot3d/io/atomic_file.hpp"

namespace mot3d::render {

Canvas::Canvas(cairo_surface_t* surface, const std::string& what) : surface_(surface) {
  if (gfx::cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
    const std::string why = gfx::cairo_status_to_string(gfx::cairo_surface_status(surface_));
    gfx::cairo_surface_destroy(surface_);
    surface_ = nullptr;
    throw std::runtime_error(fmt::format("{}: {}", what, why));
  }
  cr_ = gfx::cairo_create(surface_);
  width_ = gfx::cairo_image_surface_get_width(surface_);
  height_ = gfx::cairo_image_surface_get_height(surface_);
}

Canvas::Canvas(int width, int height, unsigned rgb) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384) {
    throw std::invalid_argument(fmt::format("a picture of {} x {} pixels (each side must be 1..16384)", width, height));
  }
  *this = Canvas(gfx::cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height), "cannot make a picture");
  gfx::cairo_set_source_rgb(cr_, ((rgb >> 16) & 0xFF) / 255.0, ((rgb >> 8) & 0xFF) / 255.0, (rgb & 0xFF) / 255.0);
  gfx::cairo_paint(cr_);
}

Canvas Canvas::from_png(const std::filesystem::path& path) {
  // cairo reports a missing file and a broken PNG alike; say which.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(fmt::format("{}: no such image", path.string()));
  return Canvas(gfx::cairo_image_surface_create_from_png(path.c_str()),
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
  if (cr_ != nullptr) gfx::cairo_destroy(cr_);
  if (surface_ != nullptr) gfx::cairo_surface_destroy(surface_);
  cr_ = nullptr;
  surface_ = nullptr;
}

void Canvas::paste(const Canvas& other, double x, double y, double scale) {
  gfx::cairo_save(cr_);
  gfx::cairo_translate(cr_, x, y);
  gfx::cairo_scale(cr_, scale, scale);
  gfx::cairo_set_source_surface(cr_, other.surface_, 0, 0);
  gfx::cairo_pattern_set_filter(gfx::cairo_get_source(cr_), scale == 1.0 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  gfx::cairo_paint(cr_);
  gfx::cairo_restore(cr_);
}

namespace {

void append_png_bytes(png_structp png, png_bytep data, png_size_t length) {
  static_cast<std::string*>(gfx::png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), length);
}

/// Encodes `height` rows of cairo RGB24 pixels (32 bits each, B G R x in memory on little-endian machines) as
/// an 8-bit RGB PNG into `out`. Returns false when libpng fails (it reports through longjmp: nothing with a
/// destructor may live in this function's frame between setjmp and the end).
bool encode_rgb24(const unsigned char* pixels, int width, int height, int stride, std::string* out) {
  png_structp png = gfx::png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return false;
  png_infop info = gfx::png_create_info_struct(png);
  if (info == nullptr || setjmp(*gfx::png_set_longjmp_fn(png, std::longjmp, sizeof(std::jmp_buf)))) {
    gfx::png_destroy_write_struct(&png, &info);
    return false;
  }
  gfx::png_set_write_fn(png, out, append_png_bytes, nullptr);
  // Speed over size: cairo's own writer used zlib's default level and every filter, 4 times slower; these
  // pictures are mostly flat colour, which level 1 with the Sub filter still packs well.
  gfx::png_set_compression_level(png, 1);
  gfx::png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  gfx::png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGB,
                    PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
  gfx::png_write_info(png, info);
  if constexpr (std::endian::native == std::endian::little) {
    gfx::png_set_bgr(png);                          // memory order B G R x ...
    gfx::png_set_filler(png, 0, PNG_FILLER_AFTER);  // ... the x byte dropped
  } else {
    gfx::png_set_filler(png, 0, PNG_FILLER_BEFORE);  // x R G B
  }
  for (int y = 0; y < height; ++y) gfx::png_write_row(png, pixels + static_cast<std::ptrdiff_t>(y) * stride);
  gfx::png_write_end(png, nullptr);
  gfx::png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::string Canvas::png() const {
  gfx::cairo_surface_flush(surface_);
  std::string out;
  out.reserve(static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) / 4);
  const unsigned char* data = gfx::cairo_image_surface_get_data(surface_);
  if (gfx::cairo_image_surface_get_format(surface_) != CAIRO_FORMAT_RGB24 &&
      gfx::cairo_image_surface_get_format(surface_) != CAIRO_FORMAT_ARGB32) {
    throw std::runtime_error("cannot encode a PNG: not an RGB picture");
  }
  if (!encode_rgb24(data, width_, height_, gfx::cairo_image_surface_get_stride(surface_), &out)) {
    throw std::runtime_error("cannot encode a PNG (libpng failed)");
  }
  return out;
}

void Canvas::write_png(const std::filesystem::path& path) const { io::write_file_atomic(path, png()); }

}  // namespace mot3d::render
