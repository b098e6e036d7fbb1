#pragma once
/// @file
/// The Gauss–Newton normal equations N Δx = n (Eq. M17) of a Network, built block by block and
/// never as a dense n × u Jacobian (docs/method.md §3, Eqs. M18a–M18c, M21a–M21c):
///
///  - every point block that shares no observation block with another point block is
///    *eliminated*: the Householder QR of its own whitened rows [A_p | A_s | b] (A_s: the station
///    and tilt columns those rows touch) gives R_pp, R_ps, y, and the rest of the triangle, whose
///    Gram matrix is the point's contribution to the Schur complement (Eq. M18a). Working on the
///    rows, not on N_pp, keeps a point that is determined very unevenly (a target a few
///    arc-seconds from the zenith: 1/h across the sight, 1/D along it) at full precision;
///  - what remains (stations, tilt, points that share observations) is the *reduced* system
///    S z = s, dense, factorized by a LinearSolver after Jacobi scaling (Eq. M18b);
///  - points follow by back-substitution, x_p = R_pp⁺ (y − R_ps x_s) (Eq. M18c).
///
/// The covariance (Eq. M21) is formed on demand from the reduced inverse and the point factors:
/// only the blocks that are asked for (Eqs. M21a–M21c).

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/linear_solver.hpp"
#include "leverarm/solve/reduced_matrix.hpp"

namespace leverarm::solve {

/// Which parameter blocks are eliminated and how the reduced system is laid out. Depends on the
/// network's structure only: computed once.
struct Elimination {
  struct Eliminated {
    std::size_t parameter_block = 0;
    std::vector<std::uint32_t> observation_blocks;  ///< the blocks that touch it
    std::vector<std::uint32_t> reduced_blocks;      ///< reduced parameter blocks those touch
    std::vector<int> local_offset;                  ///< of each reduced block in the local columns
    int local_dim = 0;
    /// The first local column of reduced block `block`, or empty when its rows do not touch it.
    [[nodiscard]] std::optional<int> column(std::size_t block) const {
      auto const it = std::lower_bound(reduced_blocks.begin(), reduced_blocks.end(), block);
      if (it == reduced_blocks.end() || *it != block) return std::nullopt;
      return local_offset[static_cast<std::size_t>(it - reduced_blocks.begin())];
    }
  };
  std::vector<std::optional<std::size_t>> reduced_offset;  ///< per parameter block; empty if eliminated
  std::vector<int> eliminated_index;                       ///< per parameter block; −1 if reduced
  std::vector<Eliminated> eliminated;
  std::vector<std::uint32_t> direct_blocks;  ///< observation blocks that touch no eliminated block
  std::size_t reduced_dim = 0;
  /// The reduced system's storage, ordering and pattern (Eq. M18d).
  std::shared_ptr<ReducedPattern const> pattern;

  [[nodiscard]] static Elimination of(model::Network const& network,
                                      ReducedStorage storage = ReducedStorage::automatic);
  /// The values of a reduced vector on eliminated point e's local columns (Eq. M18c).
  [[nodiscard]] Eigen::VectorXd local(std::size_t e, std::vector<model::ParameterBlock> const& blocks,
                                      Eigen::VectorXd const& reduced) const;
};

/// One eliminated point after its QR: x_p = R⁺ (y − R_ps x_loc) (Eq. M18c).
struct PointFactor {
  Eigen::Matrix3d R_pinv = Eigen::Matrix3d::Zero();  ///< V Σ⁺ Uᵀ of R_pp
  Eigen::MatrixXd R_ps;                              ///< 3 × local_dim
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  Eigen::Vector3d column_norm = Eigen::Vector3d::Zero();  ///< sqrt(diag N_pp), for scaling
  /// Directions (unit, point coordinates) the point's own rows leave undetermined (Eq. M19a).
  std::vector<Eigen::Vector3d> null_directions;
};

/// The second-order term p_i v_i ∇²f_i of one observation row (Eq. M19''), over the parameters
/// of the blocks its observation block touches, stacked in that order (at most 4 + 3 + 2).
struct Curvature {
  std::uint32_t block = 0;
  Eigen::Matrix<double, 9, 9> H = Eigen::Matrix<double, 9, 9>::Zero();
};

/// The normal equations at one linearization, point blocks eliminated.
struct NormalEquations {
  /// False when a curvature term made a point's block indefinite (the Newton step is then not used).
  bool positive = true;
  ReducedMatrix S;                  ///< reduced normal matrix (Schur complement), unscaled
  Eigen::VectorXd rhs;              ///< reduced right-hand side
  std::vector<PointFactor> points;  ///< per Elimination::eliminated
};

/// Builds the normal equations of −(whitened v) ~ (whitened A) Δx with weights `weight`
/// (p_i = factor_i / σ_i², Eq. M16) and Levenberg–Marquardt damping λ (Eq. M19'): each point's
/// rows get λ·diag(N_pp), the reduced matrix λ·diag(S). With `curvature`, the matrix is the
/// Newton Hessian JᵀPJ + Σ p_i v_i ∇²f_i (Eq. M19''); the points it touches are then eliminated in
/// normal form, x_p = N_pp⁻¹ (g_p − N_p,loc x_loc), held in PointFactor's R⁺, y and R_ps.
[[nodiscard]] NormalEquations build_normal_equations(model::Network const& network,
                                                     Elimination const& elimination,
                                                     model::Linearization const& lin,
                                                     Eigen::VectorXd const& v, Eigen::VectorXd const& weight,
                                                     double damping = 0.0,
                                                     std::vector<Curvature> const* curvature = nullptr);

/// Singular values of a point's R_pp below this fraction of its largest are a rank defect of
/// that point alone (Eq. M19a). R_pp comes from a QR of the rows, accurate to ε·σ_max ≈ 1e-16
/// σ_max; a target 1″ from the zenith at 2 m has σ_min/σ_max ≈ 5e-8 and is determined.
inline constexpr double kPointRankTolerance = 1e-12;

/// A point whose R_pp has a condition number up to this is eliminated by the explicit Schur
/// complement S_loc += A_locᵀA_loc − R_psᵀR_ps (Eq. M18a'), whose cancellation error is
/// ≈ ε·cond² ≤ 1e-10 relative; a worse one by the QR of all its columns (Eq. M18a).
inline constexpr double kExplicitSchurCondition = 1e3;

/// Up to this many parameters the whole Qxx is formed (at most 32 KB) on the first query: the
/// statistics' many small queries (a lever-arm survey asks thousands) then read it instead of
/// recombining the factors each time, which costs more in bookkeeping than in arithmetic at
/// these sizes (the seed paper's whole job: 2.08 M instructions before, 1.40 M after). Every
/// query of one problem takes the same path, so the numbers do not depend on which came first.
inline constexpr std::size_t kDenseCovarianceUpTo = 64;

/// The parameters' cofactor matrix Qxx = N⁻¹ at the solution (Eq. M21), held as the reduced
/// inverse and the point factors; blocks are formed when asked for (Eqs. M21a–M21c), or read
/// from the whole Qxx for a small problem (kDenseCovarianceUpTo).
class Covariance {
 public:
  Covariance(model::Network const& network, std::shared_ptr<Elimination const> elimination,
             NormalEquations const& normal, ReducedInverse reduced_inverse);

  /// The elimination it was formed with (shared: the next adjustment of the network reuses it).
  [[nodiscard]] std::shared_ptr<Elimination const> const& elimination() const { return elimination_; }

  /// Q between two parameter blocks (dim_a × dim_b).
  [[nodiscard]] Eigen::MatrixXd block(std::size_t a, std::size_t b) const;
  /// g_aᵀ Q(a, b) g_b for vectors over two parameter blocks.
  [[nodiscard]] double quadratic(std::size_t a, Eigen::Ref<Eigen::VectorXd const> const& g_a, std::size_t b,
                                 Eigen::Ref<Eigen::VectorXd const> const& g_b) const;
  /// Q of `count` consecutive parameters from `first`, all in one parameter block.
  [[nodiscard]] Eigen::MatrixXd of_parameters(std::size_t first, std::size_t count) const;
  /// a_i Qxx a_iᵀ: the cofactor of the adjusted observation i (Eq. M29).
  [[nodiscard]] double observation(model::Linearization const& lin, std::size_t i) const;
  /// Q(q, :): the rows of Qxx of parameter block q over all parameters (dim_q × u), for the
  /// effect of every observation on one block (Eq. M39): Q(q, :) a_iᵀ.
  [[nodiscard]] Eigen::MatrixXd rows_of(std::size_t q) const { return rows_of(std::vector{q}); }
  /// The rows of several blocks, stacked in the order given: one pass over the points for all.
  [[nodiscard]] Eigen::MatrixXd rows_of(std::vector<std::size_t> const& blocks) const;
  /// Q·g for a g that is nonzero on a few parameter blocks only, given as (block, g_block)
  /// pairs. Over all parameters (u).
  [[nodiscard]] Eigen::VectorXd times(std::span<std::pair<std::uint32_t, model::BlockVector> const> g) const;
  /// The whole Qxx, dense (u × u): for tests and small problems only.
  [[nodiscard]] Eigen::MatrixXd dense() const;

 private:
  // Q(q, :) over the reduced parameters (dim_q × m).
  [[nodiscard]] Eigen::MatrixXd reduced_row(std::size_t q) const;
  // rows_of from the reduced inverse and the point factors (Eqs. M21b, M21c).
  [[nodiscard]] Eigen::MatrixXd rows_from_factors(std::vector<std::size_t> const& blocks) const;
  // The whole Qxx from a dense Q_ss, each point's rows formed once (Eqs. M21a–M21c).
  [[nodiscard]] Eigen::MatrixXd whole_from_dense() const;
  // a Q aᵀ of row r of observation block k, which touches eliminated point e, in the point's own
  // form (Eqs. M21b, M29a): precise where the sum over Q's blocks cancels.
  [[nodiscard]] double point_row(model::Linearization const& lin, std::uint32_t k, Eigen::Index r,
                                 std::size_t e) const;
  // The network's structure, copied: a Covariance outlives moves of the Network it came from.
  std::vector<model::ParameterBlock> parameter_blocks_;
  std::vector<model::ObservationBlock> blocks_;
  std::vector<std::uint32_t> block_of_row_;
  std::shared_ptr<Elimination const> elimination_;
  ReducedInverse Qss_;
  std::vector<Eigen::Matrix3d> Qpp_;    // per eliminated point (Eq. M21b)
  std::vector<Eigen::MatrixXd> K_;      // R⁺ R_ps per eliminated point (3 × local_dim)
  std::vector<Eigen::Matrix3d> Rpinv_;  // R⁺ per eliminated point
  std::vector<Eigen::MatrixXd> Qps_;    // Q(p, loc_p) = −K Q_loc per eliminated point (Eq. M21c)
  // All of Qxx for a small problem (kDenseCovarianceUpTo), formed once on first use; else empty.
  [[nodiscard]] Eigen::MatrixXd const* whole() const;
  bool small_ = false;
  mutable std::once_flag whole_once_;
  mutable Eigen::MatrixXd whole_;
};

}  // namespace leverarm::solve
