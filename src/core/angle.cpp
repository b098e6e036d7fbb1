// Angle units by name, and angles wrapped to [0, 2π) or (−π, π].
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
  // The common cases without fmod (a fifth of a polar observation's evaluation), with fmod's
  // results: an angle in [0, 2π) unchanged, one in [2π, 4π) less 2π (exact: Sterbenz), one in
  // (−2π, 0) being fmod's own value.
  constexpr double kTwoPi = 2.0 * kPi;
  if (angle_rad >= 0.0 && angle_rad < kTwoPi) return angle_rad;
  if (angle_rad >= kTwoPi && angle_rad < 2.0 * kTwoPi) return angle_rad - kTwoPi;
  double wrapped = angle_rad > -kTwoPi && angle_rad < 0.0 ? angle_rad : std::fmod(angle_rad, kTwoPi);
  if (wrapped < 0.0) wrapped += kTwoPi;
  // A value just below 0 plus 2π can round up to exactly 2π.
  return wrapped >= kTwoPi ? 0.0 : wrapped;
}

double wrap_pi(double angle_rad) {
  // A residual is nearly always in range already: returned exact, where the round trip through
  // [0, 2π) would round a small negative one to the spacing of doubles near 2π (4e-16).
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double const wrapped = wrap_two_pi(angle_rad);
  return wrapped > kPi ? wrapped - 2.0 * kPi : wrapped;
}

}  // namespace leverarm
