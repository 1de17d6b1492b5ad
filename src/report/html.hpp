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

/// The reports' style sheet: one look for every page of `mot3d eval --report`.
inline constexpr std::string_view kReportStyle =
    R"(body { font: 16px/1.55 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
  color: #1f2328; background: #fff; max-width: 80rem; margin: 0 auto; padding: 2.5rem 2rem 4rem; }
p { max-width: 46rem; }
h1 { font-size: 1.75rem; line-height: 1.25; margin: 0 0 0.75rem; }
h2 { font-size: 1.3rem; margin: 2.2rem 0 0.6rem; padding-bottom: 0.25rem; border-bottom: 1px solid #d8dee4; }
table { border-collapse: collapse; margin: 0.8rem 0; font-size: 0.875rem; font-variant-numeric: tabular-nums;
  display: block; overflow-x: auto; max-width: 100%; }
th, td { border: 1px solid #d8dee4; padding: 0.3rem 0.6rem; text-align: right; white-space: nowrap; }
tr:first-child th { background: #f3f5f8; } th:first-child { text-align: left; }
.plots { display: flex; flex-wrap: wrap; gap: 0.75rem; } .plots img { width: 31rem; max-width: 100%; border: 1px solid #d8dee4; }
.note { color: #57606a; font-size: 0.9rem; }
)";

/// A report page's start: the document head with its title and style, and the title as its heading.
inline std::string page_start(std::string_view title) {
  const std::string t = escape(title);
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + t + "</title>\n<style>\n" +
         std::string(kReportStyle) + "</style></head><body>\n<h1>" + t + "</h1>\n";
}

}  // namespace mot3d::report::detail
