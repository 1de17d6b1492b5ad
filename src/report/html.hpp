#pragma once
// HTML escaping for the report's pages (internal to report).

#include <string>
#include <string_view>

namespace mot3d::report::detail {

/// `s` with &, <, > and " escaped, for text and attribute values.
inline std::string escape(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace mot3d::report::detail
