#include "leverarm/solve/normal_equations.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <unordered_map>
#include <utility>

#include "leverarm/solve/column_kernel.hpp"

namespace leverarm::solve {

using model::ParameterInfo;

Elimination Elimination::of(model::Network const& network, ReducedStorage storage) {
  auto const& pblocks = network.parameter_blocks();
  auto const& oblocks = network.blocks();
  Elimination e;
  e.eliminated_index.assign(pblocks.size(), -1);
  e.reduced_offset.assign(pblocks.size(), std::nullopt);
  // A point block is eliminated unless an observation block touches it together with another
  // point block (then both stay in the reduced system).
  std::vector<bool> eliminate(pblocks.size(), false);
  for (std::size_t b = 0; b < pblocks.size(); ++b)
    eliminate[b] = pblocks[b].owner == ParameterInfo::Owner::point;
  for (auto const& ob : oblocks) {
    int points = 0;
    for (int t = 0; t < ob.touched; ++t)
      points +=
          pblocks[ob.parameter_blocks[static_cast<std::size_t>(t)]].owner == ParameterInfo::Owner::point;
    if (points < 2) continue;
    for (int t = 0; t < ob.touched; ++t) eliminate[ob.parameter_blocks[static_cast<std::size_t>(t)]] = false;
  }
  for (std::size_t b = 0; b < pblocks.size(); ++b) {
    if (eliminate[b]) {
      e.eliminated_index[b] = static_cast<int>(e.eliminated.size());
      e.eliminated.push_back({b, {}, {}, {}, 0});
    } else {
      e.reduced_offset[b] = e.reduced_dim;
      e.reduced_dim += static_cast<std::size_t>(pblocks[b].dim);
    }
  }
  for (std::uint32_t k = 0; k < oblocks.size(); ++k) {
    auto const& ob = oblocks[k];
    int owner = -1;
    for (int t = 0; t < ob.touched; ++t) {
      int const idx = e.eliminated_index[ob.parameter_blocks[static_cast<std::size_t>(t)]];
      if (idx >= 0) owner = idx;
    }
    if (owner < 0) {
      e.direct_blocks.push_back(k);
      continue;
    }
    Eliminated& el = e.eliminated[static_cast<std::size_t>(owner)];
    el.observation_blocks.push_back(k);
    for (int t = 0; t < ob.touched; ++t) {
      std::uint32_t const pb = ob.parameter_blocks[static_cast<std::size_t>(t)];
      if (e.eliminated_index[pb] >= 0) continue;
      if (std::find(el.reduced_blocks.begin(), el.reduced_blocks.end(), pb) == el.reduced_blocks.end())
        el.reduced_blocks.push_back(pb);
    }
  }
  for (Eliminated& el : e.eliminated) {
    std::sort(el.reduced_blocks.begin(), el.reduced_blocks.end());
    el.local_offset.clear();
    el.local_dim = 0;
    for (std::uint32_t pb : el.reduced_blocks) {
      el.local_offset.push_back(el.local_dim);
      el.local_dim += pblocks[pb].dim;
    }
  }
  // The reduced blocks' graph: two are coupled when one observation block or one eliminated
  // point touches both. Each block's neighbours are collected from the cliques it lies in, so
  // that memory grows with the distinct couplings, and counting stops as soon as the reduced
  // system is bound to exceed kMaxReducedBytes: the pattern and its ordering then cost nothing
  // (5 000 stations sharing one target are 12.5 million couplings).
  std::vector<int> reduced_index(pblocks.size(), -1), dims;
  for (std::size_t b = 0; b < pblocks.size(); ++b) {
    if (!e.reduced_offset[b]) continue;
    reduced_index[b] = static_cast<int>(dims.size());
    dims.push_back(pblocks[b].dim);
  }
  std::vector<std::span<std::uint32_t const>> cliques;
  for (std::uint32_t k : e.direct_blocks) {
    auto const& ob = oblocks[k];
    cliques.emplace_back(ob.parameter_blocks.data(), static_cast<std::size_t>(ob.touched));
  }
  for (Eliminated const& el : e.eliminated) cliques.emplace_back(el.reduced_blocks);
  std::vector<std::vector<std::uint32_t>> cliques_of(dims.size());
  for (std::uint32_t c = 0; c < cliques.size(); ++c) {
    for (std::uint32_t pb : cliques[c])
      if (reduced_index[pb] >= 0) cliques_of[static_cast<std::size_t>(reduced_index[pb])].push_back(c);
  }
  std::vector<std::vector<int>> coupled(dims.size());
  std::vector<int> seen(dims.size(), -1);
  double lower_nonzeros = 0.0;
  for (std::size_t a = 0; a < dims.size(); ++a) {
    seen[a] = static_cast<int>(a);
    lower_nonzeros += static_cast<double>(dims[a]) * dims[a];
    for (std::uint32_t c : cliques_of[a]) {
      for (std::uint32_t pb : cliques[c]) {
        int const b = reduced_index[pb];
        if (b <= static_cast<int>(a) || seen[static_cast<std::size_t>(b)] == static_cast<int>(a)) continue;
        seen[static_cast<std::size_t>(b)] = static_cast<int>(a);
        coupled[a].push_back(b);
        lower_nonzeros += static_cast<double>(dims[a]) * dims[static_cast<std::size_t>(b)];
      }
    }
    if (reduced_bytes_at_least(static_cast<Eigen::Index>(e.reduced_dim), lower_nonzeros) > kMaxReducedBytes) {
      e.pattern = std::make_shared<ReducedPattern const>(ReducedPattern::of(dims, {}, ReducedStorage::dense));
      return e;
    }
    cliques_of[a] = {};
  }
  e.pattern = std::make_shared<ReducedPattern const>(ReducedPattern::of(dims, coupled, storage));
  return e;
}

Eigen::VectorXd Elimination::local(std::size_t e, std::vector<model::ParameterBlock> const& blocks,
                                   Eigen::VectorXd const& reduced) const {
  Eliminated const& el = eliminated[e];
  Eigen::VectorXd loc(el.local_dim);
  for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
    int const dim = blocks[el.reduced_blocks[k]].dim;
    loc.segment(el.local_offset[k], dim) =
        reduced.segment(static_cast<Eigen::Index>(*reduced_offset[el.reduced_blocks[k]]), dim);
  }
  return loc;
}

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

// Consecutive segments (reduced offset, dim) that are adjacent in the reduced layout too (a point
// seen from a run of stations) merged into one: a dense matrix takes them as one block, not as a
// 4 × 4 block per pair of them.
std::vector<std::pair<std::size_t, int>> adjacent_runs(
    std::vector<std::pair<std::size_t, int>> const& segments) {
  std::vector<std::pair<std::size_t, int>> runs;
  runs.reserve(segments.size());
  for (auto const& [o, d] : segments) {
    if (!runs.empty() && runs.back().first + static_cast<std::size_t>(runs.back().second) == o) {
      runs.back().second += d;
    } else {
      runs.emplace_back(o, d);
    }
  }
  return runs;
}

// Adds G and g (local columns, mapped to the reduced system by `segments`) to S and the rhs.
template <typename Gram, typename Vector>
void add_local(NormalEquations& ne, Gram const& G, Vector const& g,
               std::vector<std::pair<std::size_t, int>> const& segments) {
  auto add = [&](auto const& runs) {
    int li = 0;
    for (auto const& [oi, di] : runs) {
      int lj = 0;
      for (auto const& [oj, dj] : runs) {
        ne.S.add(static_cast<Eigen::Index>(oi), static_cast<Eigen::Index>(oj), G.block(li, lj, di, dj));
        lj += dj;
      }
      ne.rhs.segment(static_cast<Eigen::Index>(oi), di) += g.segment(li, di);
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
              Eigen::Ref<Eigen::VectorXd const> const& b,
              std::vector<std::pair<std::size_t, int>> const& segments, double sign = 1.0) {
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
// eigenvalues of RᵀR in closed form: a Jacobi SVD, per point and build, cost ten times more.
// Their error, ≈ ε·λ_max, is 1e-10 of λ_min at the bound (cond² = 1e6), and either side of the
// bound is a valid elimination (Eq. M18a or M18a').
bool well_conditioned(Eigen::Matrix3d const& R) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(R.transpose() * R, Eigen::EigenvaluesOnly);
  Eigen::Vector3d const& l = eig.eigenvalues();  // increasing
  return l[0] > 0.0 && l[2] <= kExplicitSchurCondition * kExplicitSchurCondition * l[0];
}

// One whitened row's p·aᵀa (lower triangle) and −p·v·aᵀ into a group of D parameters, N held
// column-major with kGroupMax rows. D is fixed per instance, so the loops unroll: at the seed
// paper's four parameters a row is some thirty instructions where the loops over a run-time D
// took two hundred.
constexpr int kGroupMax = model::kMaxTouched * model::kMaxBlockDim;
template <int D>
void add_row(double const* a, double w, double wv, double* N, double* b) {
  if constexpr (D == 0) {
    return;
  } else {
    // The whole square as one fixed-size outer product, which Eigen vectorizes (the lower
    // triangle alone did not); element (r, c) is a_r·(w·a_c), as the triangle had it.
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

NormalEquations build_normal_equations(model::Network const& network, Elimination const& elimination,
                                       model::Linearization const& lin, Eigen::VectorXd const& v,
                                       Eigen::VectorXd const& weight, double damping,
                                       std::vector<Curvature> const* curvature) {
  auto const& pblocks = network.parameter_blocks();
  auto const& oblocks = network.blocks();
  std::unordered_map<std::uint32_t, std::vector<Curvature const*>> curved;
  if (curvature) {
    for (Curvature const& c : *curvature) curved[c.block].push_back(&c);
  }
  // Offset of touched block t in a Curvature's stacked parameters.
  auto stacked_offset = [&](model::ObservationBlock const& ob, int t) {
    int offset = 0;
    for (int u = 0; u < t; ++u) offset += pblocks[ob.parameter_blocks[static_cast<std::size_t>(u)]].dim;
    return offset;
  };
  auto const m = static_cast<Eigen::Index>(elimination.reduced_dim);
  NormalEquations ne;
  ne.S = ReducedMatrix(elimination.pattern);
  ne.rhs = Eigen::VectorXd::Zero(m);
  ne.points.resize(elimination.eliminated.size());
  Eigen::VectorXd const root_w = weight.cwiseSqrt();

  // The reduced part of observation block k (its rows × the reduced blocks it touches, `skip`
  // left out), p_i·a_tᵀa_u and p_i·a_tᵀ(−v_i). Consecutive blocks that touch the same reduced
  // blocks (a station's rows to fixed markers, the rows to its points) are summed in a small
  // dense group and added to S once: this runs per observation.
  struct Group {
    Eigen::Matrix<double, kGroupMax, kGroupMax> N;
    Eigen::Matrix<double, kGroupMax, 1> b;
    std::array<std::uint32_t, model::kMaxTouched> blocks{};
    std::array<int, model::kMaxTouched> at{};  // first column of each block in N
    int count = 0, size = 0;
    bool filled = false;
  } group;
  auto flush = [&] {
    if (!group.filled) return;
    for (int c = 1; c < group.size; ++c) {
      for (int r = 0; r < c; ++r) group.N(r, c) = group.N(c, r);
    }
    for (int t = 0; t < group.count; ++t) {
      std::uint32_t const bt = group.blocks[static_cast<std::size_t>(t)];
      auto const ot = static_cast<Eigen::Index>(*elimination.reduced_offset[bt]);
      int const dt = pblocks[bt].dim, at = group.at[static_cast<std::size_t>(t)];
      ne.rhs.segment(ot, dt) += group.b.segment(at, dt);
      for (int u = 0; u < group.count; ++u) {
        std::uint32_t const bu = group.blocks[static_cast<std::size_t>(u)];
        ne.S.add(ot, static_cast<Eigen::Index>(*elimination.reduced_offset[bu]),
                 group.N.block(at, group.at[static_cast<std::size_t>(u)], dt, pblocks[bu].dim));
      }
    }
    group.filled = false;
  };
  auto add_reduced_rows = [&](std::uint32_t k, std::optional<std::size_t> skip) {
    auto const& ob = oblocks[k];
    if (!skip && ob.rows == 1 && ob.touched == 1 && group.filled && group.count == 1 &&
        group.blocks[0] == ob.parameter_blocks[0]) {
      // The next polar row to a fixed marker from the group's station (most rows of a survey):
      // its one Jacobian row, contiguous, goes in as it is.
      auto const i = static_cast<Eigen::Index>(ob.first_row);
      kAddRow[static_cast<std::size_t>(group.size)](lin.J[k][0].data(), weight[i], weight[i] * v[i],
                                                    group.N.data(), group.b.data());
      return;
    }
    std::array<std::uint32_t, model::kMaxTouched> blocks{};
    std::array<int, model::kMaxTouched> touched{};  // index into ob's touched blocks
    int count = 0;
    for (int t = 0; t < ob.touched; ++t) {
      std::uint32_t const bt = ob.parameter_blocks[static_cast<std::size_t>(t)];
      if (skip && bt == *skip) continue;
      blocks[static_cast<std::size_t>(count)] = bt;
      touched[static_cast<std::size_t>(count++)] = t;
    }
    if (count == 0) return;
    bool same = group.filled && count == group.count;
    for (int t = 0; t < count && same; ++t)
      same = blocks[static_cast<std::size_t>(t)] == group.blocks[static_cast<std::size_t>(t)];
    if (!same) {
      flush();
      group.blocks = blocks;
      group.count = count;
      group.size = 0;
      for (int t = 0; t < count; ++t) {
        group.at[static_cast<std::size_t>(t)] = group.size;
        group.size += pblocks[blocks[static_cast<std::size_t>(t)]].dim;
      }
      group.N.setZero();
      group.b.setZero();
      group.filled = true;
    }
    // Each row's entries gathered into at most 12 and added by a routine of that size (flush
    // mirrors the lower triangle): Eigen's dynamic-size segments cost more than the sums.
    int const d = group.size;
    if (ob.rows == 1 && count == 1) {  // a polar row to a fixed marker: J's one row is contiguous
      auto const i = static_cast<Eigen::Index>(ob.first_row);
      kAddRow[static_cast<std::size_t>(d)](lin.J[k][static_cast<std::size_t>(touched[0])].data(), weight[i],
                                           weight[i] * v[i], group.N.data(), group.b.data());
      return;
    }
    for (int r = 0; r < ob.rows; ++r) {
      auto const i = static_cast<Eigen::Index>(ob.first_row) + r;
      std::array<double, kGroupMax> a;  // NOLINT(cppcoreguidelines-pro-type-member-init): filled to d
      for (int t = 0; t < count; ++t) {
        auto const& J = lin.J[k][static_cast<std::size_t>(touched[static_cast<std::size_t>(t)])];
        int const at = group.at[static_cast<std::size_t>(t)];
        for (Eigen::Index c = 0; c < J.cols(); ++c) a[static_cast<std::size_t>(at + c)] = J(r, c);
      }
      kAddRow[static_cast<std::size_t>(d)](a.data(), weight[i], weight[i] * v[i], group.N.data(),
                                           group.b.data());
    }
  };
  // Observation blocks that touch only reduced parameters: their whitened rows go straight in.
  for (std::uint32_t k : elimination.direct_blocks) add_reduced_rows(k, std::nullopt);
  flush();
  // Second-order terms of blocks that touch only reduced parameters (Eq. M19'').
  for (auto const& [k, terms] : curved) {
    auto const& ob = oblocks[k];
    bool direct = true;
    for (int t = 0; t < ob.touched; ++t)
      direct &= elimination.eliminated_index[ob.parameter_blocks[static_cast<std::size_t>(t)]] < 0;
    if (!direct) continue;
    for (Curvature const* c : terms) {
      for (int t = 0; t < ob.touched; ++t) {
        std::uint32_t const bt = ob.parameter_blocks[static_cast<std::size_t>(t)];
        for (int u = 0; u < ob.touched; ++u) {
          std::uint32_t const bu = ob.parameter_blocks[static_cast<std::size_t>(u)];
          ne.S.add(
              static_cast<Eigen::Index>(*elimination.reduced_offset[bt]),
              static_cast<Eigen::Index>(*elimination.reduced_offset[bu]),
              c->H.block(stacked_offset(ob, t), stacked_offset(ob, u), pblocks[bt].dim, pblocks[bu].dim));
        }
      }
    }
  }

  // Well-conditioned points seen from the same reduced blocks (targets seen from the same
  // stations) are subtracted together, S_loc −= BᵀB over their stacked R_ps rows: one product
  // instead of one per point (at 50 stations, ten 200 × 200 products per build).
  constexpr Eigen::Index kBatchRows = 48;
  struct SchurBatch {
    std::vector<std::pair<std::size_t, int>> segments;
    Eigen::MatrixXd B;
    Eigen::VectorXd y;
    Eigen::Index rows = 0;
    PointFactor const* only = nullptr;  // a batch of one point is not copied into B
  } batch;
  auto flush_batch = [&] {
    if (batch.rows == 0) return;
    if (batch.only) {
      add_gram(ne, batch.only->R_ps, batch.only->y, batch.segments, -1.0);
    } else {
      add_gram(ne, batch.B.topRows(batch.rows), batch.y.head(batch.rows), batch.segments, -1.0);
    }
    batch.rows = 0;
    batch.only = nullptr;
  };

  // Eliminated points (Eq. M18a).
  for (std::size_t e = 0; e < elimination.eliminated.size(); ++e) {
    auto const& el = elimination.eliminated[e];
    int rows = 0;
    for (std::uint32_t k : el.observation_blocks) rows += oblocks[k].rows;
    int const damping_rows = damping > 0.0 ? 3 : 0;
    // The point's own columns and b first: [A_p | b] = Q [R_pp y; 0 ·].
    Eigen::MatrixXd Mp = Eigen::MatrixXd::Zero(rows + damping_rows, 4);
    int r0 = 0;
    for (std::uint32_t k : el.observation_blocks) {
      auto const& ob = oblocks[k];
      for (int t = 0; t < ob.touched; ++t) {
        if (ob.parameter_blocks[static_cast<std::size_t>(t)] == el.parameter_block)
          Mp.block(r0, 0, ob.rows, 3) = lin.J[k][static_cast<std::size_t>(t)];
      }
      for (int r = 0; r < ob.rows; ++r) {
        auto const i = static_cast<Eigen::Index>(ob.first_row) + r;
        Mp.row(r0 + r).head<3>() *= root_w[i];
        Mp(r0 + r, 3) = -root_w[i] * v[i];
      }
      r0 += ob.rows;
    }
    PointFactor& pf = ne.points[e];
    pf.column_norm = Mp.topLeftCorner(rows, 3).colwise().norm().transpose();
    if (damping_rows) {
      for (int j = 0; j < 3; ++j) Mp(rows + j, j) = std::sqrt(damping) * pf.column_norm[j];
    }
    Eigen::MatrixXd triangle = Mp;
    triangularize(triangle);
    Eigen::Index const kp = std::min<Eigen::Index>(Mp.rows(), 4);
    Eigen::Matrix4d Tp = Eigen::Matrix4d::Zero();
    Tp.topRows(kp) = triangle.topRows(kp).triangularView<Eigen::Upper>();
    Eigen::Matrix3d const R_pp = Tp.topLeftCorner<3, 3>();
    std::vector<std::pair<std::size_t, int>> segments;
    for (std::size_t s = 0; s < el.reduced_blocks.size(); ++s)
      segments.emplace_back(*elimination.reduced_offset[el.reduced_blocks[s]],
                            pblocks[el.reduced_blocks[s]].dim);

    bool const point_curved = std::any_of(el.observation_blocks.begin(), el.observation_blocks.end(),
                                          [&](std::uint32_t k) { return curved.count(k) > 0; });
    if (point_curved || well_conditioned(R_pp)) {
      // A well-conditioned point (Eq. M18a'): R_ps = R_pp⁻ᵀ A_pᵀA_loc accumulated row by row,
      // S_loc += A_locᵀA_loc − R_psᵀR_ps. Its cancellation is ≈ ε·cond(R_pp)² ≤ 1e-10.
      Eigen::MatrixXd F = Eigen::MatrixXd::Zero(3, el.local_dim);
      r0 = 0;
      for (std::uint32_t k : el.observation_blocks) {
        auto const& ob = oblocks[k];
        for (int t = 0; t < ob.touched; ++t) {
          std::uint32_t const pb = ob.parameter_blocks[static_cast<std::size_t>(t)];
          if (pb == el.parameter_block) continue;
          int const col = *el.column(pb);
          auto const& J = lin.J[k][static_cast<std::size_t>(t)];
          for (int r = 0; r < ob.rows; ++r) {
            // Mp's point columns are whitened already; J is not.
            double const root = root_w[static_cast<Eigen::Index>(ob.first_row) + r];
            F.middleCols(col, J.cols()).noalias() += Mp.row(r0 + r).head<3>().transpose() * (root * J.row(r));
          }
        }
        add_reduced_rows(k, el.parameter_block);
        r0 += ob.rows;
      }
      if (!point_curved) {
        // A point seen by no station (a marker known only from its drawing) has no local columns;
        // Eigen's triangular solve must not be handed an empty right-hand side.
        pf.R_ps = el.local_dim > 0 ? Eigen::MatrixXd(R_pp.transpose().triangularView<Eigen::Lower>().solve(F))
                                   : Eigen::MatrixXd(3, 0);
        pf.y = Tp.block<3, 1>(0, 3);
        pf.R_pinv = R_pp.triangularView<Eigen::Upper>().solve(Eigen::Matrix3d::Identity());
        if (el.local_dim == 0) continue;
        if (batch.rows > 0 && (batch.segments != segments || batch.rows + 3 > kBatchRows)) flush_batch();
        if (batch.rows == 0) {
          batch.segments = std::move(segments);
          batch.only = &pf;
          batch.rows = 3;
          continue;
        }
        if (batch.only) {  // a second point: the first is copied in
          batch.B.resize(kBatchRows, el.local_dim);
          batch.y.resize(kBatchRows);
          batch.B.topRows<3>() = batch.only->R_ps;
          batch.y.head<3>() = batch.only->y;
          batch.only = nullptr;
        }
        batch.B.middleRows(batch.rows, 3) = pf.R_ps;
        batch.y.segment<3>(batch.rows) = pf.y;
        batch.rows += 3;
        continue;
      }
      // Newton (Eq. M19''): N_pp, N_p,loc and S_loc get the second-order terms; the point is
      // eliminated in normal form, S_loc −= N_loc,p N_pp⁻¹ N_p,loc.
      Eigen::Matrix3d N_pp = R_pp.transpose() * R_pp;
      Eigen::Vector3d const g_p = R_pp.transpose() * Tp.block<3, 1>(0, 3);
      for (std::uint32_t k : el.observation_blocks) {
        auto const it = curved.find(k);
        if (it == curved.end()) continue;
        auto const& ob = oblocks[k];
        for (Curvature const* c : it->second) {
          for (int t = 0; t < ob.touched; ++t) {
            std::uint32_t const bt = ob.parameter_blocks[static_cast<std::size_t>(t)];
            for (int u = 0; u < ob.touched; ++u) {
              std::uint32_t const bu = ob.parameter_blocks[static_cast<std::size_t>(u)];
              auto const Hb =
                  c->H.block(stacked_offset(ob, t), stacked_offset(ob, u), pblocks[bt].dim, pblocks[bu].dim);
              if (bt == el.parameter_block && bu == el.parameter_block) {
                N_pp += Hb;
              } else if (bt == el.parameter_block) {
                F.middleCols(*el.column(bu), pblocks[bu].dim) += Hb;
              } else if (bu != el.parameter_block) {
                ne.S.add(static_cast<Eigen::Index>(*elimination.reduced_offset[bt]),
                         static_cast<Eigen::Index>(*elimination.reduced_offset[bu]), Hb);
              }
            }
          }
        }
      }
      Eigen::LLT<Eigen::Matrix3d> const llt(N_pp);
      if (llt.info() != Eigen::Success || llt.matrixLLT().diagonal().minCoeff() <= 0.0) {
        ne.positive = false;
        continue;
      }
      pf.R_pinv = llt.solve(Eigen::Matrix3d::Identity());
      pf.R_ps = F;
      pf.y = g_p;
      Eigen::MatrixXd const G = F.transpose() * pf.R_pinv * F;
      Eigen::VectorXd const g = F.transpose() * (pf.R_pinv * g_p);
      for (std::size_t a = 0; a < segments.size(); ++a) {
        for (std::size_t b = 0; b < segments.size(); ++b) {
          ne.S.add(static_cast<Eigen::Index>(segments[a].first), static_cast<Eigen::Index>(segments[b].first),
                   -G.block(el.local_offset[a], el.local_offset[b], segments[a].second, segments[b].second));
        }
        ne.rhs.segment(static_cast<Eigen::Index>(segments[a].first), segments[a].second) -=
            g.segment(el.local_offset[a], segments[a].second);
      }
      continue;
    }

    // An unevenly determined point: the QR of [A_p | A_loc | b] over its rows keeps full
    // precision where forming A_locᵀA_loc − R_psᵀR_ps would cancel.
    int const cols = 3 + el.local_dim + 1;
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(rows + damping_rows, cols);
    M.leftCols<3>() = Mp.leftCols<3>();
    M.col(cols - 1) = Mp.col(3);
    r0 = 0;
    for (std::uint32_t k : el.observation_blocks) {
      auto const& ob = oblocks[k];
      for (int t = 0; t < ob.touched; ++t) {
        std::uint32_t const pb = ob.parameter_blocks[static_cast<std::size_t>(t)];
        if (pb == el.parameter_block) continue;
        int const col = 3 + *el.column(pb);
        auto const& J = lin.J[k][static_cast<std::size_t>(t)];
        for (int r = 0; r < ob.rows; ++r)
          M.block(r0 + r, col, 1, J.cols()) = root_w[static_cast<Eigen::Index>(ob.first_row) + r] * J.row(r);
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
        add_gram(ne, top.row(j).head(el.local_dim), top.row(j).tail<1>(), segments);
      }
    }
    pf.R_ps = T.block(0, 3, 3, el.local_dim);
    pf.y = T.block<3, 1>(0, cols - 1);
    if (T.rows() > 3)
      add_gram(ne, T.block(3, 3, T.rows() - 3, el.local_dim), T.block(3, cols - 1, T.rows() - 3, 1),
               segments);
  }
  flush_batch();
  flush();
  if (damping > 0.0) ne.S.scale_diagonal(1.0 + damping);
  return ne;
}

Covariance::Covariance(model::Network const& network, std::shared_ptr<Elimination const> elimination,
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
    std::vector<std::pair<std::size_t, int>> segments;
    for (std::uint32_t b : el.reduced_blocks)
      segments.emplace_back(*elimination_->reduced_offset[b], parameter_blocks_[b].dim);
    std::vector<std::pair<std::size_t, int>> const runs = Qss_.sparse() ? segments : adjacent_runs(segments);
    Eigen::MatrixXd Q_loc(el.local_dim, el.local_dim);
    int la = 0;
    for (auto const& [ra, da] : runs) {
      int lb = 0;
      for (auto const& [rb, db] : runs) {
        Qss_.copy_block(static_cast<Eigen::Index>(ra), static_cast<Eigen::Index>(rb), da, db,
                        Q_loc.block(la, lb, da, db));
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

Eigen::MatrixXd const* Covariance::whole() const {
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

Eigen::MatrixXd Covariance::whole_from_dense() const {
  Eigen::Index u = 0;
  for (auto const& pb : parameter_blocks_) u += pb.dim;
  auto const m = static_cast<Eigen::Index>(elimination_->reduced_dim);
  // Each reduced scalar's parameter (the reduced blocks keep the parameters' order).
  std::vector<Eigen::Index> parameter_of(static_cast<std::size_t>(m));
  for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
    if (auto const ro = elimination_->reduced_offset[b]) {
      for (int c = 0; c < parameter_blocks_[b].dim; ++c)
        parameter_of[*ro + static_cast<std::size_t>(c)] =
            static_cast<Eigen::Index>(parameter_blocks_[b].offset) + c;
    }
  }
  Eigen::MatrixXd Q(u, u);
  for (Eigen::Index j = 0; j < m; ++j)  // Eq. M21a
    for (Eigen::Index i = 0; i < m; ++i)
      Q(parameter_of[static_cast<std::size_t>(i)], parameter_of[static_cast<std::size_t>(j)]) = Qss_.at(i, j);
  // Eq. M21c: Q(p, s) = −K_p Q_ss(loc_p, :) for every reduced s, and Q(s, p) its transpose.
  std::size_t const count = elimination_->eliminated.size();
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> rows(count);
  for (std::size_t e = 0; e < count; ++e) {
    auto const& el = elimination_->eliminated[e];
    Eigen::Matrix<double, 3, Eigen::Dynamic>& P = rows[e];
    P = Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, m);
    for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
      auto const ro = static_cast<Eigen::Index>(*elimination_->reduced_offset[el.reduced_blocks[k]]);
      for (int c = 0; c < parameter_blocks_[el.reduced_blocks[k]].dim; ++c) {
        auto const K_col = K_[e].col(el.local_offset[k] + c);
        for (Eigen::Index r = 0; r < m; ++r) P.col(r) -= K_col * Qss_.at(ro + c, r);
      }
    }
    auto const p0 = static_cast<Eigen::Index>(parameter_blocks_[el.parameter_block].offset);
    for (Eigen::Index r = 0; r < m; ++r) {
      Eigen::Index const s = parameter_of[static_cast<std::size_t>(r)];
      Q.block<3, 1>(p0, s) = P.col(r);
      Q.block<1, 3>(s, p0) = P.col(r).transpose();
    }
  }
  // Eq. M21b, and Q(p, p') = Q(p, loc_p')(−K_p')ᵀ between points.
  for (std::size_t e = 0; e < count; ++e) {
    auto const pe =
        static_cast<Eigen::Index>(parameter_blocks_[elimination_->eliminated[e].parameter_block].offset);
    for (std::size_t f = 0; f < count; ++f) {
      auto const& el = elimination_->eliminated[f];
      auto const pf = static_cast<Eigen::Index>(parameter_blocks_[el.parameter_block].offset);
      if (e == f) {
        Q.block<3, 3>(pe, pe) = Qpp_[e];
        continue;
      }
      Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
      for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
        auto const ro = static_cast<Eigen::Index>(*elimination_->reduced_offset[el.reduced_blocks[k]]);
        for (int c = 0; c < parameter_blocks_[el.reduced_blocks[k]].dim; ++c)
          q -= rows[e].col(ro + c) * K_[f].col(el.local_offset[k] + c).transpose();
      }
      Q.block<3, 3>(pe, pf) = q;
    }
  }
  return Q;
}

Eigen::MatrixXd Covariance::reduced_row(std::size_t q) const {
  if (auto const off = elimination_->reduced_offset[q]) {
    int const dim = parameter_blocks_[q].dim;
    return Qss_.combination({{static_cast<Eigen::Index>(*off), dim}}, Eigen::MatrixXd::Identity(dim, dim));
  }
  // Eq. M21c: Q(p, s) = −K_p Q_ss(loc_p, :).
  auto const e = static_cast<std::size_t>(elimination_->eliminated_index[q]);
  auto const& el = elimination_->eliminated[e];
  std::vector<std::pair<Eigen::Index, int>> segments;
  for (std::uint32_t b : el.reduced_blocks)
    segments.emplace_back(static_cast<Eigen::Index>(*elimination_->reduced_offset[b]),
                          parameter_blocks_[b].dim);
  return Qss_.combination(segments, -K_[e]);
}

Eigen::MatrixXd Covariance::block(std::size_t a, std::size_t b) const {
  if (Eigen::MatrixXd const* Q = whole()) {
    return Q->block(static_cast<Eigen::Index>(parameter_blocks_[a].offset),
                    static_cast<Eigen::Index>(parameter_blocks_[b].offset), parameter_blocks_[a].dim,
                    parameter_blocks_[b].dim);
  }
  auto const& oa = elimination_->reduced_offset[a];
  auto const& ob = elimination_->reduced_offset[b];
  int const da = parameter_blocks_[a].dim, db = parameter_blocks_[b].dim;
  if (oa && ob) return Qss_.block(static_cast<Eigen::Index>(*oa), static_cast<Eigen::Index>(*ob), da, db);
  if (!oa && a == b) return Qpp_[static_cast<std::size_t>(elimination_->eliminated_index[a])];
  // A point and a reduced block its own rows touch: the cached local part.
  auto local = [&](std::size_t p, std::size_t s) -> std::optional<Eigen::MatrixXd> {
    auto const e = static_cast<std::size_t>(elimination_->eliminated_index[p]);
    auto const& el = elimination_->eliminated[e];
    auto const col = el.column(s);
    if (!col) return std::nullopt;
    return Qps_[e].middleCols(*col, parameter_blocks_[s].dim);
  };
  if (ob) {
    if (auto q = local(a, b)) return *q;
    return reduced_row(a).middleCols(static_cast<Eigen::Index>(*ob), db);
  }
  if (oa) {
    if (auto q = local(b, a)) return q->transpose();
    return reduced_row(b).middleCols(static_cast<Eigen::Index>(*oa), da).transpose();
  }
  // Two different eliminated points: Q(a, b) = −Q(a, loc_b) K_bᵀ (Eq. M21c).
  auto const eb = static_cast<std::size_t>(elimination_->eliminated_index[b]);
  auto const& el = elimination_->eliminated[eb];
  Eigen::MatrixXd const row = reduced_row(a);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(da, db);
  for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
    int const dim = parameter_blocks_[el.reduced_blocks[k]].dim;
    out -=
        row.middleCols(static_cast<Eigen::Index>(*elimination_->reduced_offset[el.reduced_blocks[k]]), dim) *
        K_[eb].middleCols(el.local_offset[k], dim).transpose();
  }
  return out;
}

double Covariance::quadratic(std::size_t a, Eigen::Ref<Eigen::VectorXd const> const& g_a, std::size_t b,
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
      Qss_.copy_block(static_cast<Eigen::Index>(*oa), static_cast<Eigen::Index>(*ob), da, db, q);
      return g_a.dot(q * g_b);
    }
    if (!oa && a == b)
      return g_a.dot(Qpp_[static_cast<std::size_t>(elimination_->eliminated_index[a])] * g_b);
    if (!oa && ob) {
      auto const e = static_cast<std::size_t>(elimination_->eliminated_index[a]);
      if (auto const col = elimination_->eliminated[e].column(b))
        return g_a.dot(Qps_[e].middleCols(*col, db) * g_b);
    }
    if (oa && !ob) {
      auto const e = static_cast<std::size_t>(elimination_->eliminated_index[b]);
      if (auto const col = elimination_->eliminated[e].column(a))
        return g_b.dot(Qps_[e].middleCols(*col, da) * g_a);
    }
    return g_a.dot(block(a, b) * g_b);
  }
  // Plain sums: a product of a block with g_b would be a temporary (an allocation) per query.
  auto const oa = static_cast<Eigen::Index>(parameter_blocks_[a].offset);
  auto const ob = static_cast<Eigen::Index>(parameter_blocks_[b].offset);
  double q = 0.0;
  for (Eigen::Index c = 0; c < g_b.size(); ++c) {
    double const* const column = Q->col(ob + c).data() + oa;
    double s = 0.0;
    for (Eigen::Index r = 0; r < g_a.size(); ++r) s += g_a[r] * column[r];
    q += s * g_b[c];
  }
  return q;
}

Eigen::VectorXd Covariance::times(std::span<std::pair<std::uint32_t, model::BlockVector> const> g) const {
  Eigen::MatrixXd const* Q = whole();
  if (!Q) {
    // From the factors, one pass over Q_ss (Eq. M21e; block inverse of N with the points first):
    //   h = g_s − Σ_p E_loc(p) K_pᵀ g_p,  (Q g)_s = Q_ss h,  (Q g)_p = R⁺R⁺ᵀ g_p − K_p (Q_ss h)_loc(p).
    auto const m = static_cast<Eigen::Index>(elimination_->reduced_dim);
    Eigen::VectorXd h = Eigen::VectorXd::Zero(m);
    std::vector<Eigen::Vector3d> g_point(elimination_->eliminated.size(), Eigen::Vector3d::Zero());
    for (auto const& [b, gb] : g) {
      if (auto const ro = elimination_->reduced_offset[b]) {
        h.segment(static_cast<Eigen::Index>(*ro), gb.size()) += gb;
        continue;
      }
      auto const e = static_cast<std::size_t>(elimination_->eliminated_index[b]);
      g_point[e] += gb.head<3>();
      Eigen::VectorXd const Kg = K_[e].transpose() * gb.head<3>();
      auto const& el = elimination_->eliminated[e];
      for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
        int const dim = parameter_blocks_[el.reduced_blocks[k]].dim;
        h.segment(static_cast<Eigen::Index>(*elimination_->reduced_offset[el.reduced_blocks[k]]), dim) -=
            Kg.segment(el.local_offset[k], dim);
      }
    }
    Eigen::VectorXd const z =
        m > 0 ? Eigen::VectorXd(Qss_.combination({{0, m}}, h.transpose()).transpose()) : Eigen::VectorXd();
    Eigen::Index u = 0;
    for (auto const& pb : parameter_blocks_) u += pb.dim;
    Eigen::VectorXd out(u);
    for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
      auto const off = static_cast<Eigen::Index>(parameter_blocks_[b].offset);
      int const dim = parameter_blocks_[b].dim;
      if (auto const ro = elimination_->reduced_offset[b]) {
        out.segment(off, dim) = z.segment(static_cast<Eigen::Index>(*ro), dim);
        continue;
      }
      auto const e = static_cast<std::size_t>(elimination_->eliminated_index[b]);
      out.segment<3>(off) = Rpinv_[e] * (Rpinv_[e].transpose() * g_point[e]) -
                            K_[e] * elimination_->local(e, parameter_blocks_, z);
    }
    return out;
  }
  Eigen::VectorXd out = Eigen::VectorXd::Zero(Q->rows());
  for (auto const& [b, gb] : g) {
    auto const offset = static_cast<Eigen::Index>(parameter_blocks_[b].offset);
    for (Eigen::Index c = 0; c < gb.size(); ++c) out += gb[c] * Q->col(offset + c);
  }
  return out;
}

Eigen::MatrixXd Covariance::of_parameters(std::size_t first, std::size_t count) const {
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

double Covariance::observation(model::Linearization const& lin, std::size_t i) const {
  // Σ_{t,u} a_t Q(t, u) a_uᵀ over the blocks row i touches (Eq. M29), from the cached blocks:
  // Q_pp (M21b), Q(p, loc_p) (M21c) and Q_ss (M21a). No allocation: this runs per observation.
  std::uint32_t const k = block_of_row_[i];
  auto const& ob = blocks_[k];
  auto const r = static_cast<Eigen::Index>(i - ob.first_row);
  auto eliminated_point = [&] {  // the eliminated point the row touches, or −1
    int e = -1;
    for (int t = 0; t < ob.touched; ++t) {
      int const idx = elimination_->eliminated_index[ob.parameter_blocks[static_cast<std::size_t>(t)]];
      if (idx >= 0) e = idx;
    }
    return e;
  };
  // Eq. M29a: when the sum's terms exceed its value this many times, it has lost too many digits
  // (a target 20″ from the zenith: its direction's terms are 3e11 times its value, and its
  // redundancy, zero, came out 2e-5). The point's own form (M21b) then forms the difference first.
  constexpr double kCancellation = 1e4;
  auto checked = [&](double q, double magnitude) {
    if (magnitude <= kCancellation * std::abs(q)) return q;
    int const e = eliminated_point();
    return e >= 0 ? point_row(lin, k, r, static_cast<std::size_t>(e)) : q;
  };
  if (Eigen::MatrixXd const* Q = whole()) {
    // Σ_{t,u} a_t Q(t, u) a_uᵀ with each touched block's parameters contiguous in Q: plain loops
    // over at most 4 × 4 entries a pair, the row's entries read in place (stride: J's rows).
    Eigen::Index const ld = Q->rows();
    if (ob.touched == 1) {  // a polar row to a fixed marker: its station's block alone, unrolled
      auto const& J = lin.J[k][0];
      Eigen::Index const o = static_cast<Eigen::Index>(parameter_blocks_[ob.parameter_blocks[0]].offset);
      return kQuadratic[static_cast<std::size_t>(J.cols())](J.data() + r, J.rows(), Q->data() + o * ld + o,
                                                            ld);
    }
    double q = 0.0, magnitude = 0.0;
    for (int t = 0; t < ob.touched; ++t) {
      auto const& Jt = lin.J[k][static_cast<std::size_t>(t)];
      double const* const a_t = Jt.data() + r;
      Eigen::Index const st = Jt.rows(), dt = Jt.cols();
      Eigen::Index const ot = static_cast<Eigen::Index>(
          parameter_blocks_[ob.parameter_blocks[static_cast<std::size_t>(t)]].offset);
      for (int u = 0; u < ob.touched; ++u) {
        auto const& Ju = lin.J[k][static_cast<std::size_t>(u)];
        double const* const a_u = Ju.data() + r;
        Eigen::Index const su = Ju.rows();
        Eigen::Index const ou = static_cast<Eigen::Index>(
            parameter_blocks_[ob.parameter_blocks[static_cast<std::size_t>(u)]].offset);
        for (Eigen::Index c = 0; c < Ju.cols(); ++c) {
          double const* const column = Q->data() + (ou + c) * ld + ot;
          double s = 0.0;
          for (Eigen::Index d = 0; d < dt; ++d) s += a_t[d * st] * column[d];
          q += s * a_u[c * su];
          magnitude += std::abs(s * a_u[c * su]);
        }
      }
    }
    return checked(q, magnitude);
  }
  int const e = eliminated_point();
  double q = 0.0, magnitude = 0.0;
  auto add = [&](double term) {
    q += term;
    magnitude += std::abs(term);
  };
  for (int t = 0; t < ob.touched; ++t) {
    std::uint32_t const bt = ob.parameter_blocks[static_cast<std::size_t>(t)];
    auto const& Jt = lin.J[k][static_cast<std::size_t>(t)];
    auto const ot = elimination_->reduced_offset[bt];
    if (!ot) {  // the eliminated point itself
      auto const ee = static_cast<std::size_t>(e);
      add((Jt.row(r) * Qpp_[ee]).dot(Jt.row(r)));
      auto const& el = elimination_->eliminated[ee];
      for (int u = 0; u < ob.touched; ++u) {
        std::uint32_t const bu = ob.parameter_blocks[static_cast<std::size_t>(u)];
        if (bu == bt) continue;
        auto const& Ju = lin.J[k][static_cast<std::size_t>(u)];
        int const col = *el.column(bu);
        add(2.0 * (Jt.row(r) * Qps_[ee].middleCols(col, Ju.cols())).dot(Ju.row(r)));
      }
      continue;
    }
    for (int u = 0; u < ob.touched; ++u) {
      auto const ou = elimination_->reduced_offset[ob.parameter_blocks[static_cast<std::size_t>(u)]];
      if (!ou) continue;
      auto const& Ju = lin.J[k][static_cast<std::size_t>(u)];
      for (Eigen::Index a = 0; a < Jt.cols(); ++a) {
        for (Eigen::Index b = 0; b < Ju.cols(); ++b)
          add(Jt(r, a) * Qss_.at(static_cast<Eigen::Index>(*ot) + a, static_cast<Eigen::Index>(*ou) + b) *
              Ju(r, b));
      }
    }
  }
  return checked(q, magnitude);
}

double Covariance::point_row(model::Linearization const& lin, std::uint32_t k, Eigen::Index r,
                             std::size_t e) const {
  // Eq. M21b: a x = a_p R⁺ y + g x_loc, g = a_loc − a_p K, with y and x_loc independent, so
  // a Q aᵀ = |a_p R⁺|² + g Q_loc gᵀ. g is formed before any product with Q: where the point
  // absorbs the row (a target seen from one station), g vanishes instead of cancelling in Q's sums.
  auto const& ob = blocks_[k];
  auto const& el = elimination_->eliminated[e];
  Eigen::RowVector3d a_p = Eigen::RowVector3d::Zero();
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(el.local_dim);
  for (int t = 0; t < ob.touched; ++t) {
    std::uint32_t const bt = ob.parameter_blocks[static_cast<std::size_t>(t)];
    auto const& J = lin.J[k][static_cast<std::size_t>(t)];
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
    auto const ra = static_cast<Eigen::Index>(*elimination_->reduced_offset[el.reduced_blocks[a]]);
    for (std::size_t b = 0; b < el.reduced_blocks.size(); ++b) {
      int const db = parameter_blocks_[el.reduced_blocks[b]].dim;
      auto const rb = static_cast<Eigen::Index>(*elimination_->reduced_offset[el.reduced_blocks[b]]);
      q += g.segment(el.local_offset[a], da) * Qss_.block(ra, rb, da, db) *
           g.segment(el.local_offset[b], db).transpose();
    }
  }
  return q;
}

Eigen::MatrixXd Covariance::rows_of(std::vector<std::size_t> const& blocks) const {
  Eigen::MatrixXd const* Q = whole();
  if (!Q) return rows_from_factors(blocks);
  Eigen::Index rows = 0;
  for (std::size_t q : blocks) rows += parameter_blocks_[q].dim;
  Eigen::MatrixXd out(rows, Q->cols());
  rows = 0;
  for (std::size_t q : blocks) {
    out.middleRows(rows, parameter_blocks_[q].dim) =
        Q->middleRows(static_cast<Eigen::Index>(parameter_blocks_[q].offset), parameter_blocks_[q].dim);
    rows += parameter_blocks_[q].dim;
  }
  return out;
}

Eigen::MatrixXd Covariance::rows_from_factors(std::vector<std::size_t> const& blocks) const {
  std::size_t u = 0;
  for (auto const& pb : parameter_blocks_) u += static_cast<std::size_t>(pb.dim);
  // Row offset of each requested block in the stack.
  std::vector<Eigen::Index> first_row;
  Eigen::Index rows = 0;
  for (std::size_t q : blocks) {
    first_row.push_back(rows);
    rows += parameter_blocks_[q].dim;
  }
  Eigen::MatrixXd out(rows, static_cast<Eigen::Index>(u));
  // Over the reduced parameters first; each eliminated point then follows as −Q(q, loc_p) Kᵀ,
  // or Q_pp for q itself (Eqs. M21b, M21c): one product per point for the whole stack.
  Eigen::MatrixXd reduced(rows, static_cast<Eigen::Index>(elimination_->pattern->dim));
  for (std::size_t k = 0; k < blocks.size(); ++k)
    reduced.middleRows(first_row[k], parameter_blocks_[blocks[k]].dim) = reduced_row(blocks[k]);
  std::vector<std::ptrdiff_t> cols;  // a point's local columns in `reduced`
  Eigen::MatrixXd minus_K;
  for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
    auto const off = static_cast<Eigen::Index>(parameter_blocks_[b].offset);
    int const dim = parameter_blocks_[b].dim;
    if (auto const ro = elimination_->reduced_offset[b]) {
      out.middleCols(off, dim) = reduced.middleCols(static_cast<Eigen::Index>(*ro), dim);
      continue;
    }
    auto const e = static_cast<std::size_t>(elimination_->eliminated_index[b]);
    auto const& el = elimination_->eliminated[e];
    auto const& K = K_[e];
    // −Q(:, loc_p) Kᵀ as column axpys over the stack (contiguous): a general matrix product's
    // packing costs more than the product at these sizes (rows × 4 per reduced block, × 3).
    auto Qp = out.middleCols(off, dim);
    Qp.setZero();
    cols.resize(static_cast<std::size_t>(el.local_dim));
    for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
      int const d = parameter_blocks_[el.reduced_blocks[k]].dim;
      auto const ro = static_cast<std::ptrdiff_t>(*elimination_->reduced_offset[el.reduced_blocks[k]]);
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

Eigen::MatrixXd Covariance::dense() const {
  if (Eigen::MatrixXd const* Q = whole()) return *Q;
  std::size_t u = 0;
  for (auto const& pb : parameter_blocks_) u += static_cast<std::size_t>(pb.dim);
  Eigen::MatrixXd Q(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(u));
  for (std::size_t a = 0; a < parameter_blocks_.size(); ++a) {
    for (std::size_t b = 0; b < parameter_blocks_.size(); ++b) {
      Q.block(static_cast<Eigen::Index>(parameter_blocks_[a].offset),
              static_cast<Eigen::Index>(parameter_blocks_[b].offset), parameter_blocks_[a].dim,
              parameter_blocks_[b].dim) = block(a, b);
    }
  }
  return Q;
}

}  // namespace leverarm::solve
