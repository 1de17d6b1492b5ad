#include "text_reader.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/format.h>

namespace mot3d::io::detail {
namespace {

bool is_blank(char c) noexcept { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 40;
  return s.size() > kMax ? fmt::format("\"{}...\"", s.substr(0, kMax)) : fmt::format("\"{}\"", s);
}

}  // namespace

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ParseError(path, 0, 0, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ParseError(path, 0, 0,
                     std::filesystem::exists(path, ec) ? "cannot open file (permission denied?)" : "no such file");
  }
  // One read into a string of the file's size (a stream's doubling buffer held twice the text at its peak);
  // files whose size is unknown up front (pipes) are read in chunks.
  std::string text;
  const auto size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  if (!ec && size > 0) {
    text.resize(static_cast<std::size_t>(size));
    in.read(text.data(), static_cast<std::streamsize>(size));
    text.resize(static_cast<std::size_t>(in.gcount()));
  }
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) text.append(chunk, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw ParseError(path, 0, 0, "read error");
  return text;
}

LineScanner::LineScanner(std::string file, std::string_view text, char delimiter)
    : file_(std::move(file)), text_(text), limit_(text.data() + text.size()), delimiter_(delimiter) {}

bool LineScanner::next_line() {
  while (pos_ < text_.size()) {
    const char* const begin = text_.data() + pos_;
    const void* newline = std::memchr(begin, '\n', static_cast<std::size_t>(limit_ - begin));
    const char* const end = newline != nullptr ? static_cast<const char*>(newline) : limit_;
    const std::string_view line(begin, static_cast<std::size_t>(end - begin));
    pos_ = static_cast<std::size_t>(end - text_.data()) + 1;
    ++line_no_;
    if ((line.empty() || is_blank(line.front())) && trim(line).empty()) continue;
    line_ = begin;
    line_end_ = end;
    split_ = false;
    fields_.clear();
    return true;
  }
  return false;
}

void LineScanner::split_line() const {
  split_ = true;  // before splitting: a NUL byte fails from inside it, with the fields found so far
  fields_.clear();
  const std::string_view line(line_, static_cast<std::size_t>(line_end_ - line_));
  if (delimiter_ == ' ') {
    if (line.find('\0') != std::string_view::npos) fail("binary data (NUL byte) in a text file");
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      if (i >= line.size()) break;
      const std::size_t start = i;
      while (i < line.size() && !is_blank(line[i])) ++i;
      fields_.push_back({line.substr(start, i - start), static_cast<int>(start + 1)});
    }
  } else {
    split_delimited(line_, line_end_);
  }
}

bool LineScanner::numbers(std::span<long long> ints, std::span<double> decimals) const noexcept {
  const char* p = line_;
  const char* end = line_end_;
  if (end != p && end[-1] == '\r') --end;  // a "\r\n" line's CR, which splitting trims as a blank
  // short_decimal reads 8 bytes past each field, and a field ends at `end` at the latest.
  if (limit_ - end < 8 || delimiter_ == ' ') return false;
  const std::size_t n = ints.size() + decimals.size();
  for (std::size_t k = 0; k < n; ++k) {
    const char* stop = p;
    if (k < ints.size()) {
      const std::uint64_t w = load8(p);
      const int digits = digit_run(w);
      if (digits == 0 || digits > end - p) return false;
      ints[k] = static_cast<long long>(digits_value(w, digits));
      stop = p + digits;
    } else {
      stop = p == end ? nullptr : short_decimal_prefix(p, end, decimals[k - ints.size()]);
      if (stop == nullptr) return false;
    }
    if (k + 1 < n ? stop == end || *stop != delimiter_ : stop != end) return false;
    p = stop + 1;
  }
  return true;
}

void LineScanner::add_field(const char* line, const char* first, const char* last) const {
  while (first != last && is_blank(*first)) ++first;
  while (last != first && is_blank(last[-1])) --last;
  fields_.push_back(
      {std::string_view(first, static_cast<std::size_t>(last - first)), static_cast<int>(first - line + 1)});
}

void LineScanner::split_delimited(const char* line, const char* end) const {
  // Eight bytes at a time: each word's delimiters found at once, and its NUL bytes gathered; the tail a byte
  // at a time.
  const std::uint64_t delimiters = 0x0101010101010101ULL * static_cast<unsigned char>(delimiter_);
  const char* field = line;
  const char* p = line;
  std::uint64_t nul = 0;
  for (; end - p >= 8; p += 8) {
    const std::uint64_t w = load8(p);
    nul |= zero_bytes(w);
    for (std::uint64_t m = zero_bytes(w ^ delimiters); m != 0; m &= m - 1) {
      const char* const stop = p + std::countr_zero(m) / 8;
      add_field(line, field, stop);
      field = stop + 1;
    }
  }
  for (; p != end; ++p) {
    nul |= *p == '\0' ? 1 : 0;
    if (*p == delimiter_) {
      add_field(line, field, p);
      field = p + 1;
    }
  }
  if (nul != 0) fail("binary data (NUL byte) in a text file");
  add_field(line, field, end);
}

void LineScanner::fail(const std::string& message, std::size_t i) const {
  if (i != static_cast<std::size_t>(-1)) split();
  const int column = i < fields_.size() ? fields_[i].column : 0;
  throw ParseError(file_, line_no_, column, message);
}

void LineScanner::expect_fields(std::size_t n) const {
  if (fields_.size() != n) fail(fmt::format("expected {} fields, got {}", n, fields_.size()));
}

namespace {

/// A plain decimal ("-12.3456": an optional minus, digits, optionally a point and digits, no exponent)
/// whose digits make an integer m <= 2^53 and whose fraction has at most 22 digits, as the exact double:
/// m and 10^k are both exact doubles, so m / 10^k is the correctly rounded value, the double from_chars
/// gives (Clinger's fast path). nullopt for anything else, which from_chars then reads. KITTI's and
/// AB3DMOT's files hold nothing else, and from_chars cost a third of reading them.
std::optional<double> plain_decimal(const char* p, const char* end) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  constexpr std::uint64_t kExact = std::uint64_t{1} << 53;
  const bool negative = p != end && *p == '-';
  if (negative) ++p;
  // Unsigned arithmetic wraps past 19 digits, and such a number is turned down by its digit count.
  std::uint64_t m = 0;
  const auto digits = [&] {
    const char* start = p;
    for (; p != end && static_cast<unsigned char>(*p - '0') < 10; ++p) m = m * 10 + static_cast<unsigned>(*p - '0');
    return p - start;
  };
  const std::ptrdiff_t whole = digits();
  std::ptrdiff_t fraction = 0;
  if (p != end && *p == '.') {
    ++p;
    fraction = digits();
    if (fraction == 0) return std::nullopt;
  }
  if (p != end || whole == 0 || whole + fraction > 19 || fraction > 22 || m > kExact) return std::nullopt;
  const double v = static_cast<double>(m) / kPow10[fraction];
  return negative ? -v : v;
}

}  // namespace

double LineScanner::parse_number(std::size_t i, std::string_view what) const {
  const std::string_view s = fields_.at(i).text;
  double v = 0.0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (!s.empty() && *first == '+' && ++first != last && *first == '-') {
    fail(fmt::format("expected a number for {}, got {}", what, quoted(s)), i);
  }
  if (const std::optional<double> plain = plain_decimal(first, last)) return *plain;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (s.empty() || ec == std::errc::invalid_argument || ptr != last) {
    fail(fmt::format("expected a number for {}, got {}", what, quoted(s)), i);
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(v)) {
    fail(fmt::format("{} must be finite, got {}", what, quoted(s)), i);
  }
  return v;
}

long long LineScanner::parse_integer(std::size_t i, std::string_view what) const {
  const std::string_view s = fields_.at(i).text;
  long long v = 0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (!s.empty() && *first == '+' && ++first != last && *first == '-') {
    fail(fmt::format("expected an integer for {}, got {}", what, quoted(s)), i);
  }
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (s.empty() || ec != std::errc{} || ptr != last) {
    fail(fmt::format("expected an integer for {}, got {}", what, quoted(s)), i);
  }
  return v;
}

}  // namespace mot3d::io::detail
