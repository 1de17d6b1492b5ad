#include "mot3d/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

namespace mot3d::io {

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec)
      throw std::runtime_error(fmt::format("{}: cannot create folder: {}", path.parent_path().string(), ec.message()));
  }
  const fs::path tmp = path.string() + fmt::format(".tmp.{}.{}", ::getpid(), counter++);
  // Errors name the file the caller asked for (the temporary name is an implementation detail) and why.
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    throw std::runtime_error(fmt::format("{}: cannot write: {}", path.string(), std::strerror(errno)));
  }
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    const int err = !written ? write_errno : errno;
    fs::remove(tmp, ec);
    throw std::runtime_error(fmt::format("{}: write failed: {}", path.string(), std::strerror(err)));
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  }
}

namespace {

std::filesystem::path normal(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::path out = std::filesystem::weakly_canonical(std::filesystem::absolute(p, ec), ec);
  if (ec) out = std::filesystem::absolute(p).lexically_normal();
  // "dir/" and "dir" are one folder.
  if (!out.has_filename() && out.has_parent_path() && out != out.root_path()) out = out.parent_path();
  return out;
}

}  // namespace

bool same_path(const std::filesystem::path& a, const std::filesystem::path& b) {
  std::error_code ec;
  if (std::filesystem::exists(a, ec) && std::filesystem::exists(b, ec) && std::filesystem::equivalent(a, b, ec)) {
    return true;
  }
  return normal(a) == normal(b);
}

bool is_within(const std::filesystem::path& inner, const std::filesystem::path& folder) {
  const std::filesystem::path i = normal(inner), f = normal(folder);
  auto fi = f.begin();
  auto ii = i.begin();
  for (; fi != f.end(); ++fi, ++ii) {
    if (ii == i.end() || *fi != *ii) return false;
  }
  return true;
}

void refuse_overwriting_inputs(std::string_view what,
                               const std::filesystem::path& output,
                               std::span<const std::filesystem::path> inputs,
                               bool clears_folder) {
  for (const std::filesystem::path& input : inputs) {
    if (input.empty()) continue;
    std::error_code ec;
    const bool overwrites_a_file_of_the_folder = std::filesystem::is_regular_file(output, ec) &&
                                                 std::filesystem::is_directory(input, ec) &&
                                                 same_path(std::filesystem::absolute(output).parent_path(), input);
    if (same_path(output, input) || overwrites_a_file_of_the_folder) {
      throw std::invalid_argument(
          fmt::format("{} {} is one of this run's inputs: refusing to write over it", what, output.string()));
    }
    if (clears_folder && is_within(input, output)) {
      throw std::invalid_argument(
          fmt::format("{} {} holds the input {}, and its old contents are removed before "
                      "writing: refusing to write there",
                      what, output.string(), input.string()));
    }
  }
}

}  // namespace mot3d::io
