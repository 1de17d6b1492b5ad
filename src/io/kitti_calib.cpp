#include "mot3d/io/kitti_calib.hpp"

#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "mot3d/geometry/rigid_transform.hpp"
#include "text_reader.hpp"

namespace mot3d::io {

namespace {

/// A calibration's rotation is a rotation: a doubled, sheared or zero one would move every box (the oxts
/// poses) or fail far from the file. KITTI's are orthonormal to 1e-7.
void require_rotation(detail::LineScanner& scan, std::string_view key, const Eigen::Matrix3d& r) {
  RigidTransform t;
  t.rotation = r;
  if (!is_rigid(t, kRigidTolerance)) {
    const double orth = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    scan.fail(fmt::format("{}'s rotation is not a rotation (orthonormal with determinant 1, to {:g}): |R^T R - I| = "
                          "{:.3g}, det R = {:.6g}",
                          key, kRigidTolerance, orth, r.determinant()),
              1);
  }
}

}  // namespace

KittiCalib parse_kitti_calib(std::string_view text, const std::string& file_name) {
  KittiCalib c;
  bool have_p2 = false, have_r0 = false;
  std::set<std::string, std::less<>> seen;
  detail::LineScanner scan(file_name, text, ' ');
  while (scan.next()) {
    // The converted files write every key with a colon (`R0_rect:`); the KITTI tracking devkit's own write
    // P0-P3 with one and `R_rect`, `Tr_velo_cam`, `Tr_imu_velo` without. Both are read.
    std::string_view key = scan.text(0);
    if (!key.empty() && key.back() == ':') key.remove_suffix(1);
    const auto is_name_char = [](char ch) {
      return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_';
    };
    if (key.empty() || !((key[0] >= 'A' && key[0] <= 'Z') || (key[0] >= 'a' && key[0] <= 'z')) ||
        !std::all_of(key.begin(), key.end(), is_name_char)) {
      scan.fail("expected \"KEY: numbers\" (a key such as P2: or R_rect, then its numbers)", 0);
    }
    if (!seen.emplace(key).second) scan.fail(fmt::format("{} is given twice", key), 0);
    const std::size_t n = scan.fields().size() - 1;
    const bool p2 = key == "P2";
    const bool r0 = key == "R0_rect" || key == "R_rect";
    for (std::size_t i = 1; i <= n; ++i) (void)scan.number(i, key);  // every value a finite number
    if (p2) {
      if (n != 12) scan.fail(fmt::format("P2 needs 12 numbers (3 x 4, row by row), got {}", n), 0);
      for (int k = 0; k < 12; ++k) c.P2(k / 4, k % 4) = scan.number(static_cast<std::size_t>(k) + 1, key);
      if (c.P2.row(2).head<3>().isZero()) scan.fail("P2's last row gives no depth (its first three numbers are 0)", 9);
      have_p2 = true;
    } else if (r0) {
      if (have_r0) scan.fail("R0_rect is given twice (as R0_rect and R_rect)", 0);
      if (n != 9) scan.fail(fmt::format("{} needs 9 numbers (3 x 3, row by row), got {}", key, n), 0);
      for (int k = 0; k < 9; ++k) c.R0_rect(k / 3, k % 3) = scan.number(static_cast<std::size_t>(k) + 1, key);
      require_rotation(scan, key, c.R0_rect);
      have_r0 = true;
    } else if (key == "Tr_velo_to_cam" || key == "Tr_velo_cam" || key == "Tr_imu_to_velo" || key == "Tr_imu_velo") {
      auto& m = key.starts_with("Tr_velo") ? c.Tr_velo_to_cam : c.Tr_imu_to_velo;
      if (m) scan.fail(fmt::format("{} is given twice (under both of its names)", key), 0);
      if (n != 12) scan.fail(fmt::format("{} needs 12 numbers (3 x 4, row by row), got {}", key, n), 0);
      m.emplace();
      for (int k = 0; k < 12; ++k) (*m)(k / 4, k % 4) = scan.number(static_cast<std::size_t>(k) + 1, key);
      require_rotation(scan, key, m->leftCols<3>());
    }
  }
  if (!have_p2) throw ParseError(file_name, 0, 0, "no P2 (the left colour camera's projection)");
  if (!have_r0) throw ParseError(file_name, 0, 0, "no R0_rect (the rectifying rotation)");
  return c;
}

KittiCalib read_kitti_calib(const std::string& path) { return parse_kitti_calib(detail::read_file(path), path); }

}  // namespace mot3d::io
