#include "mot3d/pipeline/waymo_convert.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "mot3d/io/atomic_file.hpp"
#include "mot3d/io/parse_error.hpp"
#include "mot3d/io/waymo.hpp"

namespace mot3d {

WaymoConvertSummary convert_waymo_tfrecords(const WaymoConvertRequest& r) {
  if (r.tfrecords.empty()) throw std::invalid_argument("no TFRecord file given");
  io::refuse_overwriting_inputs("--out", r.out, r.tfrecords);
  if (r.poses) io::refuse_overwriting_inputs("--poses", *r.poses, r.tfrecords);
  WaymoConvertSummary summary;
  std::string objects;
  // context -> (timestamp, pose) of each frame, and where each context was first seen (for messages)
  std::map<std::string, std::vector<std::pair<std::int64_t, std::array<double, 16>>>> poses;
  std::map<std::string, std::vector<std::int64_t>> times;
  std::map<std::string, std::string> first_file;
  for (const std::filesystem::path& file : r.tfrecords) {
    io::for_each_tfrecord(file, [&](std::string_view record, std::size_t index) {
      const io::WaymoFrame frame = io::parse_waymo_frame(record, file.string(), index);
      const std::string& context = frame.context_name;
      if (r.poses &&
          (context == "." || context == ".." || context.find_first_of(std::string("/\0", 2)) != std::string::npos)) {
        throw io::ParseError(file.string(), 0, 0,
                             fmt::format("frame {}: context name \"{}\" cannot name a pose file", index, context));
      }
      if (times.find(context) == times.end()) first_file[context] = file.string();
      times[context].push_back(frame.timestamp_micros);
      if (r.poses) {
        if (!frame.pose) {
          throw io::ParseError(file.string(), 0, 0,
                               fmt::format("frame {} ({} at {}): no pose, and --poses asks for them", index,
                                           frame.context_name, frame.timestamp_micros));
        }
        poses[frame.context_name].emplace_back(frame.timestamp_micros, *frame.pose);
      }
      for (const io::WaymoObject& o : frame.laser_labels) io::append_waymo_object(objects, o);
      summary.boxes += frame.laser_labels.size();
      ++summary.frames;
    });
    ++summary.files;
  }
  for (auto& [context, t] : times) {
    std::sort(t.begin(), t.end());
    const auto twice = std::adjacent_find(t.begin(), t.end());
    if (twice != t.end()) {
      throw io::ParseError(first_file.at(context), 0, 0,
                           fmt::format("context {} has two frames at {} us", context, *twice));
    }
  }
  summary.contexts = times.size();
  io::write_file_atomic(r.out, objects);
  if (r.poses) {
    for (auto& [context, frames] : poses) {
      std::sort(frames.begin(), frames.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      std::string text;
      for (const auto& [t, m] : frames) {
        text += fmt::format("{}", t);
        for (std::size_t i = 0; i < 12; ++i) text += fmt::format(" {}", m[i]);
        text += '\n';
      }
      io::write_file_atomic(*r.poses / (context + ".txt"), text);
    }
  }
  return summary;
}

}  // namespace mot3d
