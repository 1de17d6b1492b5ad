#pragma once
/// \file
/// Videos from numbered PNG frames, by Debian's ffmpeg program when it is installed.

#include <filesystem>
#include <optional>
#include <string>

namespace mot3d::render {

/// The ffmpeg program on PATH, or nullopt.
[[nodiscard]] std::optional<std::filesystem::path> find_ffmpeg();

/// Encodes `dir/%06d.png` from frame `first` on into the H.264 MP4 `out` at `fps` frames a second (sides
/// padded to even sizes, as the yuv420p format needs), written to a temporary name and renamed, so `out` is
/// whole or absent. ffmpeg's own messages go to `out` + ".log". std::runtime_error when ffmpeg fails.
void encode_video(const std::filesystem::path& ffmpeg,
                  const std::filesystem::path& dir,
                  int first,
                  int fps,
                  const std::filesystem::path& out);

}  // namespace mot3d::render
