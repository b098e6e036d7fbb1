// Alarms a user can trust (docs/method.md M36a, M36b, M47''): clean surveys, generated with their
// own truth and noise and solved as `leverarm solve` solves them, raise exit 1, a suspect or a
// σ-realism finding no more often than the decision rule promises, and `simulate` measures the
// same; a blunder of one MDB is still found with the planned power.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "leverarm/core/exit_code.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Trials per geometry: the bound below is then α + 3 sd = 6.5 % at α = 5 %.
constexpr int kTrials = 2000;

// Three binomial standard deviations of a rate p over n trials: a true rate at p exceeds p by
// more in 0.13 % of runs, and a rule that leaves the cry-wolf rates of the single tests (15-50 %)
// cannot hide below it.
double three_sd(double p, int n) { return 3.0 * std::sqrt(p * (1.0 - p) / n); }

struct Rates {
  int trials = 0, exit_1 = 0, suspects = 0, realism = 0, global = 0;
  double exit_chance = 0.0;  // the level's own bound, the same for every trial of one geometry
};

// Clean surveys of a van (three sensors, both faces) seen from `stations` stations, a new geometry
// and new noise each: solve_survey itself decides.
Rates clean_surveys(int stations, Decision decision, std::uint32_t seed0) {
  Rates r;
  for (int t = 0; t < kTrials; ++t) {
    test::SyntheticOptions opt;
    opt.seed = seed0 + static_cast<std::uint32_t>(t);
    opt.stations = stations;
    opt.sensors = 3;
    opt.face_two = true;
    opt.noise = true;
    Survey survey = test::make_synthetic_survey(opt).survey;
    survey.options.decision = decision;
    Result const res = solve_survey(std::move(survey));
    if (!res.usable()) continue;
    ++r.trials;
    r.exit_1 += res.exit_code() == kExitTestFailed ? 1 : 0;
    r.suspects += res.suspects.empty() ? 0 : 1;
    r.global += res.global.applicable && !res.global.passed ? 1 : 0;
    bool realism = false;
    for (auto const& f : res.findings) realism = realism || f.kind == FindingKind::sigma_realism;
    r.realism += realism ? 1 : 0;
    r.exit_chance = res.level.exit_chance;
  }
  std::cout << stations << " stations, " << name(decision) << ": exit 1 " << r.exit_1 << ", suspects "
            << r.suspects << ", sigma realism " << r.realism << ", global test " << r.global << " of "
            << r.trials << "\n";
  return r;
}

// The targets: exit 1, a suspect and a σ-realism finding each in at most α_global (5 %)
// of clean surveys, up to the trials' own noise.
void expect_family_rates(Rates const& r) {
  ASSERT_EQ(r.trials, kTrials);
  double const alpha = Options{}.alpha_global;
  double const bound = alpha + three_sd(alpha, r.trials);
  EXPECT_NEAR(r.exit_chance, alpha, 1e-12);  // α_global/2 + α_global/2 (Eq. M36a)
  EXPECT_LE(r.exit_1 / double(r.trials), bound);
  EXPECT_LE(r.suspects / double(r.trials), bound);
  EXPECT_LE(r.realism / double(r.trials), bound);
  // The global test keeps its own size, on both sides.
  EXPECT_NEAR(r.global / double(r.trials), alpha, three_sd(alpha, r.trials));
}

TEST(FalseAlarms, TwoStationVanPassesAtTheFamilyLevel) {
  expect_family_rates(clean_surveys(2, Decision::family, 9000));
}

TEST(FalseAlarms, FourStationVanPassesAtTheFamilyLevel) {
  expect_family_rates(clean_surveys(4, Decision::family, 19000));
}

// The single rule, each test at α0 = 0.001, cries wolf on the same surveys: 1 − 0.999ⁿ of them flag
// a suspect by chance (16 % at n = 180), which the family bound above would catch.
TEST(FalseAlarms, SingleTestsCryWolfOnTheSameSurveys) {
  Rates const r = clean_surveys(2, Decision::single, 9000);
  EXPECT_GT(r.suspects / double(r.trials), 0.10);
  EXPECT_GT(r.exit_1 / double(r.trials), 0.10);
}

SimulateOptions options(int trials, std::uint64_t seed, std::optional<double> blunder_mdb = {}) {
  SimulateOptions o;
  o.trials = trials;
  o.seed = seed;
  o.blunder_mdb = blunder_mdb;
  return o;
}

Survey van() {
  return io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
}

// simulate's false_alarms (Eq. M55''): over 4000 clean trials the global test fails within 1.2
// points of alpha_global (3.5 sd of 4000 trials), and the rest stay within the family bound.
TEST(FalseAlarms, SimulateMeasuresThemOnTheVanExample) {
  constexpr int kSimTrials = 4000;
  SimulationResult const r = simulate(van(), options(kSimTrials, 28));
  ASSERT_TRUE(r.false_alarms.has_value());
  ASSERT_EQ(r.usable, kSimTrials);
  double const alpha = r.truth.level.alpha_global;
  double const bound = alpha + three_sd(alpha, kSimTrials);
  std::cout << "simulate: global " << r.false_alarms->global_test << ", suspects " << r.false_alarms->suspects
            << ", sigma realism " << r.false_alarms->sigma_realism << ", exit 1 " << r.false_alarms->exit_1
            << "\n";
  EXPECT_NEAR(r.false_alarms->global_test, alpha, 0.012);
  EXPECT_LE(r.false_alarms->suspects, bound);
  EXPECT_LE(r.false_alarms->sigma_realism, bound);
  EXPECT_LE(r.false_alarms->exit_1, bound);
  EXPECT_GE(r.false_alarms->exit_1, r.false_alarms->suspects);  // exit 1 includes every suspect
}

// A blunder of one reported MDB (at the family's critical value) is still found with the planned
// power, within 3 points in 4000 trials (the rate's sd is 0.63 points); no false_alarms then.
TEST(FalseAlarms, OneMdbBlunderIsStillFoundAtThePlannedPower) {
  constexpr int kSimTrials = 4000;
  SimulationResult const r = simulate(van(), options(kSimTrials, 29, 1.0));
  ASSERT_TRUE(r.blunder.has_value());
  EXPECT_FALSE(r.false_alarms.has_value());
  EXPECT_EQ(r.truth.level.decision, Decision::family);
  EXPECT_NEAR(r.blunder->planned_power, r.truth.level.power, 1e-3);
  EXPECT_NEAR(r.blunder->detected, r.blunder->planned_power, 0.03);
}

}  // namespace
}  // namespace leverarm
