#include "leverarm/solve/reduced_matrix.hpp"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <numeric>

namespace leverarm::solve {

namespace {

// A sparse factorization is chosen when its predicted work, times this factor, is below the
// dense one's (Eq. M18d). Measured (docs/performance.md, "Dense or sparse"; 200 stations, order
// 800): at a predicted ratio of 12.8 the sparse path takes 22 ms against 40, at 4.6 it takes 42
// against 31. Eigen's simplicial (scalar, up-looking) Cholesky and the selected inverse run
// about 6–8 times slower per flop than the blocked dense kernels.
constexpr double kSparseSlowdown = 8.0;
// Below this order the dense path is always taken: a few hundred reduced unknowns factorize in
// well under a millisecond, and the dense path's rank analysis is the exact one (Eq. M19).
constexpr Eigen::Index kSparseFrom = 400;

}  // namespace

ReducedPattern ReducedPattern::of(std::vector<int> const& dims, std::vector<std::vector<int>> const& coupled,
                                  ReducedStorage storage) {
  ReducedPattern p;
  auto const nb = static_cast<int>(dims.size());
  p.block_dim = dims;
  p.block_offset.resize(dims.size());
  for (int b = 0; b < nb; ++b) {
    p.block_offset[static_cast<std::size_t>(b)] = p.dim;
    p.dim += dims[static_cast<std::size_t>(b)];
  }
  p.block_at.assign(static_cast<std::size_t>(p.dim), -1);
  for (int b = 0; b < nb; ++b)
    p.block_at[static_cast<std::size_t>(p.block_offset[static_cast<std::size_t>(b)])] = b;
  auto const m = static_cast<double>(p.dim);
  p.dense_flops = m * m * m / 3.0;
  if (storage == ReducedStorage::dense || nb == 0) return p;
  if (storage == ReducedStorage::automatic && p.dim < kSparseFrom) return p;

  // A fill-reducing order of the blocks (approximate minimum degree on the block graph).
  std::vector<Eigen::Triplet<double, int>> edges;
  for (int b = 0; b < nb; ++b) {
    edges.emplace_back(b, b, 1.0);
    for (int c : coupled[static_cast<std::size_t>(b)]) {
      edges.emplace_back(b, c, 1.0);
      edges.emplace_back(c, b, 1.0);
    }
  }
  Eigen::SparseMatrix<double, Eigen::ColMajor, int> graph(nb, nb);
  graph.setFromTriplets(edges.begin(), edges.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
  Eigen::AMDOrdering<int>()(graph, order);
  p.position.assign(static_cast<std::size_t>(nb), 0);
  std::vector<int> block_of_place(static_cast<std::size_t>(nb));
  for (int k = 0; k < nb; ++k) {
    int const b = order.indices()[k];
    block_of_place[static_cast<std::size_t>(k)] = b;
    p.position[static_cast<std::size_t>(b)] = k;
  }

  // The symbolic factor of the block graph in that order: row k of L is the set of nodes
  // reached from k's lower neighbours up the elimination tree (Liu; Davis, "Direct Methods for
  // Sparse Linear Systems", §4.1–4.2). Its block column structure gives the scalar pattern.
  std::vector<std::vector<int>> lower(static_cast<std::size_t>(nb));  // per place: lower neighbours
  for (int b = 0; b < nb; ++b) {
    int const k = p.position[static_cast<std::size_t>(b)];
    for (int c : coupled[static_cast<std::size_t>(b)]) {
      int const j = p.position[static_cast<std::size_t>(c)];
      if (j < k) lower[static_cast<std::size_t>(k)].push_back(j);
      if (k < j) lower[static_cast<std::size_t>(j)].push_back(k);
    }
  }
  std::vector<int> parent(static_cast<std::size_t>(nb), -1), mark(static_cast<std::size_t>(nb), -1);
  std::vector<double> column_rows(static_cast<std::size_t>(nb), 0.0);  // scalar rows below each block
  for (int k = 0; k < nb; ++k) {
    mark[static_cast<std::size_t>(k)] = k;
    int const dk = dims[static_cast<std::size_t>(block_of_place[static_cast<std::size_t>(k)])];
    for (int j : lower[static_cast<std::size_t>(k)]) {
      for (int i = j; mark[static_cast<std::size_t>(i)] != k;) {
        mark[static_cast<std::size_t>(i)] = k;
        column_rows[static_cast<std::size_t>(i)] += dk;  // L(k, i) is a nonzero block
        if (parent[static_cast<std::size_t>(i)] < 0) parent[static_cast<std::size_t>(i)] = k;
        i = parent[static_cast<std::size_t>(i)];
      }
    }
  }
  double flops = 0.0, nonzeros = 0.0;
  for (int k = 0; k < nb; ++k) {
    int const d = dims[static_cast<std::size_t>(block_of_place[static_cast<std::size_t>(k)])];
    for (int c = 0; c < d; ++c) {
      double const count = column_rows[static_cast<std::size_t>(k)] + (d - c);
      flops += count * count;
      nonzeros += count;
    }
  }
  p.sparse_flops = flops;
  p.factor_nonzeros = static_cast<std::size_t>(nonzeros);
  p.sparse = storage == ReducedStorage::sparse || kSparseSlowdown * p.sparse_flops < p.dense_flops;
  if (!p.sparse) {
    p.position.clear();
    return p;
  }

  // Scalar layout in the permuted order, and the lower block triangle of S (diagonal blocks whole).
  p.permuted_offset.resize(static_cast<std::size_t>(nb));
  Eigen::Index next = 0;
  for (int k = 0; k < nb; ++k) {
    int const b = block_of_place[static_cast<std::size_t>(k)];
    p.permuted_offset[static_cast<std::size_t>(b)] = next;
    next += dims[static_cast<std::size_t>(b)];
  }
  p.permuted_scalar.resize(p.dim);
  for (int b = 0; b < nb; ++b) {
    for (int c = 0; c < dims[static_cast<std::size_t>(b)]; ++c)
      p.permuted_scalar[p.block_offset[static_cast<std::size_t>(b)] + c] =
          static_cast<int>(p.permuted_offset[static_cast<std::size_t>(b)] + c);
  }
  p.column_blocks.assign(static_cast<std::size_t>(nb), {});
  for (int k = 0; k < nb; ++k) p.column_blocks[static_cast<std::size_t>(k)].emplace_back(k, 0);
  for (int k = 0; k < nb; ++k) {
    for (int j : lower[static_cast<std::size_t>(k)])
      p.column_blocks[static_cast<std::size_t>(j)].emplace_back(k, 0);
  }
  for (int k = 0; k < nb; ++k) {
    auto& rows = p.column_blocks[static_cast<std::size_t>(k)];
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    int offset = 0;
    for (auto& [place, row] : rows) {
      row = offset;
      offset += dims[static_cast<std::size_t>(block_of_place[static_cast<std::size_t>(place)])];
    }
  }
  Eigen::SparseMatrix<double> zero(p.dim, p.dim);
  Eigen::VectorXi per_column(p.dim);
  for (int k = 0; k < nb; ++k) {
    int const b = block_of_place[static_cast<std::size_t>(k)];
    int rows = 0;
    for (auto const& [place, row] : p.column_blocks[static_cast<std::size_t>(k)])
      rows += dims[static_cast<std::size_t>(block_of_place[static_cast<std::size_t>(place)])];
    for (int c = 0; c < dims[static_cast<std::size_t>(b)]; ++c)
      per_column[p.permuted_offset[static_cast<std::size_t>(b)] + c] = rows;
  }
  zero.reserve(per_column);
  for (int k = 0; k < nb; ++k) {
    int const b = block_of_place[static_cast<std::size_t>(k)];
    for (int c = 0; c < dims[static_cast<std::size_t>(b)]; ++c) {
      Eigen::Index const col = p.permuted_offset[static_cast<std::size_t>(b)] + c;
      for (auto const& [place, row] : p.column_blocks[static_cast<std::size_t>(k)]) {
        int const rb = block_of_place[static_cast<std::size_t>(place)];
        for (int r = 0; r < dims[static_cast<std::size_t>(rb)]; ++r)
          zero.insert(p.permuted_offset[static_cast<std::size_t>(rb)] + r, col) = 0.0;
      }
    }
  }
  zero.makeCompressed();
  p.zero.swap(zero);  // Eigen 3.4 has no move assignment for SparseMatrix
  return p;
}

ReducedMatrix::ReducedMatrix(std::shared_ptr<ReducedPattern const> pattern) : pattern_(std::move(pattern)) {
  if (pattern_->sparse) {
    sparse_ = pattern_->zero;
  } else {
    dense_ = Eigen::MatrixXd::Zero(pattern_->dim, pattern_->dim);
  }
}

int ReducedMatrix::row_in_column(int row_place, int column_place) const {
  auto const& rows = pattern_->column_blocks[static_cast<std::size_t>(column_place)];
  auto const it = std::lower_bound(rows.begin(), rows.end(), std::pair<int, int>(row_place, -1));
  LEVERARM_ASSERT(it != rows.end() && it->first == row_place, "a block outside the reduced pattern");
  return it->second;
}

Eigen::VectorXd ReducedMatrix::diagonal() const {
  if (!sparse()) return dense_.diagonal();
  Eigen::VectorXd d(rows());
  for (Eigen::Index j = 0; j < rows(); ++j)
    d[j] = sparse_.coeff(pattern_->permuted_scalar[j], pattern_->permuted_scalar[j]);
  return d;
}

void ReducedMatrix::scale_diagonal(double factor) {
  if (!sparse()) {
    dense_.diagonal() *= factor;
    return;
  }
  for (Eigen::Index j = 0; j < rows(); ++j) sparse_.coeffRef(j, j) *= factor;
}

ReducedMatrix ReducedMatrix::scaled(Eigen::VectorXd const& scale) const {
  ReducedMatrix out;
  out.pattern_ = pattern_;
  if (!sparse()) {
    out.dense_ = scale.asDiagonal() * dense_ * scale.asDiagonal();
    for (Eigen::Index j = 0; j < rows(); ++j) {
      if (scale[j] == 0.0) out.dense_(j, j) = 0.0;
    }
    return out;
  }
  Eigen::VectorXd permuted(rows());
  for (Eigen::Index j = 0; j < rows(); ++j) permuted[pattern_->permuted_scalar[j]] = scale[j];
  out.sparse_ = sparse_;
  for (Eigen::Index col = 0; col < out.sparse_.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(out.sparse_, col); it; ++it) {
      it.valueRef() *= permuted[it.row()] * permuted[col];
      if (it.row() == col && permuted[col] == 0.0) it.valueRef() = 0.0;
    }
  }
  return out;
}

Eigen::MatrixXd ReducedMatrix::to_dense() const {
  if (!sparse()) return dense_;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(rows(), rows());
  Eigen::VectorXi logical(rows());
  for (Eigen::Index j = 0; j < rows(); ++j) logical[pattern_->permuted_scalar[j]] = static_cast<int>(j);
  for (Eigen::Index col = 0; col < sparse_.outerSize(); ++col) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(sparse_, col); it; ++it) {
      if (it.row() < col) continue;  // the lower triangle is the matrix
      out(logical[it.row()], logical[col]) = it.value();
      out(logical[col], logical[it.row()]) = it.value();
    }
  }
  return out;
}

namespace {
// At the peak, five reduced-size arrays are alive: during a variance-component reweighting (M46)
// the adjustment's covariance, the one being formed, and the matrix, its scaled factor and the
// new inverse of the step (measured: 1.50 GB for a dense order of 6 002, 5.2 m² doubles).
constexpr double kCopies = 5.0;
// Sparse storage, per scalar: S's pattern and values (an index and a value, 12 bytes), and L and
// Z on L's pattern (24 bytes).
constexpr double kSparseBytesOfS = 12.0;
constexpr double kSparseBytesOfL = 24.0;
}  // namespace

double reduced_bytes(ReducedPattern const& pattern) {
  auto const m = static_cast<double>(pattern.dim);
  if (!pattern.sparse) return kCopies * m * m * sizeof(double);
  return kCopies * (kSparseBytesOfS * static_cast<double>(pattern.zero.nonZeros()) +
                    kSparseBytesOfL * static_cast<double>(pattern.factor_nonzeros));
}

double reduced_bytes_at_least(Eigen::Index dim, double lower_nonzeros) {
  auto const m = static_cast<double>(dim);
  // L holds at least S's lower triangle.
  return std::min(kCopies * m * m * sizeof(double),
                  kCopies * (kSparseBytesOfS + kSparseBytesOfL) * lower_nonzeros);
}

}  // namespace leverarm::solve
