#pragma once
// A small line plot drawn with cairo (internal to report).

#include <filesystem>
#include <string>
#include <vector>

namespace mot3d::report {

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<double> x, y;  // x in [0, 1] (recall)
  bool unit_y = true;        // y axis 0..1, else 0..max(y)
};

/// Renders `plot` as a 720 x 480 PNG at `path` (written atomically). Throws std::runtime_error on failure.
void write_png(const LinePlot& plot, const std::filesystem::path& path);

}  // namespace mot3d::report
