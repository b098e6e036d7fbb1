#pragma once
/// @file
/// Gauss–Newton adjustment of indirect observations (docs/method.md, Eqs. M16–M22), with
/// shortened steps and Levenberg–Marquardt damping whenever a full step would increase the
/// weighted sum of squares. The normal equations are built block by block with the points
/// eliminated (Eqs. M18a–M18c); rank defects are found in the points' own factors and in the
/// reduced system's pivots, and named (Eq. M19).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/covariance.hpp"
#include "leverarm/solve/reduced_storage.hpp"

namespace leverarm::solve {

/// Which parameter blocks the solver eliminates and how its reduced system is laid out: the
/// solver's own (src/solve/normal_equations.hpp), passed on between adjustments of one network.
struct Elimination;

struct SolveOptions {
  int max_iterations = Options{}.max_iterations;  ///< defaults are the project file's (Options)
  /// Converged once max_j |Δx_j| < convergence_m, an angular correction counting as the arc it
  /// sweeps at the survey's longest sight, |Δω|·D_max (Eq. M20).
  double convergence_m = Options{}.convergence_m;
  /// A pivot of the Jacobi-scaled reduced matrix (unit diagonal) below this marks a rank defect:
  /// the combination is then determined 1e5 times worse than by its own observations, i.e. more
  /// than 10 of double precision's 16 digits are lost solving for it (Eq. M19).
  double rank_tolerance = 1e-10;
  /// Dense or sparse reduced system: by the predicted cost unless forced (Eq. M18d).
  ReducedStorage reduced_storage = ReducedStorage::automatic;
  /// The covariance from the last iteration's factorization, at the iterate before the solution
  /// (within convergence_m of it: Q changes by |Δx|/D, 1e-7 relative at 10 m), instead of a new
  /// one at the solution. For Monte Carlo trials (Eq. M55), whose coverage counts cannot see that.
  bool covariance_at_last_iterate = false;
};

enum class Termination {
  converged,       ///< the last correction met SolveOptions::convergence_m
  max_iterations,  ///< not converged within SolveOptions::max_iterations; x is the last iterate
  rank_deficient,  ///< the normal matrix is singular: Summary::undetermined names what
  diverged,        ///< no damped step reduced the cost, or the cost became non-finite
  too_large,       ///< the reduced system would need more memory than kMaxReducedBytes
};

[[nodiscard]] char const* name(Termination termination);

struct IterationRecord {
  int iteration = 0;
  double cost = 0.0;              ///< vᵀPv before the step
  double max_correction_m = 0.0;  ///< the step's size in the sense of Eq. M20
  double damping = 0.0;           ///< Levenberg–Marquardt λ used for the step (0 = Gauss–Newton)
  double step_fraction = 1.0;     ///< fraction of the Gauss–Newton step taken (undamped steps)
};

struct Summary {
  Termination termination = Termination::max_iterations;
  std::string message;  ///< with numbers: "converged in 3 iterations, last correction 2.1e-09 m"
  std::vector<IterationRecord> iterations;
  /// When rank_deficient: per null-space direction, the parameters it involves (Eq. M19).
  std::vector<std::vector<std::size_t>> undetermined_sets;
  [[nodiscard]] bool usable() const { return termination == Termination::converged; }
};

/// The adjusted state at the last iterate. When `summary.usable()` is false only `summary`, `x`
/// and the observation-space vectors are meaningful, and `covariance` is empty.
struct Adjustment {
  Summary summary;
  Eigen::VectorXd x;  ///< parameters (Eq. M12), m and rad
  /// Qxx = (AᵀPA)⁻¹ for σ0 = 1 [m², rad²] (Eq. M21), blocks on demand.
  std::shared_ptr<Covariance const> covariance;
  /// f(x), σ and the Jacobian blocks at x (shared: copies of an adjustment share it).
  std::shared_ptr<model::Linearization const> linearization;
  Eigen::VectorXd computed;  ///< f(x)
  Eigen::VectorXd residual;  ///< v = f(x) − l (Eq. M15)
  Eigen::VectorXd sigma;     ///< a priori σ_i at x (Eq. M10)
  Eigen::VectorXd weight;    ///< p_i = factor_i / σ_i² (factor 0: excluded)
  Eigen::VectorXd factor;    ///< weight factors used (robust estimation, snooping)
  double vtpv = 0.0;         ///< Σ p_i v_i²
  Eigen::Index active = 0;   ///< observations with factor > 0
  Eigen::Index dof = 0;      ///< active − unknowns (Eq. M22)

  /// Qxx of `count` consecutive parameters from `first` within one parameter block.
  [[nodiscard]] Eigen::MatrixXd Q(std::size_t first, std::size_t count) const {
    return covariance->of_parameters(first, count);
  }
};

/// One step of a usable adjustment's linear model with new weight factors: its Jacobian,
/// residuals and σ, factorized with the new weights and stepped; the residuals and the covariance
/// follow that step. Iterated with the weights (Förstner's variance components, Eq. M46), it
/// converges to the variance components of the linearized model at the solution.
/// `summary.iterations` holds the step (its size in the sense of Eq. M20).
[[nodiscard]] Adjustment reweighted(model::Network const& network, Adjustment const& adjustment,
                                    Eigen::VectorXd const& factor, SolveOptions const& options);

/// Adjusts `network` from `x0`. `factor` (empty = all 1) scales each observation's weight; 0
/// removes it. `structure`, when given, is the network's Elimination::of (its ordering and
/// symbolic analysis), reused by repeated adjustments of one model (Monte Carlo trials).
/// Never throws for numerical reasons: the outcome is in the Summary.
[[nodiscard]] Adjustment adjust(model::Network const& network, Eigen::VectorXd const& x0,
                                SolveOptions const& options, Eigen::VectorXd const& factor = {},
                                std::shared_ptr<Elimination const> structure = {});

}  // namespace leverarm::solve
