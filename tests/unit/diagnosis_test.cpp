// Suspects and model-error findings (docs/method.md §10, Eqs. M48–M52), checked against a dense
// computation from the Jacobian alone and against simulated surveys whose error is known.
#include "leverarm/stats/diagnosis.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "leverarm/core/angle.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "stats/extension_analysis.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Dense and block computations of cᵀPQvvPc differ by rounding of (AᵀPA)⁻¹, cond ~1e8 after the
// scaling of angles and metres: 1e-7 relative is a thousand times that rounding's size.
constexpr double kDenseRel = 1e-7;

Survey seed_paper() {
  return io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/as_printed.yaml");
}

// The seed paper by least squares alone: the tests and extensions of one adjustment.
Result seed_paper_least_squares() {
  Survey s = seed_paper();
  s.options.estimator = Estimator::lsq;
  return solve_survey(s);
}

// The extension test from A, P and v alone: Qvv = P⁻¹ − A (AᵀPA)⁻¹ Aᵀ (Eq. M49).
struct Dense {
  Eigen::MatrixXd PQvvP;
  Eigen::VectorXd Pv;
  explicit Dense(Result const& r) {
    solve::Adjustment const& adj = r.adjustment;
    Eigen::MatrixXd const A = r.network.dense_jacobian(*adj.linearization);
    Eigen::VectorXd const p = adj.weight;
    Eigen::MatrixXd const N = A.transpose() * p.asDiagonal() * A;
    Eigen::MatrixXd const Q = N.ldlt().solve(Eigen::MatrixXd::Identity(N.rows(), N.cols()));
    Eigen::MatrixXd const PA = p.asDiagonal() * A;
    PQvvP = Eigen::MatrixXd(p.asDiagonal()) - PA * Q * PA.transpose();
    Pv = p.cwiseProduct(adj.residual);
  }
  [[nodiscard]] double n(Eigen::VectorXd const& c) const { return c.dot(PQvvP * c); }
  [[nodiscard]] double estimate(Eigen::VectorXd const& c) const { return -c.dot(Pv) / n(c); }
  [[nodiscard]] double correlation(Eigen::VectorXd const& c, Eigen::VectorXd const& d) const {
    return c.dot(PQvvP * d) / std::sqrt(n(c) * n(d));
  }
};

TEST(Diagnosis, ExtensionTestsEqualTheDenseComputation) {
  Result const r = seed_paper_least_squares();
  ASSERT_TRUE(r.usable());
  Dense const dense(r);
  auto const n = static_cast<Eigen::Index>(r.network.observations().size());
  // One observation: ∇̂ = −v/r, and its w is the w-test with the opposite sign.
  for (std::size_t i : {0u, 17u, 35u, 56u}) {
    stats::ExtensionAnalysis const one(r.network, r.adjustment, stats::Extension{{i, 1.0}});
    Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
    c[static_cast<Eigen::Index>(i)] = 1.0;
    if (r.tests[i].control == stats::Control::uncontrolled) {
      EXPECT_FALSE(one.test().estimable) << i;
      continue;
    }
    ASSERT_TRUE(one.test().estimable) << i;
    EXPECT_NEAR(one.test().estimate, dense.estimate(c), kDenseRel * std::abs(dense.estimate(c))) << i;
    EXPECT_NEAR(one.test().sd, 1.0 / std::sqrt(dense.n(c)), kDenseRel / std::sqrt(dense.n(c))) << i;
    EXPECT_NEAR(one.test().w, -*r.tests[i].w, kDenseRel * std::abs(*r.tests[i].w)) << i;
  }
  // Several observations with unequal coefficients, and the correlation of two extensions.
  stats::Extension const e1{{3, 1.0}, {6, 1.0}, {9, -0.5}};
  stats::Extension const e2{{6, 1.0}, {12, 2.0}};
  Eigen::VectorXd c1 = Eigen::VectorXd::Zero(n), c2 = Eigen::VectorXd::Zero(n);
  for (auto const& [i, c] : e1) c1[static_cast<Eigen::Index>(i)] = c;
  for (auto const& [i, c] : e2) c2[static_cast<Eigen::Index>(i)] = c;
  stats::ExtensionAnalysis const a1(r.network, r.adjustment, e1), a2(r.network, r.adjustment, e2);
  EXPECT_NEAR(a1.test().estimate, dense.estimate(c1), kDenseRel * std::abs(dense.estimate(c1)));
  EXPECT_NEAR(a1.correlation_with(a2), dense.correlation(c1, c2), kDenseRel);
  Eigen::VectorXd e12 = Eigen::VectorXd::Zero(n);
  e12[12] = 1.0;
  EXPECT_NEAR(a1.correlation_with(std::size_t{12}), dense.correlation(c1, e12), kDenseRel);
}

// The pool's correlation matrix and every observation's correlations, formed as products for
// all at once (the ranking and the suspects use these), against the dense computation one pair at
// a time.
TEST(Diagnosis, CorrelationsAsProductsEqualTheDenseComputation) {
  Result const r = seed_paper_least_squares();
  ASSERT_TRUE(r.usable());
  Dense const dense(r);
  auto const n = static_cast<Eigen::Index>(r.network.observations().size());
  auto unit = [&](std::size_t i) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(n);
    e[static_cast<Eigen::Index>(i)] = 1.0;
    return e;
  };
  // Single observations (one uncontrolled, 55), and an extension that shares rows with them.
  std::vector<stats::Extension> const extensions{
      {{0, 1.0}}, {{17, 1.0}}, {{55, 1.0}}, {{3, 1.0}, {17, 2.0}}, {{30, 1.0}}};
  std::vector<stats::ExtensionAnalysis> pool;
  std::vector<Eigen::VectorXd> c;
  for (auto const& e : extensions) {
    pool.emplace_back(r.network, r.adjustment, e);
    Eigen::VectorXd ci = Eigen::VectorXd::Zero(n);
    for (auto const& [i, ce] : e) ci[static_cast<Eigen::Index>(i)] = ce;
    c.push_back(ci);
  }
  ASSERT_FALSE(pool[2].test().estimable);
  std::vector<stats::ExtensionAnalysis const*> analyses;
  analyses.reserve(pool.size());
  for (auto const& a : pool) analyses.push_back(&a);
  Eigen::MatrixXd const R = stats::correlation_matrix(analyses);
  for (std::size_t k = 0; k < pool.size(); ++k) {
    for (std::size_t l = 0; l < pool.size(); ++l) {
      auto const kk = static_cast<Eigen::Index>(k), ll = static_cast<Eigen::Index>(l);
      double const want = k == l ? 1.0
                          : pool[k].test().estimable && pool[l].test().estimable
                              ? dense.correlation(c[k], c[l])
                              : 0.0;
      EXPECT_NEAR(R(kk, ll), want, kDenseRel) << k << ", " << l;
    }
  }
  Eigen::VectorXd redundancy(n);
  for (std::size_t j = 0; j < r.tests.size(); ++j)
    redundancy[static_cast<Eigen::Index>(j)] = r.tests[j].redundancy;
  Eigen::MatrixXd const rho = stats::observation_correlations(analyses, redundancy);
  ASSERT_EQ(rho.cols(), static_cast<Eigen::Index>(pool.size()));
  for (std::size_t k = 0; k < pool.size(); ++k) {
    for (std::size_t j = 0; j < r.tests.size(); ++j) {
      // An uncontrolled observation has no w-test to correlate with (its r_j is rounding).
      if (r.tests[j].control == stats::Control::uncontrolled) continue;
      double const want = pool[k].test().estimable ? dense.correlation(c[k], unit(j)) : 0.0;
      EXPECT_NEAR(rho(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)), want, kDenseRel)
          << k << ", observation " << j;
    }
  }
}

// A simulated two-station survey with 1 mm / 1" noise: the truth is known, and so is the error
// put in.
test::SyntheticSurvey two_stations(std::uint32_t seed) {
  test::SyntheticOptions o;
  o.seed = seed;
  o.stations = 2;
  o.sensors = 2;
  o.noise = true;
  return test::make_synthetic_survey(o);
}

TEST(Diagnosis, OneBlunderIsThePrimeSuspectAndItsNeighboursAreNot) {
  for (std::uint32_t seed : {3u, 4u, 5u}) {
    test::SyntheticSurvey sim = two_stations(seed);
    Survey& s = sim.survey;
    s.options.estimator = Estimator::lsq;
    // 40 σ on the zenith angle of the third row of the second station.
    auto& row = s.stations[1].pointings[2];
    *row.zenith_rad += 40.0 * 4.84813681109536e-6;
    Result const r = solve_survey(s);
    ASSERT_TRUE(r.usable());
    ASSERT_FALSE(r.suspects.empty());
    auto const& o = r.network.observations()[r.suspects.front().observation];
    EXPECT_EQ(o.where.line, row.where.line) << seed;
    EXPECT_EQ(o.kind, model::ObservationKind::zenith) << seed;
    // Its estimate is the blunder put in, within 3 of its standard deviations.
    EXPECT_NEAR(r.suspects.front().estimate, 40.0 * 4.84813681109536e-6,
                3.0 * r.suspects.front().estimate_sd);
    // What it smeared onto the others drops out of the conditional ranking.
    EXPECT_EQ(r.suspects.size(), 1u) << seed;
    ASSERT_FALSE(r.findings.empty());
    EXPECT_EQ(r.findings.front().kind, FindingKind::blunder);
    // Snooping removes it, and the cleaned solution passes: exit 0 (FORMAT.md).
    s.options.estimator = Estimator::snooping;
    Result const cleaned = solve_survey(s);
    ASSERT_EQ(cleaned.snooping.size(), 1u);
    EXPECT_TRUE(cleaned.suspects.front().removed);
    if (cleaned.global.passed) {
      EXPECT_EQ(cleaned.exit_code(), 0);
    }
  }
}

TEST(Diagnosis, ForgottenPrismConstantIsNamedWithItsSize) {
  constexpr double kForgotten_m = 0.0174;
  for (std::uint32_t seed : {3u, 4u, 5u}) {
    test::SyntheticSurvey sim = two_stations(seed);
    Survey& s = sim.survey;
    std::string const target = s.targets.front().name;
    for (auto& setup : s.stations) {
      for (auto& p : setup.pointings) {
        if (p.target == target && p.distance_m) *p.distance_m += kForgotten_m;
      }
    }
    for (Estimator e : {Estimator::lsq, Estimator::snooping}) {
      s.options.estimator = e;
      Result const r = solve_survey(s);
      ASSERT_TRUE(r.usable());
      auto const f = std::find_if(r.findings.begin(), r.findings.end(),
                                  [](Finding const& x) { return x.kind == FindingKind::prism_constant; });
      ASSERT_NE(f, r.findings.end()) << seed;
      EXPECT_EQ(f, r.findings.begin()) << "the most important warning first";
      EXPECT_EQ(r.network.points()[f->index].name, target);
      EXPECT_NEAR(*f->value("estimate_m"), kForgotten_m, 3.0 * *f->value("sd_m")) << seed;
      EXPECT_EQ(std::count_if(r.findings.begin(), r.findings.end(),
                              [](Finding const& x) { return x.kind == FindingKind::prism_constant; }),
                1)
          << "no other point's distances are blamed";
    }
  }
}

TEST(Diagnosis, WrongSignTiltIsNamedWithTheMarkersValue) {
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    test::SyntheticOptions o;
    o.seed = 11;
    o.stations = 2;
    o.noise = true;
    o.frame = frame;
    o.tilt = Tilt::Mode::observed;
    o.roll_rad = 0.004;
    o.pitch_rad = -0.009;
    test::SyntheticSurvey sim = test::make_synthetic_survey(o);
    Survey& s = sim.survey;
    s.options.estimator = Estimator::lsq;
    double const true_pitch = s.tilt.pitch_rad;
    s.tilt.pitch_rad = -true_pitch;  // entered with the wrong sign
    Result const r = solve_survey(s);
    ASSERT_TRUE(r.usable());
    ASSERT_FALSE(r.findings.empty());
    Finding const& f = r.findings.front();
    ASSERT_EQ(f.kind, FindingKind::tilt_sign) << name(frame);
    EXPECT_EQ(f.components, std::vector<int>{1});
    EXPECT_NEAR(*f.value("markers_rad"), true_pitch, 3.0 * *f.value("sd_rad"));
  }
}

TEST(Diagnosis, AerospaceConventionIsTheFramesPitchWithItsSignInFlu) {
  test::SyntheticOptions o;
  o.seed = 11;
  o.stations = 2;
  o.frame = MarkerFrame::FLU;
  o.tilt = Tilt::Mode::observed;
  o.roll_rad = 0.004;
  o.pitch_rad = -0.009;
  Survey const s = test::make_synthetic_survey(o).survey;
  // pitch_sign: −1 only for aerospace angles in FLU (docs/method.md M3).
  EXPECT_EQ(pitch_sign(MarkerFrame::FLU, Tilt::Convention::aerospace), -1.0);
  EXPECT_EQ(pitch_sign(MarkerFrame::FRD, Tilt::Convention::aerospace), 1.0);
  EXPECT_EQ(pitch_sign(MarkerFrame::FLU, Tilt::Convention::frame), 1.0);
  Result const r = solve_survey(s);
  ASSERT_TRUE(r.usable());
  EXPECT_TRUE(std::none_of(r.findings.begin(), r.findings.end(),
                           [](Finding const& f) { return f.kind == FindingKind::tilt_sign; }));
}

TEST(Diagnosis, VarianceFactorTestIsTheChiSquareIntervalNotItsOwnSd) {
  // Directions 3 times noisier than their a priori σ: a factor near 9, which the rule of thumb
  // "1 within factor ± 1.96 sd" (sd = factor·sqrt(2/r) grows with it) can accept at small r.
  test::SyntheticOptions o;
  o.seed = 21;
  o.stations = 1;
  o.noise = true;
  o.noise_scale = Eigen::Vector3d(1.0, 3.0, 1.0);
  Survey s = test::make_synthetic_survey(o).survey;
  s.options.estimator = Estimator::lsq;
  Result const r = solve_survey(s);
  ASSERT_TRUE(r.usable());
  auto const c = std::find_if(r.variance_components.begin(), r.variance_components.end(),
                              [](auto const& v) { return v.group.rfind("direction", 0) == 0; });
  ASSERT_NE(c, r.variance_components.end());
  ASSERT_TRUE(c->factor.has_value());
  EXPECT_GT(*c->factor, c->upper);
  EXPECT_FALSE(c->realistic);
  EXPECT_LT(c->lower, 1.0);
  EXPECT_GT(c->upper, 1.0);
  EXPECT_TRUE(std::any_of(r.findings.begin(), r.findings.end(), [&](Finding const& f) {
    return f.kind == FindingKind::sigma_realism && f.group == c->group;
  }));
}

// A target seen from one station: its observations are uncontrolled. A second station does not
// control its angles (two stations' directions and zenith angles intersect it exactly, only the
// 1 mm distances check them); measuring it again does. The remedy says so, and a survey that
// adds the repeat (observations from the truth) controls them as predicted.
TEST(Diagnosis, OneStationRemedyIsARepeatThatControlsTheTarget) {
  test::SyntheticOptions o;
  o.seed = 9;
  o.stations = 1;
  o.sensors = 1;
  test::SyntheticSurvey sim = test::make_synthetic_survey(o);
  Survey s = sim.survey;
  s.options.estimator = Estimator::lsq;
  Result const r = solve_survey(s);
  ASSERT_TRUE(r.usable());
  auto const f = std::find_if(r.findings.begin(), r.findings.end(),
                              [](Finding const& x) { return x.kind == FindingKind::poor_geometry; });
  ASSERT_NE(f, r.findings.end());
  EXPECT_EQ(*f->value("remedy"), 1.0) << "measure it again";
  EXPECT_LT(*f->value("r_min_now"), stats::kUncontrolled);
  EXPECT_GE(*f->value("r_min_new"), stats::kPoorlyControlled);
  std::string const name = r.network.points()[f->index].name;
  // The repeat, in face two, exact.
  Eigen::Vector3d const e =
      test::exact_polar(o.frame, 0.0, 0.0, sim.station_truth[0], sim.orientation_truth[0], sim.truth[name]);
  Pointing again;
  again.target = name;
  again.distance_m = e[0];
  again.direction_rad = wrap_two_pi(e[1] + kPi);
  again.zenith_rad = 2.0 * kPi - e[2];
  s.stations[0].pointings.push_back(again);
  Result const both = solve_survey(s);
  ASSERT_TRUE(both.usable());
  double r_min = 1.0;
  for (std::size_t i = 0; i < both.network.observations().size(); ++i) {
    auto const& ob = both.network.observations()[i];
    if (ob.polar() && both.network.points()[ob.point].name == name)
      r_min = std::min(r_min, both.tests[i].redundancy);
  }
  // The local prediction holds the station; the adjustment also estimates it from the markers.
  constexpr double kPredictionTol = 0.05;
  EXPECT_NEAR(r_min, *f->value("r_min_new"), kPredictionTol);
  EXPECT_TRUE(std::none_of(both.findings.begin(), both.findings.end(), [&](Finding const& x) {
    return x.kind == FindingKind::poor_geometry && both.network.points()[x.index].name == name;
  }));
}

}  // namespace
}  // namespace leverarm
