#include "mot3d/io/waymo.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "../support/test_support.hpp"
#include "mot3d/io/parse_error.hpp"

namespace mot3d::io {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path write_bytes(const std::string& name, const std::string& bytes) {
  const auto p = std::filesystem::temp_directory_path() / fmt::format("mot3d_waymo_{}_{}", ::getpid(), name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

WaymoObject car(double x, std::string id) {
  WaymoObject o;
  o.context_name = "ctx";
  o.timestamp_micros = 1'500'000'000'000'000;
  o.center_x = x;
  o.center_y = -2.5;
  o.center_z = 0.9;
  o.length = 4.5;
  o.width = 1.9;
  o.height = 1.6;
  o.heading = 0.25;
  o.type = WaymoType::kVehicle;
  o.id = std::move(id);
  o.tracking_difficulty = 2;
  o.num_lidar_points = 120;
  return o;
}

void expect_same(const WaymoObject& a, const WaymoObject& b) {
  EXPECT_EQ(a.context_name, b.context_name);
  EXPECT_EQ(a.timestamp_micros, b.timestamp_micros);
  EXPECT_EQ(a.center_x, b.center_x);
  EXPECT_EQ(a.center_y, b.center_y);
  EXPECT_EQ(a.center_z, b.center_z);
  EXPECT_EQ(a.length, b.length);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.heading, b.heading);
  EXPECT_EQ(a.speed, b.speed);
  EXPECT_EQ(a.type, b.type);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.overlap_with_nlz, b.overlap_with_nlz);
  EXPECT_EQ(a.detection_difficulty, b.detection_difficulty);
  EXPECT_EQ(a.tracking_difficulty, b.tracking_difficulty);
  EXPECT_EQ(a.num_lidar_points, b.num_lidar_points);
}

// CRC-32C's check value (the CRC of "123456789") is 0xe3069283; TFRecord masks it: rotated right by 15
// bits, plus 0xa282ead8.
TEST(TfRecord, TheMaskedCrcIsCrc32cRotatedPlusTheConstant) {
  const std::uint32_t crc = 0xe3069283U;
  EXPECT_EQ(tfrecord_masked_crc("123456789"), ((crc >> 15) | (crc << 17)) + 0xa282ead8U);
  // Past the eight-byte steps: the same CRC byte by byte and eight at a time.
  const std::string long_text(1000, 'x');
  std::uint32_t c = 0xffffffffU;
  for (const unsigned char b : long_text) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? (c >> 1) ^ 0x82f63b78U : c >> 1;
  }
  c = ~c;
  EXPECT_EQ(tfrecord_masked_crc(long_text), ((c >> 15) | (c << 17)) + 0xa282ead8U);
}

TEST(TfRecord, RecordsWrittenAreReadBackInOrder) {
  const std::vector<std::string> records = {"first", "", std::string(200'000, '\x7f'), std::string("a\0b", 3)};
  std::string file;
  for (const std::string& r : records) append_tfrecord(file, r);
  EXPECT_EQ(file.size(), 4 * 16 + 5 + 200'000 + 3);
  const auto path = write_bytes("records.tfrecord", file);
  std::vector<std::string> read;
  for_each_tfrecord(path, [&](std::string_view r, std::size_t i) {
    EXPECT_EQ(i, read.size());
    read.emplace_back(r);
  });
  EXPECT_EQ(read, records);
  std::filesystem::remove(path);
}

TEST(TfRecord, ACorruptOrTruncatedRecordIsNamedWithItsOffset) {
  std::string file;
  append_tfrecord(file, "first record");
  append_tfrecord(file, "second record");
  const auto read = [](const std::string& bytes) {
    const auto path = write_bytes("bad.tfrecord", bytes);
    const std::string e = error_of([&] { for_each_tfrecord(path, [](std::string_view, std::size_t) {}); });
    std::filesystem::remove(path);
    return e;
  };
  EXPECT_EQ(read(file), "");
  std::string flipped = file;
  flipped[28 + 12 + 3] ^= 0x01;  // a byte of the second record's data
  EXPECT_NE(read(flipped).find("record 1 at byte 28: the data's checksum does not match"), std::string::npos)
      << read(flipped);
  std::string length = file;
  length[0] ^= 0x01;  // the first record's length
  EXPECT_NE(read(length).find("record 0 at byte 0: the length's checksum does not match"), std::string::npos);
  EXPECT_NE(read(file.substr(0, file.size() - 2)).find("record 1 at byte 28: truncated"), std::string::npos)
      << read(file.substr(0, file.size() - 2));
  EXPECT_NE(read(file.substr(0, 33)).find("record 1 at byte 28: truncated: 5 of the header's 12 bytes"),
            std::string::npos);
  EXPECT_NE(read("not a tfrecord file at all").find("checksum does not match: not a TFRecord file"), std::string::npos);
  EXPECT_NE(error_of([] {
              for_each_tfrecord("/nonexistent.tfrecord", [](std::string_view, std::size_t) {});
            }).find("no such file"),
            std::string::npos);
}

TEST(WaymoObjects, WrittenAndReadBackFieldByField) {
  std::vector<WaymoObject> objects = {car(10.0, "a"), car(-35.5, "b"), car(60.0, "")};
  objects[1].score = 0.0f;
  objects[1].overlap_with_nlz = true;
  objects[1].type = WaymoType::kSign;
  objects[1].speed = std::array{3.5, -0.25};
  objects[2].context_name = "other";
  objects[2].detection_difficulty = 1;
  const std::vector<WaymoObject> back = parse_waymo_objects(serialize_waymo_objects(objects), "mem");
  ASSERT_EQ(back.size(), objects.size());
  for (std::size_t i = 0; i < objects.size(); ++i) expect_same(back[i], objects[i]);
}

// ../shared/data/reference/waymo_synth: its README gives the counts (4,938 ground-truth boxes: 2,933
// vehicles, 908 pedestrians, 609 cyclists, 448 signs, 40 unknown; 975 at LEVEL_2; 1,861 / 1,568 / 1,509 in
// [0, 30), [30, 50), 50+ m from the vehicle; predictions 4,747, 76 in no-label zones, 13 scored exactly 0).
TEST(WaymoObjects, TheSyntheticReferenceSetHasTheCountsItsReadmeGives) {
  MOT3D_REQUIRE_DATA(data);
  const auto dir = data / "reference/waymo_synth";
  const std::vector<WaymoObject> gt = read_waymo_objects(dir / "gt.bin");
  ASSERT_EQ(gt.size(), 4938U);
  std::map<WaymoType, int> types;
  std::set<std::string> contexts;
  int level2 = 0, near = 0, middle = 0, far = 0;
  for (const WaymoObject& o : gt) {
    ++types[o.type];
    contexts.insert(o.context_name);
    level2 += o.tracking_difficulty == 2;
    const double r = std::sqrt(o.center_x * o.center_x + o.center_y * o.center_y + o.center_z * o.center_z);
    (r < 30 ? near : r < 50 ? middle : far) += 1;
  }
  EXPECT_EQ(types[WaymoType::kVehicle], 2933);
  EXPECT_EQ(types[WaymoType::kPedestrian], 908);
  EXPECT_EQ(types[WaymoType::kCyclist], 609);
  EXPECT_EQ(types[WaymoType::kSign], 448);
  EXPECT_EQ(types[WaymoType::kUnknown], 40);
  EXPECT_EQ(level2, 975);
  EXPECT_EQ(near, 1861);
  EXPECT_EQ(middle, 1568);
  EXPECT_EQ(far, 1509);
  EXPECT_EQ(contexts.size(), 6U);
  EXPECT_TRUE(contexts.contains("synth_1001_0"));

  const std::vector<WaymoObject> pred = read_waymo_objects(dir / "pred.bin");
  ASSERT_EQ(pred.size(), 4747U);
  int nlz = 0, zero = 0, one = 0;
  for (const WaymoObject& o : pred) {
    nlz += o.overlap_with_nlz;
    zero += o.score == 0.0f;
    one += o.score == 1.0f;
  }
  EXPECT_EQ(nlz, 76);
  EXPECT_EQ(zero, 13);
  EXPECT_GE(one, 20);  // the 20 left unset read as the proto's default
  // What is written reads back as the same boxes.
  const std::vector<WaymoObject> again = parse_waymo_objects(serialize_waymo_objects(pred), "again");
  ASSERT_EQ(again.size(), pred.size());
  for (std::size_t i = 0; i < pred.size(); i += 97) expect_same(again[i], pred[i]);
}

TEST(WaymoObjects, ABoxThatIsNotABoxIsRefusedWithItsIndex) {
  const auto error = [](const std::function<void(WaymoObject&)>& spoil) {
    std::vector<WaymoObject> objects = {car(1.0, "a"), car(2.0, "b")};
    spoil(objects[1]);
    return error_of([&] { (void)parse_waymo_objects(serialize_waymo_objects(objects), "gt.bin"); });
  };
  EXPECT_EQ(error([](WaymoObject&) {}), "");
  EXPECT_NE(error([](WaymoObject& o) { o.width = 0.0; }).find("gt.bin: box 1: width is 0: a size must be positive"),
            std::string::npos);
  EXPECT_NE(error([](WaymoObject& o) { o.length = -4.0; }).find("box 1: length is -4"), std::string::npos);
  EXPECT_NE(error([](WaymoObject& o) { o.center_x = std::nan(""); }).find("box 1: center_x is nan"), std::string::npos);
  EXPECT_NE(error([](WaymoObject& o) { o.heading = INFINITY; }).find("box 1: heading is inf"), std::string::npos);
  // Values outside the enums cannot be written by mot3d (std::invalid_argument), so they are written by
  // hand here, as another writer could: Objects { Object { Label { box, type or level }, context } }.
  const auto varint = [](std::string& out, std::uint64_t v) {
    do {
      out.push_back(static_cast<char>((v & 0x7f) | (v >= 0x80 ? 0x80 : 0)));
      v >>= 7;
    } while (v != 0);
  };
  const auto field = [&](std::string& out, int number, const std::string& bytes) {
    varint(out, static_cast<std::uint64_t>(number << 3 | 2));
    varint(out, bytes.size());
    out += bytes;
  };
  const auto by_hand = [&](int label_field, std::uint64_t value) {
    std::string box;
    for (int f = 1; f <= 7; ++f) {
      const double v = f >= 4 && f <= 6 ? 2.0 : 0.5;
      box.push_back(static_cast<char>(f << 3 | 1));
      box.append(reinterpret_cast<const char*>(&v), 8);
    }
    std::string label, object, objects;
    field(label, 1, box);
    varint(label, static_cast<std::uint64_t>(label_field << 3));
    varint(label, value);
    field(object, 1, label);
    field(object, 4, "ctx");
    varint(object, 5 << 3);
    varint(object, 1000);
    field(objects, 1, object);
    return error_of([&] { (void)parse_waymo_objects(objects, "gt.bin"); });
  };
  EXPECT_EQ(by_hand(3, 4), "");
  EXPECT_NE(by_hand(3, 7).find("box 0: type 7 is not a Label.Type"), std::string::npos) << by_hand(3, 7);
  EXPECT_NE(by_hand(6, 3).find("box 0: tracking_difficulty_level 3 is not a difficulty level"), std::string::npos);
  EXPECT_NE(by_hand(5, 9).find("box 0: detection_difficulty_level 9 is not a difficulty level"), std::string::npos);
  // The type's number with another wire type (bytes, not a varint), which fuzzing found: refused too.
  {
    std::string label, object, objects;
    field(label, 3, "xy");
    field(object, 1, label);
    field(object, 4, "ctx");
    field(objects, 1, object);
    EXPECT_NE(error_of([&] { (void)parse_waymo_objects(objects, "gt.bin"); }).find("box 0: type is not an enum value"),
              std::string::npos);
  }
  std::vector<WaymoObject> unknown_type = {car(1.0, "a")};
  unknown_type[0].type = static_cast<WaymoType>(7);
  EXPECT_THROW((void)serialize_waymo_objects(unknown_type), std::invalid_argument);
  EXPECT_NE(error([](WaymoObject& o) { o.context_name.clear(); }).find("box 1: no context_name"), std::string::npos);
  EXPECT_NE(error([](WaymoObject& o) { o.score = NAN; }).find("box 1: score is nan"), std::string::npos);
  // Truncated or not an Objects at all.
  const std::string bytes = serialize_waymo_objects(std::vector{car(1.0, "a"), car(2.0, "b")});
  EXPECT_NE(error_of([&] {
              (void)parse_waymo_objects(bytes.substr(0, bytes.size() - 3), "gt.bin");
            }).find("gt.bin: not a serialized waymo.open_dataset.Objects"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)parse_waymo_objects("\xff\xff\xff", "x.bin"); }).find("truncated or corrupt"),
            std::string::npos);
  EXPECT_NE(error_of([] { (void)read_waymo_objects("/nonexistent/gt.bin"); }).find("no such file"), std::string::npos);
}

TEST(WaymoFrames, AFramesContextTimePoseAndLabelsReadBackAndTheRestIsSkipped) {
  WaymoFrame f;
  f.context_name = "segment-123";
  f.timestamp_micros = 1'550'000'000'000'123;
  f.pose = std::array<double, 16>{0.8, -0.6, 0, 100, 0.6, 0.8, 0, -50, 0, 0, 1, 2, 0, 0, 0, 1};
  f.laser_labels = {car(5.0, "x"), car(-8.0, "y")};
  for (WaymoObject& o : f.laser_labels) o.context_name = "ignored: the frame's context is the labels'";
  std::string record = serialize_waymo_frame(f);
  // What mot3d does not read, as the dataset has it: field 4 (images, bytes), 5 (lasers), 9 (no-label
  // zones), 11 (map_pose_offset), a varint: skipped.
  const auto add_bytes = [&](int field, std::size_t n) {
    record.push_back(static_cast<char>(field << 3 | 2));
    std::size_t v = n;
    do {
      record.push_back(static_cast<char>((v & 0x7f) | (v >= 0x80 ? 0x80 : 0)));
      v >>= 7;
    } while (v != 0);
    record += std::string(n, '\x5a');
  };
  add_bytes(4, 1'000'000);
  add_bytes(5, 300);
  add_bytes(11, 24);
  record += std::string("\x38\x05", 2);  // field 7, varint 5
  const WaymoFrame back = parse_waymo_frame(record, "seg.tfrecord", 0);
  EXPECT_EQ(back.context_name, f.context_name);
  EXPECT_EQ(back.timestamp_micros, f.timestamp_micros);
  EXPECT_EQ(back.pose, f.pose);
  ASSERT_EQ(back.laser_labels.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    WaymoObject want = f.laser_labels[i];
    want.context_name = f.context_name;
    want.timestamp_micros = f.timestamp_micros;
    expect_same(back.laser_labels[i], want);
  }
  EXPECT_NE(error_of([&] {
              (void)parse_waymo_frame(record.substr(0, record.size() - 100), "seg.tfrecord", 3);
            }).find("seg.tfrecord: frame 3: truncated or corrupt"),
            std::string::npos);
  // The pose's 16 numbers packed (as a proto3-minded writer may put them) read the same.
  std::string packed = std::string(
                           "\x0a\x05\x0a\x03"  // context { name: "ctx" }
                           "ctx") +
                       std::string("\x10\x07", 2);
  packed += std::string("\x1a\x83\x01\x0a\x80\x01", 6);  // pose (131 bytes) { transform: 128 bytes, packed }
  for (const double v : *f.pose) packed.append(reinterpret_cast<const char*>(&v), 8);
  const WaymoFrame from_packed = parse_waymo_frame(packed, "p", 0);
  EXPECT_EQ(from_packed.context_name, "ctx");
  EXPECT_EQ(from_packed.timestamp_micros, 7);
  EXPECT_EQ(from_packed.pose, f.pose);
  WaymoFrame nameless = f;
  nameless.context_name.clear();
  EXPECT_NE(error_of([&] { (void)parse_waymo_frame(serialize_waymo_frame(nameless), "s", 0); }).find("no context name"),
            std::string::npos);
  WaymoFrame flat = f;
  flat.laser_labels[1].height = 0.0;
  EXPECT_NE(error_of([&] {
              (void)parse_waymo_frame(serialize_waymo_frame(flat), "s", 2);
            }).find("frame 2, laser label 1: height is 0"),
            std::string::npos);
}

}  // namespace
}  // namespace mot3d::io
