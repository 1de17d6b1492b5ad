#include "mot3d/io/kitti_tracking.hpp"

#include <gtest/gtest.h>

#include "mot3d/io/parse_error.hpp"
#include "test_support.hpp"

namespace mot3d::io {
namespace {

TEST(KittiTracking, ParsesLabelsAndResults) {
  const std::string text =
      "0 -1 DontCare -1 -1 -10.000000 219.310000 188.490000 245.500000 218.560000 -1000.000000 -1000.000000 "
      "-1000.000000 -10.000000 -1.000000 -1.000000 -1.000000\n"
      "0 0 Van 0 0 -1.793451 296.744956 161.752147 455.226042 292.372804 2.000000 1.823255 4.433886 -4.552284 "
      "1.858523 13.410495 -2.115488\n"
      "3 12 Car 0 0 -0.758200 364.727400 137.887400 453.824300 172.594000 1.477900 1.595200 3.867400 -9.094200 "
      "-0.012200 32.821100 -1.028500 -0.450100\n";
  const auto objs = parse_kitti_tracking(text, "x");
  ASSERT_EQ(objs.size(), 3u);
  EXPECT_EQ(objs[0].track_id, -1);
  EXPECT_EQ(objs[0].type, "DontCare");
  EXPECT_FALSE(objs[0].score);
  EXPECT_EQ(objs[1].type, "Van");
  EXPECT_DOUBLE_EQ(objs[1].box.h, 2.0);
  EXPECT_DOUBLE_EQ(objs[1].box.l, 4.433886);
  EXPECT_DOUBLE_EQ(objs[1].box.z, 13.410495);
  EXPECT_EQ(objs[2].frame, 3);
  ASSERT_TRUE(objs[2].score);
  EXPECT_DOUBLE_EQ(*objs[2].score, -0.4501);
}

TEST(KittiTracking, Errors) {
  const auto error_of = [](const std::string& text) {
    try {
      (void)parse_kitti_tracking(text, "label_02/0007.txt");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("0 1 Car 0 0 1 2 3 4 5 6 7 8 9 10 11\n"), "label_02/0007.txt:1: expected 17 or 18 fields, got 16");
  EXPECT_EQ(error_of("0 1 Car 0 0 1 2 3 4 5 6 7 8 9 x 11 12\n"),
            "label_02/0007.txt:1:31: expected a number for y, got \"x\"");
  EXPECT_EQ(error_of("0 one Car 0 0 1 2 3 4 5 6 7 8 9 10 11 12\n"),
            "label_02/0007.txt:1:3: expected an integer for track id, got \"one\"");
}

TEST(KittiTracking, ResultRowUsesPrintfPrecision) {
  Track t;
  t.box = Box3D{-9.0942, -0.0122, 32.8211, -1.0285, 3.8674, 1.5952, 1.4779};
  t.detection.alpha = -0.7582;
  t.detection.bbox_2d = {364.7274, 137.8874, 453.8243, 172.594};
  t.detection.score = -0.4501;
  fmt::memory_buffer buf;
  append_kitti_result(buf, 0, 3, "Car", t);
  EXPECT_EQ(fmt::to_string(buf),
            "0 3 Car 0 0 -0.758200 364.727400 137.887400 453.824300 172.594000 1.477900 1.595200 3.867400 -9.094200 "
            "-0.012200 32.821100 -1.028500 -0.450100\n");
}

TEST(KittiTracking, ReadsEveryRealLabelFile) {
  MOT3D_REQUIRE_DATA(data);
  std::size_t total = 0;
  for (const auto& e : std::filesystem::directory_iterator(data / "kitti" / "label_02")) {
    total += read_kitti_tracking(e.path().string()).size();
  }
  EXPECT_GT(total, 30000u);
}

}  // namespace
}  // namespace mot3d::io
