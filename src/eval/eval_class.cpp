#include "mot3d/eval/eval_class.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "lower.hpp"

namespace mot3d::eval {
namespace {

constexpr std::array<std::string_view, 8> kClassNames{"car",        "pedestrian", "cyclist", "bicycle",
                                                      "motorcycle", "bus",        "trailer", "truck"};

constexpr std::array<std::string_view, 14> kTypeWords{"car",     "van",  "truck",      "pedestrian", "person_sitting",
                                                      "cyclist", "tram", "misc",       "dontcare",   "person",
                                                      "bicycle", "bus",  "motorcycle", "trailer"};

}  // namespace

std::span<const std::string_view> eval_class_names() noexcept { return kClassNames; }

EvalClass eval_class(std::string_view name) {
  const std::string n = detail::lower(name);
  if (n == "car") return {"car", "car", "van"};
  if (n == "pedestrian") return {"pedestrian", "pedestrian", "person_sitting"};
  if (std::find(kClassNames.begin(), kClassNames.end(), n) != kClassNames.end()) return {n, n, ""};
  throw std::invalid_argument(
      fmt::format("unknown evaluation class \"{}\" (known: {})", name, fmt::join(kClassNames, ", ")));
}

bool is_known_type(std::string_view word) noexcept {
  const auto same = [word](std::string_view known) {
    return known.size() == word.size() && std::equal(known.begin(), known.end(), word.begin(), [](char k, char c) {
             return k == (c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c);
           });
  };
  return std::any_of(kTypeWords.begin(), kTypeWords.end(), same);
}

}  // namespace mot3d::eval
