#pragma once
/// \file
/// Line and field scanning shared by the text readers (internal to io; not installed API surface).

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

/// Splits lines and fields of a text buffer, keeping file, line and column for errors. Lines may end in
/// "\n" or "\r\n"; blank lines (only white space) are skipped; fields are separated by `delimiter`
/// (surrounding blanks trimmed) or, with delimiter ' ', by runs of blanks and tabs.
class LineScanner {
 public:
  LineScanner(std::string file, std::string_view text, char delimiter);

  /// Advances to the next non-blank line and splits it; false at the end.
  bool next();
  [[nodiscard]] int line() const noexcept { return line_no_; }
  [[nodiscard]] const std::vector<Field>& fields() const noexcept { return fields_; }
  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  /// Throws ParseError unless the line has exactly n fields.
  void expect_fields(std::size_t n) const;
  /// Parses field i as a finite double / an integer; ParseError naming the column otherwise.
  [[nodiscard]] double number(std::size_t i, std::string_view what) const;
  [[nodiscard]] long long integer(std::size_t i, std::string_view what) const;
  [[nodiscard]] std::string_view text(std::size_t i) const { return fields_.at(i).text; }

  /// Throws ParseError at the current line (column of field i, or none with i = npos).
  [[noreturn]] void fail(const std::string& message, std::size_t i = static_cast<std::size_t>(-1)) const;

 private:
  std::string file_;
  std::string_view text_;
  std::size_t pos_ = 0;
  char delimiter_;
  int line_no_ = 0;
  std::vector<Field> fields_;
};

}  // namespace mot3d::io::detail
