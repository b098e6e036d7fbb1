#include "leverarm/core/survey.hpp"

namespace leverarm {

char const* name(Estimator estimator) {
  switch (estimator) {
    case Estimator::lsq:
      return "lsq";
    case Estimator::snooping:
      return "snooping";
    case Estimator::huber:
      return "huber";
    case Estimator::danish:
      return "danish";
  }
  return "?";
}

Accuracy Accuracy::or_else(Accuracy const& fallback) const {
  Accuracy merged = *this;
  if (!merged.distance_m) merged.distance_m = fallback.distance_m;
  if (!merged.distance_ppm) merged.distance_ppm = fallback.distance_ppm;
  if (!merged.direction_rad) merged.direction_rad = fallback.direction_rad;
  if (!merged.zenith_rad) merged.zenith_rad = fallback.zenith_rad;
  if (!merged.centering_m) merged.centering_m = fallback.centering_m;
  return merged;
}

}  // namespace leverarm
