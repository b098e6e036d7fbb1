/// @file
/// The covariance of the adjusted parameters (Eq. M21) from the reduced inverse and the point
/// factors: its blocks, rows and products with sparse vectors (Eqs. M21a–M21e), and the whole
/// Qxx of a small problem. The public Covariance forwards to Covariance::Impl.
#include "leverarm/solve/covariance.hpp"

#include <algorithm>
#include <optional>

#include "column_kernel.hpp"
#include "covariance_impl.hpp"

namespace leverarm::solve {

Covariance::Covariance(model::Network const& network, std::shared_ptr<Elimination const> elimination,
                       NormalEquations const& normal, ReducedInverse reduced_inverse)
    : impl_(std::make_unique<Impl const>(network, std::move(elimination), normal,
                                         std::move(reduced_inverse))) {}

Covariance::~Covariance() = default;

std::shared_ptr<Elimination const> const& Covariance::elimination() const { return impl_->elimination(); }

Eigen::MatrixXd Covariance::block(std::size_t a, std::size_t b) const { return impl_->block(a, b); }

double Covariance::quadratic(std::size_t a, Eigen::Ref<Eigen::VectorXd const> const& g_a, std::size_t b,
                             Eigen::Ref<Eigen::VectorXd const> const& g_b) const {
  return impl_->quadratic(a, g_a, b, g_b);
}

Eigen::MatrixXd Covariance::of_parameters(std::size_t first, std::size_t count) const {
  return impl_->of_parameters(first, count);
}

double Covariance::observation(model::Linearization const& lin, std::size_t i) const {
  return impl_->observation(lin, i);
}

Eigen::MatrixXd Covariance::rows_of(std::vector<std::size_t> const& blocks) const {
  return impl_->rows_of(blocks);
}

Eigen::VectorXd Covariance::times(std::span<std::pair<std::uint32_t, model::BlockVector> const> g) const {
  return impl_->times(g);
}

Eigen::MatrixXd Covariance::dense() const { return impl_->dense(); }

Covariance::Impl::Impl(model::Network const& network, std::shared_ptr<Elimination const> elimination,
                       NormalEquations const& normal, ReducedInverse reduced_inverse)
    : parameter_blocks_(network.parameter_blocks()),
      blocks_(network.blocks()),
      elimination_(std::move(elimination)),
      Qss_(std::move(reduced_inverse)) {
  block_of_row_.reserve(network.observations().size());
  for (auto const& o : network.observations()) block_of_row_.push_back(static_cast<std::uint32_t>(o.block));
  std::size_t const count = elimination_->eliminated.size();
  Qpp_.resize(count);
  K_.resize(count);
  Rpinv_.resize(count);
  Qps_.resize(count);
  for (std::size_t e = 0; e < count; ++e) {
    PointFactor const& pf = normal.points[e];
    K_[e] = pf.R_pinv * pf.R_ps;
    Rpinv_[e] = pf.R_pinv;
  }
  // Q_ss over a point's local columns (Eq. M21b), formed once for a run of points seen from the
  // same reduced blocks (targets seen from the same stations), and their Q(p, loc) = −K Q_loc in
  // one product (at 50 stations one 30 × 200 × 200 product instead of ten 3 × 200 × 200).
  for (std::size_t first = 0; first < count;) {
    auto const& el = elimination_->eliminated[first];
    std::size_t last = first + 1;
    while (last < count && elimination_->eliminated[last].reduced_blocks == el.reduced_blocks) ++last;
    // The local columns are the reduced blocks' in order: a run's local offset is the sum of
    // the runs before it.
    Segments segments;
    for (std::uint32_t b : el.reduced_blocks)
      segments.emplace_back(*elimination_->reduced_offset[b], parameter_blocks_[b].dim);
    Segments const runs = Qss_.sparse() ? segments : adjacent_runs(segments);
    Eigen::MatrixXd Q_loc(el.local_dim, el.local_dim);
    int la = 0;
    for (auto const& [ra, da] : runs) {
      int lb = 0;
      for (auto const& [rb, db] : runs) {
        Qss_.copy_block(ra, rb, da, db, Q_loc.block(la, lb, da, db));
        lb += db;
      }
      la += da;
    }
    auto const points = static_cast<Eigen::Index>(last - first);
    Eigen::MatrixXd K(3 * points, el.local_dim);
    for (Eigen::Index k = 0; k < points; ++k)
      K.middleRows<3>(3 * k) = K_[first + static_cast<std::size_t>(k)];
    Eigen::MatrixXd const Qps = -K * Q_loc;
    for (Eigen::Index k = 0; k < points; ++k) {
      std::size_t const e = first + static_cast<std::size_t>(k);
      Qps_[e] = Qps.middleRows<3>(3 * k);
      Qpp_[e] = Rpinv_[e] * Rpinv_[e].transpose() - Qps_[e] * K_[e].transpose();  // R⁺R⁺ᵀ + K Q_loc Kᵀ
    }
    first = last;
  }
  small_ = network.parameter_count() <= kDenseCovarianceUpTo;
}

Eigen::MatrixXd const* Covariance::Impl::whole() const {
  if (!small_) return nullptr;
  std::call_once(whole_once_, [this] {
    if (!Qss_.sparse()) {
      whole_ = whole_from_dense();
      return;
    }
    std::vector<std::size_t> all(parameter_blocks_.size());
    for (std::size_t b = 0; b < all.size(); ++b) all[b] = b;
    whole_ = rows_from_factors(all);  // blocks are laid out in parameter order (Eq. M12)
  });
  return &whole_;
}

Eigen::MatrixXd Covariance::Impl::whole_from_dense() const {
  Eigen::Index u = 0;
  for (auto const& pb : parameter_blocks_) u += pb.dim;
  auto const m = static_cast<Eigen::Index>(elimination_->reduced_dim);
  // Each reduced scalar's parameter (the reduced blocks keep the parameters' order).
  Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1> parameter_of(m);
  for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
    if (auto const ro = elimination_->reduced_offset[b]) {
      for (int c = 0; c < parameter_blocks_[b].dim; ++c) parameter_of[*ro + c] = first_parameter(b) + c;
    }
  }
  Eigen::MatrixXd Q(u, u);
  for (Eigen::Index j = 0; j < m; ++j)  // Eq. M21a
    for (Eigen::Index i = 0; i < m; ++i) Q(parameter_of[i], parameter_of[j]) = Qss_.at(i, j);
  // Eq. M21c: Q(p, s) = −K_p Q_ss(loc_p, :) for every reduced s, and Q(s, p) its transpose.
  std::size_t const count = elimination_->eliminated.size();
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> rows(count);
  for (std::size_t e = 0; e < count; ++e) {
    auto const& el = elimination_->eliminated[e];
    Eigen::Matrix<double, 3, Eigen::Dynamic>& P = rows[e];
    P = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, m);
    for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
      auto const ro = *elimination_->reduced_offset[el.reduced_blocks[k]];
      for (int c = 0; c < parameter_blocks_[el.reduced_blocks[k]].dim; ++c) {
        auto const K_col = K_[e].col(el.local_offset[k] + c);
        for (Eigen::Index r = 0; r < m; ++r) P.col(r) -= K_col * Qss_.at(ro + c, r);
      }
    }
    auto const p0 = first_parameter(el.parameter_block);
    for (Eigen::Index r = 0; r < m; ++r) {
      Eigen::Index const s = parameter_of[r];
      Q.block<3, 1>(p0, s) = P.col(r);
      Q.block<1, 3>(s, p0) = P.col(r).transpose();
    }
  }
  // Eq. M21b, and Q(p, p') = Q(p, loc_p')(−K_p')ᵀ between points.
  for (std::size_t e = 0; e < count; ++e) {
    auto const pe = first_parameter(elimination_->eliminated[e].parameter_block);
    for (std::size_t f = 0; f < count; ++f) {
      auto const& el = elimination_->eliminated[f];
      auto const pf = first_parameter(el.parameter_block);
      if (e == f) {
        Q.block<3, 3>(pe, pe) = Qpp_[e];
        continue;
      }
      Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
      for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
        auto const ro = *elimination_->reduced_offset[el.reduced_blocks[k]];
        for (int c = 0; c < parameter_blocks_[el.reduced_blocks[k]].dim; ++c)
          q -= rows[e].col(ro + c) * K_[f].col(el.local_offset[k] + c).transpose();
      }
      Q.block<3, 3>(pe, pf) = q;
    }
  }
  return Q;
}

Eigen::MatrixXd Covariance::Impl::reduced_row(std::size_t q) const {
  if (auto const off = elimination_->reduced_offset[q]) {
    int const dim = parameter_blocks_[q].dim;
    return Qss_.combination({{*off, dim}}, Eigen::MatrixXd::Identity(dim, dim));
  }
  // Eq. M21c: Q(p, s) = −K_p Q_ss(loc_p, :).
  auto const e = point_index(q);
  auto const& el = elimination_->eliminated[e];
  std::vector<std::pair<Eigen::Index, int>> segments;
  for (std::uint32_t b : el.reduced_blocks)
    segments.emplace_back(*elimination_->reduced_offset[b], parameter_blocks_[b].dim);
  return Qss_.combination(segments, -K_[e]);
}

Eigen::MatrixXd Covariance::Impl::block(std::size_t a, std::size_t b) const {
  if (Eigen::MatrixXd const* Q = whole()) {
    return Q->block(first_parameter(a), first_parameter(b), parameter_blocks_[a].dim,
                    parameter_blocks_[b].dim);
  }
  auto const& oa = elimination_->reduced_offset[a];
  auto const& ob = elimination_->reduced_offset[b];
  int const da = parameter_blocks_[a].dim, db = parameter_blocks_[b].dim;
  if (oa && ob) return Qss_.block(*oa, *ob, da, db);
  if (!oa && a == b) return Qpp_[point_index(a)];
  // A point and a reduced block its own rows touch: the cached local part.
  auto local = [&](std::size_t p, std::size_t s) -> std::optional<Eigen::MatrixXd> {
    auto const e = point_index(p);
    auto const& el = elimination_->eliminated[e];
    auto const col = el.column(s);
    if (!col) return std::nullopt;
    return Qps_[e].middleCols(*col, parameter_blocks_[s].dim);
  };
  if (ob) {
    if (auto q = local(a, b)) return *q;
    return reduced_row(a).middleCols(*ob, db);
  }
  if (oa) {
    if (auto q = local(b, a)) return q->transpose();
    return reduced_row(b).middleCols(*oa, da).transpose();
  }
  // Two different eliminated points: Q(a, b) = −Q(a, loc_b) K_bᵀ (Eq. M21c).
  auto const eb = point_index(b);
  auto const& el = elimination_->eliminated[eb];
  Eigen::MatrixXd const row = reduced_row(a);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(da, db);
  for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
    int const dim = parameter_blocks_[el.reduced_blocks[k]].dim;
    out -= row.middleCols(*elimination_->reduced_offset[el.reduced_blocks[k]], dim) *
           K_[eb].middleCols(el.local_offset[k], dim).transpose();
  }
  return out;
}

double Covariance::Impl::quadratic(std::size_t a, Eigen::Ref<Eigen::VectorXd const> const& g_a, std::size_t b,
                                   Eigen::Ref<Eigen::VectorXd const> const& g_b) const {
  Eigen::MatrixXd const* Q = whole();
  if (!Q) {
    // The cases that need no new matrix (the diagnosis asks this per pair of touched blocks):
    // two reduced blocks, a point with itself, a point with a reduced block its rows touch.
    auto const& oa = elimination_->reduced_offset[a];
    auto const& ob = elimination_->reduced_offset[b];
    int const da = parameter_blocks_[a].dim, db = parameter_blocks_[b].dim;
    if (oa && ob) {
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxBlockDim, model::kMaxBlockDim> q(
          da, db);
      Qss_.copy_block(*oa, *ob, da, db, q);
      return g_a.dot(q * g_b);
    }
    if (!oa && a == b) return g_a.dot(Qpp_[point_index(a)] * g_b);
    if (!oa && ob) {
      auto const e = point_index(a);
      if (auto const col = elimination_->eliminated[e].column(b))
        return g_a.dot(Qps_[e].middleCols(*col, db) * g_b);
    }
    if (oa && !ob) {
      auto const e = point_index(b);
      if (auto const col = elimination_->eliminated[e].column(a))
        return g_b.dot(Qps_[e].middleCols(*col, da) * g_a);
    }
    return g_a.dot(block(a, b) * g_b);
  }
  // Plain sums: a product of a block with g_b would be a temporary (an allocation) per query.
  auto const oa = first_parameter(a);
  auto const ob = first_parameter(b);
  double q = 0.0;
  for (Eigen::Index c = 0; c < g_b.size(); ++c) {
    double const* const column = Q->col(ob + c).data() + oa;
    double s = 0.0;
    for (Eigen::Index r = 0; r < g_a.size(); ++r) s += g_a[r] * column[r];
    q += s * g_b[c];
  }
  return q;
}

Eigen::VectorXd Covariance::Impl::times(
    std::span<std::pair<std::uint32_t, model::BlockVector> const> g) const {
  Eigen::MatrixXd const* Q = whole();
  if (!Q) {
    // From the factors, one pass over Q_ss (Eq. M21e; block inverse of N with the points first):
    //   h = g_s − Σ_p E_loc(p) K_pᵀ g_p,  (Q g)_s = Q_ss h,  (Q g)_p = R⁺R⁺ᵀ g_p − K_p (Q_ss h)_loc(p).
    auto const m = static_cast<Eigen::Index>(elimination_->reduced_dim);
    Eigen::VectorXd h = Eigen::VectorXd::Zero(m);
    std::vector<Eigen::Vector3d> g_point(elimination_->eliminated.size(), Eigen::Vector3d::Zero());
    for (auto const& [b, gb] : g) {
      if (auto const ro = elimination_->reduced_offset[b]) {
        h.segment(*ro, gb.size()) += gb;
        continue;
      }
      auto const e = point_index(b);
      g_point[e] += gb.head<3>();
      Eigen::VectorXd const Kg = K_[e].transpose() * gb.head<3>();
      auto const& el = elimination_->eliminated[e];
      for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
        int const dim = parameter_blocks_[el.reduced_blocks[k]].dim;
        h.segment(*elimination_->reduced_offset[el.reduced_blocks[k]], dim) -=
            Kg.segment(el.local_offset[k], dim);
      }
    }
    Eigen::VectorXd const z =
        m > 0 ? Eigen::VectorXd(Qss_.combination({{0, m}}, h.transpose()).transpose()) : Eigen::VectorXd();
    Eigen::Index u = 0;
    for (auto const& pb : parameter_blocks_) u += pb.dim;
    Eigen::VectorXd out(u);
    for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
      auto const off = first_parameter(b);
      int const dim = parameter_blocks_[b].dim;
      if (auto const ro = elimination_->reduced_offset[b]) {
        out.segment(off, dim) = z.segment(*ro, dim);
        continue;
      }
      auto const e = point_index(b);
      out.segment<3>(off) = Rpinv_[e] * (Rpinv_[e].transpose() * g_point[e]) -
                            K_[e] * elimination_->local(e, parameter_blocks_, z);
    }
    return out;
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(Q->rows());
  for (auto const& [b, gb] : g) {
    auto const offset = first_parameter(b);
    for (Eigen::Index c = 0; c < gb.size(); ++c) out += gb[c] * Q->col(offset + c);
  }
  return out;
}

Eigen::MatrixXd Covariance::Impl::of_parameters(std::size_t first, std::size_t count) const {
  // The last block that starts at or before `first` (blocks are laid out in offset order).
  auto const it =
      std::upper_bound(parameter_blocks_.begin(), parameter_blocks_.end(), first,
                       [](std::size_t f, model::ParameterBlock const& pb) { return f < pb.offset; });
  LEVERARM_ASSERT(it != parameter_blocks_.begin(), "a parameter within a block");
  auto const b = static_cast<std::size_t>(it - parameter_blocks_.begin() - 1);
  auto const& pb = parameter_blocks_[b];
  LEVERARM_ASSERT(first + count <= pb.offset + static_cast<std::size_t>(pb.dim),
                  "parameters span two blocks");
  return block(b, b).block(static_cast<Eigen::Index>(first - pb.offset),
                           static_cast<Eigen::Index>(first - pb.offset), static_cast<Eigen::Index>(count),
                           static_cast<Eigen::Index>(count));
}

Eigen::MatrixXd Covariance::Impl::rows_of(std::vector<std::size_t> const& blocks) const {
  Eigen::MatrixXd const* Q = whole();
  if (!Q) return rows_from_factors(blocks);
  Eigen::Index rows = 0;
  for (std::size_t q : blocks) rows += parameter_blocks_[q].dim;
  Eigen::MatrixXd out(rows, Q->cols());
  rows = 0;
  for (std::size_t q : blocks) {
    out.middleRows(rows, parameter_blocks_[q].dim) =
        Q->middleRows(first_parameter(q), parameter_blocks_[q].dim);
    rows += parameter_blocks_[q].dim;
  }
  return out;
}

Eigen::MatrixXd Covariance::Impl::rows_from_factors(std::vector<std::size_t> const& blocks) const {
  Eigen::Index u = 0;
  for (auto const& pb : parameter_blocks_) u += pb.dim;
  // Row offset of each requested block in the stack.
  std::vector<Eigen::Index> first_row;
  Eigen::Index rows = 0;
  for (std::size_t q : blocks) {
    first_row.push_back(rows);
    rows += parameter_blocks_[q].dim;
  }
  Eigen::MatrixXd out(rows, u);
  // Over the reduced parameters first; each eliminated point then follows as −Q(q, loc_p) Kᵀ,
  // or Q_pp for q itself (Eqs. M21b, M21c): one product per point for the whole stack.
  Eigen::MatrixXd reduced(rows, elimination_->pattern->dim);
  for (std::size_t k = 0; k < blocks.size(); ++k)
    reduced.middleRows(first_row[k], parameter_blocks_[blocks[k]].dim) = reduced_row(blocks[k]);
  std::vector<std::ptrdiff_t> cols;  // a point's local columns in `reduced`
  Eigen::MatrixXd minus_K;
  for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
    auto const off = first_parameter(b);
    int const dim = parameter_blocks_[b].dim;
    if (auto const ro = elimination_->reduced_offset[b]) {
      out.middleCols(off, dim) = reduced.middleCols(*ro, dim);
      continue;
    }
    auto const e = point_index(b);
    auto const& el = elimination_->eliminated[e];
    auto const& K = K_[e];
    // −Q(:, loc_p) Kᵀ as column axpys over the stack (contiguous): a general matrix product's
    // packing costs more than the product at these sizes (rows × 4 per reduced block, × 3).
    auto Qp = out.middleCols(off, dim);
    Qp.setZero();
    cols.resize(static_cast<std::size_t>(el.local_dim));
    for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
      int const d = parameter_blocks_[el.reduced_blocks[k]].dim;
      auto const ro = *elimination_->reduced_offset[el.reduced_blocks[k]];
      auto const local = static_cast<std::size_t>(el.local_offset[k]);
      for (int j = 0; j < d; ++j) cols[local + static_cast<std::size_t>(j)] = ro + j;
    }
    minus_K = -K;
    add_column_combination({reduced.data(), reduced.rows(), reduced.rows()}, cols.data(), el.local_dim,
                           minus_K.data(), 1, minus_K.rows(), dim, Qp.data(), out.rows());
    for (std::size_t k = 0; k < blocks.size(); ++k)  // the point's own rows: Q_pp
      if (blocks[k] == b) out.block(first_row[k], off, dim, dim) = Qpp_[e];
  }
  return out;
}

Eigen::MatrixXd Covariance::Impl::dense() const {
  if (Eigen::MatrixXd const* Q = whole()) return *Q;
  Eigen::Index u = 0;
  for (auto const& pb : parameter_blocks_) u += pb.dim;
  Eigen::MatrixXd Q(u, u);
  for (std::size_t a = 0; a < parameter_blocks_.size(); ++a) {
    for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
      Q.block(first_parameter(a), first_parameter(b), parameter_blocks_[a].dim, parameter_blocks_[b].dim) =
          block(a, b);
    }
  }
  return Q;
}

}  // namespace leverarm::solve
