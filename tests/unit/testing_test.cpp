// The statistical tests (stats/testing.hpp): the quantiles against printed tables, and the
// observation tests' w, redundancy and MDB against a full-matrix computation.
#include "leverarm/stats/testing.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "leverarm/model/network.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/numdiff.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Printed tables carry 3–4 decimals; 5e-4 is half a unit in the last printed place.
constexpr double kTableTol = 5e-4;

// Eq. M36a: the family's α0 solves (1 − α0)ⁿ = 1 − α_global/2, so that the chance of any |w| > k
// in a clean survey (independent tests) is α_global/2; the single rule keeps the file's α0.
TEST(DecisionLevel, SidakShareOfTheFamily) {
  stats::TestingOptions family;  // α_global 0.05, family by default
  for (std::size_t n : {1U, 57U, 360U, 100000U}) {
    stats::DecisionLevel const level = stats::decision_level(family, n);
    // pow of the rounded 1 − α0 carries n times its rounding (1.1e-16): 1e-15·n bounds it.
    EXPECT_NEAR(std::pow(1.0 - level.alpha0, static_cast<double>(n)), 0.975,
                1e-15 * static_cast<double>(n) + 1e-14)
        << n;
    // Exact in exact arithmetic; 1e-12 is rounding in expm1/log1p.
    EXPECT_NEAR(level.w_family, 0.025, 1e-12) << n;
    EXPECT_NEAR(level.exit_chance, 0.05, 1e-12) << n;
    // The largest |w| at k has exactly the family's chance (Eq. M36b); 1e-9 bounds the round trip
    // through Boost's normal quantile and cdf (each good to a few ulps, times n up to 1e5).
    EXPECT_NEAR(stats::chance_of_largest(level.critical, n), 0.025, 1e-9) << n;
    EXPECT_NEAR(level.delta0, level.critical + 0.8416212335729143, 1e-12) << n;  // Φ⁻¹(0.8)
  }
  // n = 1: one test of size α_global/2, k = Φ⁻¹(1 − 0.0125) = 2.2414 (normal tables).
  EXPECT_NEAR(stats::decision_level(family, 1).critical, 2.2414, kTableTol);
  stats::TestingOptions single;
  single.decision = Decision::single;
  stats::DecisionLevel const s = stats::decision_level(single, 360);
  EXPECT_DOUBLE_EQ(s.alpha0, 0.001);
  EXPECT_NEAR(s.critical, 3.2905, kTableTol);
  EXPECT_NEAR(s.w_family, 1.0 - std::pow(0.999, 360.0), 1e-12);  // 30 % of clean surveys
  EXPECT_NEAR(s.exit_chance, 0.05 + s.w_family, 1e-12);
}

// Eq. M27a: the global test's p-value is two-sided, from the nearer tail; only the upper tail is an
// alarm under the family rule.
TEST(DecisionLevel, GlobalTestSideAndChance) {
  stats::GlobalTest const high = stats::global_test(71.420, 50, 0.05);  // the upper 2.5 % point
  // 71.420 is the table's 3-decimal value: half a unit there moves p by less than 1e-4.
  EXPECT_NEAR(high.p, 0.05, 1e-4);
  stats::GlobalTest const low = stats::global_test(30.0, 50, 0.05);
  EXPECT_FALSE(low.passed);
  EXPECT_FALSE(low.alarm(Decision::family));
  EXPECT_TRUE(low.alarm(Decision::single));
  stats::GlobalTest const bad = stats::global_test(80.0, 50, 0.05);
  EXPECT_TRUE(bad.too_large());
  EXPECT_TRUE(bad.alarm(Decision::family));
  EXPECT_LT(bad.p, 0.05);
}

TEST(Quantiles, MatchPrintedTables) {
  // Chi-square table (e.g. Abramowitz & Stegun 26.8): f = 50 and f = 10, two-sided 5 %.
  stats::GlobalTest const g50 = stats::global_test(60.0, 50, 0.05);
  EXPECT_NEAR(g50.lower, 32.357, kTableTol);
  EXPECT_NEAR(g50.upper, 71.420, kTableTol);
  EXPECT_TRUE(g50.passed);
  stats::GlobalTest const g10 = stats::global_test(25.0, 10, 0.05);
  EXPECT_NEAR(g10.lower, 3.247, kTableTol);
  EXPECT_NEAR(g10.upper, 20.483, kTableTol);
  EXPECT_FALSE(g10.passed);
  EXPECT_FALSE(stats::global_test(0.0, 0, 0.05).applicable);
  // Normal quantile Φ⁻¹(0.9995) = 3.2905, Baarda's δ0(0.001, 0.80) = 3.2905 + 0.8416 = 4.1321.
  EXPECT_NEAR(stats::w_critical(0.001), 3.2905, kTableTol);
  EXPECT_NEAR(stats::noncentrality(0.001, 0.80), 4.1321, kTableTol);
  EXPECT_NEAR(stats::w_critical(0.05), 1.9600, kTableTol);
}

TEST(Quantiles, TauTendsToNormalAndConfidenceScales) {
  // Pope's τ with many degrees of freedom approaches the normal quantile; with f = 2 it is
  // bounded by sqrt(f − 1)... here sqrt(2)·t/sqrt(1 + t²) < sqrt(2).
  EXPECT_NEAR(*stats::tau_critical(0.001, 100000), 3.2905, 1e-3);
  EXPECT_LT(*stats::tau_critical(0.001, 2), std::sqrt(2.0));
  EXPECT_FALSE(stats::tau_critical(0.001, 1).has_value());
  // χ²_3(0.95) = 7.815 and F_{3,50}(0.95) = 2.790 (F table).
  stats::ConfidenceRegion const known =
      stats::confidence_region(Eigen::Matrix3d::Identity(), 0.95, std::nullopt);
  EXPECT_NEAR(known.scale * known.scale, 7.815, 1e-3);
  stats::ConfidenceRegion const est = stats::confidence_region(Eigen::Matrix3d::Identity(), 0.95, 50);
  EXPECT_NEAR(est.scale * est.scale / 3.0, 2.790, 1e-3);
}

// Redundancy numbers and w by a second computation: the full Qvv = Qll − A·(AᵀPA)⁻¹·Aᵀ with A from
// central differences of f(x) (not the analytic Jacobian), in a noisy synthetic survey.
TEST(ObservationTests, MatchFullMatrixComputation) {
  test::SyntheticOptions opt;
  opt.seed = 31;
  opt.stations = 2;
  opt.sensors = 2;
  opt.noise = true;
  test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
  Result const r = solve_survey(syn.survey);
  ASSERT_TRUE(r.usable());
  solve::Adjustment const& adj = r.adjustment;
  auto f = [&](Eigen::VectorXd const& x) { return Eigen::VectorXd(r.network.linearize(x).computed); };
  Eigen::MatrixXd const A = test::central_diff(f, adj.x, 1e-6);
  Eigen::VectorXd const sigma2 = adj.sigma.cwiseProduct(adj.sigma);
  Eigen::MatrixXd const P = sigma2.cwiseInverse().asDiagonal();
  Eigen::MatrixXd const Qxx = (A.transpose() * P * A).inverse();
  Eigen::MatrixXd const Qvv = Eigen::MatrixXd(sigma2.asDiagonal()) - A * Qxx * A.transpose();
  double sum_r = 0.0;
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    auto const& t = r.tests[static_cast<std::size_t>(i)];
    double const ri = Qvv(i, i) / sigma2[i];
    sum_r += t.redundancy;
    // Numeric A carries ~1e-9 relative error; r and w inherit it.
    EXPECT_NEAR(t.redundancy, ri, 1e-6) << i;
    if (t.w) {
      EXPECT_NEAR(*t.w, adj.residual[i] / std::sqrt(Qvv(i, i)), 1e-5 * std::max(1.0, std::abs(*t.w))) << i;
    }
  }
  // Σ r_i = n − u (Eq. M30).
  EXPECT_NEAR(sum_r, static_cast<double>(adj.dof), 1e-8);
}

// A blunder of exactly one MDB shifts w by δ0 (its expected value under the alternative), up to
// the model's non-linearity at 1e-3 m blunders over ≥ 3 m sights.
TEST(ObservationTests, BlunderOfOneMdbShiftsWByDelta0) {
  test::SyntheticOptions opt;
  opt.seed = 32;
  opt.stations = 2;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  Result const clean = solve_survey(syn.survey);
  ASSERT_TRUE(clean.usable());
  // δ0 of the decision level in force: its critical value for this many tests (Eq. M36a) plus Φ⁻¹(β0).
  double const delta0 = clean.level.critical + 0.8416212335729143;
  ASSERT_DOUBLE_EQ(clean.level.delta0, stats::noncentrality(clean.level.alpha0, 0.80));
  // Distance to marker M3 from TS1: row 2.
  std::size_t const obs = 6;  // rows have 3 observations each: row 2, distance
  ASSERT_EQ(clean.network.observations()[obs].kind, model::ObservationKind::distance);
  double const mdb = *clean.tests[obs].mdb;
  *syn.survey.stations[0].pointings[2].distance_m += mdb;
  Result const bad = solve_survey(syn.survey);
  EXPECT_NEAR(std::abs(*bad.tests[obs].w), delta0, 1e-3);  // v = f − l: the blunder makes w negative
  EXPECT_TRUE(bad.tests[obs].outlier);
}

TEST(ObservationTests, ExcludedObservationKeepsItsW) {
  // Baarda: w of observation i in the full adjustment equals the predicted-residual test of i
  // against the adjustment without it (exactly for a linear model; here to non-linearity).
  test::SyntheticOptions opt;
  opt.seed = 33;
  opt.noise = true;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  *syn.survey.stations[0].pointings[4].distance_m += 0.01;
  Result const r = solve_survey(syn.survey);
  // The row of that distance: station 0's distance to the fifth pointing's target.
  auto const target = r.network.find_point(syn.survey.stations[0].pointings[4].target);
  ASSERT_TRUE(target.has_value());
  auto const& rows = r.network.observations();
  auto const row = std::find_if(rows.begin(), rows.end(), [&](model::Observation const& o) {
    return o.kind == model::ObservationKind::distance && o.station == 0 && o.point == *target;
  });
  ASSERT_NE(row, rows.end());
  auto const obs = static_cast<std::size_t>(row - rows.begin());
  ASSERT_TRUE(r.tests[obs].w);
  syn.survey.options.estimator = Estimator::snooping;
  Result const s = solve_survey(syn.survey);
  ASSERT_FALSE(s.snooping.empty());
  EXPECT_EQ(s.snooping.front().observation, obs);
  EXPECT_NEAR(s.snooping.front().w, *r.tests[obs].w, 1e-9);
  EXPECT_EQ(s.tests[obs].control, stats::Control::excluded);
  EXPECT_NEAR(*s.tests[obs].w, *r.tests[obs].w, 1e-3 * std::abs(*r.tests[obs].w));
}

}  // namespace
}  // namespace leverarm
