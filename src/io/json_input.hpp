#pragma once
/// \file
/// Reading large JSON files with simdjson's on-demand parser (no DOM: memory is the file plus simdjson's
/// padding and index), with errors as ParseError at the line and column where the parser stood.

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include <simdjson.h>

#include "mot3d/io/parse_error.hpp"

namespace mot3d::io::detail {

/// A JSON file loaded for on-demand parsing. What the parser hands out (strings, numbers) is valid while
/// the JsonFile lives.
class JsonFile {
 public:
  /// Loads `path`; ParseError naming the file when it cannot be read. `display` names it in messages
  /// (e.g. "v1.0-trainval/sample.json"); empty: the path.
  explicit JsonFile(const std::filesystem::path& path, std::string display = {});
  /// Parses `text` (copied) named `name` in messages.
  JsonFile(std::string_view text, std::string name);

  JsonFile(const JsonFile&) = delete;
  JsonFile& operator=(const JsonFile&) = delete;

  simdjson::ondemand::document& document() noexcept { return doc_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  /// ParseError at what follows when the document holds more than one JSON value (`[...] [...]`,
  /// `{...}{...}`): Python's json.load refuses such a file ("Extra data"), so a reader that stopped at the
  /// first value would score less than the file says. Call once the value has been read to its end.
  void expect_end();

  /// Throws ParseError at the parser's current position (or at `at`, a pointer into the file's text).
  [[noreturn]] void fail(const std::string& message, const char* at = nullptr);

  /// The 1-based line and column of a byte offset.
  [[nodiscard]] std::array<int, 2> line_column(std::size_t offset) const noexcept;

 private:
  void start();

  std::string name_;
  simdjson::padded_string text_;
  simdjson::ondemand::parser parser_;
  simdjson::ondemand::document doc_;
};

/// Names a value in messages ("record 17: 'size'"), formatted only when a message needs it: readers of
/// large files name every value they read.
struct Where {
  const char* kind;  ///< "record", "box"
  std::size_t index;
  std::string_view key;
  [[nodiscard]] std::string str() const;
};

/// ParseError naming `where` and the key when `object` holds a key twice: Python's json keeps the last
/// value and simdjson's lookups find the first, so such a file has no one meaning. Leaves `object` reset
/// for lookups.
void check_unique_keys(JsonFile& file, simdjson::ondemand::object& object, const Where& where);

/// A finite number (integers too); ParseError naming `where` otherwise.
double finite_number(JsonFile& file, simdjson::ondemand::value value, const Where& where);

/// A finite number or Python's json's NaN (the token `NaN`, which simdjson does not parse as a number).
double finite_number_or_nan(JsonFile& file, simdjson::ondemand::value value, const Where& where);

/// Exactly N finite numbers (with `allow_nan`, each may be NaN as Python's json writes it).
template <std::size_t N, bool allow_nan = false>
std::array<double, N> number_array(JsonFile& file, simdjson::ondemand::value value, const Where& where) {
  std::array<double, N> out{};
  std::size_t n = 0;
  simdjson::ondemand::array items;
  if (value.get_array().get(items) != simdjson::SUCCESS) file.fail(where.str() + ": expected an array of numbers");
  for (auto item : items) {
    simdjson::ondemand::value v;
    if (item.get(v) != simdjson::SUCCESS) file.fail(where.str() + ": expected an array of numbers");
    if (n == N) file.fail(where.str() + ": expected " + std::to_string(N) + " numbers, got more");
    out[n++] = allow_nan ? finite_number_or_nan(file, v, where) : finite_number(file, v, where);
  }
  if (n != N) file.fail(where.str() + ": expected " + std::to_string(N) + " numbers, got " + std::to_string(n));
  return out;
}

/// A copy of a string field.
std::string string_of(simdjson::ondemand::value value);

}  // namespace mot3d::io::detail
