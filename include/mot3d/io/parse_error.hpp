#pragma once
/// \file
/// ParseError: the exception every reader throws for bad input.

#include <stdexcept>
#include <string>

namespace mot3d::io {

/// Bad input in a file: carries the file, the 1-based line and column (0 when not known) and a message.
/// what() reads `file:line:column: message` (`file:line: message` without a column, `file: message`
/// without a line), the format compilers use, so editors can jump to it.
class ParseError : public std::runtime_error {
 public:
  ParseError(std::string file, int line, int column, const std::string& message);

  [[nodiscard]] const std::string& file() const noexcept { return file_; }
  [[nodiscard]] int line() const noexcept { return line_; }
  [[nodiscard]] int column() const noexcept { return column_; }
  /// The message without the location.
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string message_;
};

}  // namespace mot3d::io
