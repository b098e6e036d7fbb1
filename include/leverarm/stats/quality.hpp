#pragma once
/// @file
/// Quality beyond the single-observation tests: confidence regions of a 3D point (Eqs. M42–M44)
/// and variance component estimation per observation group (Förstner's iterative estimator;
/// Eqs. M45–M47). Robust estimation is estimate/robust.hpp's.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "leverarm/core/survey.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::stats {

/// A 2D standard (1σ) ellipse of two coordinates.
struct Ellipse2D {
  double semi_major_m = 0.0;
  double semi_minor_m = 0.0;
  double angle_rad = 0.0;  ///< of the major axis, from the first coordinate toward the second
};

/// A confidence ellipsoid: {x : (x − x̂)ᵀ C⁻¹ (x − x̂) ≤ k²}, semi-axes k·sqrt(λ_j).
struct ConfidenceRegion {
  double level = 0.95;
  double scale = 0.0;  ///< k: sqrt(χ²_3(level)) a priori, sqrt(3·F_{3,f}(level)) a posteriori
  bool posterior = false;
  Eigen::Vector3d semi_axes_m = Eigen::Vector3d::Zero();  ///< descending
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();     ///< columns: unit directions
  Ellipse2D plan;                                         ///< x–y (view from above)
  Ellipse2D side;                                         ///< x–z (view from the side)
};

/// `cov` is the a priori covariance (σ0 = 1) when `dof` is empty, else the a posteriori one with
/// σ̂0 estimated from `dof` degrees of freedom (Eqs. M42–M44).
[[nodiscard]] ConfidenceRegion confidence_region(Eigen::Matrix3d const& cov, double level,
                                                 std::optional<Eigen::Index> dof);
[[nodiscard]] Ellipse2D standard_ellipse(Eigen::Matrix2d const& cov);

/// Observation groups (Eq. M45): polar observations by kind, per station when there are several;
/// coordinates and tilt as their own. Observations with factor 0 are left out.
[[nodiscard]] std::vector<std::pair<std::string, std::vector<std::size_t>>> observation_groups(
    model::Network const& network, Eigen::VectorXd const& factor);

/// One observation group's variance factor.
struct VarianceComponent {
  std::string group;  ///< "distance", "direction @ TS1", ...
  std::vector<std::size_t> members;
  double redundancy = 0.0;          ///< r_g = Σ r_i (Eq. M46)
  std::optional<double> factor;     ///< σ̂_g² (the a priori variances should be multiplied by it)
  std::optional<double> factor_sd;  ///< ≈ σ̂_g²·sqrt(2/r_g) (Eq. M47)
  /// The factor's acceptance interval under the a priori σ: χ²_{α/2}(r_g)/r_g to χ²_{1−α/2}(r_g)/r_g
  /// (Eq. M47'), α the group test's (Eq. M47'').
  double lower = 0.0;
  double upper = 0.0;
  /// The test's statistic: the first estimate v_gᵀP_g v_g / r_g, at the a priori weights that H0
  /// asserts (Eq. M47'); the factor iterates on from it.
  double statistic = 1.0;
  double statistic_dof = 0.0;  ///< its χ² degrees of freedom: r_g at the a priori weights
  bool realistic = true;       ///< the statistic lies in [lower, upper]
  double alpha = 0.0;          ///< each group test's size: α_global shared by the m groups (M47'')
  double p = 1.0;              ///< the chance of a statistic at least this far out, either side, alone
  double chance = 1.0;         ///< ... and of one among the m groups: 1 − (1 − p)^m (Eq. M47'')
  /// Tested (Eq. M47'): at least one redundant observation at the a priori weights.
  [[nodiscard]] bool tested() const { return statistic_dof >= 1.0; }
};

/// The groups (Eq. M45) and their tests at the a priori weights (Eqs. M47', M47''), without
/// Förstner's iteration: what decides a σ-realism finding. `redundancy` as in variance_components.
[[nodiscard]] std::vector<VarianceComponent> group_tests(model::Network const& network,
                                                         solve::Adjustment const& adj,
                                                         TestingOptions const& testing,
                                                         std::span<double const> redundancy = {});

/// Förstner's iterative estimator over groups by kind, and by kind per station when there are
/// several stations (Eq. M45). Diagnostic only: the reported solution keeps the a priori weights.
/// `redundancy`, when given, holds adj's redundancy numbers r_i as test_observations computed
/// them (Eq. M30), which the first iteration then need not form again.
[[nodiscard]] std::vector<VarianceComponent> variance_components(model::Network const& network,
                                                                 solve::Adjustment const& adj,
                                                                 solve::SolveOptions const& options,
                                                                 TestingOptions const& testing,
                                                                 std::span<double const> redundancy = {});

}  // namespace leverarm::stats
