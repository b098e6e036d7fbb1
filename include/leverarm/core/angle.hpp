#pragma once
/// @file
/// Angle units. Internally every angle is in radians; `AngleUnit` exists only at the boundaries
/// (the project file, the report and the JSON), as FORMAT.md requires.

#include <numbers>
#include <optional>
#include <string_view>

namespace leverarm {

enum class AngleUnit { deg, gon, rad };

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kArcsecond_rad = kPi / (180.0 * 3600.0);  ///< 1″ = 4.8481 µrad

/// Radians in one `unit` (e.g. π/200 for gon).
[[nodiscard]] constexpr double radians_per(AngleUnit unit) {
  switch (unit) {
    case AngleUnit::deg:
      return kPi / 180.0;
    case AngleUnit::gon:
      return kPi / 200.0;
    case AngleUnit::rad:
      return 1.0;
  }
  return 1.0;
}
/// A full circle in `unit`: 360, 400 or 2π (exact, for range checks in file units).
[[nodiscard]] constexpr double full_circle(AngleUnit unit) {
  return unit == AngleUnit::deg ? 360.0 : unit == AngleUnit::gon ? 400.0 : 2.0 * kPi;
}
[[nodiscard]] constexpr double to_rad(double value, AngleUnit unit) { return value * radians_per(unit); }
[[nodiscard]] constexpr double from_rad(double value_rad, AngleUnit unit) {
  return value_rad / radians_per(unit);
}

/// "deg", "gon" or "rad".
[[nodiscard]] std::string_view name(AngleUnit unit);
[[nodiscard]] std::optional<AngleUnit> parse_angle_unit(std::string_view text);

/// `angle_rad` wrapped into (−π, π].
[[nodiscard]] double wrap_pi(double angle_rad);
/// `angle_rad` wrapped into [0, 2π).
[[nodiscard]] double wrap_two_pi(double angle_rad);

}  // namespace leverarm
