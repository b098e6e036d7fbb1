#pragma once
// A synthetic-survey generator with known truth: an IMU box with markers on its faces, stations
// around it, sensors up to 2 m away; exact or noisy observations. Seeded, so every run of a
// test sees the same surveys.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "leverarm/core/survey.hpp"

namespace leverarm::test {

struct SyntheticOptions {
  std::uint32_t seed = 1;
  int stations = 1;
  int sensors = 1;
  MarkerFrame frame = MarkerFrame::FRD;
  Tilt::Mode tilt = Tilt::Mode::level;
  double roll_rad = 0.0, pitch_rad = 0.0;                 // true tilt of the marker frame
  bool noise = false;                                     // draw observation errors from the a priori σ ...
  Eigen::Vector3d noise_scale = Eigen::Vector3d::Ones();  // ... times these (distance, direction, zenith)
  double sigma_distance_m = 1e-3;
  double sigma_angle_rad = 1.0 * 4.84813681109536e-6;  // 1″
  bool face_two = false;                               // observe every point in both faces
  double missing_distances = 0.0;                      // fraction of marker rows without a distance
  bool approximations = true;   // give targets' and stations' approximate values (perturbed)
  double marker_sigma_m = 0.0;  // > 0: markers are uncertain; the file's coordinates are the
                                // truth plus N(0, marker_sigma_m) (drawing tolerance)
};

struct SyntheticSurvey {
  Survey survey;
  std::map<std::string, Eigen::Vector3d> truth;  // every point, marker frame
  std::vector<Eigen::Vector3d> station_truth;
  std::vector<double> orientation_truth;
};

[[nodiscard]] SyntheticSurvey make_synthetic_survey(SyntheticOptions const& options);

/// Exact (D, direction, zenith) in SI from station s (marker frame) with orientation ω to p.
[[nodiscard]] Eigen::Vector3d exact_polar(MarkerFrame frame, double roll_rad, double pitch_rad,
                                          Eigen::Vector3d const& station, double orientation_rad,
                                          Eigen::Vector3d const& point);

}  // namespace leverarm::test
