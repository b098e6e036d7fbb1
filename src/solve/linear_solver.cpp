#include "leverarm/solve/linear_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#ifdef LEVERARM_HAVE_LAPACKE
#include <lapacke.h>
#endif

namespace leverarm::solve {

namespace {
// Below this order Eigen's Cholesky and inverse are as fast as LAPACK's (measured on this
// machine class: 64: 79 vs 83 µs; 128: 529 vs 292 µs; docs/performance.md), without its threads.
[[maybe_unused]] constexpr Eigen::Index kLapackFrom = 96;
}  // namespace

bool DenseCholesky::factorize(Eigen::MatrixXd S, double min_pivot) {
  L_ = std::move(S);
  auto const m = L_.rows();
  smallest_pivot_ = 1.0;
  if (m == 0) return true;
  bool ok = true;
#ifdef LEVERARM_HAVE_LAPACKE
  if (m >= kLapackFrom) {
    // LAPACK's blocked right-looking Cholesky (OpenBLAS kernels for the machine's vector units).
    ok = LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'L', static_cast<lapack_int>(m), L_.data(),
                        static_cast<lapack_int>(m)) == 0;
  } else
#endif
  {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> const llt(L_);
    ok = llt.info() == Eigen::Success;
  }
  if (!ok) {
    smallest_pivot_ = 0.0;
    return false;
  }
  smallest_pivot_ = L_.diagonal().cwiseAbs2().minCoeff();
  return smallest_pivot_ >= min_pivot;
}

Eigen::VectorXd DenseCholesky::solve(Eigen::VectorXd const& b) const {
  Eigen::VectorXd x = L_.triangularView<Eigen::Lower>().solve(b);
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
  return x;
}

Eigen::MatrixXd DenseCholesky::inverse() const {
  auto const m = L_.rows();
#ifdef LEVERARM_HAVE_LAPACKE
  if (m >= kLapackFrom) {
    Eigen::MatrixXd inv = L_;
    LAPACKE_dpotri(LAPACK_COL_MAJOR, 'L', static_cast<lapack_int>(m), inv.data(), static_cast<lapack_int>(m));
    inv.triangularView<Eigen::StrictlyUpper>() = inv.transpose();
    return inv;
  }
#endif
  // (L Lᵀ)⁻¹ = L⁻ᵀ L⁻¹: one triangular inverse and one symmetric product (≈ 2m³/3 flops).
  Eigen::MatrixXd Linv = Eigen::MatrixXd::Identity(m, m);
  L_.triangularView<Eigen::Lower>().solveInPlace(Linv);
  Eigen::MatrixXd inv = Eigen::MatrixXd::Zero(m, m);
  inv.selfadjointView<Eigen::Lower>().rankUpdate(Linv.transpose());
  inv.triangularView<Eigen::StrictlyUpper>() = inv.transpose();
  return inv;
}

std::vector<Eigen::VectorXd> null_directions(Eigen::MatrixXd const& S, double tolerance) {
  std::vector<Eigen::VectorXd> out;
  auto const m = S.rows();
  if (m == 0) return out;
  Eigen::LDLT<Eigen::MatrixXd> const ldlt(S);
  Eigen::VectorXd const d = ldlt.vectorD();
  // Diagonal pivoting takes the largest remaining pivot first, so the small ones come last.
  Eigen::MatrixXd directions(m, 0);
  for (Eigen::Index k = 0; k < m; ++k) {
    if (std::abs(d[k]) >= tolerance) continue;
    Eigen::VectorXd y = Eigen::VectorXd::Zero(m);
    y[k] = 1.0;
    ldlt.matrixU().solveInPlace(y);  // Lᵀ y = e_k
    Eigen::VectorXd const v = ldlt.transpositionsP().transpose() * y;
    directions.conservativeResize(m, directions.cols() + 1);
    directions.col(directions.cols() - 1) = v;
  }
  if (directions.cols() == 0) return out;
  Eigen::HouseholderQR<Eigen::MatrixXd> const qr(directions);
  Eigen::MatrixXd const Q = qr.householderQ() * Eigen::MatrixXd::Identity(m, directions.cols());
  for (Eigen::Index k = 0; k < Q.cols(); ++k) out.push_back(Q.col(k));
  return out;
}

}  // namespace leverarm::solve
