#include "leverarm/core/survey.hpp"

#include <fmt/format.h>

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

char const* name(SensorType type) {
  switch (type) {
    case SensorType::gnss:
      return "gnss";
    case SensorType::odometer:
      return "odometer";
    case SensorType::lidar:
      return "lidar";
    case SensorType::camera:
      return "camera";
    case SensorType::other:
      return "other";
  }
  return "?";
}

std::optional<Estimator> parse_estimator(std::string_view text) {
  for (Estimator e : kEstimators) {
    if (text == name(e)) return e;
  }
  return std::nullopt;
}

std::vector<std::string> Options::validate() const {
  std::vector<std::string> errors;
  auto fraction = [&](char const* key, double v) {
    if (!(v > 0.0 && v < 1.0)) errors.push_back(fmt::format("{} {} is not in (0, 1)", key, v));
  };
  fraction("alpha", alpha);
  fraction("alpha_global", alpha_global);
  fraction("power", power);
  fraction("confidence", confidence);
  if (!(convergence_m > 0.0))
    errors.push_back(fmt::format("convergence {} m is not positive", convergence_m));
  if (max_iterations < 1 || max_iterations > 10000)
    errors.push_back(fmt::format("max_iterations {} is not a whole number from 1 to 10000", max_iterations));
  if (!(huber_k > 0.0)) errors.push_back(fmt::format("huber_k {} is not positive", huber_k));
  if (!(danish_k > 0.0)) errors.push_back(fmt::format("danish_k {} is not positive", danish_k));
  return errors;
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
