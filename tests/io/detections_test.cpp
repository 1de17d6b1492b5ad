#include "mot3d/io/detections.hpp"

#include <bit>
#include <charconv>
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "mot3d/io/parse_error.hpp"
#include "test_support.hpp"

namespace mot3d::io {
namespace {

const std::string kLine =
    "0,2,298.3125,165.1800,458.2292,293.4391,8.2981,1.9605,1.8137,4.7549,-4.5720,1.8435,13.5308,-2.1125,-1.7867";

std::string error_of(const std::string& text) {
  try {
    (void)parse_ab3dmot_detections(text, "dets/0007.txt", kitti_dataset());
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

/// kLine with field i replaced.
std::string with_field(int i, const std::string& value) {
  std::vector<std::string> f;
  std::size_t start = 0;
  while (true) {
    const std::size_t stop = kLine.find(',', start);
    f.push_back(kLine.substr(start, stop - start));
    if (stop == std::string::npos) break;
    start = stop + 1;
  }
  f[i] = value;
  std::string out;
  for (std::size_t k = 0; k < f.size(); ++k) out += (k ? "," : "") + f[k];
  return out;
}

TEST(Detections, ParsesTheAB3DMOTFormat) {
  const auto dets = parse_ab3dmot_detections(kLine + "\n" + with_field(0, "1") + "\n", "x", kitti_dataset());
  ASSERT_EQ(dets.size(), 2u);
  const Detection& d = dets[0].detection;
  EXPECT_EQ(dets[0].frame, 0);
  EXPECT_EQ(dets[1].frame, 1);
  EXPECT_EQ(d.class_id, 2);
  EXPECT_DOUBLE_EQ(d.bbox_2d[0], 298.3125);
  EXPECT_DOUBLE_EQ(d.score, 8.2981);
  EXPECT_DOUBLE_EQ(d.box.h, 1.9605);
  EXPECT_DOUBLE_EQ(d.box.w, 1.8137);
  EXPECT_DOUBLE_EQ(d.box.l, 4.7549);
  EXPECT_DOUBLE_EQ(d.box.x, -4.5720);
  EXPECT_DOUBLE_EQ(d.box.y, 1.8435);
  EXPECT_DOUBLE_EQ(d.box.z, 13.5308);
  EXPECT_DOUBLE_EQ(d.box.yaw, -2.1125);
  EXPECT_DOUBLE_EQ(d.alpha, -1.7867);
}

TEST(Detections, ToleratesCrlfBlankLinesAndSpacesAroundCommas) {
  const std::string spaced =
      "0, 2 ,298.3125,165.18,458.2292,293.4391,8.2981,1.9605,1.8137,4.7549,-4.572,1.8435,13.5308,-2.1125,-1.7867";
  const auto dets = parse_ab3dmot_detections(kLine + "\r\n\n   \r\n" + spaced + "\r\n", "x", kitti_dataset());
  EXPECT_EQ(dets.size(), 2u);
}

TEST(Detections, EmptyFileHoldsNoDetections) {
  EXPECT_TRUE(parse_ab3dmot_detections("", "x", kitti_dataset()).empty());
  EXPECT_TRUE(parse_ab3dmot_detections("\n\n", "x", kitti_dataset()).empty());
}

TEST(Detections, WrongFieldCount) {
  EXPECT_EQ(error_of(kLine + "\n" + kLine + ",1\n"), "dets/0007.txt:2: expected 15 fields, got 16");
  EXPECT_EQ(error_of("0,2,3\n"), "dets/0007.txt:1: expected 15 fields, got 3");
}

TEST(Detections, NonNumbersNaNAndInfinity) {
  EXPECT_EQ(error_of(with_field(6, "abc")), "dets/0007.txt:1:41: expected a number for score, got \"abc\"");
  EXPECT_EQ(error_of(with_field(10, "nan")), "dets/0007.txt:1:69: x must be finite, got \"nan\"");
  EXPECT_EQ(error_of(with_field(12, "inf")), "dets/0007.txt:1:84: z must be finite, got \"inf\"");
  EXPECT_EQ(error_of(with_field(12, "")), "dets/0007.txt:1:84: expected a number for z, got \"\"");
  EXPECT_EQ(error_of(with_field(12, "1e999")), "dets/0007.txt:1:84: z must be finite, got \"1e999\"");
  EXPECT_EQ(error_of(with_field(0, "1.5")), "dets/0007.txt:1:1: expected an integer for frame, got \"1.5\"");
}

TEST(Detections, ASignAfterAPlusIsNotANumber) {
  EXPECT_EQ(error_of(with_field(10, "+-4.5")), "dets/0007.txt:1:69: expected a number for x, got \"+-4.5\"");
  EXPECT_EQ(error_of(with_field(0, "+-0")), "dets/0007.txt:1:1: expected an integer for frame, got \"+-0\"");
  EXPECT_EQ(parse_ab3dmot_detections(with_field(10, "+4.5"), "d", kitti_dataset()).at(0).detection.box.x, 4.5);
}

// Plain decimals take a fast exact path (digits over a power of ten); everything else goes to from_chars.
// Either way a field must read as the very double std::from_chars gives: checked on random decimals of
// 1 to 21 digits with 0 to 24 after the point (both sides of the path's 2^53 and 10^22 limits), the
// limits themselves, zeros of either sign, exponents and leading zeros.
TEST(Detections, NumbersReadAsFromCharsReadsThem) {
  std::mt19937_64 rng(20261217);
  std::vector<std::string> values = {"0",
                                     "-0",
                                     "0.0",
                                     "-0.000",
                                     "9007199254740992",
                                     "9007199254740993",
                                     "-9007199254740992.5",
                                     "0.1",
                                     "1.0000000000000000000001",
                                     "0.0000000000000000000001",
                                     "00012.5000",
                                     "1e5",
                                     "-2.5E-3",
                                     "123.",
                                     ".5",
                                     "4503599627370495.5",
                                     "0.30000000000000004"};
  for (int k = 0; k < 20000; ++k) {
    const int digits = 1 + static_cast<int>(rng() % 21);
    const int point = static_cast<int>(rng() % (digits + 4));  // digits after the point (may exceed digits)
    std::string d;
    for (int i = 0; i < digits; ++i) d += static_cast<char>('0' + rng() % 10);
    if (point > 0) {
      // Zeros in front when the point goes further left than the digits, then split whole and fraction.
      const std::string padded = std::string(static_cast<std::size_t>(std::max(0, point - digits + 1)), '0') + d;
      const std::size_t whole = padded.size() - static_cast<std::size_t>(point);
      d = padded.substr(0, whole) + "." + padded.substr(whole);
    }
    values.push_back((rng() % 2 ? "-" : "") + d);
  }
  std::string text;
  for (const std::string& v : values) text += with_field(10, v) + "\n";
  const auto dets = parse_ab3dmot_detections(text, "d", kitti_dataset());
  ASSERT_EQ(dets.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    double want = 0.0;
    const std::string& v = values[i];
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), want);
    ASSERT_EQ(ec, std::errc{}) << v;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(dets[i].detection.box.x), std::bit_cast<std::uint64_t>(want))
        << v << " read as " << fmt::format("{}", dets[i].detection.box.x) << ", from_chars gives " << want;
  }
}

// The splitter reads eight bytes at a time: fields must come out the same wherever a line's commas, blanks,
// ends and bad fields fall against those words. Random lines of kLine's fields, each padded with blanks and
// tabs, in files of one to three lines (the last with or without its newline): every value as in kLine, and a
// field made bad named at its own column.
/// A line read in one pass (LineScanner::numbers) gives what its fields read one by one give: the same bits
/// for every value (-0 included), and for a bad line the same message. The second reading is forced by a
/// tab after each field, which the one-pass reader does not take. Fields are drawn from the forms that
/// pass takes and from those it leaves to the field reader (8 or more digits, exponents, "5.", "+5", "-3" as
/// a frame, junk, empty fields).
TEST(Detections, ALineReadWholeGivesWhatItsFieldsReadOneByOneGive) {
  std::mt19937 rng(29);
  const auto digits = [&](int n) {
    std::string d;
    for (int i = 0; i < n; ++i) d += static_cast<char>('0' + rng() % 10);
    return d;
  };
  // Built with fmt::format: GCC 12 warns falsely (-Wrestrict) on chains of std::string operator+.
  const auto integer = [&]() -> std::string {
    switch (rng() % 8) {
      case 0:
        return fmt::format("-{}", digits(1));
      case 1:
        return digits(9);
      case 2:
        return fmt::format("+{}", digits(1));
      case 3:
        return "2";  // a known class
      default:
        return digits(1 + static_cast<int>(rng() % 4));
    }
  };
  const auto decimal = [&]() -> std::string {
    const char* sign = rng() % 3 == 0 ? "-" : "";
    const auto some = [&](int most) { return digits(1 + static_cast<int>(rng() % static_cast<unsigned>(most))); };
    switch (rng() % 12) {
      case 0:
        return fmt::format("{}{}.{}", sign, digits(8), digits(2));
      case 1:
        return fmt::format("{}{}.{}", sign, digits(2), digits(8));
      case 2:
        return fmt::format("{}{}e{}", sign, digits(1), digits(1));
      case 3:
        return fmt::format("{}{}.", sign, digits(2));
      case 4:
        return fmt::format("+{}.{}", digits(2), digits(3));
      case 5:
        return rng() % 2 == 0 ? "x" : "";
      case 6:
        return fmt::format("{}0.0000", sign);
      case 7:
        return fmt::format("{}{}", sign, some(7));
      default:
        return fmt::format("{}{}.{}", sign, some(7), some(7));
    }
  };
  struct Reading {
    std::vector<FrameDetection> dets;
    std::string error;
  };
  const auto read = [](const std::string& text) {
    Reading r;
    try {
      r.dets = parse_ab3dmot_detections(text, "d", kitti_dataset());
    } catch (const ParseError& e) {
      r.error = fmt::format("line {}: {}", e.line(), e.message());
    }
    return r;
  };
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  int whole_lines = 0;
  for (int k = 0; k < 20000; ++k) {
    std::vector<std::string> fields;
    for (int f = 0; f < 15; ++f) {
      const bool clean = rng() % 10 != 0;  // most fields are well formed, as in real files
      if (f < 2) {
        fields.push_back(clean ? (f == 1 ? std::string("2") : digits(1 + static_cast<int>(rng() % 3))) : integer());
      } else {
        fields.push_back(clean ? fmt::format("{}.{}", digits(1 + static_cast<int>(rng() % 3)), digits(4)) : decimal());
      }
    }
    if (rng() % 20 == 0) fields.pop_back();
    std::string a, b;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      a += fmt::format("{}{}", f > 0 ? "," : "", fields[f]);
      b += fmt::format("{}{}\t", f > 0 ? "," : "", fields[f]);
    }
    const std::string eol = rng() % 2 == 0 ? "\n" : "\r\n";
    constexpr const char* kNext = "        ";  // a blank line: 8 readable bytes after the line
    const Reading ra = read(fmt::format("{}{}{}{}", a, eol, kNext, eol));
    const Reading rb = read(fmt::format("{}{}{}{}", b, eol, kNext, eol));
    if (ra.error.empty() && rb.error.empty()) {
      ASSERT_EQ(ra.dets.size(), rb.dets.size()) << a;
      const Detection& x = ra.dets[0].detection;
      const Detection& y = rb.dets[0].detection;
      ASSERT_EQ(ra.dets[0].frame, rb.dets[0].frame) << a;
      ASSERT_EQ(x.class_id, y.class_id) << a;
      for (int i = 0; i < 4; ++i) ASSERT_EQ(bits(x.bbox_2d[i]), bits(y.bbox_2d[i])) << a;
      for (const auto& [u, v] : {std::pair{x.score, y.score},
                                 {x.box.h, y.box.h},
                                 {x.box.w, y.box.w},
                                 {x.box.l, y.box.l},
                                 {x.box.x, y.box.x},
                                 {x.box.y, y.box.y},
                                 {x.box.z, y.box.z},
                                 {x.box.yaw, y.box.yaw},
                                 {x.alpha, y.alpha}}) {
        ASSERT_EQ(bits(u), bits(v)) << a;
      }
      ++whole_lines;
    } else {
      ASSERT_EQ(ra.error, rb.error) << a;
    }
  }
  EXPECT_GT(whole_lines, 2000);  // the draw reaches the one-pass reader often
}

TEST(Detections, FieldsSplitTheSameWhereverTheyFallInTheLine) {
  std::vector<std::string> fields;
  for (std::size_t start = 0;;) {
    const std::size_t stop = kLine.find(',', start);
    fields.push_back(kLine.substr(start, stop - start));
    if (stop == std::string::npos) break;
    start = stop + 1;
  }
  const Detection want = parse_ab3dmot_detections(kLine, "d", kitti_dataset()).at(0).detection;
  std::mt19937 rng(20261221);
  const auto blanks = [&] {
    std::string b;
    for (int n = static_cast<int>(rng() % 4); n > 0; --n) b += rng() % 3 == 0 ? '\t' : ' ';
    return b;
  };
  for (int k = 0; k < 3000; ++k) {
    const int lines = 1 + static_cast<int>(rng() % 3);
    const int bad_line = rng() % 3 == 0 ? static_cast<int>(rng() % lines) : -1;
    const int bad_field = static_cast<int>(rng() % fields.size());
    std::string text;
    int bad_column = 0;
    for (int l = 0; l < lines; ++l) {
      std::string line;
      for (std::size_t f = 0; f < fields.size(); ++f) {
        if (f > 0) line += ',';
        line.append(blanks());
        if (l == bad_line && static_cast<int>(f) == bad_field) {
          bad_column = static_cast<int>(line.size()) + 1;
          line += "1x";
        } else {
          line += fields[f];
        }
        line.append(blanks());
      }
      text.append(line);
      if (l + 1 < lines || rng() % 2 != 0) text.append(rng() % 2 != 0 ? "\n" : "\r\n");
    }
    if (bad_line >= 0) {
      try {
        (void)parse_ab3dmot_detections(text, "d", kitti_dataset());
        FAIL() << text;
      } catch (const ParseError& e) {
        EXPECT_EQ(e.line(), bad_line + 1) << text;
        EXPECT_EQ(e.column(), bad_column) << text << e.what();
      }
      continue;
    }
    const auto dets = parse_ab3dmot_detections(text, "d", kitti_dataset());
    ASSERT_EQ(dets.size(), static_cast<std::size_t>(lines)) << text;
    for (const FrameDetection& fd : dets) {
      const Detection& d = fd.detection;
      ASSERT_EQ(d.class_id, want.class_id) << text;
      ASSERT_EQ(d.bbox_2d, want.bbox_2d) << text;
      ASSERT_EQ(d.score, want.score) << text;
      ASSERT_EQ(d.box.x, want.box.x) << text;
      ASSERT_EQ(d.box.yaw, want.box.yaw) << text;
      ASSERT_EQ(d.alpha, want.alpha) << text;
    }
  }
}

TEST(Detections, ANulByteAnywhereIsBinaryData) {
  for (std::size_t at = 0; at < kLine.size(); ++at) {
    std::string line = kLine;
    line[at] = '\0';
    EXPECT_EQ(error_of(line + "\n" + kLine), "dets/0007.txt:1: binary data (NUL byte) in a text file") << at;
  }
}

TEST(Detections, NegativeAndZeroSizes) {
  EXPECT_EQ(error_of(with_field(7, "-1.9605")), "dets/0007.txt:1:48: h must be positive, got -1.9605");
  EXPECT_EQ(error_of(with_field(9, "0")), "dets/0007.txt:1:62: l must be positive, got 0");
}

TEST(Detections, UnknownClassAndNegativeFrame) {
  EXPECT_EQ(error_of(with_field(1, "9")),
            "dets/0007.txt:1:3: unknown class id 9 for dataset kitti (known: 1 Pedestrian, 2 Car, 3 Cyclist)");
  EXPECT_EQ(error_of(with_field(0, "-1")), "dets/0007.txt:1:1: frame must be in 0..999999, got -1");
}

TEST(Detections, FramesOutOfOrder) {
  EXPECT_EQ(error_of(with_field(0, "2") + "\n" + with_field(0, "2") + "\n" + with_field(0, "1") + "\n"),
            "dets/0007.txt:3:1: frames out of order: frame 1 after frame 2 (frames must not decrease)");
}

TEST(Detections, MissingFileIsAnErrorNamingIt) {
  try {
    (void)read_ab3dmot_detections("/nonexistent/0001.txt", kitti_dataset());
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/0001.txt: no such file");
    EXPECT_EQ(e.line(), 0);
  }
}

TEST(Detections, ReadsEveryRealDetectionFile) {
  MOT3D_REQUIRE_DATA(data);
  std::size_t total = 0;
  for (const char* cls : {"Car", "Pedestrian", "Cyclist"}) {
    for (const char* split : {"val", "test"}) {
      const auto dir = data / "kitti" / "detection" / (std::string("pointrcnn_") + cls + "_" + split);
      for (const auto& e : std::filesystem::directory_iterator(dir)) {
        total += read_ab3dmot_detections(e.path().string(), kitti_dataset()).size();
      }
    }
  }
  EXPECT_EQ(total, 193400u);
}

}  // namespace
}  // namespace mot3d::io
