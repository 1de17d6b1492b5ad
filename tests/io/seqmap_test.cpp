#include "mot3d/io/seqmap.hpp"

#include <gtest/gtest.h>

#include "mot3d/io/parse_error.hpp"
#include "test_support.hpp"

namespace mot3d::io {
namespace {

TEST(Seqmap, ParsesEntries) {
  const auto s = parse_seqmap("0001 empty 000000 000447\n0006 empty 000010 000270\n", "seqmap.txt");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "0001");
  EXPECT_EQ(s[0].last_frame_plus_one, 447);
  EXPECT_EQ(s[1].first_frame, 10);
}

TEST(Seqmap, Errors) {
  const auto error_of = [](const std::string& text) {
    try {
      (void)parse_seqmap(text, "seqmap.txt");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error_of("0001 empty 000000\n"), "seqmap.txt:1: expected 4 fields, got 3");
  EXPECT_EQ(error_of("0001 empty 10 5\n"), "seqmap.txt:1:12: frame range 10..5 is empty or negative");
  EXPECT_EQ(error_of("0001 empty 0 5\n0001 empty 0 5\n"), "seqmap.txt:2:1: sequence 0001 is listed twice");
}

TEST(Seqmap, RealValidationSplit) {
  MOT3D_REQUIRE_DATA(data);
  const auto s = read_seqmap((data / "kitti" / "seqmap_val.txt").string());
  ASSERT_EQ(s.size(), 11u);
  EXPECT_EQ(s.back().name, "0019");
  EXPECT_EQ(s.back().last_frame_plus_one, 1059);
}

}  // namespace
}  // namespace mot3d::io
