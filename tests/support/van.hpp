#pragma once
// A synthetic van for the antenna and export tests: two GNSS antennas and an odometer, surveyed
// from two stations in both faces, and its solution.
#include <utility>

#include "leverarm/core/survey.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm::test {

struct Van {
  Survey survey;
  Result result;
};

// Two GNSS antennas and an odometer on a synthetic survey of two stations, both faces.
inline Van van(MarkerFrame frame) {
  test::SyntheticOptions opt;
  opt.seed = 4242;
  opt.stations = 2;
  opt.sensors = 3;
  opt.frame = frame;
  opt.face_two = true;
  opt.noise = true;
  Survey s = test::make_synthetic_survey(opt).survey;
  s.sensors[0].type = SensorType::gnss;
  s.sensors[0].offset_imu_m = Eigen::Vector3d(0.0, 0.0, frame == MarkerFrame::FRD ? -0.0621 : 0.0621);
  s.sensors[0].antenna =
      Antenna{"LVA_GEODETIC1 NONE", "", "", "G01", Eigen::Vector3d(0.61, -0.42, 88.37) * 1e-3, {}, {}, {}};
  s.sensors[1].type = SensorType::gnss;
  s.sensors[1].antenna = Antenna{"", "", "", "", Eigen::Vector3d(-0.8, 1.1, 24.6) * 1e-3, {}, {}, {}};
  s.sensors[2].type = SensorType::odometer;
  Result r = solve_survey(s);
  return {s, std::move(r)};
}

}  // namespace leverarm::test
