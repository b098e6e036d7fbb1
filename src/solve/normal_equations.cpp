/// @file
/// The normal equations at one linearization with the points eliminated (Eqs. M18a, M18a',
/// M19''): the rows that touch reduced parameters only go in directly, grouped by the blocks
/// they touch; each eliminated point follows by its PointEliminator variant.
#include "normal_equations.hpp"

#include <array>
#include <cmath>
#include <utility>

#include "point_eliminator.hpp"

namespace leverarm::solve {

Segments adjacent_runs(Segments const& segments) {
  Segments runs;
  runs.reserve(segments.size());
  for (auto const& [o, d] : segments) {
    if (!runs.empty() && runs.back().first + runs.back().second == o) {
      runs.back().second += d;
    } else {
      runs.emplace_back(o, d);
    }
  }
  return runs;
}

namespace {

// One whitened row's p·aᵀa (lower triangle) and −p·v·aᵀ into a group of D parameters, N held
// column-major with kGroupMax rows. D is fixed per instance, so the loops unroll: at the seed
// paper's four parameters a row is some thirty instructions where loops over a run-time D take
// two hundred.
template <int D>
void add_row(double const* a, double w, double wv, double* N, double* b) {
  if constexpr (D == 0) {
    return;
  } else {
    // The whole square as one fixed-size outer product, which Eigen vectorizes (the lower
    // triangle alone it does not); element (r, c) is a_r·(w·a_c), as in the lower triangle.
    Eigen::Map<Eigen::Matrix<double, D, 1> const> const row(a);
    Eigen::Map<Eigen::Matrix<double, D, D>, Eigen::Unaligned, Eigen::OuterStride<kGroupMax>>(N).noalias() +=
        row * (w * row).transpose();
    Eigen::Map<Eigen::Matrix<double, D, 1>>(b) -= wv * row;
  }
}
template <std::size_t... D>
constexpr auto add_row_table(std::index_sequence<D...> /*sizes*/) {
  return std::array<void (*)(double const*, double, double, double*, double*), sizeof...(D)>{
      &add_row<static_cast<int>(D)>...};
}
constexpr auto kAddRow = add_row_table(std::make_index_sequence<kGroupMax + 1>{});

// Second-order terms of the blocks that touch only reduced parameters (Eq. M19'').
void add_direct_curvature(model::Network const& network, Elimination const& elimination, Curved const& curved,
                          NormalEquations& ne) {
  auto const& pblocks = network.parameter_blocks();
  for (auto const& [k, terms] : curved) {
    auto const& ob = network.blocks()[k];
    bool direct = true;
    for (std::uint32_t b : touched_blocks(ob)) direct &= elimination.eliminated_index[b] < 0;
    if (!direct) continue;
    for (Curvature const* c : terms) {
      for (std::size_t t = 0; t < touched_count(ob); ++t) {
        std::uint32_t const bt = ob.parameter_blocks[t];
        for (std::size_t u = 0; u < touched_count(ob); ++u) {
          std::uint32_t const bu = ob.parameter_blocks[u];
          ne.S.add(*elimination.reduced_offset[bt], *elimination.reduced_offset[bu],
                   c->H.block(stacked_offset(pblocks, ob, t), stacked_offset(pblocks, ob, u), pblocks[bt].dim,
                              pblocks[bu].dim));
        }
      }
    }
  }
}

}  // namespace

void ReducedRows::flush() {
  if (!filled_) return;
  for (int c = 1; c < size_; ++c) {
    for (int r = 0; r < c; ++r) N_(r, c) = N_(c, r);
  }
  for (std::size_t t = 0; t < count_; ++t) {
    std::uint32_t const bt = blocks_[t];
    auto const ot = *elimination_.reduced_offset[bt];
    int const dt = pblocks_[bt].dim, at = at_[t];
    ne_.rhs.segment(ot, dt) += b_.segment(at, dt);
    for (std::size_t u = 0; u < count_; ++u) {
      std::uint32_t const bu = blocks_[u];
      ne_.S.add(ot, *elimination_.reduced_offset[bu], N_.block(at, at_[u], dt, pblocks_[bu].dim));
    }
  }
  filled_ = false;
}

void ReducedRows::start(std::array<std::uint32_t, model::kMaxTouched> const& blocks, std::size_t count) {
  flush();
  blocks_ = blocks;
  count_ = count;
  size_ = 0;
  for (std::size_t t = 0; t < count; ++t) {
    at_[t] = size_;
    size_ += pblocks_[blocks[t]].dim;
  }
  N_.setZero();
  b_.setZero();
  filled_ = true;
}

void ReducedRows::add(std::uint32_t k, std::optional<std::size_t> skip) {
  auto const& ob = oblocks_[k];
  auto const& J = lin_.J[k];
  if (!skip && ob.rows == 1 && ob.touched == 1 && filled_ && count_ == 1 &&
      blocks_[0] == ob.parameter_blocks[0]) {
    // The next polar row to a fixed marker from the group's station (most rows of a survey):
    // its one Jacobian row, contiguous, goes in as it is.
    auto const i = static_cast<Eigen::Index>(ob.first_row);
    kAddRow[static_cast<std::size_t>(size_)](J[0].data(), weight_[i], weight_[i] * v_[i], N_.data(),
                                             b_.data());
    return;
  }
  std::array<std::uint32_t, model::kMaxTouched> blocks{};
  std::array<std::size_t, model::kMaxTouched> touched{};  // index into ob's touched blocks
  std::size_t count = 0;
  for (std::size_t t = 0; t < touched_count(ob); ++t) {
    std::uint32_t const bt = ob.parameter_blocks[t];
    if (skip && bt == *skip) continue;
    blocks[count] = bt;
    touched[count++] = t;
  }
  if (count == 0) return;
  bool same = filled_ && count == count_;
  for (std::size_t t = 0; t < count && same; ++t) same = blocks[t] == blocks_[t];
  if (!same) start(blocks, count);
  // Each row's entries gathered into at most 12 and added by a routine of that size (flush
  // mirrors the lower triangle): Eigen's dynamic-size segments cost more than the sums.
  auto const add_row = kAddRow[static_cast<std::size_t>(size_)];
  if (ob.rows == 1 && count == 1) {  // a polar row to a fixed marker: J's one row is contiguous
    auto const i = static_cast<Eigen::Index>(ob.first_row);
    add_row(J[touched[0]].data(), weight_[i], weight_[i] * v_[i], N_.data(), b_.data());
    return;
  }
  for (int r = 0; r < ob.rows; ++r) {
    auto const i = static_cast<Eigen::Index>(ob.first_row) + r;
    std::array<double, kGroupMax> a;  // NOLINT(cppcoreguidelines-pro-type-member-init): filled to size_
    for (std::size_t t = 0; t < count; ++t) {
      auto const& Jt = J[touched[t]];
      auto const at = static_cast<std::size_t>(at_[t]);
      for (Eigen::Index c = 0; c < Jt.cols(); ++c) a[at + static_cast<std::size_t>(c)] = Jt(r, c);
    }
    add_row(a.data(), weight_[i], weight_[i] * v_[i], N_.data(), b_.data());
  }
}

NormalEquations build_normal_equations(model::Network const& network, Elimination const& elimination,
                                       model::Linearization const& lin, Eigen::VectorXd const& v,
                                       Eigen::VectorXd const& weight, double damping,
                                       std::vector<Curvature> const* curvature) {
  Curved curved;
  if (curvature) {
    for (Curvature const& c : *curvature) curved[c.block].push_back(&c);
  }
  NormalEquations ne;
  ne.S = ReducedMatrix(elimination.pattern);
  ne.rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(elimination.reduced_dim));
  ne.points.resize(elimination.eliminated.size());
  Eigen::VectorXd const root_w = weight.cwiseSqrt();

  // Observation blocks that touch only reduced parameters: their whitened rows go straight in.
  ReducedRows reduced_rows(network, elimination, lin, v, weight, ne);
  for (std::uint32_t k : elimination.direct_blocks) reduced_rows.add(k, std::nullopt);
  reduced_rows.flush();
  add_direct_curvature(network, elimination, curved, ne);
  // Then every eliminated point with the reduced rows of its observation blocks.
  PointEliminator points(network, elimination, lin, v, root_w, damping, curved, reduced_rows, ne);
  for (std::size_t e = 0; e < elimination.eliminated.size(); ++e) points.eliminate(e);
  points.finish();
  reduced_rows.flush();
  if (damping > 0.0) ne.S.scale_diagonal(1.0 + damping);
  return ne;
}

}  // namespace leverarm::solve
