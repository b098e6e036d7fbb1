// The survey's vocabulary: names of estimators, conventions and sensor types, the options' check, and the
// vehicle and antenna frames (Eqs. M57, M58).
#include "leverarm/core/survey.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include "leverarm/core/frames.hpp"
#include "leverarm/core/limits.hpp"

namespace leverarm {

double pitch_sign(MarkerFrame frame, Tilt::Convention convention) {
  return convention == Tilt::Convention::aerospace && frame == MarkerFrame::FLU ? -1.0 : 1.0;
}

char const* name(Tilt::Convention convention) {
  return convention == Tilt::Convention::aerospace ? "aerospace" : "frame";
}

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

Eigen::Matrix3d imu_R_vehicle(Imu const& imu) {
  // Eq. M57; marker_R_imu = Rz·Ry·Rx of imu.rpy (Eq. M2), so imu_R_marker is its transpose.
  return imu.vehicle_rpy_rad ? rotation_from_rpy(*imu.vehicle_rpy_rad)
                             : Eigen::Matrix3d(rotation_from_rpy(imu.rpy_rad).transpose());
}

Eigen::Matrix3d antenna_neu_axes_vehicle(Antenna const& antenna, MarkerFrame frame) {
  // Eq. M58: the vehicle's up is −z in FRD, +z in FLU; its forward is x in both.
  Eigen::Vector3d const up = antenna.axis_vehicle.value_or(frd_R(frame) * Eigen::Vector3d(0.0, 0.0, -1.0));
  Eigen::Vector3d north = antenna.north_vehicle.value_or(Eigen::Vector3d::UnitX());
  north = (north - north.dot(up) * up).normalized();
  Eigen::Matrix3d R;
  R.col(0) = north;
  R.col(1) = north.cross(up);  // east: N × U in any right-handed axes (FRD and FLU both are)
  R.col(2) = up;
  return R;
}

Eigen::Vector3d pco_vehicle_m(Antenna const& antenna, MarkerFrame frame) {
  return antenna_neu_axes_vehicle(antenna, frame) * antenna.pco_neu_m;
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

char const* name(Decision decision) { return decision == Decision::family ? "family" : "single"; }

std::optional<Decision> parse_decision(std::string_view text) {
  for (Decision d : {Decision::family, Decision::single}) {
    if (text == name(d)) return d;
  }
  return std::nullopt;
}

std::vector<std::string> Options::validate() const {
  // The reader's ranges (core/limits.hpp), without file positions.
  std::vector<std::string> errors;
  auto check = [&](char const* key, double v, limits::Range const& range, char const* unit = "") {
    if (!range.contains(v))
      errors.push_back(fmt::format("{} {:g}{} is outside {:g} to {:g}", key, v, unit, range.low, range.high));
  };
  check("alpha", alpha, limits::kAlpha);
  check("alpha_global", alpha_global, limits::kAlpha);
  check("power", power, limits::kPower);
  // Under `family` a single test's size is at most alpha_global/2 (docs/method.md M36a).
  if (decision == Decision::single && !(power > alpha))
    errors.push_back(fmt::format("power {:g} does not exceed alpha {:g}", power, alpha));
  if (decision == Decision::family && !(power > alpha_global / 2.0))
    errors.push_back(
        fmt::format("power {:g} does not exceed alpha_global/2 = {:g}", power, alpha_global / 2.0));
  check("confidence", confidence, limits::kConfidence);
  check("convergence_mm", convergence_m * 1e3, limits::kConvergence_mm, " mm");
  if (max_iterations < 1 || max_iterations > limits::kMaxIterations)
    errors.push_back(fmt::format("max_iterations {} is not a whole number from 1 to {}", max_iterations,
                                 limits::kMaxIterations));
  check("huber_k", huber_k, limits::kTuningConstant);
  check("danish_k", danish_k, limits::kTuningConstant);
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
