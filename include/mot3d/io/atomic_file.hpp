#pragma once
/// \file
/// Writing files so that a failed run never leaves a half-written result that looks whole.

#include <cstdio>
#include <filesystem>
#include <span>
#include <string_view>

namespace mot3d::io {

/// Writes `content` to a temporary file beside `path`, then renames it over `path` (atomic on POSIX file
/// systems). Creates missing parent folders. Throws std::runtime_error naming the path on failure, after
/// removing the temporary file.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// write_file_atomic in pieces, for an output too large to hold whole: the pieces go to a temporary file
/// beside `path`, which commit() renames over it. Destroyed without a commit (an error on the way), the
/// temporary file is removed and `path` is untouched. Throws std::runtime_error naming `path`.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::string_view piece);
  /// Closes the temporary file, complete, without putting it in place yet (a run that writes many files and
  /// puts them in place together holds no open file a file); the writer takes no more pieces.
  void close();
  /// Closes the file (unless closed) and renames it into place.
  void commit();

 private:
  void fail(const char* what, int err);
  std::filesystem::path path_, tmp_;
  std::FILE* file_ = nullptr;
};

/// True when `a` and `b` name the same file or folder: the same existing file (hard links and symbolic
/// links included), or the same path once made absolute and normal.
[[nodiscard]] bool same_path(const std::filesystem::path& a, const std::filesystem::path& b);

/// True when `inner` is `folder` or lies below it (paths made absolute and normal, links resolved).
[[nodiscard]] bool is_within(const std::filesystem::path& inner, const std::filesystem::path& folder);

/// Refuses to write over a run's own input: std::invalid_argument naming both when `output` (a file, or a
/// folder whose files the command writes) is one of `inputs` or an existing file directly inside an input
/// folder; with `clears_folder` (a folder the command empties before writing it) also when an input lies
/// inside `output`. `what` names the output in the message ("--out").
void refuse_overwriting_inputs(std::string_view what,
                               const std::filesystem::path& output,
                               std::span<const std::filesystem::path> inputs,
                               bool clears_folder = false);

}  // namespace mot3d::io
