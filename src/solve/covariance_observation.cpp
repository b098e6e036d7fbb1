/// @file
/// The cofactor a_i Qxx a_iᵀ of an adjusted observation (Eq. M29) from the covariance's cached
/// blocks, and in the eliminated point's own form where that sum cancels (Eqs. M21b, M29a).
#include <array>
#include <cmath>
#include <utility>

#include "covariance_impl.hpp"

namespace leverarm::solve {

namespace {

// aᵀ Q a for one parameter block of D parameters: a read with a stride (a row of a column-major
// Jacobian block), Q a column-major block with leading dimension ld. D is fixed per instance, so
// the loops unroll (Covariance::observation, per observation and variance-component iteration).
template <int D>
double quadratic_form(double const* a, Eigen::Index stride, double const* Q, Eigen::Index ld) {
  double q = 0.0;
  for (int c = 0; c < D; ++c) {
    double const* const column = Q + c * ld;
    double s = 0.0;
    for (int d = 0; d < D; ++d) s += a[d * stride] * column[d];
    q += a[c * stride] * s;
  }
  return q;
}
template <std::size_t... D>
constexpr auto quadratic_form_table(std::index_sequence<D...> /*sizes*/) {
  return std::array<double (*)(double const*, Eigen::Index, double const*, Eigen::Index), sizeof...(D)>{
      &quadratic_form<static_cast<int>(D)>...};
}
constexpr auto kQuadratic = quadratic_form_table(std::make_index_sequence<model::kMaxBlockDim + 1>{});

}  // namespace

double Covariance::Impl::observation(model::Linearization const& lin, std::size_t i) const {
  // Σ_{t,u} a_t Q(t, u) a_uᵀ over the blocks row i touches (Eq. M29), from the cached blocks:
  // Q_pp (M21b), Q(p, loc_p) (M21c) and Q_ss (M21a). No allocation: this runs per observation.
  std::uint32_t const k = block_of_row_[i];
  auto const& ob = blocks_[k];
  auto const r = static_cast<Eigen::Index>(i - ob.first_row);
  if (Eigen::MatrixXd const* Q = whole()) {
    if (ob.touched == 1) {  // a polar row to a fixed marker: its station's block alone, unrolled
      auto const& J = lin.J[k][0];
      Eigen::Index const ld = Q->rows();
      auto const o = first_parameter(ob.parameter_blocks[0]);
      return kQuadratic[static_cast<std::size_t>(J.cols())](J.data() + r, J.rows(), Q->data() + o * ld + o,
                                                            ld);
    }
    return checked(lin, k, r, row_sum_over_whole(*Q, lin, k, r));
  }
  return checked(lin, k, r, row_sum_over_blocks(lin, k, r));
}

int Covariance::Impl::eliminated_point(model::ObservationBlock const& ob) const {
  int e = -1;
  for (std::uint32_t b : touched_blocks(ob)) {
    int const idx = elimination_->eliminated_index[b];
    if (idx >= 0) e = idx;
  }
  return e;
}

double Covariance::Impl::checked(model::Linearization const& lin, std::uint32_t k, Eigen::Index r,
                                 RowSum const& sum) const {
  // Eq. M29a: when the sum's terms exceed its value this many times, it has lost too many digits
  // (a target 20″ from the zenith: its direction's terms are 3e11 times its value, and its
  // redundancy, zero, comes out 2e-5). The point's own form (M21b) then forms the difference first.
  constexpr double kCancellation = 1e4;
  if (sum.magnitude <= kCancellation * std::abs(sum.q)) return sum.q;
  int const e = eliminated_point(blocks_[k]);
  return e >= 0 ? point_row(lin, k, r, static_cast<std::size_t>(e)) : sum.q;
}

Covariance::Impl::RowSum Covariance::Impl::row_sum_over_whole(Eigen::MatrixXd const& Q,
                                                              model::Linearization const& lin,
                                                              std::uint32_t k, Eigen::Index r) const {
  // Σ_{t,u} a_t Q(t, u) a_uᵀ with each touched block's parameters contiguous in Q: plain loops
  // over at most 4 × 4 entries a pair, the row's entries read in place (stride: J's rows).
  auto const& ob = blocks_[k];
  Eigen::Index const ld = Q.rows();
  RowSum sum;
  for (std::size_t t = 0; t < touched_count(ob); ++t) {
    auto const& Jt = lin.J[k][t];
    double const* const a_t = Jt.data() + r;
    Eigen::Index const st = Jt.rows(), dt = Jt.cols();
    auto const ot = first_parameter(ob.parameter_blocks[t]);
    for (std::size_t u = 0; u < touched_count(ob); ++u) {
      auto const& Ju = lin.J[k][u];
      double const* const a_u = Ju.data() + r;
      Eigen::Index const su = Ju.rows();
      auto const ou = first_parameter(ob.parameter_blocks[u]);
      for (Eigen::Index c = 0; c < Ju.cols(); ++c) {
        double const* const column = Q.data() + (ou + c) * ld + ot;
        double s = 0.0;
        for (Eigen::Index d = 0; d < dt; ++d) s += a_t[d * st] * column[d];
        sum.q += s * a_u[c * su];
        sum.magnitude += std::abs(s * a_u[c * su]);
      }
    }
  }
  return sum;
}

Covariance::Impl::RowSum Covariance::Impl::row_sum_over_blocks(model::Linearization const& lin,
                                                               std::uint32_t k, Eigen::Index r) const {
  auto const& ob = blocks_[k];
  int const e = eliminated_point(ob);
  RowSum sum;
  for (std::size_t t = 0; t < touched_count(ob); ++t) {
    std::uint32_t const bt = ob.parameter_blocks[t];
    auto const& Jt = lin.J[k][t];
    auto const ot = elimination_->reduced_offset[bt];
    if (!ot) {  // the eliminated point itself
      auto const ee = static_cast<std::size_t>(e);
      sum.add((Jt.row(r) * Qpp_[ee]).dot(Jt.row(r)));
      auto const& el = elimination_->eliminated[ee];
      for (std::size_t u = 0; u < touched_count(ob); ++u) {
        std::uint32_t const bu = ob.parameter_blocks[u];
        if (bu == bt) continue;
        auto const& Ju = lin.J[k][u];
        int const col = *el.column(bu);
        sum.add(2.0 * (Jt.row(r) * Qps_[ee].middleCols(col, Ju.cols())).dot(Ju.row(r)));
      }
      continue;
    }
    for (std::size_t u = 0; u < touched_count(ob); ++u) {
      auto const ou = elimination_->reduced_offset[ob.parameter_blocks[u]];
      if (!ou) continue;
      auto const& Ju = lin.J[k][u];
      for (Eigen::Index a = 0; a < Jt.cols(); ++a) {
        for (Eigen::Index b = 0; b < Ju.cols(); ++b) sum.add(Jt(r, a) * Qss_.at(*ot + a, *ou + b) * Ju(r, b));
      }
    }
  }
  return sum;
}

double Covariance::Impl::point_row(model::Linearization const& lin, std::uint32_t k, Eigen::Index r,
                                   std::size_t e) const {
  // Eq. M21b: a x = a_p R⁺ y + g x_loc, g = a_loc − a_p K, with y and x_loc independent, so
  // a Q aᵀ = |a_p R⁺|² + g Q_loc gᵀ. g is formed before any product with Q: where the point
  // absorbs the row (a target seen from one station), g vanishes instead of cancelling in Q's sums.
  auto const& ob = blocks_[k];
  auto const& el = elimination_->eliminated[e];
  Eigen::RowVector3d a_p = Eigen::RowVector3d::Zero();
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(el.local_dim);
  for (std::size_t t = 0; t < touched_count(ob); ++t) {
    std::uint32_t const bt = ob.parameter_blocks[t];
    auto const& J = lin.J[k][t];
    if (bt == el.parameter_block) {
      a_p = J.row(r);
    } else {
      g.segment(*el.column(bt), J.cols()) += J.row(r);
    }
  }
  g -= a_p * K_[e];
  double q = (a_p * Rpinv_[e]).squaredNorm();
  for (std::size_t a = 0; a < el.reduced_blocks.size(); ++a) {
    int const da = parameter_blocks_[el.reduced_blocks[a]].dim;
    auto const ra = *elimination_->reduced_offset[el.reduced_blocks[a]];
    for (std::size_t b = 0; b < el.reduced_blocks.size(); ++b) {
      int const db = parameter_blocks_[el.reduced_blocks[b]].dim;
      auto const rb = *elimination_->reduced_offset[el.reduced_blocks[b]];
      q += g.segment(el.local_offset[a], da) * Qss_.block(ra, rb, da, db) *
           g.segment(el.local_offset[b], db).transpose();
    }
  }
  return q;
}

}  // namespace leverarm::solve
