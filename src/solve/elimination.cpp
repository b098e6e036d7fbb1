/// @file
/// Which parameter blocks are eliminated and how the reduced system is laid out (Eqs. M18a,
/// M18d): from the network's structure only, once per network.
#include <algorithm>
#include <span>

#include "normal_equations.hpp"

namespace leverarm::solve {

using model::ParameterInfo;

namespace {

// Per parameter block, whether it is eliminated: a point block is, unless an observation block
// touches it together with another point block (then both stay in the reduced system).
std::vector<bool> eliminable(std::vector<model::ParameterBlock> const& pblocks,
                             std::vector<model::ObservationBlock> const& oblocks) {
  std::vector<bool> eliminate(pblocks.size(), false);
  for (std::size_t b = 0; b < pblocks.size(); ++b)
    eliminate[b] = pblocks[b].owner == ParameterInfo::Owner::point;
  for (auto const& ob : oblocks) {
    int points = 0;
    for (std::uint32_t b : touched_blocks(ob)) points += pblocks[b].owner == ParameterInfo::Owner::point;
    if (points < 2) continue;
    for (std::uint32_t b : touched_blocks(ob)) eliminate[b] = false;
  }
  return eliminate;
}

// Each parameter block's place: its index among the eliminated points, or its reduced offset.
void lay_out(Elimination& e, std::vector<model::ParameterBlock> const& pblocks,
             std::vector<bool> const& eliminate) {
  e.eliminated_index.assign(pblocks.size(), -1);
  e.reduced_offset.assign(pblocks.size(), std::nullopt);
  for (std::size_t b = 0; b < pblocks.size(); ++b) {
    if (eliminate[b]) {
      e.eliminated_index[b] = static_cast<int>(e.eliminated.size());
      e.eliminated.push_back({b, {}, {}, {}, 0});
    } else {
      e.reduced_offset[b] = static_cast<Eigen::Index>(e.reduced_dim);
      e.reduced_dim += static_cast<std::size_t>(pblocks[b].dim);
    }
  }
}

// Each observation block to the eliminated point it touches, with the reduced blocks it touches
// besides; or to the direct blocks when it touches none.
void assign_observations(Elimination& e, std::vector<model::ObservationBlock> const& oblocks) {
  for (std::uint32_t k = 0; k < oblocks.size(); ++k) {
    auto const& ob = oblocks[k];
    int owner = -1;
    for (std::uint32_t b : touched_blocks(ob)) {
      int const idx = e.eliminated_index[b];
      if (idx >= 0) owner = idx;
    }
    if (owner < 0) {
      e.direct_blocks.push_back(k);
      continue;
    }
    Elimination::Eliminated& el = e.eliminated[static_cast<std::size_t>(owner)];
    el.observation_blocks.push_back(k);
    for (std::uint32_t const pb : touched_blocks(ob)) {
      if (e.eliminated_index[pb] >= 0) continue;
      if (std::find(el.reduced_blocks.begin(), el.reduced_blocks.end(), pb) == el.reduced_blocks.end())
        el.reduced_blocks.push_back(pb);
    }
  }
}

// Each eliminated point's local columns: its reduced blocks in order.
void local_columns(Elimination& e, std::vector<model::ParameterBlock> const& pblocks) {
  for (Elimination::Eliminated& el : e.eliminated) {
    std::sort(el.reduced_blocks.begin(), el.reduced_blocks.end());
    el.local_offset.clear();
    el.local_dim = 0;
    for (std::uint32_t pb : el.reduced_blocks) {
      el.local_offset.push_back(el.local_dim);
      el.local_dim += pblocks[pb].dim;
    }
  }
}

// The reduced blocks' dimensions and couplings (ReducedPattern::of's input); `too_large` when
// the couplings already show the reduced system to exceed kMaxReducedBytes.
struct ReducedGraph {
  std::vector<int> dims;
  std::vector<std::vector<int>> coupled;
  bool too_large = false;
};

// The reduced blocks' graph: two are coupled when one observation block or one eliminated point
// touches both. Each block's neighbours are collected from the cliques it lies in, so that memory
// grows with the distinct couplings, and counting stops as soon as the reduced system is bound to
// exceed kMaxReducedBytes: the pattern and its ordering then cost nothing (5 000 stations sharing
// one target are 12.5 million couplings).
ReducedGraph reduced_graph(Elimination const& e, std::vector<model::ParameterBlock> const& pblocks,
                           std::vector<model::ObservationBlock> const& oblocks) {
  ReducedGraph graph;
  auto& dims = graph.dims;
  std::vector<int> reduced_index(pblocks.size(), -1);
  for (std::size_t b = 0; b < pblocks.size(); ++b) {
    if (!e.reduced_offset[b]) continue;
    reduced_index[b] = static_cast<int>(dims.size());
    dims.push_back(pblocks[b].dim);
  }
  std::vector<std::span<std::uint32_t const>> cliques;
  for (std::uint32_t k : e.direct_blocks) cliques.push_back(touched_blocks(oblocks[k]));
  for (Elimination::Eliminated const& el : e.eliminated) cliques.emplace_back(el.reduced_blocks);
  std::vector<std::vector<std::uint32_t>> cliques_of(dims.size());
  for (std::uint32_t c = 0; c < cliques.size(); ++c) {
    for (std::uint32_t pb : cliques[c])
      if (reduced_index[pb] >= 0) cliques_of[static_cast<std::size_t>(reduced_index[pb])].push_back(c);
  }
  graph.coupled.resize(dims.size());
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
        graph.coupled[a].push_back(b);
        lower_nonzeros += static_cast<double>(dims[a]) * dims[static_cast<std::size_t>(b)];
      }
    }
    if (reduced_bytes_at_least(static_cast<Eigen::Index>(e.reduced_dim), lower_nonzeros) > kMaxReducedBytes) {
      graph.too_large = true;
      return graph;
    }
    cliques_of[a] = {};
  }
  return graph;
}

}  // namespace

Elimination Elimination::of(model::Network const& network, ReducedStorage storage) {
  auto const& pblocks = network.parameter_blocks();
  auto const& oblocks = network.blocks();
  Elimination e;
  lay_out(e, pblocks, eliminable(pblocks, oblocks));
  assign_observations(e, oblocks);
  local_columns(e, pblocks);
  ReducedGraph const graph = reduced_graph(e, pblocks, oblocks);
  e.pattern = std::make_shared<ReducedPattern const>(
      graph.too_large ? ReducedPattern::of(graph.dims, {}, ReducedStorage::dense)
                      : ReducedPattern::of(graph.dims, graph.coupled, storage));
  return e;
}

Eigen::VectorXd Elimination::local(std::size_t e, std::vector<model::ParameterBlock> const& blocks,
                                   Eigen::VectorXd const& reduced) const {
  Eliminated const& el = eliminated[e];
  Eigen::VectorXd loc(el.local_dim);
  for (std::size_t k = 0; k < el.reduced_blocks.size(); ++k) {
    int const dim = blocks[el.reduced_blocks[k]].dim;
    loc.segment(el.local_offset[k], dim) = reduced.segment(*reduced_offset[el.reduced_blocks[k]], dim);
  }
  return loc;
}

}  // namespace leverarm::solve
