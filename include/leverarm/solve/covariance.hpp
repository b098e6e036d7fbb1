#pragma once
/// @file
/// The cofactor matrix Qxx = N⁻¹ of an adjustment's parameters at the solution (Eq. M21), formed
/// block by block on demand from the solver's factors (Eqs. M21a–M21c). Its storage (the reduced
/// inverse and the eliminated points' factors) is the solver's and stays behind the interface.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "leverarm/model/network.hpp"

namespace leverarm::solve {

struct Elimination;
struct NormalEquations;
class ReducedInverse;

/// The parameters' cofactor matrix Qxx = N⁻¹ at the solution (Eq. M21). Blocks are formed when
/// asked for (Eqs. M21a–M21c), or read from the whole Qxx for a small problem.
class Covariance {
 public:
  /// From the solver's factors at the solution: the elimination, the points' factors in `normal`
  /// and the reduced inverse Q_ss.
  Covariance(model::Network const& network, std::shared_ptr<Elimination const> elimination,
             NormalEquations const& normal, ReducedInverse reduced_inverse);
  Covariance(Covariance const&) = delete;
  Covariance& operator=(Covariance const&) = delete;
  ~Covariance();

  /// The elimination it was formed with (shared: the next adjustment of the network reuses it).
  [[nodiscard]] std::shared_ptr<Elimination const> const& elimination() const;

  /// Q between two parameter blocks (dim_a × dim_b).
  [[nodiscard]] Eigen::MatrixXd block(std::size_t a, std::size_t b) const;
  /// g_aᵀ Q(a, b) g_b for vectors over two parameter blocks.
  [[nodiscard]] double quadratic(std::size_t a, Eigen::Ref<Eigen::VectorXd const> const& g_a, std::size_t b,
                                 Eigen::Ref<Eigen::VectorXd const> const& g_b) const;
  /// Q of `count` consecutive parameters from `first`, all in one parameter block.
  [[nodiscard]] Eigen::MatrixXd of_parameters(std::size_t first, std::size_t count) const;
  /// a_i Qxx a_iᵀ: the cofactor of the adjusted observation i (Eq. M29).
  [[nodiscard]] double observation(model::Linearization const& lin, std::size_t i) const;
  /// Q(q, :): the rows of Qxx of parameter block q over all parameters (dim_q × u), for the
  /// effect of every observation on one block (Eq. M39): Q(q, :) a_iᵀ.
  [[nodiscard]] Eigen::MatrixXd rows_of(std::size_t q) const { return rows_of(std::vector{q}); }
  /// The rows of several blocks, stacked in the order given: one pass over the points for all.
  [[nodiscard]] Eigen::MatrixXd rows_of(std::vector<std::size_t> const& blocks) const;
  /// Q·g for a g that is nonzero on a few parameter blocks only, given as (block, g_block)
  /// pairs. Over all parameters (u).
  [[nodiscard]] Eigen::VectorXd times(std::span<std::pair<std::uint32_t, model::BlockVector> const> g) const;
  /// The whole Qxx, dense (u × u): for tests and small problems only.
  [[nodiscard]] Eigen::MatrixXd dense() const;

 private:
  class Impl;  // src/solve/covariance_impl.hpp
  std::unique_ptr<Impl const> impl_;
};

}  // namespace leverarm::solve
