#include "mot3d/io/waymo.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/unknown_field_set.h>
#include <google/protobuf/wire_format_lite.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/parse_error.hpp"
#include "waymo_open_dataset.pb.h"

namespace mot3d::io {

namespace pb = waymo::open_dataset;

std::string_view waymo_type_name(WaymoType type) noexcept {
  switch (type) {
    case WaymoType::kVehicle:
      return "TYPE_VEHICLE";
    case WaymoType::kPedestrian:
      return "TYPE_PEDESTRIAN";
    case WaymoType::kSign:
      return "TYPE_SIGN";
    case WaymoType::kCyclist:
      return "TYPE_CYCLIST";
    case WaymoType::kUnknown:
      break;
  }
  return "TYPE_UNKNOWN";
}

Box3D box_from_waymo(double center_x,
                     double center_y,
                     double center_z,
                     double length,
                     double width,
                     double height,
                     double heading) noexcept {
  return Box3D{center_x, -(center_z - 0.5 * height), center_y, -heading, length, width, height};
}

void set_waymo_box(WaymoObject& o, const Box3D& b) noexcept {
  o.center_x = b.x;
  o.center_y = b.z;
  o.center_z = 0.5 * b.h - b.y + 0.0;  // no -0
  o.length = b.l;
  o.width = b.w;
  o.height = b.h;
  o.heading = -b.yaw + 0.0;
}

const Eigen::Matrix3d& waymo_axes() noexcept {
  static const Eigen::Matrix3d kAxes = (Eigen::Matrix3d() << 1, 0, 0, 0, 0, -1, 0, 1, 0).finished();
  return kAxes;
}

namespace {

/// A Label as a WaymoObject (context, time and score left to the caller); ParseError when it is not a box.
/// `what()` names it ("box 17"), called only for an error: a file of millions of boxes formats no name.
template <typename What>
WaymoObject from_label(const pb::Label& label, const std::string& file, const What& what) {
  const auto fail = [&](const std::string& message) { throw ParseError(file, 0, 0, what() + ": " + message); };
  // A value outside an enum lands in the unknown fields (proto2): the field looks unset.
  // A field of the right number but another wire type lands there too (fuzzing found it): not a varint.
  for (int i = 0; i < label.unknown_fields().field_count(); ++i) {
    const google::protobuf::UnknownField& u = label.unknown_fields().field(i);
    const int number = u.number();
    if (number != 3 && number != 5 && number != 6) continue;
    const char* field = number == 3 ? "type" : number == 5 ? "detection_difficulty_level" : "tracking_difficulty_level";
    if (u.type() != google::protobuf::UnknownField::TYPE_VARINT) fail(fmt::format("{} is not an enum value", field));
    if (number == 3) fail(fmt::format("type {} is not a Label.Type (0-4)", u.varint()));
    fail(fmt::format("{} {} is not a difficulty level (0-2)", field, u.varint()));
  }
  if (!label.has_box()) fail("no box");
  WaymoObject o;
  const pb::Label::Box& b = label.box();
  o.center_x = b.center_x();
  o.center_y = b.center_y();
  o.center_z = b.center_z();
  o.length = b.length();
  o.width = b.width();
  o.height = b.height();
  o.heading = b.heading();
  for (const auto& [name, v] : {std::pair{"center_x", o.center_x},
                                {"center_y", o.center_y},
                                {"center_z", o.center_z},
                                {"heading", o.heading}}) {
    if (!std::isfinite(v)) fail(fmt::format("{} is {}", name, v));
  }
  for (const auto& [name, v] : {std::pair{"length", o.length}, {"width", o.width}, {"height", o.height}}) {
    if (!(std::isfinite(v) && v > 0.0)) fail(fmt::format("{} is {}: a size must be positive and finite", name, v));
  }
  if (label.has_metadata() && (label.metadata().has_speed_x() || label.metadata().has_speed_y())) {
    o.speed = std::array{label.metadata().speed_x(), label.metadata().speed_y()};
    if (!std::isfinite((*o.speed)[0]) || !std::isfinite((*o.speed)[1])) fail("the speed is not finite");
  }
  o.type = static_cast<WaymoType>(label.type());
  o.id = label.id();
  o.detection_difficulty = label.detection_difficulty_level();
  o.tracking_difficulty = label.tracking_difficulty_level();
  o.num_lidar_points = label.num_lidar_points_in_box();
  return o;
}

void to_label(const WaymoObject& o, pb::Label& label) {
  if (!pb::Label::Type_IsValid(static_cast<int>(o.type))) {
    throw std::invalid_argument(fmt::format("type {} is not a Label.Type (0-4)", static_cast<int>(o.type)));
  }
  for (const int level : {o.detection_difficulty, o.tracking_difficulty}) {
    if (!pb::Label::DifficultyLevel_IsValid(level)) {
      throw std::invalid_argument(fmt::format("difficulty level {} is not one (0-2)", level));
    }
  }
  pb::Label::Box& b = *label.mutable_box();
  b.set_center_x(o.center_x);
  b.set_center_y(o.center_y);
  b.set_center_z(o.center_z);
  b.set_length(o.length);
  b.set_width(o.width);
  b.set_height(o.height);
  b.set_heading(o.heading);
  if (o.speed) {
    label.mutable_metadata()->set_speed_x((*o.speed)[0]);
    label.mutable_metadata()->set_speed_y((*o.speed)[1]);
  }
  label.set_type(static_cast<pb::Label::Type>(o.type));
  if (!o.id.empty()) label.set_id(o.id);
  if (o.detection_difficulty != 0) {
    label.set_detection_difficulty_level(static_cast<pb::Label::DifficultyLevel>(o.detection_difficulty));
  }
  if (o.tracking_difficulty != 0) {
    label.set_tracking_difficulty_level(static_cast<pb::Label::DifficultyLevel>(o.tracking_difficulty));
  }
  if (o.num_lidar_points != 0) label.set_num_lidar_points_in_box(o.num_lidar_points);
}

// CRC-32C, reflected polynomial 0x82f63b78, eight bytes a step (slicing by 8).
struct Crc32cTables {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
  constexpr Crc32cTables() {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1U) != 0 ? (c >> 1) ^ 0x82f63b78U : c >> 1;
      t[0][i] = c;
    }
    for (std::size_t i = 0; i < 256; ++i) {
      for (std::size_t s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xffU];
    }
  }
};
constexpr Crc32cTables kCrc;

std::uint32_t crc32c(std::string_view bytes) noexcept {
  std::uint32_t c = 0xffffffffU;
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t n = bytes.size();
  for (; n >= 8; n -= 8, p += 8) {
    std::uint32_t lo = 0, hi = 0;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;  // little-endian words (x86, ARM as Debian builds them)
    c = kCrc.t[7][lo & 0xffU] ^ kCrc.t[6][(lo >> 8) & 0xffU] ^ kCrc.t[5][(lo >> 16) & 0xffU] ^ kCrc.t[4][lo >> 24] ^
        kCrc.t[3][hi & 0xffU] ^ kCrc.t[2][(hi >> 8) & 0xffU] ^ kCrc.t[1][(hi >> 16) & 0xffU] ^ kCrc.t[0][hi >> 24];
  }
  for (; n > 0; --n, ++p) c = (c >> 8) ^ kCrc.t[0][(c ^ *p) & 0xffU];
  return ~c;
}

std::uint64_t load_le64(const char* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

std::uint32_t load_le32(const char* p) noexcept {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

void store_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffU));
}

}  // namespace

namespace {

/// The top level of serialized `Objects` bytes walked record by record (`objects` is field 1; any other
/// field is skipped, as protobuf keeps it as an unknown field). Reads what `bytes` holds whole and returns
/// how much of it that was; `at_end` says no more bytes follow (a record cut short is then an error).
/// `offset` is where `bytes` starts in the file, `index` counts the boxes read so far.
class ObjectsWalker {
 public:
  ObjectsWalker(const std::string& name, const std::function<void(WaymoObject&&, std::size_t)>& fn)
      : name_(name), fn_(fn) {}

  std::size_t walk(std::string_view bytes, std::uint64_t offset, bool at_end) {
    std::size_t pos = 0;
    while (pos < bytes.size()) {
      const std::size_t start = pos;
      const auto truncated = [&]() -> std::size_t {
        if (!at_end) return start;
        throw ParseError(
            name_, 0, 0,
            fmt::format("not a serialized waymo.open_dataset.Objects: truncated or corrupt at byte {} (box {})",
                        offset + start, index_));
      };
      std::uint64_t tag = 0;
      if (!varint(bytes, pos, tag)) return truncated();
      const auto wire = static_cast<int>(tag & 7U);
      std::uint64_t length = 0;
      switch (wire) {
        case 0: {  // varint
          std::uint64_t ignored = 0;
          if (!varint(bytes, pos, ignored)) return truncated();
          continue;
        }
        case 1:  // fixed64
          length = 8;
          break;
        case 5:  // fixed32
          length = 4;
          break;
        case 2:
          if (!varint(bytes, pos, length)) return truncated();
          break;
        default:
          throw ParseError(name_, 0, 0,
                           fmt::format("not a serialized waymo.open_dataset.Objects: wire type {} at byte {} (box {}): "
                                       "truncated or corrupt",
                                       wire, offset + start, index_));
      }
      if (length > bytes.size() - pos) return truncated();
      if (tag >> 3 == 1 && wire == 2) box(bytes.substr(pos, static_cast<std::size_t>(length)), offset + start);
      pos += static_cast<std::size_t>(length);
    }
    return pos;
  }

  [[nodiscard]] std::size_t boxes() const noexcept { return index_; }

 private:
  static bool varint(std::string_view bytes, std::size_t& pos, std::uint64_t& v) {
    v = 0;
    for (int shift = 0; pos < bytes.size() && shift < 64; shift += 7) {
      const auto b = static_cast<unsigned char>(bytes[pos++]);
      v |= static_cast<std::uint64_t>(b & 0x7fU) << shift;
      if ((b & 0x80U) == 0) return true;
    }
    return false;
  }

  void box(std::string_view record, std::uint64_t at) {
    const auto what = [&] { return fmt::format("box {}", index_); };
    if (!object_.ParseFromArray(record.data(), static_cast<int>(record.size()))) {
      throw ParseError(name_, 0, 0, fmt::format("{} (byte {}): not a waymo.open_dataset.Object: corrupt", what(), at));
    }
    const pb::Object& o = object_;
    if (!o.has_object()) throw ParseError(name_, 0, 0, what() + ": no label");
    WaymoObject w = from_label(o.object(), name_, what);
    if (!o.has_context_name() || o.context_name().empty()) throw ParseError(name_, 0, 0, what() + ": no context_name");
    if (!o.has_frame_timestamp_micros()) throw ParseError(name_, 0, 0, what() + ": no frame_timestamp_micros");
    if (!std::isfinite(o.score())) throw ParseError(name_, 0, 0, fmt::format("{}: score is {}", what(), o.score()));
    w.context_name = o.context_name();
    w.timestamp_micros = o.frame_timestamp_micros();
    w.score = o.score();  // the default, 1.0, when unset
    w.overlap_with_nlz = o.overlap_with_nlz();
    fn_(std::move(w), index_++);
  }

  const std::string& name_;
  const std::function<void(WaymoObject&&, std::size_t)>& fn_;
  pb::Object object_;  // reused: its strings keep their buffers from box to box
  std::size_t index_ = 0;
};

}  // namespace

void for_each_waymo_object(std::string_view bytes,
                           const std::string& name,
                           const std::function<void(WaymoObject&&, std::size_t)>& fn) {
  ObjectsWalker walker(name, fn);
  walker.walk(bytes, 0, true);
}

void for_each_waymo_object(const std::filesystem::path& path,
                           const std::function<void(WaymoObject&&, std::size_t)>& fn) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ParseError(path.string(), 0, 0, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path.string(), 0, 0, "cannot read");
  const std::string name = path.string();
  ObjectsWalker walker(name, fn);
  // Pieces of 4 MB, or the whole file when it is smaller (a buffer's pages are the run's cost for a small
  // file); a record longer than what is held grows the buffer to hold it.
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  std::string buffer(
      ec ? std::size_t{4} << 20 : std::clamp<std::size_t>(static_cast<std::size_t>(size) + 1, 64, std::size_t{4} << 20),
      '\0');
  std::size_t held = 0;
  std::uint64_t offset = 0;
  for (;;) {
    if (held == buffer.size()) buffer.resize(buffer.size() * 2);
    in.read(buffer.data() + held, static_cast<std::streamsize>(buffer.size() - held));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (in.bad()) throw ParseError(name, 0, 0, "cannot read");
    held += got;
    const bool at_end = got == 0 || in.eof();
    const std::size_t used = walker.walk(std::string_view(buffer.data(), held), offset, at_end);
    if (at_end) return;
    std::memmove(buffer.data(), buffer.data() + used, held - used);
    held -= used;
    offset += used;
  }
}

std::vector<WaymoObject> parse_waymo_objects(std::string_view bytes, const std::string& name) {
  std::vector<WaymoObject> out;
  for_each_waymo_object(bytes, name, [&](WaymoObject&& o, std::size_t) { out.push_back(std::move(o)); });
  return out;
}

std::vector<WaymoObject> read_waymo_objects(const std::filesystem::path& path) {
  std::vector<WaymoObject> out;
  for_each_waymo_object(path, [&](WaymoObject&& o, std::size_t) { out.push_back(std::move(o)); });
  return out;
}

void append_waymo_object(std::string& objects, const WaymoObject& w) {
  pb::Object o;
  to_label(w, *o.mutable_object());
  o.set_score(w.score);
  if (w.overlap_with_nlz) o.set_overlap_with_nlz(true);
  o.set_context_name(w.context_name);
  o.set_frame_timestamp_micros(w.timestamp_micros);
  const std::string bytes = o.SerializeAsString();
  // Objects.objects is field 1, length-delimited: its tag, the length as a varint, the bytes.
  objects.push_back(static_cast<char>(1 << 3 | 2));
  for (std::size_t v = bytes.size();; v >>= 7) {
    if (v < 0x80) {
      objects.push_back(static_cast<char>(v));
      break;
    }
    objects.push_back(static_cast<char>((v & 0x7fU) | 0x80U));
  }
  objects += bytes;
}

std::string serialize_waymo_objects(std::span<const WaymoObject> objects) {
  std::string out;
  for (const WaymoObject& w : objects) append_waymo_object(out, w);
  return out;
}

void write_waymo_objects(const std::filesystem::path& path, std::span<const WaymoObject> objects) {
  write_file_atomic(path, serialize_waymo_objects(objects));
}

// ---- TFRecord ------------------------------------------------------------------------------------------

std::uint32_t tfrecord_masked_crc(std::string_view bytes) noexcept {
  const std::uint32_t c = crc32c(bytes);
  return ((c >> 15) | (c << 17)) + 0xa282ead8U;
}

void append_tfrecord(std::string& out, std::string_view record) {
  std::string length;
  store_le(length, record.size(), 8);
  out += length;
  store_le(out, tfrecord_masked_crc(length), 4);
  out += record;
  store_le(out, tfrecord_masked_crc(record), 4);
}

void for_each_tfrecord(const std::filesystem::path& path,
                       const std::function<void(std::string_view record, std::size_t index)>& fn) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ParseError(path.string(), 0, 0, "no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path.string(), 0, 0, "cannot read");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  std::string record;
  std::uint64_t offset = 0;
  for (std::size_t index = 0;; ++index) {
    char header[12];
    in.read(header, sizeof header);
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) return;
    const auto fail = [&](const std::string& message) {
      throw ParseError(path.string(), 0, 0, fmt::format("record {} at byte {}: {}", index, offset, message));
    };
    if (got < sizeof header) fail(fmt::format("truncated: {} of the header's 12 bytes", got));
    if (load_le32(header + 8) != tfrecord_masked_crc(std::string_view(header, 8))) {
      fail("the length's checksum does not match: not a TFRecord file, or a corrupt one");
    }
    const std::uint64_t length = load_le64(header);
    if (length > size - std::min<std::uintmax_t>(size, offset + 16)) {
      fail(fmt::format("truncated: the record says {} bytes, the file holds {} after its header", length,
                       size - std::min<std::uintmax_t>(size, offset + 12)));
    }
    record.resize(static_cast<std::size_t>(length));
    in.read(record.data(), static_cast<std::streamsize>(length));
    char footer[4];
    in.read(footer, sizeof footer);
    if (!in) fail("truncated");
    if (load_le32(footer) != tfrecord_masked_crc(record)) fail("the data's checksum does not match: a corrupt record");
    fn(record, index);
    offset += 16 + length;
  }
}

// ---- Frames ---------------------------------------------------------------------------------------------

WaymoFrame parse_waymo_frame(std::string_view record, const std::string& name, std::size_t index) {
  using google::protobuf::internal::WireFormatLite;
  const auto fail = [&](const std::string& message) {
    throw ParseError(name, 0, 0, fmt::format("frame {}: {}", index, message));
  };
  if (record.size() > static_cast<std::size_t>(INT32_MAX)) fail("larger than 2 GB");
  WaymoFrame out;
  // The Frame's fields walked one by one: those mot3d reads parsed, the rest (images, lasers) skipped.
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const std::uint8_t*>(record.data()),
                                            static_cast<int>(record.size()));
  in.SetTotalBytesLimit(INT32_MAX);
  std::vector<pb::Label> labels;
  bool have_context = false, have_time = false;
  const auto sub_message = [&](google::protobuf::MessageLite& m, const char* what) {
    std::uint32_t length = 0;
    if (!in.ReadVarint32(&length)) fail(fmt::format("truncated {}", what));
    const auto limit = in.PushLimit(static_cast<int>(length));
    if (!m.ParseFromCodedStream(&in) || !in.ConsumedEntireMessage()) fail(fmt::format("a corrupt {}", what));
    in.PopLimit(limit);
  };
  for (std::uint32_t tag = in.ReadTag(); tag != 0; tag = in.ReadTag()) {
    const int field = static_cast<int>(WireFormatLite::GetTagFieldNumber(tag));
    const auto type = WireFormatLite::GetTagWireType(tag);
    const bool delimited = type == WireFormatLite::WIRETYPE_LENGTH_DELIMITED;
    if (field == 1 && delimited) {
      pb::Context context;
      sub_message(context, "context");
      out.context_name = context.name();
      have_context = true;
    } else if (field == 2 && type == WireFormatLite::WIRETYPE_VARINT) {
      std::uint64_t t = 0;
      if (!in.ReadVarint64(&t)) fail("truncated timestamp_micros");
      out.timestamp_micros = static_cast<std::int64_t>(t);
      have_time = true;
    } else if (field == 3 && delimited) {
      pb::Transform pose;
      sub_message(pose, "pose");
      if (pose.transform_size() != 16) fail(fmt::format("a pose of {} numbers, not 16", pose.transform_size()));
      std::array<double, 16> m{};
      for (int i = 0; i < 16; ++i) {
        m[static_cast<std::size_t>(i)] = pose.transform(i);
        if (!std::isfinite(m[static_cast<std::size_t>(i)])) fail("the pose is not finite");
      }
      out.pose = m;
    } else if (field == 6 && delimited) {
      sub_message(labels.emplace_back(), "laser label");
    } else if (!WireFormatLite::SkipField(&in, tag)) {
      fail("truncated or corrupt");
    }
  }
  if (!in.ConsumedEntireMessage() || in.CurrentPosition() != static_cast<int>(record.size())) {
    fail("truncated or corrupt");
  }
  if (!have_context || out.context_name.empty()) fail("no context name");
  if (!have_time) fail("no timestamp_micros");
  out.laser_labels.reserve(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    WaymoObject o = from_label(labels[i], name, [&] { return fmt::format("frame {}, laser label {}", index, i); });
    o.context_name = out.context_name;
    o.timestamp_micros = out.timestamp_micros;
    out.laser_labels.push_back(std::move(o));
  }
  return out;
}

std::string serialize_waymo_frame(const WaymoFrame& frame) {
  pb::Frame out;
  out.mutable_context()->set_name(frame.context_name);
  out.set_timestamp_micros(frame.timestamp_micros);
  if (frame.pose) {
    for (const double v : *frame.pose) out.mutable_pose()->add_transform(v);
  }
  for (const WaymoObject& o : frame.laser_labels) to_label(o, *out.add_laser_labels());
  return out.SerializeAsString();
}

}  // namespace mot3d::io
