#pragma once
/// \file
/// Writing files so that a failed run never leaves a half-written result that looks whole.

#include <filesystem>
#include <string_view>

namespace mot3d::io {

/// Writes `content` to a temporary file beside `path`, then renames it over `path` (atomic on POSIX file
/// systems). Creates missing parent folders. Throws std::runtime_error naming the path on failure, after
/// removing the temporary file.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

}  // namespace mot3d::io
