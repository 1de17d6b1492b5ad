#pragma once
/// \file
/// The object classes mot3d evaluates and the type words its ground truth and results may use, shared by
/// every protocol (KITTI / AB3DMOT, TrackEval's families, nuScenes-style).

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace mot3d::eval {

/// The object class evaluated, with the type word that counts as it and its neighbouring class (matched
/// but never counted as FN or FP under the KITTI rules).
struct EvalClass {
  std::string name;       ///< the class as printed: car, pedestrian, cyclist, bicycle, motorcycle, bus, ...
  std::string type;       ///< the type word of the class, lower case
  std::string neighbour;  ///< lower-case neighbouring type (van, person_sitting) or empty

  friend bool operator==(const EvalClass&, const EvalClass&) = default;
};

/// The classes that can be evaluated: KITTI's car (Van neighbouring), pedestrian (Person_sitting) and
/// cyclist, and the other classes the tracker presets track (nuScenes' bicycle, motorcycle, bus, trailer,
/// truck), so every class a preset writes can be scored.
[[nodiscard]] std::span<const std::string_view> eval_class_names() noexcept;

/// The class with this name (ASCII case-insensitive); std::invalid_argument naming the known ones otherwise.
[[nodiscard]] EvalClass eval_class(std::string_view name);

/// The rule for type words, the same in every protocol: a ground-truth or result row must carry one of
/// KITTI's words (Car, Van, Truck, Pedestrian, Person_sitting, Cyclist, Tram, Misc, DontCare, Person) or a
/// class the presets track (Bicycle, Motorcycle, Bus, Trailer); case-insensitive. Any other word is bad
/// input (io::ParseError naming file and line), never silently skipped.
[[nodiscard]] bool is_known_type(std::string_view word) noexcept;

/// The rule for IDs, the same in every metric family: a ground-truth row with ID -1 marks a region, not an
/// object (KITTI's DontCare convention); every other integer ID, negative ones included, is an object.
/// Tracker IDs are never special: any integer is a trajectory.
[[nodiscard]] constexpr bool is_gt_object_id(std::int64_t id) noexcept { return id != -1; }

}  // namespace mot3d::eval
