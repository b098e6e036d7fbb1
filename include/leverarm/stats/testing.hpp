#pragma once
/// @file
/// Statistical testing of an adjustment (docs/method.md Eqs. M27–M36): the global test of the
/// variance factor, redundancy numbers, Baarda's w-test, Pope's τ-test and internal reliability
/// (minimal detectable bias). Pure functions of a `solve::Adjustment`; quantiles from Boost.Math.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "leverarm/solve/adjustment.hpp"

namespace leverarm::stats {

/// Redundancy numbers below this are "poorly controlled" (a blunder there shows up in less than a
/// tenth of itself in the residual; Förstner 1987's customary bound).
inline constexpr double kPoorlyControlled = 0.1;
/// ... and below this "uncontrolled": r_i is zero up to the rounding of Qxx (cond(N) · 1e-16 with
/// cond(N) up to 1e10 after scaling), so w and the MDB are not defined.
inline constexpr double kUncontrolled = 1e-6;

struct TestingOptions {
  double alpha_global = Options{}.alpha_global;  ///< size of the two-sided global test
  double alpha = Options{}.alpha;                ///< size α0 of each single test under `single`
  double power = Options{}.power;                ///< power β0 for the MDB
  Decision decision = Options{}.decision;        ///< how α0 follows (Eq. M36a)
};

/// The decision rule in force for n tested observations (Eq. M36a). Under `family` the w-tests
/// share α_global/2 as a family (Šidák: α0 = 1 − (1 − α_global/2)^(1/n)) and the global test's
/// upper tail has the other half; under `single` α0 is the file's `alpha`.
struct DecisionLevel {
  Decision decision = Options{}.decision;
  std::size_t tested = 0;     ///< n: observations with a w-test
  double alpha0 = 0.0;        ///< size of each single test
  double critical = 0.0;      ///< k = Φ⁻¹(1 − α0/2) (Eq. M31)
  double delta0 = 0.0;        ///< k + Φ⁻¹(β0) (Eq. M33)
  double power = 0.0;         ///< β0
  double alpha_global = 0.0;  ///< the global test's size (Eq. M27)
  /// The global test's share of exit 1: α_global/2 (its upper tail) under `family`, α_global under
  /// `single` (Eq. M36a).
  double global_share = 0.0;
  /// The chance that a clean survey has at least one |w| > k: 1 − (1 − α0)ⁿ (Eq. M36b).
  double w_family = 0.0;
  /// The chance that a clean survey fails its tests (exit 1), at most: global_share plus w_family.
  double exit_chance = 0.0;
};
[[nodiscard]] DecisionLevel decision_level(TestingOptions const& options, std::size_t tested);

/// The chance that at least one of n independent events of chance p happens: 1 − (1 − p)ⁿ.
[[nodiscard]] double chance_of_any(double p, double n);
/// Šidák's size of each of n independent tests whose family has size `family`: the p with
/// chance_of_any(p, n) = family (Eq. M36a, M47'').
[[nodiscard]] double sidak_share(double family, double n);

/// The chance that the largest of n independent |w| of a clean survey reaches |w|:
/// 1 − (1 − 2Φ(−|w|))ⁿ (Eq. M36b); the single test's p-value at n = 1.
[[nodiscard]] double chance_of_largest(double w, std::size_t tested);

/// Two-sided χ² test of the variance factor (Eq. M27): vᵀPv ~ χ²(f) under H0 with σ0 = 1.
struct GlobalTest {
  bool applicable = false;  ///< false at zero redundancy
  double statistic = 0.0;   ///< vᵀPv
  double lower = 0.0;       ///< χ²_{α/2}(f)
  double upper = 0.0;       ///< χ²_{1−α/2}(f)
  bool passed = true;
  double alpha = 0.05;
  /// The chance that a clean survey's vᵀPv lies at least this far out on its side:
  /// 2·min(F(vᵀPv), 1 − F(vᵀPv)), F the χ²(f) distribution function (Eq. M27a).
  double p = 1.0;
  /// vᵀPv above the upper bound: the observations fit worse than their σ say (a blunder, a model
  /// error or optimistic σ). Below the lower bound they fit better: σ pessimistic.
  [[nodiscard]] bool too_large() const { return applicable && statistic > upper; }
  /// What `decision` makes of it (Eq. M36a): under `family` only the upper tail fails the survey.
  [[nodiscard]] bool alarm(Decision decision) const {
    return decision == Decision::family ? too_large() : applicable && !passed;
  }
};
[[nodiscard]] GlobalTest global_test(double vtpv, Eigen::Index dof, double alpha);

/// a posteriori σ0 = sqrt(vᵀPv / f) (Eq. M28); empty at zero redundancy.
[[nodiscard]] std::optional<double> sigma0_posterior(double vtpv, Eigen::Index dof);

/// Baarda's non-centrality δ0 = Φ⁻¹(1 − α0/2) + Φ⁻¹(β0) (Eq. M33); 4.13 for 0.001 and 0.80.
[[nodiscard]] double noncentrality(double alpha, double power);
/// Critical value of the w-test, Φ⁻¹(1 − α0/2) (Eq. M31); 3.29 for α0 = 0.001.
[[nodiscard]] double w_critical(double alpha);
/// Critical value of Pope's τ-test with f degrees of freedom (Eq. M32); empty for f < 2.
[[nodiscard]] std::optional<double> tau_critical(double alpha, Eigen::Index dof);

enum class Control { controlled, poorly_controlled, uncontrolled, excluded };
[[nodiscard]] char const* name(Control control);

/// The tests of one observation (Eqs. M29–M34).
struct ObservationTest {
  /// r_i = 1 − p_i·a_i Qxx a_iᵀ, in [0, 1], with the weight p_i = f_i / σ_i² (f_i the weight
  /// factor: 1, or a robust estimator's; Eq. M30)
  double redundancy = 0.0;
  double qvv = 0.0;           ///< cofactor of the residual, r_i / p_i [m² or rad²]
  std::optional<double> w;    ///< Baarda: v_i / sqrt(qvv_i) (σ0 = 1 a priori)
  std::optional<double> tau;  ///< Pope: v_i / (σ̂0 sqrt(qvv_i))
  std::optional<double> mdb;  ///< ∇_i = δ0 / sqrt(p_i r_i) [m or rad]; δ0 σ_i / sqrt(r_i) at f_i = 1
  bool outlier = false;       ///< |w| > k of the decision level (Eq. M36a)
  Control control = Control::controlled;
};

/// Tests every observation at the decision level of its tested count (Eq. M36a). Observations with
/// factor 0 are `excluded`; their w is the predicted residual's (the observation against the
/// adjustment without it, Eq. M35).
[[nodiscard]] std::vector<ObservationTest> test_observations(solve::Adjustment const& adj,
                                                             TestingOptions const& options);
/// The largest |w| among the tests that are not excluded, and its chance (Eq. M36b).
struct LargestW {
  std::size_t observation = 0;
  double w = 0.0;       ///< signed, as in ObservationTest
  double chance = 1.0;  ///< chance_of_largest(w, tested_count)
};
[[nodiscard]] std::optional<LargestW> largest_w(std::vector<ObservationTest> const& tests);

/// The tests' redundancy numbers r_i, in observation order (what variance_components reuses).
[[nodiscard]] std::vector<double> redundancy_numbers(std::vector<ObservationTest> const& tests);

/// n of Eq. M36a: the observations that have a w-test (the excluded ones' by their predicted residual).
[[nodiscard]] std::size_t tested_count(std::vector<ObservationTest> const& tests);
/// The decision level of `tests` (decision_level of their tested_count).
[[nodiscard]] DecisionLevel decision_level(TestingOptions const& options,
                                           std::vector<ObservationTest> const& tests);

}  // namespace leverarm::stats
