#include "json_input.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace mot3d::io::detail {

JsonFile::JsonFile(const std::filesystem::path& path, std::string display)
    : name_(display.empty() ? path.string() : std::move(display)) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ParseError(name_, 0, 0, "no such file");
  if (const auto error = simdjson::padded_string::load(path.string()).get(text_); error != simdjson::SUCCESS) {
    throw ParseError(name_, 0, 0, fmt::format("cannot read: {}", simdjson::error_message(error)));
  }
  start();
}

JsonFile::JsonFile(std::string_view text, std::string name) : name_(std::move(name)), text_(text) { start(); }

void JsonFile::start() {
  if (const auto error = parser_.iterate(text_).get(doc_); error != simdjson::SUCCESS) {
    throw ParseError(name_, 0, 0, fmt::format("not JSON: {}", simdjson::error_message(error)));
  }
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

double finite_number(JsonFile& file, simdjson::ondemand::value value, const Where& where) {
  double x = 0.0;
  if (value.get_double().get(x) != simdjson::SUCCESS) file.fail(fmt::format("{}: expected a number", where.str()));
  if (!std::isfinite(x)) file.fail(fmt::format("{}: expected a finite number", where.str()));
  return x;
}

std::string string_of(simdjson::ondemand::value value) { return std::string(std::string_view(value.get_string())); }

}  // namespace mot3d::io::detail
