#pragma once
/// @file
/// Factorization of the reduced normal matrix S̃ (the Jacobi-scaled Schur complement of the
/// stations and the tilt, Eq. M18b). `LinearSolver` is the interface the adjustment uses;
/// `DenseCholesky` is the implementation for the reduced systems of lever-arm surveys and
/// networks up to a few thousand reduced unknowns (LAPACK's blocked Cholesky through OpenBLAS
/// when the build has it, Eigen's blocked LLT otherwise). See docs/performance.md for the costs.

#include <Eigen/Core>
#include <vector>

namespace leverarm::solve {

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  /// Factorizes the symmetric matrix S̃ (only its lower triangle is read). False when S̃ is not
  /// positive definite beyond the smallest pivot `min_pivot` (relative to its unit diagonal).
  virtual bool factorize(Eigen::MatrixXd S, double min_pivot) = 0;
  /// The smallest pivot d_k = L_kk² of the last factorization (1 for an empty matrix).
  [[nodiscard]] virtual double smallest_pivot() const = 0;
  /// S̃⁻¹·b after a successful factorize().
  [[nodiscard]] virtual Eigen::VectorXd solve(Eigen::VectorXd const& b) const = 0;
  /// S̃⁻¹ (dense) after a successful factorize().
  [[nodiscard]] virtual Eigen::MatrixXd inverse() const = 0;
};

/// Dense Cholesky S̃ = L Lᵀ.
class DenseCholesky final : public LinearSolver {
 public:
  bool factorize(Eigen::MatrixXd S, double min_pivot) override;
  [[nodiscard]] double smallest_pivot() const override { return smallest_pivot_; }
  [[nodiscard]] Eigen::VectorXd solve(Eigen::VectorXd const& b) const override;
  [[nodiscard]] Eigen::MatrixXd inverse() const override;

 private:
  Eigen::MatrixXd L_;  // lower triangle holds the factor
  double smallest_pivot_ = 1.0;
};

/// Null directions of a singular symmetric matrix S̃ (unit diagonal), from a pivoted LDLᵀ:
/// every pivot below `tolerance` gives the direction L⁻ᵀ e_k; the set is orthonormalized.
/// Only used on failure, to name what is undetermined (Eq. M19).
[[nodiscard]] std::vector<Eigen::VectorXd> null_directions(Eigen::MatrixXd const& S, double tolerance);

}  // namespace leverarm::solve
