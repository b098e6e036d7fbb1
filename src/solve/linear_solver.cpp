// The reduced normal equations' factorization: dense (LAPACK or Eigen) or sparse (Eq. M18d).
#include "linear_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <random>
#include <string_view>

#include "column_kernel.hpp"

#ifdef LEVERARM_HAVE_LAPACKE
#include <lapacke.h>
#endif

// OpenBLAS's thread count and its worker threads, when the BLAS is OpenBLAS (weak symbols:
// absent with another BLAS).
extern "C" void openblas_set_num_threads(int) __attribute__((weak));
extern "C" void blas_thread_shutdown_() __attribute__((weak));
// OpenBLAS's own start (idempotent): linked statically, its constructor runs after this file's.
extern "C" void gotoblas_init() __attribute__((weak));

// OpenBLAS's kernel choice (weak: absent with another BLAS). gotoblas_dynamic_init and _quit are
// what OpenBLAS's own constructor runs in its run-time dispatching ("DYNAMIC_ARCH") builds.
extern "C" char* openblas_get_corename() __attribute__((weak));
extern "C" void gotoblas_dynamic_init() __attribute__((weak));
extern "C" void gotoblas_dynamic_quit() __attribute__((weak));

namespace leverarm::solve {

namespace {

// One BLAS thread: a threaded dgemm sums in an order that depends on the thread count, so the
// last digits of every result would too (the same input gives byte-identical output on any
// machine setting). A second thread gains about 10 % at order 2 000 and keeps a core spinning.
//
// And kernels for the processor: Debian 12's OpenBLAS (0.3.21) chooses its kernels by CPU model
// and falls back to its SSE3 ones ("Prescott") for a model newer than itself, such as this
// project's Xeon (family 6, model 207). There a Cholesky and inverse of order 2 000 take several
// times longer than with the AVX-512 kernels it has (docs/performance.md). OpenBLAS reads
// OPENBLAS_CORETYPE in its constructor, before main, so the choice is made again here, once,
// before the first BLAS call: only on that fallback, only when the user did not choose, and
// only for kernels whose instructions the processor and the kernel (xgetbv) support.
[[maybe_unused]] void blas_kernels_for_this_processor() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (!openblas_get_corename || !gotoblas_dynamic_init || !gotoblas_dynamic_quit) return;
  if (std::getenv("OPENBLAS_CORETYPE") != nullptr) return;
  if (std::string_view(openblas_get_corename()) != "Prescott") return;
  char const* core = nullptr;
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl")) {
    core = "SkylakeX";
  } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    core = "Haswell";
  }
  if (core == nullptr) return;
  setenv("OPENBLAS_CORETYPE", core, 0);  // NOLINT(concurrency-mt-unsafe): once, before any BLAS call
  gotoblas_dynamic_quit();
  gotoblas_dynamic_init();
  unsetenv("OPENBLAS_CORETYPE");  // NOLINT(concurrency-mt-unsafe): leave the environment as it was
#endif
}

#ifdef LEVERARM_HAVE_LAPACKE
// OpenBLAS starts its worker threads when it loads, and each spins (sched_yield) for a while
// waiting for work, which never comes since the solver calls the BLAS on one thread (below):
// at 200 stations they take 9 % of the process's samples and the second core from the
// program's own threads. Stopped at program start, before main; a threaded call would start
// them again. Linked statically, OpenBLAS has not started yet when this runs (constructors run
// in link order): it is started first, and its own constructor then finds it started.
struct StopBlasWorkers {
  StopBlasWorkers() {
    if (gotoblas_init) gotoblas_init();
    if (openblas_set_num_threads) openblas_set_num_threads(1);
    if (blas_thread_shutdown_) blas_thread_shutdown_();
  }
};
StopBlasWorkers const stop_blas_workers;
#endif

[[maybe_unused]] void prepare_blas() {
  // The thread count was set at start (StopBlasWorkers): setting it again after the workers
  // stopped would start one (OpenBLAS 0.3.21 counts the workers it has from zero then).
  static bool const once = [] {
    blas_kernels_for_this_processor();
    return true;
  }();
  (void)once;
}

// Below this order Eigen's Cholesky and inverse are as fast as LAPACK's (docs/performance.md),
// without its threads.
[[maybe_unused]] constexpr Eigen::Index kLapackFrom = 96;
// Up to this order (two stations) the inverse is formed by plain loops (take_inverse).
constexpr Eigen::Index kPlainInverseUpTo = 8;
}  // namespace

std::unique_ptr<LinearSolver> make_linear_solver(ReducedPattern const& pattern) {
  if (pattern.sparse) return std::make_unique<SparseCholesky>();
  return std::make_unique<DenseCholesky>();
}

bool DenseCholesky::factorize(ReducedMatrix S, double min_pivot) {
  LEVERARM_ASSERT(!S.sparse(), "a dense solver for a dense matrix");
  L_ = std::move(S.dense_storage());
  auto const m = L_.rows();
  smallest_pivot_ = 1.0;
  if (m == 0) return true;
  bool ok = true;
#ifdef LEVERARM_HAVE_LAPACKE
  if (m >= kLapackFrom) {
    prepare_blas();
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

Eigen::MatrixXd DenseCholesky::solve(Eigen::MatrixXd const& B) const {
  if (B.cols() == 1) {  // a step: Eigen's vector substitution, not its blocked matrix one
    Eigen::VectorXd x = B.col(0);
    L_.triangularView<Eigen::Lower>().solveInPlace(x);
    L_.triangularView<Eigen::Lower>().transpose().solveInPlace(x);
    return x;
  }
  Eigen::MatrixXd X = L_.triangularView<Eigen::Lower>().solve(B);
  L_.triangularView<Eigen::Lower>().transpose().solveInPlace(X);
  return X;
}

ReducedInverse DenseCholesky::take_inverse(Eigen::VectorXd const& scale) {
  auto const m = L_.rows();
#ifdef LEVERARM_HAVE_LAPACKE
  if (m >= kLapackFrom) {
    Eigen::MatrixXd inv = std::move(L_);
    LAPACKE_dpotri(LAPACK_COL_MAJOR, 'L', static_cast<lapack_int>(m), inv.data(), static_cast<lapack_int>(m));
    inv.triangularView<Eigen::StrictlyUpper>() = inv.transpose();
    inv.array().colwise() *= scale.array();  // D inv D in place
    inv.array().rowwise() *= scale.transpose().array();
    return ReducedInverse(std::move(inv));
  }
#endif
  if (m <= kPlainInverseUpTo) {
    // (L Lᵀ)⁻¹ = L⁻ᵀ L⁻¹ by plain loops: at the order of a station or two, Eigen's blocked
    // triangular solve and rank update cost several times their hundred flops.
    Eigen::MatrixXd Linv = Eigen::MatrixXd::Zero(m, m);
    for (Eigen::Index j = 0; j < m; ++j) {
      Linv(j, j) = 1.0 / L_(j, j);
      for (Eigen::Index i = j + 1; i < m; ++i) {
        double s = 0.0;
        for (Eigen::Index k = j; k < i; ++k) s += L_(i, k) * Linv(k, j);
        Linv(i, j) = -s / L_(i, i);
      }
    }
    Eigen::MatrixXd inv(m, m);
    for (Eigen::Index b = 0; b < m; ++b) {
      for (Eigen::Index a = b; a < m; ++a) {
        double s = 0.0;
        for (Eigen::Index k = a; k < m; ++k) s += Linv(k, a) * Linv(k, b);
        inv(a, b) = inv(b, a) = s;
      }
    }
    for (Eigen::Index b = 0; b < m; ++b)
      for (Eigen::Index a = 0; a < m; ++a) inv(a, b) = scale[a] * inv(a, b) * scale[b];
    return ReducedInverse(std::move(inv));
  }
  // (L Lᵀ)⁻¹ = L⁻ᵀ L⁻¹: one triangular inverse and one symmetric product (≈ 2m³/3 flops).
  Eigen::MatrixXd Linv = Eigen::MatrixXd::Identity(m, m);
  L_.triangularView<Eigen::Lower>().solveInPlace(Linv);
  Eigen::MatrixXd inv = Eigen::MatrixXd::Zero(m, m);
  inv.selfadjointView<Eigen::Lower>().rankUpdate(Linv.transpose());
  inv.triangularView<Eigen::StrictlyUpper>() = inv.transpose();
  return ReducedInverse(scale.asDiagonal() * inv * scale.asDiagonal());
}

namespace {

// X = S̃⁻¹ B for S̃ = Pᵀ L Lᵀ P in the logical layout, rows scaled by `scale` before and after
// (then X = D (D S D)⁻¹ D B); an empty scale is 1.
Eigen::MatrixXd permuted_solve(Eigen::SparseMatrix<double> const& L, ReducedPattern const& pattern,
                               Eigen::MatrixXd const& B, Eigen::VectorXd const& scale) {
  Eigen::MatrixXd Bp(B.rows(), B.cols());
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    Bp.row(pattern.permuted_scalar[i]) = scale.size() ? (scale[i] * B.row(i)).eval() : B.row(i).eval();
  L.triangularView<Eigen::Lower>().solveInPlace(Bp);
  L.transpose().triangularView<Eigen::Upper>().solveInPlace(Bp);
  Eigen::MatrixXd X(B.rows(), B.cols());
  for (Eigen::Index i = 0; i < B.rows(); ++i)
    X.row(i) = scale.size() ? (scale[i] * Bp.row(pattern.permuted_scalar[i])).eval()
                            : Bp.row(pattern.permuted_scalar[i]).eval();
  return X;
}

// Takahashi's recurrences (Eq. M21d): Z = L⁻ᵀL⁻¹ on the pattern of L, column by column from the
// last: Z_ij = −(1/L_jj) Σ_k Z_ik L_kj, Z_jj = 1/L_jj² − (1/L_jj) Σ_k Z_kj L_kj over k ∈ struct(j).
// Every Z_ik needed lies in the pattern, since the factor's graph is chordal (i, k ∈ struct(j),
// i > k ⇒ i ∈ struct(k)); one merge along column k finds them.
Eigen::SparseMatrix<double> selected_inverse(Eigen::SparseMatrix<double> const& L) {
  Eigen::SparseMatrix<double> Z = L;
  int const* outer = L.outerIndexPtr();
  int const* inner = L.innerIndexPtr();
  double const* l = L.valuePtr();
  double* z = Z.valuePtr();
  std::vector<double> s;
  for (Eigen::Index j = L.cols() - 1; j >= 0; --j) {
    int const p0 = outer[j];  // the diagonal comes first in each column
    int const len = outer[j + 1] - p0 - 1;
    double const ljj = l[p0];
    s.assign(static_cast<std::size_t>(len), 0.0);
    for (int b = 0; b < len; ++b) {
      int const k = inner[p0 + 1 + b];
      double const lb = l[p0 + 1 + b];
      int q = outer[k];
      int const q_end = outer[k + 1];
      for (int a = b; a < len; ++a) {
        int const i = inner[p0 + 1 + a];
        while (q < q_end && inner[q] < i) ++q;
        LEVERARM_ASSERT(q < q_end && inner[q] == i, "the factor's pattern is chordal");
        s[static_cast<std::size_t>(a)] += z[q] * lb;
        if (a != b) s[static_cast<std::size_t>(b)] += z[q] * l[p0 + 1 + a];
      }
    }
    double diagonal = 1.0 / (ljj * ljj);
    for (int a = 0; a < len; ++a) {
      z[p0 + 1 + a] = -s[static_cast<std::size_t>(a)] / ljj;
      diagonal -= z[p0 + 1 + a] * l[p0 + 1 + a] / ljj;
    }
    z[p0] = diagonal;
  }
  return Z;
}

}  // namespace

bool SparseCholesky::factorize(ReducedMatrix S, double min_pivot) {
  LEVERARM_ASSERT(S.sparse(), "a sparse solver for a sparse matrix");
  pattern_ = S.pattern();
  smallest_pivot_ = 1.0;
  if (S.rows() == 0) return true;
  llt_.compute(S.sparse_storage());
  if (llt_.info() != Eigen::Success) {
    smallest_pivot_ = 0.0;
    return false;
  }
  auto const& L = llt_.matrixL().nestedExpression();
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < L.cols(); ++j) {
    double const d = L.valuePtr()[L.outerIndexPtr()[j]];
    smallest = std::min(smallest, d * d);
  }
  smallest_pivot_ = smallest;
  return smallest_pivot_ >= min_pivot;
}

Eigen::MatrixXd SparseCholesky::solve(Eigen::MatrixXd const& B) const {
  return permuted_solve(llt_.matrixL().nestedExpression(), *pattern_, B, Eigen::VectorXd());
}

ReducedInverse SparseCholesky::take_inverse(Eigen::VectorXd const& scale) {
  return ReducedInverse(pattern_, llt_.matrixL().nestedExpression(), scale);
}

ReducedInverse::ReducedInverse(Eigen::MatrixXd Q) : Q_(std::move(Q)) {}

ReducedInverse::ReducedInverse(std::shared_ptr<ReducedPattern const> pattern, Eigen::SparseMatrix<double> L,
                               Eigen::VectorXd scale)
    : pattern_(std::move(pattern)), scale_(std::move(scale)) {
  L_.swap(L);  // Eigen 3.4's SparseMatrix has no move constructor
  Z_ = selected_inverse(L_);
}

std::optional<Eigen::Index> ReducedInverse::position(Eigen::Index i, Eigen::Index j) const {
  Eigen::Index const pi = pattern_->permuted_scalar[i], pj = pattern_->permuted_scalar[j];
  Eigen::Index const r = std::max(pi, pj), c = std::min(pi, pj);  // the lower triangle holds Z
  int const* first = Z_.innerIndexPtr() + Z_.outerIndexPtr()[c];
  int const* last = Z_.innerIndexPtr() + Z_.outerIndexPtr()[c + 1];
  int const* it = std::lower_bound(first, last, static_cast<int>(r));
  if (it == last || *it != r) return std::nullopt;
  return it - Z_.innerIndexPtr();
}

double ReducedInverse::selected(Eigen::Index i, Eigen::Index j) const {
  auto const at = position(i, j);
  LEVERARM_ASSERT(at.has_value(), "Q_ss outside the factor's pattern");
  return scale_[i] * Z_.valuePtr()[*at] * scale_[j];
}

Eigen::MatrixXd ReducedInverse::block(Eigen::Index row, Eigen::Index col, int rows, int cols) const {
  if (!pattern_) return Q_.block(row, col, rows, cols);
  Eigen::MatrixXd out(rows, cols);
  // The pattern is block-dense: one scalar tells whether the whole block is in it.
  if (position(row, col)) {
    for (int j = 0; j < cols; ++j)
      for (int i = 0; i < rows; ++i) out(i, j) = selected(row + i, col + j);
    return out;
  }
  return combination({{row, rows}}, Eigen::MatrixXd::Identity(rows, rows)).middleCols(col, cols);
}

Eigen::MatrixXd ReducedInverse::combination(std::vector<std::pair<Eigen::Index, int>> const& segments,
                                            Eigen::MatrixXd const& C) const {
  if (!pattern_) {
    // Q_ss is symmetric: its columns (contiguous) instead of its rows, as column axpys. A
    // general matrix product would pack a segment's m × 4 columns for 3 rows of C each time.
    Eigen::MatrixXd outT = Eigen::MatrixXd::Zero(Q_.rows(), C.rows());
    std::vector<std::ptrdiff_t> cols;
    for (auto const& [first, count] : segments)
      for (int j = 0; j < count; ++j) cols.push_back(first + j);
    LEVERARM_ASSERT(static_cast<Eigen::Index>(cols.size()) == C.cols(), "one coefficient column per column");
    add_column_combination({Q_.data(), Q_.rows(), Q_.rows()}, cols.data(), static_cast<int>(cols.size()),
                           C.data(), 1, C.rows(), static_cast<int>(C.rows()), outT.data(), outT.rows());
    return outT.transpose();
  }
  // (Q_ss B)ᵀ with B = Σ_a E_a C_aᵀ: |C| columns, two triangular solves each.
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(pattern_->dim, C.rows());
  int c = 0;
  for (auto const& [first, count] : segments) {
    B.middleRows(first, count) += C.middleCols(c, count).transpose();
    c += count;
  }
  return permuted_solve(L_, *pattern_, B, scale_).transpose();
}

namespace {

std::vector<Eigen::VectorXd> dense_null_directions(Eigen::MatrixXd const& S, double tolerance) {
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

// Inverse subspace iteration (Eq. M19c): X ← (S̃ + δI)⁻¹ X, orthonormalized, amplifies the null
// space of S̃ by 1/δ against 1/(λ + δ) for every other eigenvalue λ; Rayleigh–Ritz then gives
// the directions with xᵀS̃x below the tolerance. The block grows until one Ritz value is above
// it (so every null direction is in the block).
std::vector<Eigen::VectorXd> sparse_null_directions(ReducedMatrix const& S, double tolerance) {
  auto const m = S.rows();
  ReducedPattern const& pattern = *S.pattern();
  // δ at the rank tolerance: the shifted matrix is positive definite, and each iteration shrinks
  // a direction with λ ≥ 100δ by 100 against the null space.
  double const delta = tolerance;
  Eigen::SparseMatrix<double> A = S.sparse_storage();
  for (Eigen::Index j = 0; j < m; ++j) A.coeffRef(j, j) += delta;
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::NaturalOrdering<int>> const llt(A);
  std::vector<Eigen::VectorXd> out;
  if (llt.info() != Eigen::Success) return out;
  auto const& L = llt.matrixL().nestedExpression();
  // Deterministic start: the same file gives the same directions.
  std::mt19937 rng(20221214);
  std::normal_distribution<double> normal;
  constexpr int kIterations = 4;
  for (Eigen::Index b = std::min<Eigen::Index>(8, m);; b = std::min<Eigen::Index>(2 * b, m)) {
    Eigen::MatrixXd X = Eigen::MatrixXd::NullaryExpr(m, b, [&] { return normal(rng); });
    for (int it = 0; it < kIterations; ++it) {
      X = permuted_solve(L, pattern, X, Eigen::VectorXd());
      Eigen::HouseholderQR<Eigen::MatrixXd> const qr(X);
      X = qr.householderQ() * Eigen::MatrixXd::Identity(m, b);
    }
    // S̃ X in the logical layout, from the permuted lower triangle.
    Eigen::MatrixXd Xp(m, b);
    for (Eigen::Index i = 0; i < m; ++i) Xp.row(pattern.permuted_scalar[i]) = X.row(i);
    Eigen::MatrixXd const SXp = S.sparse_storage().selfadjointView<Eigen::Lower>() * Xp;
    Eigen::MatrixXd SX(m, b);
    for (Eigen::Index i = 0; i < m; ++i) SX.row(i) = SXp.row(pattern.permuted_scalar[i]);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> const ritz(X.transpose() * SX);
    Eigen::Index const below = (ritz.eigenvalues().array() < tolerance).count();
    if (below < b || b == m) {
      Eigen::MatrixXd const V = X * ritz.eigenvectors().leftCols(below);
      for (Eigen::Index k = 0; k < below; ++k) out.push_back(V.col(k));
      return out;
    }
  }
}

}  // namespace

std::vector<Eigen::VectorXd> null_directions(ReducedMatrix const& S, double tolerance) {
  if (S.sparse()) return sparse_null_directions(S, tolerance);
  return dense_null_directions(S.to_dense(), tolerance);
}

}  // namespace leverarm::solve
