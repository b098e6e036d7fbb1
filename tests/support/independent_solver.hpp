#pragma once
// A second, independent adjustment for the tests: its own observation equations (spherical
// coordinates of p − s), numeric Jacobians by five-point central differences, Levenberg–Marquardt steps
// solved by a column-pivoting QR of the weighted Jacobian (not the normal equations). It shares
// nothing with src/ but the Survey struct, and handles what the seed paper needs: levelled FRD
// stations, fixed markers, targets with approximate values, σ from the instrument (no centring,
// no ppm).
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "leverarm/core/survey.hpp"

namespace leverarm::test {

struct IndependentSolution {
  bool converged = false;
  int iterations = 0;
  double vtpv = 0.0;
  std::map<std::string, Eigen::Vector3d> targets;
  std::vector<Eigen::Vector3d> stations;
  std::vector<double> orientations_rad;
};

[[nodiscard]] IndependentSolution independent_adjustment(Survey const& survey);

}  // namespace leverarm::test
