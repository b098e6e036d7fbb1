/// @file
/// The elimination of one point (Eq. M18a) in the variant its rows call for: the explicit Schur
/// complement of a well-conditioned point (Eq. M18a'), batched with its neighbours; the normal
/// form with second-order terms (Eq. M19''); the QR of all its columns for an unevenly
/// determined one (Eq. M18a).
#include "point_eliminator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <utility>

namespace leverarm::solve {

namespace {

// Householder triangularization in place (Golub & Van Loan, Alg. 5.2.1): M becomes Qᵀ M, zero
// below its diagonal. Unblocked: a point's rows are a few to a few dozen, its columns 4 to 20,
// where Eigen's blocked HouseholderQR spends more on setting up than on the arithmetic.
void triangularize(Eigen::Ref<Eigen::MatrixXd> M) {
  Eigen::Index const rows = M.rows(), cols = M.cols();
  for (Eigen::Index j = 0; j < std::min(rows, cols); ++j) {
    Eigen::Index const below = rows - j - 1;
    auto x = M.col(j).tail(rows - j);
    double const norm = x.norm();
    if (norm == 0.0) continue;
    // v = x − α e1 with α = −sign(x0)·‖x‖ (no cancellation); vᵀv = 2‖x‖(‖x‖ + |x0|).
    double const alpha = x[0] > 0.0 ? -norm : norm;
    double const v0 = x[0] - alpha;
    double const vtv = 2.0 * norm * (norm + std::abs(x[0]));
    for (Eigen::Index k = j + 1; k < cols; ++k) {
      auto c = M.col(k).tail(rows - j);
      double const f = 2.0 * (v0 * c[0] + x.tail(below).dot(c.tail(below))) / vtv;
      c[0] -= f * v0;
      c.tail(below) -= f * x.tail(below);
    }
    x[0] = alpha;
    x.tail(below).setZero();
  }
}

// Adds G and g (local columns, mapped to the reduced system by `segments`) to S and the rhs.
template <typename Gram, typename Vector>
void add_local(NormalEquations& ne, Gram const& G, Vector const& g, Segments const& segments) {
  auto add = [&](auto const& runs) {
    int li = 0;
    for (auto const& [oi, di] : runs) {
      int lj = 0;
      for (auto const& [oj, dj] : runs) {
        ne.S.add(oi, oj, G.block(li, lj, di, dj));
        lj += dj;
      }
      ne.rhs.segment(oi, di) += g.segment(li, di);
      li += di;
    }
  };
  if (ne.S.sparse()) {
    add(segments);
  } else {
    add(adjacent_runs(segments));
  }
}

// Local columns up to this many (three stations) have their Gram matrix in place, not on the heap.
constexpr Eigen::Index kLocalInPlace = 12;

// Adds Bᵀ B (B: rows × local columns, mapped to the reduced system by `segments`) and Bᵀ b,
// both times sign.
void add_gram(NormalEquations& ne, Eigen::Ref<Eigen::MatrixXd const> const& B,
              Eigen::Ref<Eigen::VectorXd const> const& b, Segments const& segments, double sign = 1.0) {
  if (B.cols() <= kLocalInPlace) {
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kLocalInPlace, kLocalInPlace>;
    Small const G = sign * (B.transpose() * B);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kLocalInPlace, 1> const g = sign * (B.transpose() * b);
    add_local(ne, G, g, segments);
  } else {
    Eigen::MatrixXd const G = sign * (B.transpose() * B);
    Eigen::VectorXd const g = sign * (B.transpose() * b);
    add_local(ne, G, g, segments);
  }
}

// Whether the upper-triangular R has a condition number up to kExplicitSchurCondition, from the
// eigenvalues of RᵀR in closed form: a Jacobi SVD, per point and build, costs ten times more.
// Their error, ≈ ε·λ_max, is 1e-10 of λ_min at the bound (cond² = 1e6), and either side of the
// bound is a valid elimination (Eq. M18a or M18a').
bool well_conditioned(Eigen::Matrix3d const& R) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(R.transpose() * R, Eigen::EigenvaluesOnly);
  Eigen::Vector3d const& l = eig.eigenvalues();  // increasing
  return l[0] > 0.0 && l[2] <= kExplicitSchurCondition * kExplicitSchurCondition * l[0];
}

}  // namespace

void SchurBatch::add(PointFactor const& pf, Segments& segments, int local_dim, NormalEquations& ne) {
  if (rows_ > 0 && (segments_ != segments || rows_ + 3 > kBatchRows)) flush(ne);
  if (rows_ == 0) {
    segments_ = std::move(segments);
    only_ = &pf;
    rows_ = 3;
    return;
  }
  if (only_) {  // a second point: the first is copied in
    B_.resize(kBatchRows, local_dim);
    y_.resize(kBatchRows);
    B_.topRows<3>() = only_->R_ps;
    y_.head<3>() = only_->y;
    only_ = nullptr;
  }
  B_.middleRows(rows_, 3) = pf.R_ps;
  y_.segment<3>(rows_) = pf.y;
  rows_ += 3;
}

void SchurBatch::flush(NormalEquations& ne) {
  if (rows_ == 0) return;
  if (only_) {
    add_gram(ne, only_->R_ps, only_->y, segments_, -1.0);
  } else {
    add_gram(ne, B_.topRows(rows_), y_.head(rows_), segments_, -1.0);
  }
  rows_ = 0;
  only_ = nullptr;
}

void PointEliminator::eliminate(std::size_t e) {
  auto const& el = elimination_.eliminated[e];
  int rows = 0;
  for (std::uint32_t k : el.observation_blocks) rows += oblocks_[k].rows;
  int const damping_rows = damping_ > 0.0 ? 3 : 0;
  PointFactor& pf = ne_.points[e];
  Eigen::MatrixXd const Mp = point_rows(el, rows, damping_rows, pf);
  // [A_p | b] = Q [R_pp y; 0 ·].
  Eigen::MatrixXd triangle = Mp;
  triangularize(triangle);
  Eigen::Index const kp = std::min<Eigen::Index>(Mp.rows(), 4);
  Eigen::Matrix4d Tp = Eigen::Matrix4d::Zero();
  Tp.topRows(kp) = triangle.topRows(kp).triangularView<Eigen::Upper>();
  Eigen::Matrix3d const R_pp = Tp.topLeftCorner<3, 3>();
  Segments segments;
  for (std::uint32_t b : el.reduced_blocks)
    segments.emplace_back(*elimination_.reduced_offset[b], pblocks_[b].dim);

  bool const point_curved = std::any_of(el.observation_blocks.begin(), el.observation_blocks.end(),
                                        [&](std::uint32_t k) { return curved_.count(k) > 0; });
  if (!point_curved && !well_conditioned(R_pp)) {
    by_qr(el, Mp, rows, damping_rows, segments, pf);
    return;
  }
  Eigen::MatrixXd F = cross_products(el, Mp);
  for (std::uint32_t k : el.observation_blocks) reduced_rows_.add(k, el.parameter_block);
  if (point_curved) {
    newton(el, R_pp, Tp, std::move(F), segments, pf);
  } else {
    explicit_schur(el, R_pp, Tp, F, segments, pf);
  }
}

Eigen::MatrixXd PointEliminator::point_rows(Elimination::Eliminated const& el, int rows, int damping_rows,
                                            PointFactor& pf) const {
  Eigen::MatrixXd Mp = Eigen::MatrixXd::Zero(rows + damping_rows, 4);
  int r0 = 0;
  for (std::uint32_t k : el.observation_blocks) {
    auto const& ob = oblocks_[k];
    for (std::size_t t = 0; t < touched_count(ob); ++t) {
      if (ob.parameter_blocks[t] == el.parameter_block) Mp.block(r0, 0, ob.rows, 3) = lin_.J[k][t];
    }
    for (int r = 0; r < ob.rows; ++r) {
      auto const i = static_cast<Eigen::Index>(ob.first_row) + r;
      Mp.row(r0 + r).head<3>() *= root_w_[i];
      Mp(r0 + r, 3) = -root_w_[i] * v_[i];
    }
    r0 += ob.rows;
  }
  pf.column_norm = Mp.topLeftCorner(rows, 3).colwise().norm().transpose();
  if (damping_rows) {
    for (int j = 0; j < 3; ++j) Mp(rows + j, j) = std::sqrt(damping_) * pf.column_norm[j];
  }
  return Mp;
}

Eigen::MatrixXd PointEliminator::cross_products(Elimination::Eliminated const& el,
                                                Eigen::MatrixXd const& Mp) const {
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(3, el.local_dim);
  int r0 = 0;
  for (std::uint32_t k : el.observation_blocks) {
    auto const& ob = oblocks_[k];
    for (std::size_t t = 0; t < touched_count(ob); ++t) {
      std::uint32_t const pb = ob.parameter_blocks[t];
      if (pb == el.parameter_block) continue;
      int const col = *el.column(pb);
      auto const& J = lin_.J[k][t];
      for (int r = 0; r < ob.rows; ++r) {
        // Mp's point columns are whitened already; J is not.
        double const root = root_w_[static_cast<Eigen::Index>(ob.first_row) + r];
        F.middleCols(col, J.cols()).noalias() += Mp.row(r0 + r).head<3>().transpose() * (root * J.row(r));
      }
    }
    r0 += ob.rows;
  }
  return F;
}

// A well-conditioned point (Eq. M18a'): R_ps = R_pp⁻ᵀ A_pᵀA_loc, S_loc += A_locᵀA_loc − R_psᵀR_ps.
// Its cancellation is ≈ ε·cond(R_pp)² ≤ 1e-10.
void PointEliminator::explicit_schur(Elimination::Eliminated const& el, Eigen::Matrix3d const& R_pp,
                                     Eigen::Matrix4d const& Tp, Eigen::MatrixXd const& F, Segments& segments,
                                     PointFactor& pf) {
  // A point seen by no station (a marker known only from its drawing) has no local columns;
  // Eigen's triangular solve must not be handed an empty right-hand side.
  pf.R_ps = el.local_dim > 0 ? Eigen::MatrixXd(R_pp.transpose().triangularView<Eigen::Lower>().solve(F))
                             : Eigen::MatrixXd(3, 0);
  pf.y = Tp.block<3, 1>(0, 3);
  pf.R_pinv = R_pp.triangularView<Eigen::Upper>().solve(Eigen::Matrix3d::Identity());
  if (el.local_dim == 0) return;
  batch_.add(pf, segments, el.local_dim, ne_);
}

// Newton (Eq. M19''): N_pp, N_p,loc and S_loc get the second-order terms; the point is eliminated
// in normal form, S_loc −= N_loc,p N_pp⁻¹ N_p,loc, held in PointFactor's R⁺, y and R_ps.
void PointEliminator::newton(Elimination::Eliminated const& el, Eigen::Matrix3d const& R_pp,
                             Eigen::Matrix4d const& Tp, Eigen::MatrixXd F, Segments const& segments,
                             PointFactor& pf) {
  Eigen::Matrix3d N_pp = R_pp.transpose() * R_pp;
  Eigen::Vector3d const g_p = R_pp.transpose() * Tp.block<3, 1>(0, 3);
  for (std::uint32_t k : el.observation_blocks) {
    auto const it = curved_.find(k);
    if (it == curved_.end()) continue;
    auto const& ob = oblocks_[k];
    for (Curvature const* c : it->second) {
      for (std::size_t t = 0; t < touched_count(ob); ++t) {
        std::uint32_t const bt = ob.parameter_blocks[t];
        for (std::size_t u = 0; u < touched_count(ob); ++u) {
          std::uint32_t const bu = ob.parameter_blocks[u];
          auto const Hb = c->H.block(stacked_offset(pblocks_, ob, t), stacked_offset(pblocks_, ob, u),
                                     pblocks_[bt].dim, pblocks_[bu].dim);
          if (bt == el.parameter_block && bu == el.parameter_block) {
            N_pp += Hb;
          } else if (bt == el.parameter_block) {
            F.middleCols(*el.column(bu), pblocks_[bu].dim) += Hb;
          } else if (bu != el.parameter_block) {
            ne_.S.add(*elimination_.reduced_offset[bt], *elimination_.reduced_offset[bu], Hb);
          }
        }
      }
    }
  }
  Eigen::LLT<Eigen::Matrix3d> const llt(N_pp);
  if (llt.info() != Eigen::Success || llt.matrixLLT().diagonal().minCoeff() <= 0.0) {
    ne_.positive = false;
    return;
  }
  pf.R_pinv = llt.solve(Eigen::Matrix3d::Identity());
  pf.R_ps = F;
  pf.y = g_p;
  Eigen::MatrixXd const G = F.transpose() * pf.R_pinv * F;
  Eigen::VectorXd const g = F.transpose() * (pf.R_pinv * g_p);
  for (std::size_t a = 0; a < segments.size(); ++a) {
    for (std::size_t b = 0; b < segments.size(); ++b) {
      ne_.S.add(segments[a].first, segments[b].first,
                -G.block(el.local_offset[a], el.local_offset[b], segments[a].second, segments[b].second));
    }
    ne_.rhs.segment(segments[a].first, segments[a].second) -=
        g.segment(el.local_offset[a], segments[a].second);
  }
}

// An unevenly determined point (Eq. M18a): the QR of [A_p | A_loc | b] over its rows keeps full
// precision where forming A_locᵀA_loc − R_psᵀR_ps would cancel.
void PointEliminator::by_qr(Elimination::Eliminated const& el, Eigen::MatrixXd const& Mp, int rows,
                            int damping_rows, Segments const& segments, PointFactor& pf) {
  int const cols = 3 + el.local_dim + 1;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows + damping_rows, cols);
  M.leftCols<3>() = Mp.leftCols<3>();
  M.col(cols - 1) = Mp.col(3);
  int r0 = 0;
  for (std::uint32_t k : el.observation_blocks) {
    auto const& ob = oblocks_[k];
    for (std::size_t t = 0; t < touched_count(ob); ++t) {
      std::uint32_t const pb = ob.parameter_blocks[t];
      if (pb == el.parameter_block) continue;
      int const col = 3 + *el.column(pb);
      auto const& J = lin_.J[k][t];
      for (int r = 0; r < ob.rows; ++r)
        M.block(r0 + r, col, 1, J.cols()) = root_w_[static_cast<Eigen::Index>(ob.first_row) + r] * J.row(r);
    }
    r0 += ob.rows;
  }
  triangularize(M);
  Eigen::Index const k = std::min<Eigen::Index>(M.rows(), cols);
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(std::max<Eigen::Index>(k, 3), cols);
  T.topRows(k) = M.topRows(k).triangularView<Eigen::Upper>();
  Eigen::Matrix3d const R_full = T.topLeftCorner(3, 3);
  Eigen::JacobiSVD<Eigen::Matrix3d> const svd(R_full, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Vector3d const& sv = svd.singularValues();
  Eigen::Matrix3d const &U = svd.matrixU(), &V = svd.matrixV();
  Eigen::MatrixXd const top = U.transpose() * T.topRightCorner(3, cols - 3);  // rotated [R_ps | y]
  pf.R_pinv.setZero();
  for (int j = 0; j < 3; ++j) {
    if (sv[j] > kPointRankTolerance * sv[0] && sv[0] > 0.0) {
      pf.R_pinv += V.col(j) * U.col(j).transpose() / sv[j];
    } else {
      // Not absorbed by the point: that row's information stays with the reduced parameters.
      pf.null_directions.push_back(V.col(j));
      add_gram(ne_, top.row(j).head(el.local_dim), top.row(j).tail<1>(), segments);
    }
  }
  pf.R_ps = T.block(0, 3, 3, el.local_dim);
  pf.y = T.block<3, 1>(0, cols - 1);
  if (T.rows() > 3)
    add_gram(ne_, T.block(3, 3, T.rows() - 3, el.local_dim), T.block(3, cols - 1, T.rows() - 3, 1), segments);
}

}  // namespace leverarm::solve
