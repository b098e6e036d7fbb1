// The adjustment (solve::adjust): exact observations solved back from any start, intersections
// and resections, tilt free or observed, and the outcomes of surveys it cannot solve.
#include "leverarm/solve/adjustment.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "leverarm/model/network.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Exact observations are reproduced to rounding: 1e-9 m is ~1e7 ulp of a 10 m sight, the
// accuracy Gauss–Newton reaches after a last correction below 1e-10 m (it converges quadratically,
// so what remains is far smaller; 1e-12 m is below the rounding floor of the step itself).
constexpr double kRoundTripTol_m = 1e-9;

Survey tight(Survey s) {
  s.options.convergence_m = 1e-10;
  return s;
}

void expect_truth(Result const& r, test::SyntheticSurvey const& syn) {
  ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
  for (std::size_t p = 0; p < r.network.points().size(); ++p) {
    auto const& point = r.network.points()[p];
    EXPECT_LT((r.network.point_position(r.adjustment.x, p) - syn.truth.at(point.name)).norm(),
              kRoundTripTol_m)
        << point.name;
  }
  for (std::size_t s = 0; s < syn.station_truth.size(); ++s) {
    EXPECT_LT((r.network.station_position(r.adjustment.x, s) - syn.station_truth[s]).norm(), kRoundTripTol_m);
    // Orientation as the arc at 12 m, the longest sight.
    EXPECT_LT(std::abs(wrap_pi(r.network.orientation(r.adjustment.x, s) - syn.orientation_truth[s])) * 12.0,
              kRoundTripTol_m);
  }
  for (SensorResult const& sensor : r.sensors) {
    Eigen::Vector3d const truth = syn.truth.at(sensor.name) - syn.survey.imu.origin_m;
    EXPECT_LT((sensor.lever_arm_imu_m - truth).norm(), kRoundTripTol_m) << sensor.name;
  }
}

TEST(RoundTrip, ExactObservationsAreSolvedBack) {
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    test::SyntheticOptions opt;
    opt.seed = seed;
    opt.stations = 1 + static_cast<int>(seed % 3);
    opt.sensors = 1 + static_cast<int>(seed % 4);
    test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
    expect_truth(solve_survey(tight(syn.survey)), syn);
  }
}

TEST(RoundTrip, WithoutApproximationsFaceTwoAndFlu) {
  for (std::uint32_t seed = 11; seed <= 16; ++seed) {
    test::SyntheticOptions opt;
    opt.seed = seed;
    opt.stations = 2;
    opt.sensors = 2;
    opt.approximations = false;
    opt.face_two = seed % 2 == 0;
    opt.frame = seed % 3 == 0 ? MarkerFrame::FLU : MarkerFrame::FRD;
    opt.missing_distances = 0.3;
    test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
    expect_truth(solve_survey(tight(syn.survey)), syn);
  }
}

TEST(RoundTrip, TargetsWithoutDistancesAreIntersected) {
  // No approximations and no distance to any sensor: each is placed by intersecting the rays of
  // three stations (Eq. M26), then adjusted.
  test::SyntheticOptions opt;
  opt.seed = 17;
  opt.stations = 3;
  opt.sensors = 3;
  opt.approximations = false;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  for (auto& st : syn.survey.stations) {
    for (auto& p : st.pointings) {
      if (p.target[0] == 'S') p.distance_m.reset();
    }
  }
  expect_truth(solve_survey(tight(syn.survey)), syn);
}

TEST(RoundTrip, StationsWithoutMarkerDistancesAreResected) {
  // Directions and zenith angles to the markers only (no distances) and no approximations: each
  // station is resected in closed form (Eq. M25'), then adjusted.
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    test::SyntheticOptions opt;
    opt.seed = seed;
    opt.stations = 1 + static_cast<int>(seed % 3);
    opt.sensors = 2;
    opt.approximations = false;
    opt.missing_distances = 1.0;
    test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
    expect_truth(solve_survey(tight(syn.survey)), syn);
  }
}

TEST(RoundTrip, FreeAndObservedTilt) {
  for (Tilt::Mode mode : {Tilt::Mode::free, Tilt::Mode::observed}) {
    for (std::uint32_t seed = 21; seed <= 24; ++seed) {
      test::SyntheticOptions opt;
      opt.seed = seed;
      opt.stations = 2;
      opt.tilt = mode;
      opt.roll_rad = 0.03;
      opt.pitch_rad = -0.02;
      opt.approximations = seed % 2 == 0;
      test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
      Result const r = solve_survey(tight(syn.survey));
      expect_truth(r, syn);
      EXPECT_LT((r.network.tilt(r.adjustment.x) - Eigen::Vector2d(0.03, -0.02)).norm() * 12.0,
                kRoundTripTol_m);
    }
  }
}

TEST(RoundTrip, BadApproximationsEndAtTheSameSolution) {
  test::SyntheticOptions opt;
  opt.seed = 5;
  opt.stations = 2;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  // Tens of metres off: still the same solution (the start that fits better begins the
  // iteration, Eq. M26'; the next test adjusts from the bad start itself).
  syn.survey.stations[0].approx_m = syn.station_truth[0] + Eigen::Vector3d(20.0, -15.0, 5.0);
  syn.survey.targets[0].approx_m = syn.truth.at("S1") + Eigen::Vector3d(-5.0, 8.0, 3.0);
  expect_truth(solve_survey(tight(syn.survey)), syn);
  // 90° off: both stations and the sensor placed a quarter turn around the box.
  for (std::size_t s = 0; s < 2; ++s)
    syn.survey.stations[s].approx_m = rotation_z(kPi / 2) * syn.station_truth[s];
  syn.survey.targets[0].approx_m = rotation_z(kPi / 2) * syn.truth.at("S1");
  expect_truth(solve_survey(tight(syn.survey)), syn);
}

// From the file's approximations alone, tens of metres off, the Gauss–Newton steps overshoot:
// damped (Levenberg–Marquardt) or shortened steps must bring the iteration back to the truth.
TEST(Adjustment, DampedStepsBringBackAStartTensOfMetresOff) {
  test::SyntheticOptions opt;
  opt.seed = 5;
  opt.stations = 2;
  opt.noise = false;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  syn.survey.stations[0].approx_m = syn.station_truth[0] + Eigen::Vector3d(20.0, -15.0, 5.0);
  syn.survey.targets[0].approx_m = syn.truth.at("S1") + Eigen::Vector3d(-5.0, 8.0, 3.0);
  Survey const survey = tight(syn.survey);
  model::Network const net = model::Network::from_survey(survey);
  solve::SolveOptions options;
  options.convergence_m = survey.options.convergence_m;
  solve::Adjustment const adj = solve::adjust(net, solve::initial_values(net, true).x, options);
  ASSERT_TRUE(adj.summary.usable()) << adj.summary.message;
  bool const held_back = std::any_of(
      adj.summary.iterations.begin(), adj.summary.iterations.end(),
      [](solve::IterationRecord const& it) { return it.damping > 0.0 || it.step_fraction < 1.0; });
  EXPECT_TRUE(held_back) << "every step was a full Gauss–Newton step: the start was not far enough off";
  for (std::size_t s = 0; s < syn.station_truth.size(); ++s)
    EXPECT_LT((net.station_position(adj.x, s) - syn.station_truth[s]).norm(), kRoundTripTol_m);
  auto const sensor = net.find_point("S1");
  ASSERT_TRUE(sensor.has_value());
  EXPECT_LT((net.point_position(adj.x, *sensor) - syn.truth.at("S1")).norm(), kRoundTripTol_m);
}

TEST(Adjustment, TargetSeenOnceByDirectionIsUndetermined) {
  test::SyntheticOptions opt;
  opt.seed = 3;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  // Keep only the direction to the sensor: its distance along the ray and its height are free.
  for (Pointing& p : syn.survey.stations[0].pointings) {
    if (p.target == "S1") p.distance_m.reset(), p.zenith_rad.reset();
  }
  model::Network const net = model::Network::from_survey(syn.survey);
  Eigen::VectorXd x = solve::initial_values(net).x;
  solve::Adjustment const adj = solve::adjust(net, x, {});
  EXPECT_EQ(adj.summary.termination, solve::Termination::rank_deficient);
  std::vector<std::string> const lines = report::undetermined_lines(adj.summary.undetermined_sets, net);
  ASSERT_FALSE(lines.empty());
  bool names_target = false;
  for (auto const& line : lines) names_target |= line.find("point S1") != std::string::npos;
  EXPECT_TRUE(names_target) << lines.front();
  Result const r = solve_survey(syn.survey);
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(r.exit_code(), 3);
}

TEST(Adjustment, NonConvergenceIsAnOutcome) {
  test::SyntheticOptions opt;
  opt.seed = 4;
  opt.noise = true;  // so that one step cannot land on the solution
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  syn.survey.stations[0].approx_m = syn.station_truth[0] + Eigen::Vector3d(3.0, 0.0, 0.0);
  syn.survey.options.max_iterations = 1;
  Result const r = solve_survey(syn.survey);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::max_iterations);
  EXPECT_NE(r.adjustment.summary.message.find("not converged in 1 iteration:"), std::string::npos);
  EXPECT_EQ(r.exit_code(), 3);
}

TEST(Adjustment, StationWithOneMarkerCannotBePlaced) {
  test::SyntheticOptions opt;
  opt.seed = 6;
  opt.approximations = false;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  auto& rows = syn.survey.stations[0].pointings;
  rows.erase(rows.begin() + 1, rows.end() - 1);  // one marker and the sensor remain
  Result const r = solve_survey(syn.survey);
  EXPECT_FALSE(r.usable());
  ASSERT_FALSE(r.problems.empty());
  std::string const first = report::describe(r.problems.front(), r.network);
  EXPECT_NE(
      first.find("station TS1: its position (y) and orientation are not determined: it sees one marker"),
      std::string::npos)
      << first;
}

TEST(Adjustment, ZeroRedundancyTargetIsThePolarPoint) {
  // Closed form: with a single pointing, the target is exactly where its polar coordinates put it
  // from the adjusted station, written out here with spherical coordinates (FRD, level).
  test::SyntheticOptions opt;
  opt.seed = 8;
  opt.noise = true;
  test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
  Result const r = solve_survey(tight(syn.survey));
  ASSERT_TRUE(r.usable());
  Pointing const& row = syn.survey.stations[0].pointings.back();
  ASSERT_EQ(row.target, "S1");
  Eigen::Vector3d const s = r.network.station_position(r.adjustment.x, 0);
  double const a = *row.direction_rad - r.network.orientation(r.adjustment.x, 0);
  double const D = *row.distance_m, z = *row.zenith_rad;
  Eigen::Vector3d const polar =
      s + D * Eigen::Vector3d(std::sin(z) * std::cos(a), std::sin(z) * std::sin(a), -std::cos(z));
  EXPECT_LT((r.sensors[0].lever_arm_imu_m + syn.survey.imu.origin_m - polar).norm(), kRoundTripTol_m);
}

TEST(BlockCore, NotConvergedMessageNamesACorrectionAboveTheLimit) {
  test::SyntheticOptions opt;
  opt.seed = 3;
  opt.approximations = false;
  test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
  model::Network const net = model::Network::from_survey(syn.survey);
  solve::SolveOptions options;
  options.max_iterations = 1;
  options.convergence_m = 1e-12;
  Eigen::VectorXd x0 = solve::initial_values(net).x;
  x0.head<3>() += Eigen::Vector3d(0.05, -0.03, 0.02);
  solve::Adjustment const adj = solve::adjust(net, x0, options);
  ASSERT_EQ(adj.summary.termination, solve::Termination::max_iterations);
  double const printed = std::stod(adj.summary.message.substr(adj.summary.message.find("correction ") + 11));
  EXPECT_GE(printed, options.convergence_m) << adj.summary.message;
}

}  // namespace
}  // namespace leverarm
