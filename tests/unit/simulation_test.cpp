// Monte Carlo checks of the statistics (seeded): the tests' size and power, the confidence
// ellipsoid's coverage, and variance component estimation, on simulated surveys with known truth.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <iostream>
#include <random>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/stats/quality.hpp"
#include "leverarm/stats/testing.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

constexpr int kTrials = 1000;

test::SyntheticOptions survey_options(std::uint32_t seed) {
  test::SyntheticOptions opt;
  opt.seed = seed;
  opt.stations = 2;
  opt.sensors = 2;
  opt.noise = true;
  return opt;
}

// The value in the survey behind network observation `obs`, for synthetic surveys whose rows all
// hold a distance, direction and zenith angle (in that order) and whose stations see the same rows.
double& observed_value(Survey& survey, std::size_t obs) {
  std::size_t const rows_per_station = survey.stations[0].pointings.size();
  std::size_t const row = obs / 3, kind = obs % 3;
  Pointing& p = survey.stations[row / rows_per_station].pointings[row % rows_per_station];
  return kind == 0 ? *p.distance_m : kind == 1 ? *p.direction_rad : *p.zenith_rad;
}

struct Trial {
  model::Network network;
  solve::Adjustment adj;
  std::vector<stats::ObservationTest> tests;
};

Trial run(Survey const& survey, stats::TestingOptions const& testing = {}) {
  model::Network net = model::Network::from_survey(survey);
  Eigen::VectorXd const x0 = solve::initial_values(net).x;
  solve::Adjustment adj = solve::adjust(net, x0, {});
  EXPECT_TRUE(adj.summary.usable());
  std::vector<stats::ObservationTest> tests = stats::test_observations(adj, testing);
  return {std::move(net), std::move(adj), std::move(tests)};
}

// Under H0 the w-test rejects at α0 = 0.001 per observation (the single rule) and the global test at 0.05.
// Bounds are ±4 binomial standard deviations: ~90 000 w-tests (sd 0.0001) and 1000 global tests
// (sd 0.0069); a wrong redundancy number or quantile moves the rates far outside.
TEST(Simulation, FalseAlarmsStayNearAlpha) {
  long tests = 0, alarms = 0;
  int global_rejections = 0;
  stats::TestingOptions single;
  single.decision = Decision::single;
  for (int t = 0; t < kTrials; ++t) {
    Trial const trial =
        run(test::make_synthetic_survey(survey_options(1000 + static_cast<std::uint32_t>(t))).survey, single);
    for (auto const& w : trial.tests) {
      if (!w.w) continue;
      ++tests;
      alarms += w.outlier ? 1 : 0;
    }
    global_rejections += stats::global_test(trial.adj.vtpv, trial.adj.dof, 0.05).passed ? 0 : 1;
  }
  double const rate = static_cast<double>(alarms) / static_cast<double>(tests);
  double const expected_sd = std::sqrt(0.001 * 0.999 / static_cast<double>(tests));
  std::cout << "w-test false alarms " << alarms << " of " << tests << " (" << rate
            << "), global test rejections " << global_rejections << " of " << kTrials << "\n";
  EXPECT_NEAR(rate, 0.001, 4.0 * expected_sd) << alarms << " of " << tests;
  EXPECT_NEAR(global_rejections / static_cast<double>(kTrials), 0.05, 4.0 * 0.0069);
}

// A blunder of one MDB is found with the nominal power β0 = 0.80, one of 1.5 MDB with at least
// that (Φ(1.5·δ0 − k) ≈ 0.999 expected at the family's k ≈ 3.6 of ~100 tests). Bound: 4 sd of 1000 Bernoulli
// trials (0.0126).
TEST(Simulation, BlundersAreDetectedWithNominalPower) {
  std::mt19937 rng(77);
  int detected_1 = 0, detected_15 = 0;
  for (int t = 0; t < kTrials; ++t) {
    test::SyntheticOptions opt = survey_options(5000 + static_cast<std::uint32_t>(t));
    test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
    Trial const clean = run(syn.survey);
    // A random controlled polar observation; rows hold distance, direction, zenith in that order.
    std::size_t obs = 0;
    do {
      obs = std::uniform_int_distribution<std::size_t>(0, clean.tests.size() - 1)(rng);
    } while (clean.tests[obs].control != stats::Control::controlled);
    double const sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
    double& value = observed_value(syn.survey, obs);
    double const original = value;
    for (double multiple : {1.0, 1.5}) {
      value = original + sign * multiple * *clean.tests[obs].mdb;
      Trial const bad = run(syn.survey);
      if (bad.tests[obs].outlier) (multiple == 1.0 ? detected_1 : detected_15) += 1;
    }
  }
  std::cout << "detected: 1 MDB " << detected_1 << ", 1.5 MDB " << detected_15 << " of " << kTrials << "\n";
  EXPECT_NEAR(detected_1 / static_cast<double>(kTrials), 0.80, 4.0 * 0.0126);
  EXPECT_GE(detected_15 / static_cast<double>(kTrials), 0.80);
}

// The 95 % ellipsoid of a lever arm covers the truth 95 ± 2 % of the time (2 % ≈ 3 sd of 1000
// trials), both with σ0 known (χ²(3)) and estimated (F(3, f)).
TEST(Simulation, ConfidenceEllipsoidCoversTheTruth) {
  int inside_known = 0, inside_estimated = 0;
  for (int t = 0; t < kTrials; ++t) {
    test::SyntheticSurvey const syn =
        test::make_synthetic_survey(survey_options(9000 + static_cast<std::uint32_t>(t)));
    Trial const trial = run(syn.survey);
    auto const p = *trial.network.find_point("S1");
    Eigen::Vector3d const error = trial.network.point_position(trial.adj.x, p) - syn.truth.at("S1");
    Eigen::Matrix3d const Q = trial.adj.Q(*trial.network.points()[p].parameter, 3);
    double const s02 = trial.adj.vtpv / static_cast<double>(trial.adj.dof);
    stats::ConfidenceRegion const known = stats::confidence_region(Q, 0.95, std::nullopt);
    stats::ConfidenceRegion const est = stats::confidence_region(Q * s02, 0.95, trial.adj.dof);
    double const q = error.dot(Q.ldlt().solve(error));
    inside_known += q <= known.scale * known.scale ? 1 : 0;
    inside_estimated += q / s02 <= est.scale * est.scale ? 1 : 0;
  }
  std::cout << "inside the 95 % ellipsoid: sigma0 known " << inside_known << ", estimated "
            << inside_estimated << " of " << kTrials << "\n";
  EXPECT_NEAR(inside_known / static_cast<double>(kTrials), 0.95, 0.02);
  EXPECT_NEAR(inside_estimated / static_cast<double>(kTrials), 0.95, 0.02);
}

// Förstner's estimator recovers simulated variance factors: noise drawn with σ × (2, 0.7, 1.5)
// for distances, directions and zenith angles, i.e. factors (4, 0.49, 2.25) on σ². The mean over
// 200 trials is within 10 % (the mean's own sd is ~2 % with r_g ≈ 40 per group).
TEST(Simulation, VarianceComponentsRecoverTheFactors) {
  constexpr int kVceTrials = 200;
  Eigen::Vector3d const truth(4.0, 0.49, 2.25);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int t = 0; t < kVceTrials; ++t) {
    test::SyntheticOptions opt = survey_options(13000 + static_cast<std::uint32_t>(t));
    opt.stations = 1;  // groups by kind only
    opt.sensors = 3;
    opt.noise_scale = Eigen::Vector3d(2.0, 0.7, 1.5);
    Trial const trial = run(test::make_synthetic_survey(opt).survey);
    auto const components = stats::variance_components(trial.network, trial.adj, {}, {});
    ASSERT_EQ(components.size(), 3u);
    for (int g = 0; g < 3; ++g) {
      ASSERT_TRUE(components[static_cast<std::size_t>(g)].factor.has_value());
      sum[g] += *components[static_cast<std::size_t>(g)].factor;
    }
  }
  Eigen::Vector3d const mean = sum / kVceTrials;
  std::cout << "mean variance factors " << mean.transpose() << " (truth " << truth.transpose() << ")\n";
  for (int g = 0; g < 3; ++g) EXPECT_NEAR(mean[g] / truth[g], 1.0, 0.10) << "group " << g << ": " << mean[g];
}

// External reliability by brute force: a blunder of one MDB in the observation that mdb_effect
// names moves the lever arm by mdb_effect (to the model's non-linearity, 1 %).
TEST(Simulation, MdbEffectIsTheShiftOfAJustUndetectableBlunder) {
  test::SyntheticOptions opt = survey_options(21);
  opt.noise = false;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  Result const clean = solve_survey(syn.survey);
  ASSERT_TRUE(clean.usable());
  SensorResult const& s1 = clean.sensors[0];
  ASSERT_TRUE(s1.mdb_effect_observation.has_value());
  std::size_t const obs = *s1.mdb_effect_observation;
  double& value = observed_value(syn.survey, obs);
  value += *clean.tests[obs].mdb;
  Result const shifted = solve_survey(syn.survey);
  Eigen::Vector3d const shift = (shifted.sensors[0].lever_arm_imu_m - s1.lever_arm_imu_m).cwiseAbs();
  EXPECT_LT((shift - s1.mdb_effect_imu_m).norm(), 0.01 * s1.mdb_effect_imu_m.norm())
      << shift.transpose() << " vs " << s1.mdb_effect_imu_m.transpose();
  // And no other single observation's MDB moves it further (it is the largest), to the same 1 %.
  EXPECT_GT(s1.mdb_effect_imu_m.norm(), 0.0);
  std::size_t const polar_rows = 3 * syn.survey.stations.size() * syn.survey.stations[0].pointings.size();
  std::size_t tried = 0;
  for (std::size_t i = 0; i < polar_rows; ++i) {
    if (!clean.tests[i].mdb) continue;
    ++tried;
    test::SyntheticSurvey other = test::make_synthetic_survey(opt);
    observed_value(other.survey, i) += *clean.tests[i].mdb;
    Result const moved = solve_survey(other.survey);
    ASSERT_TRUE(moved.usable()) << "a blunder in observation " << i;
    double const moved_m = (moved.sensors[0].lever_arm_imu_m - s1.lever_arm_imu_m).norm();
    EXPECT_LE(moved_m, 1.01 * s1.mdb_effect_imu_m.norm()) << "observation " << i << " moves it " << moved_m;
  }
  EXPECT_EQ(tried, polar_rows) << "every polar observation of this survey is controlled";
}

}  // namespace
}  // namespace leverarm
