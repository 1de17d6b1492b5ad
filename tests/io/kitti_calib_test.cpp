#include "mot3d/io/kitti_calib.hpp"

#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::io {
namespace {

const char* kP = " 721.5377 0 609.5593 44.85728 0 721.5377 172.854 0.2163791 0 0 1 0.002745884\n";
const char* kR =
    " 0.9999239 0.00983776 -0.007445048 -0.009869795 0.9999421 -0.004278459 0.007402527 0.004351614 0.9999631\n";
const char* kTv =
    " 0.007533745 -0.9999714 -0.000616602 -0.004069766 0.01480249 0.0007280733 -0.9998902 -0.07631618 "
    "0.9998621 0.007523790 0.01480755 -0.2717806\n";
const char* kTi =
    " 0.9999976 0.0007553071 -0.002035826 -0.8086759 -0.0007854027 0.9998898 -0.01482298 0.3195559 "
    "0.002024406 0.01482454 0.9998881 -0.7997231\n";

std::string converted() {
  return std::string("P0:") + kP + "P1:" + kP + "P2:" + kP + "P3:" + kP + "R0_rect:" + kR + "Tr_velo_to_cam:" + kTv +
         "Tr_imu_to_velo:" + kTi;
}

// Review 3, item 14: the KITTI tracking devkit's calibration files write R_rect, Tr_velo_cam and
// Tr_imu_velo without a colon (P0-P3 with one). Both spellings give the same calibration.
TEST(KittiCalib, ReadsTheDevkitsSpellingWithoutColons) {
  const KittiCalib a = parse_kitti_calib(converted(), "a.txt");
  const std::string devkit = std::string("P0:") + kP + "P1:" + kP + "P2:" + kP + "P3:" + kP + "R_rect" + kR +
                             "Tr_velo_cam" + kTv + "Tr_imu_velo" + kTi;
  const KittiCalib b = parse_kitti_calib(devkit, "b.txt");
  EXPECT_EQ(a.P2, b.P2);
  EXPECT_EQ(a.R0_rect, b.R0_rect);
  ASSERT_TRUE(b.Tr_velo_to_cam && b.Tr_imu_to_velo);
  EXPECT_EQ(*a.Tr_velo_to_cam, *b.Tr_velo_to_cam);
  EXPECT_EQ(*a.Tr_imu_to_velo, *b.Tr_imu_to_velo);
  EXPECT_THROW((void)parse_kitti_calib("P2:" + std::string(kP) + "0.5 1 2\n", "c.txt"), ParseError);
}

// Review 3, item 6: a rectifying rotation or a Tr_* that is not a rotation is refused where it is read.
TEST(KittiCalib, RefusesRotationsThatAreNotRotations) {
  const auto error = [](const std::string& text) {
    try {
      (void)parse_kitti_calib(text, "calib.txt");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = std::string("P2:") + kP;
  EXPECT_NE(error(head + "R0_rect: 2 0 0 0 2 0 0 0 2\n").find("calib.txt:2:10: R0_rect's rotation is not a rotation"),
            std::string::npos)
      << error(head + "R0_rect: 2 0 0 0 2 0 0 0 2\n");
  EXPECT_NE(error(head + "R0_rect: 1 0.5 0 0 1 0 0 0 1\n").find("R0_rect's rotation"), std::string::npos);
  EXPECT_NE(error(head + "R0_rect: 0 0 0 0 0 0 0 0 0\n").find("R0_rect's rotation"), std::string::npos);
  EXPECT_NE(error(head + "R0_rect: -1 0 0 0 1 0 0 0 1\n").find("det R = -1"), std::string::npos) << "a reflection";
  EXPECT_NE(error(converted() + "").find("no error"), std::string::npos) << error(converted());
  std::string sheared = converted();
  sheared.replace(sheared.find("Tr_imu_to_velo: 0.9999976"), 25, "Tr_imu_to_velo: 1.9999976");
  EXPECT_NE(error(sheared).find("calib.txt:7:17: Tr_imu_to_velo's rotation"), std::string::npos) << error(sheared);
}

}  // namespace
}  // namespace mot3d::io
