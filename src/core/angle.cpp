#include "leverarm/core/angle.hpp"

#include <cmath>

namespace leverarm {

std::string_view name(AngleUnit unit) {
  switch (unit) {
    case AngleUnit::deg:
      return "deg";
    case AngleUnit::gon:
      return "gon";
    case AngleUnit::rad:
      return "rad";
  }
  return "?";
}

std::optional<AngleUnit> parse_angle_unit(std::string_view text) {
  if (text == "deg") return AngleUnit::deg;
  if (text == "gon") return AngleUnit::gon;
  if (text == "rad") return AngleUnit::rad;
  return std::nullopt;
}

double wrap_two_pi(double angle_rad) {
  double wrapped = std::fmod(angle_rad, 2.0 * kPi);
  if (wrapped < 0.0) wrapped += 2.0 * kPi;
  // fmod of a value just below 0 can round up to exactly 2π.
  return wrapped >= 2.0 * kPi ? 0.0 : wrapped;
}

double wrap_pi(double angle_rad) {
  double const wrapped = wrap_two_pi(angle_rad);
  return wrapped > kPi ? wrapped - 2.0 * kPi : wrapped;
}

}  // namespace leverarm
