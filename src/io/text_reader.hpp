#pragma once
/// \file
/// Line and field scanning shared by the text readers (internal to io; not installed API surface).

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mot3d/io/parse_error.hpp"

namespace mot3d::io::detail {

/// Reads a whole file. Throws ParseError (no line) when it cannot be opened or read.
[[nodiscard]] std::string read_file(const std::string& path);

/// One field of a line, with its 1-based column.
struct Field {
  std::string_view text;
  int column = 0;
};

/// Eight bytes from p as one little-endian word (the first byte lowest).
inline std::uint64_t load8(const char* p) noexcept {
  std::uint64_t w = 0;
  std::memcpy(&w, p, sizeof w);
  if constexpr (std::endian::native == std::endian::big) w = __builtin_bswap64(w);
  return w;
}

/// 0x80 in each byte of w that is zero, 0 in every other byte (exact: no carry crosses a byte).
inline std::uint64_t zero_bytes(std::uint64_t w) noexcept {
  constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7FULL;
  return ~(((w & kLow7) + kLow7) | w | kLow7);
}

/// The index (0..8) of the first byte of w that is not an ASCII digit; 8 when all eight are.
inline int digit_run(std::uint64_t w) noexcept {
  const std::uint64_t x = w ^ 0x3030303030303030ULL;  // a digit's byte becomes 0..9
  // High bit of each byte above 9: x + 0x76 reaches 0x80 from x = 10, and "| x" keeps bytes of 0x80 and up.
  // A carry out of a byte above 0x89 only reaches later bytes, past the first non-digit.
  const std::uint64_t over = ((x + 0x7676767676767676ULL) | x) & 0x8080808080808080ULL;
  return over == 0 ? 8 : std::countr_zero(over) / 8;
}

/// The value of the first n (1..8) digits of w (checked by digit_run), branch-free.
inline std::uint64_t digits_value(std::uint64_t w, int n) noexcept {
  w <<= 8 * (8 - n);  // the n digits into the high bytes, zeros (leading zero digits) below
  w &= 0x0F0F0F0F0F0F0F0FULL;
  w = (w * 2561) >> 8;                                             // pairs
  w = ((w & 0x00FF00FF00FF00FFULL) * 6553601) >> 16;               // fours
  return ((w & 0x0000FFFF0000FFFFULL) * 42949672960001ULL) >> 32;  // eight
}

/// Reads a plain decimal of 1 to 7 digits before an optional point and 1 to 7 after it, with an optional
/// minus, from the start of [p, end) into v, and returns where it stops; nullptr when [p, end) does not
/// start with one, or its digits run on past that form. Reads 8 bytes past each digit run, so `end + 8`
/// must be readable. The value is m / 10^k with m < 10^16 < 2^53: both exact doubles, so the quotient is the
/// correctly rounded double std::from_chars gives (Clinger's fast path). KITTI's and AB3DMOT's numbers are
/// all of this form; the rest goes to the general reader.
inline const char* short_decimal_prefix(const char* p, const char* end, double& v) noexcept {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8};
  const bool negative = *p == '-';
  p += negative;
  const int whole = digit_run(load8(p));
  if (whole == 0 || whole == 8 || whole > end - p) return nullptr;
  std::uint64_t m = digits_value(load8(p), whole);
  p += whole;
  int fraction = 0;
  if (p != end && *p == '.') {
    const std::uint64_t w = load8(p + 1);
    fraction = digit_run(w);
    if (fraction == 0 || fraction == 8 || fraction > end - p - 1) return nullptr;
    m = m * static_cast<std::uint64_t>(kPow10[fraction]) + digits_value(w, fraction);
    p += 1 + fraction;
  }
  const double r = static_cast<double>(m) / kPow10[fraction];
  v = negative ? -r : r;
  return p;
}

/// short_decimal_prefix() over all of [p, end): true when the whole range is one such decimal.
inline bool short_decimal(const char* p, const char* end, double& v) noexcept {
  double r = 0.0;
  if (short_decimal_prefix(p, end, r) != end) return false;
  v = r;
  return true;
}

/// Splits lines and fields of a text buffer, keeping file, line and column for errors. Lines may end in
/// "\n" or "\r\n"; blank lines (only white space) are skipped; fields are separated by `delimiter`
/// (surrounding blanks trimmed) or, with delimiter ' ', by runs of blanks and tabs.
class LineScanner {
 public:
  LineScanner(std::string file, std::string_view text, char delimiter);

  /// Advances to the next non-blank line and splits it; false at the end.
  bool next() {
    if (!next_line()) return false;
    split();
    return true;
  }
  /// Advances to the next non-blank line without splitting it (numbers() may read it whole); false at the
  /// end. split() before the field functions; fail() splits by itself, for its column.
  bool next_line();
  /// Splits the current line into fields (once).
  void split() const {
    if (!split_) split_line();
  }
  /// The current line read in one pass when it is exactly ints.size() + decimals.size() fields apart by
  /// the delimiter, with no blanks: first the integers, each 1 to 8 digits, then the decimals, each the form
  /// short_decimal() reads. The values are the ones integer() and number() give for those fields. False,
  /// with nothing read, for any other line (split() and read it by field: it may be bad input).
  bool numbers(std::span<long long> ints, std::span<double> decimals) const noexcept;
  [[nodiscard]] int line() const noexcept { return line_no_; }
  [[nodiscard]] const std::vector<Field>& fields() const noexcept { return fields_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  /// Throws ParseError unless the line has exactly n fields.
  void expect_fields(std::size_t n) const;
  /// Parses field i as a finite double / an integer; ParseError naming the column otherwise.
  [[nodiscard]] double number(std::size_t i, std::string_view what) const {
    const std::string_view s = fields_.at(i).text;
    double v = 0.0;
    if (!s.empty() && s.data() + s.size() + 8 <= limit_ && short_decimal(s.data(), s.data() + s.size(), v)) return v;
    return parse_number(i, what);
  }
  [[nodiscard]] long long integer(std::size_t i, std::string_view what) const {
    const std::string_view s = fields_.at(i).text;
    if (!s.empty() && s.data() + 8 <= limit_) {
      const std::uint64_t w = load8(s.data());
      const int n = digit_run(w);
      if (n != 0 && static_cast<std::size_t>(n) == s.size()) return static_cast<long long>(digits_value(w, n));
    }
    return parse_integer(i, what);
  }
  [[nodiscard]] std::string_view text(std::size_t i) const { return fields_.at(i).text; }

  /// Throws ParseError at the current line (column of field i, or none with i = npos).
  [[noreturn]] void fail(const std::string& message, std::size_t i = static_cast<std::size_t>(-1)) const;

 private:
  /// Splits [line_, line_end_) into fields_.
  void split_line() const;
  /// Appends the field [first, last) of the line starting at `line`, blanks trimmed.
  void add_field(const char* line, const char* first, const char* last) const;
  /// Splits [line, end) at delimiter_ into fields_ (a delimiter other than ' ').
  void split_delimited(const char* line, const char* end) const;
  [[nodiscard]] double parse_number(std::size_t i, std::string_view what) const;
  [[nodiscard]] long long parse_integer(std::size_t i, std::string_view what) const;

  std::string file_;
  std::string_view text_;
  const char* limit_ = nullptr;  ///< text_'s end: the fast paths read 8 bytes at a time before it
  std::size_t pos_ = 0;
  char delimiter_;
  int line_no_ = 0;
  const char* line_ = nullptr;  ///< the current line, without its "\n"
  const char* line_end_ = nullptr;
  // The current line's fields, split on demand (by split() or by fail(), for its column).
  mutable bool split_ = false;
  mutable std::vector<Field> fields_;
};

}  // namespace mot3d::io::detail
