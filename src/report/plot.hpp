#pragma once
// Small line and scatter plots drawn with cairo (internal to report).

#include <filesystem>
#include <string>
#include <vector>

namespace mot3d::report {

struct Series {
  std::string name;
  std::vector<double> x, y;
  bool points = false;              // scatter instead of a line
  bool drop_to_zero = false;        // recall curves: fall to 0 after the last point, to x = 1
  bool mark_max = false;            // mark and label the maximum (x100, as the paper's figures)
  std::vector<std::string> labels;  // per point labels (scatter)
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  bool unit_y = true;            // y axis 0..1, else 0..max(y)
  std::vector<double> iso_hota;  // draw curves sqrt(x * y) = h (the DetA / AssA plane)
  bool unit_x = true;            // x axis 0..1, else 0..max(x)
};

/// Renders `plot` as a 720 x 480 PNG at `path` (written atomically). Throws std::runtime_error on failure.
void write_png(const Plot& plot, const std::filesystem::path& path);

}  // namespace mot3d::report
