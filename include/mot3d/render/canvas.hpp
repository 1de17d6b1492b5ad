#pragma once
/// \file
/// A picture to draw on: an RGB image in memory (cairo underneath), read from and written to PNG.

#include <filesystem>
#include <string>

using cairo_t = struct _cairo;
using cairo_surface_t = struct _cairo_surface;

namespace mot3d::render {

class Canvas {
 public:
  /// A width x height picture filled with `rgb` (0xRRGGBB). std::invalid_argument for a size below 1 or
  /// above 16384.
  Canvas(int width, int height, unsigned rgb = 0xFFFFFF);
  /// The picture of a PNG file. std::runtime_error naming the file when it cannot be read as a PNG.
  static Canvas from_png(const std::filesystem::path& path);

  Canvas(const Canvas& other);
  Canvas& operator=(const Canvas& other);
  Canvas(Canvas&& other) noexcept;
  Canvas& operator=(Canvas&& other) noexcept;
  ~Canvas();

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }

  /// Copies `other` into this picture with its top-left corner at (x, y), scaled by `scale`.
  void paste(const Canvas& other, double x, double y, double scale = 1.0);
  /// The picture as PNG bytes.
  [[nodiscard]] std::string png() const;
  /// Writes the PNG atomically (a whole file or none). std::runtime_error when it cannot.
  void write_png(const std::filesystem::path& path) const;

  /// The cairo context drawing on this picture (for the drawing code; valid while the canvas lives).
  [[nodiscard]] cairo_t* context() noexcept { return cr_; }

 private:
  Canvas(cairo_surface_t* surface, const std::string& what);
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
  int width_ = 0, height_ = 0;
};

}  // namespace mot3d::render
