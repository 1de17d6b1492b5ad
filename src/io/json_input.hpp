#pragma once
/// \file
/// Reading large JSON files with simdjson's on-demand parser (no DOM: memory is the file, mapped rather
/// than copied, plus simdjson's index), with errors as ParseError at the line and column where the parser stood.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <simdjson.h>

#include "mot3d/io/parse_error.hpp"

namespace mot3d::io::detail {

/// A JSON file loaded for on-demand parsing. What the parser hands out (strings, numbers) is valid while
/// the JsonFile lives.
class JsonFile {
 public:
  /// Loads `path`; ParseError naming the file when it cannot be read. `display` names it in messages
  /// (e.g. "v1.0-trainval/sample.json"); empty: the path.
  /// A text longer than `piece_bytes` may be read in pieces (array_pieces, object_outline).
  explicit JsonFile(const std::filesystem::path& path, std::string display = {}, std::size_t piece_bytes = kPieceBytes);
  /// Parses `text` (copied) named `name` in messages.
  JsonFile(std::string_view text, std::string name, std::size_t piece_bytes = kPieceBytes);

  JsonFile(const JsonFile&) = delete;
  JsonFile& operator=(const JsonFile&) = delete;

  /// The whole text as one document (parsed on the first call).
  simdjson::ondemand::document& document();
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  /// How much text a piece holds at least (the last one excepted): big enough that a piece's parse costs
  /// nothing against its records, small enough that its text and simdjson's index of it are a MB or two.
  static constexpr std::size_t kPieceBytes = std::size_t{1} << 20;

  /// A run of whole values cut out of the text: `first` is the byte before the first value (the
  /// container's opening bracket or a comma), `last` the byte after the last (a comma or the container's
  /// closing bracket). parse_piece reads it as a container of its own.
  struct Piece {
    std::size_t first = 0, last = 0;
  };

  /// The elements of the root array in pieces of about piece_bytes, found by an outline of the text
  /// (brackets, commas and strings, no values parsed), so that memory holds one piece and its index, not
  /// the whole text and its index. Empty when the text is no longer than one piece or its outline is not
  /// one root array with only whitespace around it: then document() reads it whole, and reports whatever
  /// is wrong as it always did.
  [[nodiscard]] std::vector<Piece> array_pieces();

  /// The members of the root object, and the members of its member `inner` (an object) in pieces.
  struct ObjectOutline {
    struct Member {
      std::string_view key;         ///< as spelled (no escape in it)
      std::size_t value_first = 0;  ///< the value's first byte
      std::size_t value_last = 0;   ///< its last
    };
    std::vector<Member> members;
    std::vector<Piece> inner_pieces;  ///< in order; none when `inner` is empty
  };
  /// Empty (no members) when the text is no longer than one piece or its outline is not one root object
  /// with unique keys without escapes, `inner` among them with an object value, and only whitespace
  /// around: then document() reads it whole.
  [[nodiscard]] ObjectOutline object_outline(std::string_view inner);

  /// Parses text [first, last] as a document, `first` and `last` replaced by `open` and `close` (a piece
  /// as an array or an object) or kept (one value, `open` 0). The pages of text before `first` are
  /// given back to the system: a piece read is not read again.
  simdjson::ondemand::document& parse_piece(Piece piece, char open = 0, char close = 0);

  /// ParseError at what follows when the document holds more than one JSON value (`[...] [...]`,
  /// `{...}{...}`): Python's json.load refuses such a file ("Extra data"), so a reader that stopped at the
  /// first value would score less than the file says. Call once the value has been read to its end.
  void expect_end();

  /// Throws ParseError at the parser's current position (or at `at`, a pointer into the file's text).
  [[noreturn]] void fail(const std::string& message, const char* at = nullptr);

  /// The 1-based line and column of a byte offset.
  [[nodiscard]] std::array<int, 2> line_column(std::size_t offset) const noexcept;

 private:
  /// The file's pages mapped privately (writes stay ours) with zeroed padding after them (no copy of the
  /// text), or empty.
  struct Mapping {
    void* base = nullptr;
    std::size_t size = 0;
    Mapping() = default;
    Mapping(const Mapping&) = delete;
    Mapping& operator=(const Mapping&) = delete;
    ~Mapping();
  };

  /// Puts back the bytes the last parse_piece replaced.
  void restore_piece();

  std::string name_;
  std::size_t piece_bytes_ = kPieceBytes;
  Mapping mapping_;
  simdjson::padded_string owned_;  ///< the text when not mapped
  simdjson::padded_string_view text_;
  char* writable_ = nullptr;  ///< text_'s bytes, writable (a private mapping, or owned_)
  simdjson::ondemand::parser parser_;
  simdjson::ondemand::document doc_;
  bool whole_ = false;        ///< doc_ is the whole text
  std::size_t released_ = 0;  ///< text before this offset given back (page-aligned)
  Piece replaced_{};          ///< the last piece's bytes replaced, and what they were
  char replaced_first_ = 0, replaced_last_ = 0;
  bool has_replaced_ = false;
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

/// A field's key as the file spells it (no copy), unescaped (into the parser's buffer, valid until the next
/// string is read) when it holds an escape.
std::string_view key_of(JsonFile& file, simdjson::ondemand::field& field, const Where& where);

/// Reads an object in one pass: fn(i, value) for each field whose key is keys[i] (up to 64 keys), the other
/// fields skipped; ParseError naming `where` when any key, known or not, is given twice (what
/// check_unique_keys and a lookup a field would do, in one walk). Returns the keys given, bit i for keys[i].
template <typename Fn>
std::uint64_t read_fields(JsonFile& file,
                          simdjson::ondemand::object& object,
                          const Where& where,
                          std::span<const std::string_view> keys,
                          Fn&& fn) {
  std::uint64_t seen = 0;
  // Unknown keys, as views into the text or the parser's string buffer (both live as long as the document).
  std::array<std::string_view, 16> few{};
  std::vector<std::string_view> more;
  std::size_t others = 0;
  for (auto f : object) {
    simdjson::ondemand::field field;
    if (std::move(f).get(field) != simdjson::SUCCESS) file.fail(where.str() + ": a key is not a string");
    const std::string_view key = key_of(file, field, where);
    std::size_t i = 0;
    while (i < keys.size() && keys[i] != key) ++i;
    if (i < keys.size()) {
      if ((seen >> i & 1U) != 0) file.fail(where.str() + ": key '" + std::string(key) + "' is given twice");
      seen |= std::uint64_t{1} << i;
      fn(i, field.value());
    } else {
      const auto last = few.begin() + static_cast<std::ptrdiff_t>(std::min(others, few.size()));
      if (std::find(few.begin(), last, key) != last || std::find(more.begin(), more.end(), key) != more.end()) {
        file.fail(where.str() + ": key '" + std::string(key) + "' is given twice");
      }
      if (others < few.size()) {
        few[others] = key;
      } else {
        more.push_back(key);
      }
      ++others;
    }
  }
  return seen;
}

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
