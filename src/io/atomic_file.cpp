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

AtomicFileWriter::AtomicFileWriter(std::filesystem::path path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  if (path_.has_parent_path()) {
    fs::create_directories(path_.parent_path(), ec);
    if (ec) {
      throw std::runtime_error(fmt::format("{}: cannot create folder: {}", path_.parent_path().string(), ec.message()));
    }
  }
  tmp_ = path_.string() + fmt::format(".tmp.{}.{}", ::getpid(), counter++);
  // Errors name the file the caller asked for (the temporary name is an implementation detail) and why.
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (file_ == nullptr) {
    throw std::runtime_error(fmt::format("{}: cannot write: {}", path_.string(), std::strerror(errno)));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (file_ != nullptr) std::fclose(file_);
  if (!tmp_.empty()) {
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
  }
}

void AtomicFileWriter::fail(const char* what, int err) {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  std::error_code ignored;
  std::filesystem::remove(tmp_, ignored);
  tmp_.clear();
  throw std::runtime_error(fmt::format("{}: {}: {}", path_.string(), what, std::strerror(err)));
}

void AtomicFileWriter::write(std::string_view piece) {
  if (file_ == nullptr) throw std::logic_error("AtomicFileWriter::write after close or commit");
  if (std::fwrite(piece.data(), 1, piece.size(), file_) != piece.size()) fail("write failed", errno);
}

void AtomicFileWriter::close() {
  if (file_ == nullptr) throw std::logic_error("AtomicFileWriter::close after close or commit");
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) fail("write failed", errno);
}

void AtomicFileWriter::commit() {
  if (tmp_.empty()) throw std::logic_error("AtomicFileWriter::commit twice");
  if (file_ != nullptr) close();
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
    tmp_.clear();
    throw std::runtime_error(fmt::format("{}: cannot rename into place: {}", path_.string(), ec.message()));
  }
  tmp_.clear();
}

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  AtomicFileWriter out(path);
  out.write(content);
  out.commit();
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
