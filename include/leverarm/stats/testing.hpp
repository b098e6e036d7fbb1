#pragma once
/// @file
/// Statistical testing of an adjustment (docs/method.md Eqs. M27–M36): the global test of the
/// variance factor, redundancy numbers, Baarda's w-test, Pope's τ-test and internal reliability
/// (minimal detectable bias). Pure functions of a `solve::Adjustment`; quantiles from Boost.Math.

#include <Eigen/Core>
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
  double alpha = Options{}.alpha;                ///< size α0 of each single-observation test
  double power = Options{}.power;                ///< power β0 for the MDB
};

/// Two-sided χ² test of the variance factor (Eq. M27): vᵀPv ~ χ²(f) under H0 with σ0 = 1.
struct GlobalTest {
  bool applicable = false;  ///< false at zero redundancy
  double statistic = 0.0;   ///< vᵀPv
  double lower = 0.0;       ///< χ²_{α/2}(f)
  double upper = 0.0;       ///< χ²_{1−α/2}(f)
  bool passed = true;
  double alpha = 0.05;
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
  bool outlier = false;       ///< |w| > w_critical
  Control control = Control::controlled;
};

/// Tests every observation. Observations with factor 0 are `excluded`; their w is the predicted
/// residual's (the observation against the adjustment without it, Eq. M35).
[[nodiscard]] std::vector<ObservationTest> test_observations(solve::Adjustment const& adj,
                                                             TestingOptions const& options);

}  // namespace leverarm::stats
