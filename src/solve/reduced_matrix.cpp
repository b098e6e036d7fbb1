// The reduced normal matrix's pattern and storage, and its predicted size (Eq. M18d).
#include "reduced_matrix.hpp"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <numeric>

namespace leverarm::solve {

namespace {

// A sparse factorization is chosen when its predicted work, times this factor, is below the
// dense one's (Eq. M18d; docs/performance.md, "Dense or sparse": at 200 stations, order 800, a
// predicted ratio of 12.8 makes the sparse path take 22 ms against 40, 4.6 makes it 42 against
// 31). Eigen's simplicial (scalar, up-looking) Cholesky and the selected inverse run several
// times slower per flop than the blocked dense kernels.
constexpr double kSparseSlowdown = 8.0;
// Below this order the dense path is always taken: a few hundred reduced unknowns factorize in
// well under a millisecond, and the dense path's rank analysis is the exact one (Eq. M19).
constexpr Eigen::Index kSparseFrom = 400;

// Places in the fill-reducing order: per place, the block there.
using BlockOfPlace = std::vector<std::size_t>;
// Per place, the places of its lower neighbours in the block graph.
using LowerNeighbours = std::vector<std::vector<int>>;

// Each block's first scalar in the logical layout, and the blocks' starts per scalar.
void lay_out_blocks(ReducedPattern& p, std::vector<int> const& dims) {
  p.block_dim = dims;
  p.block_offset.resize(dims.size());
  for (std::size_t b = 0; b < dims.size(); ++b) {
    p.block_offset[b] = p.dim;
    p.dim += dims[b];
  }
  p.block_at.assign(static_cast<std::size_t>(p.dim), -1);
  for (std::size_t b = 0; b < dims.size(); ++b)
    p.block_at[static_cast<std::size_t>(p.block_offset[b])] = static_cast<int>(b);
}

// A fill-reducing order of the blocks (approximate minimum degree on the block graph) into
// p.position; the block at each place.
BlockOfPlace fill_reducing_order(ReducedPattern& p, std::vector<std::vector<int>> const& coupled) {
  std::size_t const blocks = p.block_dim.size();
  auto const nb = static_cast<int>(blocks);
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
  p.position.assign(blocks, 0);
  BlockOfPlace block_of_place(blocks);
  for (int k = 0; k < nb; ++k) {
    auto const b = static_cast<std::size_t>(order.indices()[k]);
    block_of_place[static_cast<std::size_t>(k)] = b;
    p.position[b] = k;
  }
  return block_of_place;
}

// Per place, the places of the blocks coupled to it that come before it.
LowerNeighbours lower_neighbours(std::vector<int> const& position,
                                 std::vector<std::vector<int>> const& coupled) {
  LowerNeighbours lower(position.size());
  for (std::size_t b = 0; b < position.size(); ++b) {
    int const k = position[b];
    for (int c : coupled[b]) {
      int const j = position[static_cast<std::size_t>(c)];
      if (j < k) lower[static_cast<std::size_t>(k)].push_back(j);
      if (k < j) lower[static_cast<std::size_t>(j)].push_back(k);
    }
  }
  return lower;
}

// The symbolic factor of the block graph in that order: row k of L is the set of nodes reached
// from k's lower neighbours up the elimination tree (Liu; Davis, "Direct Methods for Sparse
// Linear Systems", §4.1–4.2). Its column counts give the predicted work and nonzeros.
void predict_sparse_cost(ReducedPattern& p, std::vector<int> const& dims, BlockOfPlace const& block_of_place,
                         LowerNeighbours const& lower) {
  auto const nb = static_cast<int>(dims.size());
  std::vector<int> parent(dims.size(), -1), mark(dims.size(), -1);
  std::vector<double> column_rows(dims.size(), 0.0);  // scalar rows below each block
  for (int k = 0; k < nb; ++k) {
    auto const place = static_cast<std::size_t>(k);
    mark[place] = k;
    int const dk = dims[block_of_place[place]];
    for (int j : lower[place]) {
      for (int i = j; mark[static_cast<std::size_t>(i)] != k;) {
        auto const at = static_cast<std::size_t>(i);
        mark[at] = k;
        column_rows[at] += dk;  // L(k, i) is a nonzero block
        if (parent[at] < 0) parent[at] = k;
        i = parent[at];
      }
    }
  }
  double flops = 0.0, nonzeros = 0.0;
  for (std::size_t k = 0; k < dims.size(); ++k) {
    int const d = dims[block_of_place[k]];
    for (int c = 0; c < d; ++c) {
      double const count = column_rows[k] + (d - c);
      flops += count * count;
      nonzeros += count;
    }
  }
  p.sparse_flops = flops;
  p.factor_nonzeros = static_cast<std::size_t>(nonzeros);
}

// The scalar layout in the permuted order.
void lay_out_permuted(ReducedPattern& p, std::vector<int> const& dims, BlockOfPlace const& block_of_place) {
  p.permuted_offset.resize(dims.size());
  Eigen::Index next = 0;
  for (std::size_t b : block_of_place) {
    p.permuted_offset[b] = next;
    next += dims[b];
  }
  p.permuted_scalar.resize(p.dim);
  for (std::size_t b = 0; b < dims.size(); ++b) {
    for (int c = 0; c < dims[b]; ++c)
      p.permuted_scalar[p.block_offset[b] + c] = static_cast<int>(p.permuted_offset[b] + c);
  }
}

// Per place, the places of the lower block triangle's blocks in its column (diagonal block
// included) and their first rows within it.
void column_structure(ReducedPattern& p, std::vector<int> const& dims, BlockOfPlace const& block_of_place,
                      LowerNeighbours const& lower) {
  auto const nb = static_cast<int>(dims.size());
  p.column_blocks.assign(dims.size(), {});
  for (int k = 0; k < nb; ++k) p.column_blocks[static_cast<std::size_t>(k)].emplace_back(k, 0);
  for (int k = 0; k < nb; ++k) {
    for (int j : lower[static_cast<std::size_t>(k)])
      p.column_blocks[static_cast<std::size_t>(j)].emplace_back(k, 0);
  }
  for (auto& rows : p.column_blocks) {
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    int offset = 0;
    for (auto& [place, row] : rows) {
      row = offset;
      offset += dims[block_of_place[static_cast<std::size_t>(place)]];
    }
  }
}

// The lower block triangle's pattern (diagonal blocks whole) in the permuted order, zero.
void zero_pattern(ReducedPattern& p, std::vector<int> const& dims, BlockOfPlace const& block_of_place) {
  Eigen::SparseMatrix<double> zero(p.dim, p.dim);
  Eigen::VectorXi per_column(p.dim);
  for (std::size_t k = 0; k < dims.size(); ++k) {
    std::size_t const b = block_of_place[k];
    int rows = 0;
    for (auto const& [place, row] : p.column_blocks[k])
      rows += dims[block_of_place[static_cast<std::size_t>(place)]];
    for (int c = 0; c < dims[b]; ++c) per_column[p.permuted_offset[b] + c] = rows;
  }
  zero.reserve(per_column);
  for (std::size_t k = 0; k < dims.size(); ++k) {
    std::size_t const b = block_of_place[k];
    for (int c = 0; c < dims[b]; ++c) {
      Eigen::Index const col = p.permuted_offset[b] + c;
      for (auto const& [place, row] : p.column_blocks[k]) {
        std::size_t const rb = block_of_place[static_cast<std::size_t>(place)];
        for (int r = 0; r < dims[rb]; ++r) zero.insert(p.permuted_offset[rb] + r, col) = 0.0;
      }
    }
  }
  zero.makeCompressed();
  p.zero.swap(zero);  // Eigen 3.4 has no move assignment for SparseMatrix
}

}  // namespace

ReducedPattern ReducedPattern::of(std::vector<int> const& dims, std::vector<std::vector<int>> const& coupled,
                                  ReducedStorage storage) {
  ReducedPattern p;
  lay_out_blocks(p, dims);
  auto const m = static_cast<double>(p.dim);
  p.dense_flops = m * m * m / 3.0;
  if (storage == ReducedStorage::dense || dims.empty()) return p;
  if (storage == ReducedStorage::automatic && p.dim < kSparseFrom) return p;

  BlockOfPlace const block_of_place = fill_reducing_order(p, coupled);
  LowerNeighbours const lower = lower_neighbours(p.position, coupled);
  predict_sparse_cost(p, dims, block_of_place, lower);
  p.sparse = storage == ReducedStorage::sparse || kSparseSlowdown * p.sparse_flops < p.dense_flops;
  if (!p.sparse) {
    p.position.clear();
    return p;
  }
  lay_out_permuted(p, dims, block_of_place);
  column_structure(p, dims, block_of_place, lower);
  zero_pattern(p, dims, block_of_place);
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
// new inverse of the step (a dense order of 6 002 peaks at 1.50 GB, 5.2 m² doubles).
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
