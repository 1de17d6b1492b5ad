#include "json_input.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace mot3d::io::detail {

namespace {

/// Maps `size` bytes of `fd` followed by at least simdjson's padding of zeros: an anonymous zeroed region
/// reserved first, the file mapped over its start. Null when the system refuses (the caller reads instead).
void* map_padded(int fd, std::size_t size, std::size_t& mapped) {
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  mapped = (size + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
  void* base = mmap(nullptr, mapped, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (base == MAP_FAILED) return nullptr;
  // MAP_POPULATE: the page cache's pages mapped in one call, not one fault each.
  if (mmap(base, size, PROT_READ, MAP_PRIVATE | MAP_FIXED | MAP_POPULATE, fd, 0) == MAP_FAILED) {
    munmap(base, mapped);
    return nullptr;
  }
  return base;
}

}  // namespace

JsonFile::Mapping::~Mapping() {
  if (base != nullptr) munmap(base, size);
}

JsonFile::JsonFile(const std::filesystem::path& path, std::string display)
    : name_(display.empty() ? path.string() : std::move(display)) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ParseError(name_, 0, 0, "no such file");
  const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw ParseError(name_, 0, 0, fmt::format("cannot read: {}", std::strerror(errno)));
  struct stat st {};
  const std::size_t size = fstat(fd, &st) == 0 ? static_cast<std::size_t>(st.st_size) : 0;
  if (size > 0) mapping_.base = map_padded(fd, size, mapping_.size);
  close(fd);
  if (mapping_.base != nullptr) {
    text_ = simdjson::padded_string_view(static_cast<const char*>(mapping_.base), size, mapping_.size);
  } else {
    if (const auto error = simdjson::padded_string::load(path.string()).get(owned_); error != simdjson::SUCCESS) {
      throw ParseError(name_, 0, 0, fmt::format("cannot read: {}", simdjson::error_message(error)));
    }
    text_ = owned_;
  }
  start();
}

JsonFile::JsonFile(std::string_view text, std::string name) : name_(std::move(name)), owned_(text), text_(owned_) {
  start();
}

void JsonFile::start() {
  if (const auto error = parser_.iterate(text_).get(doc_); error != simdjson::SUCCESS) {
    throw ParseError(name_, 0, 0, fmt::format("not JSON: {}", simdjson::error_message(error)));
  }
}

void JsonFile::expect_end() {
  // After the value, the parser's position is past the last token unless another value follows.
  const char* at = nullptr;
  if (doc_.current_location().get(at) != simdjson::SUCCESS) return;
  fail("unexpected content after the JSON value: a file holds one JSON value (Python's json.load: \"Extra data\")");
}

std::array<int, 2> JsonFile::line_column(std::size_t offset) const noexcept {
  offset = std::min(offset, text_.size());
  const char* begin = text_.data();
  const char* end = begin + offset;
  int line = 1;
  const char* line_start = begin;
  for (const char* p = begin; p < end; ++p) {
    if (*p == '\n') {
      ++line;
      line_start = p + 1;
    }
  }
  return {line, static_cast<int>(end - line_start) + 1};
}

void JsonFile::fail(const std::string& message, const char* at) {
  if (at == nullptr) {
    const char* where = nullptr;
    if (doc_.current_location().get(where) == simdjson::SUCCESS) at = where;
  }
  if (at != nullptr && at >= text_.data() && at <= text_.data() + text_.size()) {
    const auto [line, column] = line_column(static_cast<std::size_t>(at - text_.data()));
    throw ParseError(name_, line, column, message);
  }
  throw ParseError(name_, 0, 0, message);
}

std::string Where::str() const {
  return key.empty() ? fmt::format("{} {}", kind, index) : fmt::format("{} {}: '{}'", kind, index, key);
}

std::string_view key_of(JsonFile& file, simdjson::ondemand::field& field, const Where& where) {
  // The key's bytes as the file has them (no copy): a key with an escape is compared unescaped.
  const char* raw = field.key().raw();
  std::size_t len = 0;
  while (raw[len] != '"' && raw[len] != '\\') ++len;
  std::string_view key(raw, len);
  if (raw[len] == '\\' && field.unescaped_key().get(key) != simdjson::SUCCESS) {
    file.fail(fmt::format("{}: a key is not a string", where.str()));
  }
  return key;
}

void check_unique_keys(JsonFile& file, simdjson::ondemand::object& object, const Where& where) {
  // Records have a dozen keys: a linear scan over those seen beats hashing them.
  std::array<std::string_view, 24> small{};
  std::vector<std::string_view> more;
  std::size_t n = 0;
  for (auto f : object) {
    simdjson::ondemand::field field;
    if (std::move(f).get(field) != simdjson::SUCCESS) file.fail(fmt::format("{}: a key is not a string", where.str()));
    const std::string_view key = key_of(file, field, where);
    const auto same = [&](std::string_view k) { return k == key; };
    if (std::any_of(small.begin(), small.begin() + static_cast<std::ptrdiff_t>(std::min(n, small.size())), same) ||
        std::any_of(more.begin(), more.end(), same)) {
      file.fail(fmt::format("{}: key '{}' is given twice", where.str(), key));
    }
    if (n < small.size()) {
      small[n] = key;
    } else {
      more.push_back(key);
    }
    ++n;
  }
  bool ok = false;
  if (object.reset().get(ok) != simdjson::SUCCESS) file.fail(fmt::format("{}: cannot re-read the object", where.str()));
}

double finite_number(JsonFile& file, simdjson::ondemand::value value, const Where& where) {
  double x = 0.0;
  if (value.get_double().get(x) != simdjson::SUCCESS) file.fail(fmt::format("{}: expected a number", where.str()));
  if (!std::isfinite(x)) file.fail(fmt::format("{}: expected a finite number", where.str()));
  return x;
}

double finite_number_or_nan(JsonFile& file, simdjson::ondemand::value value, const Where& where) {
  std::string_view raw = value.raw_json_token();  // may carry the whitespace after it
  while (!raw.empty() && (raw.back() == ' ' || raw.back() == '\n' || raw.back() == '\r' || raw.back() == '\t')) {
    raw.remove_suffix(1);
  }
  if (raw == "NaN") return std::numeric_limits<double>::quiet_NaN();
  return finite_number(file, value, where);
}

std::string string_of(simdjson::ondemand::value value) { return std::string(std::string_view(value.get_string())); }

}  // namespace mot3d::io::detail
