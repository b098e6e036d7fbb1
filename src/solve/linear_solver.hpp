#pragma once
/// @file
/// Factorization of the reduced normal matrix S̃ (the Jacobi-scaled Schur complement of the
/// stations and the tilt, Eq. M18b). `LinearSolver` is the interface the adjustment uses:
///  - `DenseCholesky`: LAPACK's blocked Cholesky through OpenBLAS when the build has it, Eigen's
///    blocked LLT below order 96 or without LAPACK;
///  - `SparseCholesky`: Eigen's simplicial Cholesky of the block-sparse S̃ in the pattern's
///    fill-reducing order (Eq. M18d); the ordering is computed once per network.
/// Which one a network gets is decided by ReducedPattern from the predicted work (Eq. M18d).
/// See docs/performance.md for the costs and the crossover. A private header of the solver.

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "reduced_matrix.hpp"

namespace leverarm::solve {

/// Q_ss = S⁻¹ (unscaled) after a factorization: the whole inverse when S is dense; when S is
/// sparse, the selected inverse on the factor's pattern (Takahashi's recurrences, Eq. M21d),
/// which holds every block that an observation or an eliminated point couples, and the factor
/// for anything else (a few columns by two triangular solves).
class ReducedInverse {
 public:
  ReducedInverse() = default;
  /// Dense: Q_ss itself.
  explicit ReducedInverse(Eigen::MatrixXd Q);
  /// Sparse: from the Cholesky factor L of D S D in the pattern's order (D = diag(scale)).
  ReducedInverse(std::shared_ptr<ReducedPattern const> pattern, Eigen::SparseMatrix<double> L,
                 Eigen::VectorXd scale);

  [[nodiscard]] bool sparse() const { return pattern_ != nullptr; }
  /// Q_ss(i, j) in the logical layout. Sparse: (i, j) must be in the factor's pattern.
  [[nodiscard]] double at(Eigen::Index i, Eigen::Index j) const {
    return pattern_ ? selected(i, j) : Q_(i, j);
  }
  /// Q_ss(row.., col..) for a rows × cols block; any block.
  [[nodiscard]] Eigen::MatrixXd block(Eigen::Index row, Eigen::Index col, int rows, int cols) const;
  /// The same block written into `out` (rows × cols): no temporary when Q_ss is dense, for
  /// callers that gather many small blocks (a point's local Q_ss, Eq. M21b).
  template <class Out>
  void copy_block(Eigen::Index row, Eigen::Index col, int rows, int cols, Out&& out) const {
    if (pattern_) {
      out = block(row, col, rows, cols);
    } else {
      out = Q_.block(row, col, rows, cols);
    }
  }
  /// Σ_a C_a Q_ss(segment_a, :): C's columns stacked over the segments (first scalar, count);
  /// rows(C) × m. A point's rows of Q (Eq. M21c) without forming Q_ss's rows one by one.
  [[nodiscard]] Eigen::MatrixXd combination(std::vector<std::pair<Eigen::Index, int>> const& segments,
                                            Eigen::MatrixXd const& C) const;

 private:
  [[nodiscard]] double selected(Eigen::Index i, Eigen::Index j) const;
  // Where Q_ss(i, j) is held in Z, if it is in the factor's pattern.
  [[nodiscard]] std::optional<Eigen::Index> position(Eigen::Index i, Eigen::Index j) const;
  Eigen::MatrixXd Q_;
  std::shared_ptr<ReducedPattern const> pattern_;
  Eigen::SparseMatrix<double> L_;  // factor of D S D, permuted
  Eigen::SparseMatrix<double> Z_;  // (D S D)⁻¹ on L's pattern, permuted, lower triangle
  Eigen::VectorXd scale_;          // D, logical
};

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Factorizes the symmetric matrix S̃ (lower triangle read). False when S̃ is not positive
  /// definite beyond the smallest pivot `min_pivot` (relative to its unit diagonal).
  virtual bool factorize(ReducedMatrix S, double min_pivot) = 0;
  /// The smallest pivot d_k = L_kk² of the last factorization (1 for an empty matrix).
  [[nodiscard]] virtual double smallest_pivot() const = 0;
  /// S̃⁻¹·B after a successful factorize().
  [[nodiscard]] virtual Eigen::MatrixXd solve(Eigen::MatrixXd const& B) const = 0;
  /// Q_ss = D S̃⁻¹ D after a successful factorize() (S̃ = D S D), formed in the factor's own
  /// storage: the solver is spent afterwards (memory: one m × m matrix, not three).
  [[nodiscard]] virtual ReducedInverse take_inverse(Eigen::VectorXd const& scale) = 0;
};

/// The solver for a pattern's storage.
[[nodiscard]] std::unique_ptr<LinearSolver> make_linear_solver(ReducedPattern const& pattern);

/// Dense Cholesky S̃ = L Lᵀ.
class DenseCholesky final : public LinearSolver {
 public:
  bool factorize(ReducedMatrix S, double min_pivot) override;
  [[nodiscard]] double smallest_pivot() const override { return smallest_pivot_; }
  [[nodiscard]] Eigen::MatrixXd solve(Eigen::MatrixXd const& B) const override;
  [[nodiscard]] ReducedInverse take_inverse(Eigen::VectorXd const& scale) override;

 private:
  Eigen::MatrixXd L_;  // lower triangle holds the factor
  double smallest_pivot_ = 1.0;
};

/// Sparse Cholesky P S̃ Pᵀ = L Lᵀ, P the pattern's block order.
class SparseCholesky final : public LinearSolver {
 public:
  bool factorize(ReducedMatrix S, double min_pivot) override;
  [[nodiscard]] double smallest_pivot() const override { return smallest_pivot_; }
  [[nodiscard]] Eigen::MatrixXd solve(Eigen::MatrixXd const& B) const override;
  [[nodiscard]] ReducedInverse take_inverse(Eigen::VectorXd const& scale) override;

 private:
  std::shared_ptr<ReducedPattern const> pattern_;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> llt_;
  double smallest_pivot_ = 1.0;
};

/// Null directions of a singular symmetric matrix S̃ (unit diagonal), orthonormal. Dense: from
/// a pivoted LDLᵀ, every pivot below `tolerance` giving L⁻ᵀ e_k. Sparse: by inverse subspace
/// iteration with S̃ + δI (Eq. M19c), every Ritz value below `tolerance`. Only used on failure,
/// to name what is undetermined (Eq. M19).
[[nodiscard]] std::vector<Eigen::VectorXd> null_directions(ReducedMatrix const& S, double tolerance);

}  // namespace leverarm::solve
