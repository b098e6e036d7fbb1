#pragma once
/// @file
/// The storage behind the public Covariance (Eq. M21): the reduced inverse Q_ss and, per
/// eliminated point, its factors and cached blocks (Eqs. M21a–M21c). A private header of the
/// solver: covariance.cpp forms the blocks, covariance_observation.cpp the observations' a Q aᵀ.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <utility>
#include <vector>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/covariance.hpp"
#include "linear_solver.hpp"
#include "normal_equations.hpp"

namespace leverarm::solve {

/// Up to this many parameters the whole Qxx is formed (at most 32 KB) on the first query: the
/// statistics' many small queries (a lever-arm survey asks thousands) then read it instead of
/// recombining the factors each time, which costs more in bookkeeping than in arithmetic at
/// these sizes. Every query of one problem takes the same path, so the numbers do not depend on
/// which came first.
inline constexpr std::size_t kDenseCovarianceUpTo = 64;

/// Qxx held as the reduced inverse and the point factors; the public Covariance's queries, one
/// for one.
class Covariance::Impl {
 public:
  Impl(model::Network const& network, std::shared_ptr<Elimination const> elimination,
       NormalEquations const& normal, ReducedInverse reduced_inverse);

  [[nodiscard]] std::shared_ptr<Elimination const> const& elimination() const { return elimination_; }
  [[nodiscard]] Eigen::MatrixXd block(std::size_t a, std::size_t b) const;
  [[nodiscard]] double quadratic(std::size_t a, Eigen::Ref<Eigen::VectorXd const> const& g_a, std::size_t b,
                                 Eigen::Ref<Eigen::VectorXd const> const& g_b) const;
  [[nodiscard]] Eigen::MatrixXd of_parameters(std::size_t first, std::size_t count) const;
  [[nodiscard]] double observation(model::Linearization const& lin, std::size_t i) const;
  [[nodiscard]] Eigen::MatrixXd rows_of(std::vector<std::size_t> const& blocks) const;
  [[nodiscard]] Eigen::VectorXd times(std::span<std::pair<std::uint32_t, model::BlockVector> const> g) const;
  [[nodiscard]] Eigen::MatrixXd dense() const;

 private:
  // The first parameter of block b in x: its offset in Qxx.
  [[nodiscard]] Eigen::Index first_parameter(std::size_t b) const {
    return static_cast<Eigen::Index>(parameter_blocks_[b].offset);
  }
  // Eliminated block b's place among the eliminated points (Elimination::eliminated).
  [[nodiscard]] std::size_t point_index(std::size_t b) const {
    return static_cast<std::size_t>(elimination_->eliminated_index[b]);
  }
  // Q(q, :) over the reduced parameters (dim_q × m).
  [[nodiscard]] Eigen::MatrixXd reduced_row(std::size_t q) const;
  // rows_of from the reduced inverse and the point factors (Eqs. M21b, M21c).
  [[nodiscard]] Eigen::MatrixXd rows_from_factors(std::vector<std::size_t> const& blocks) const;
  // The whole Qxx from a dense Q_ss, each point's rows formed once (Eqs. M21a–M21c).
  [[nodiscard]] Eigen::MatrixXd whole_from_dense() const;
  // a Q aᵀ of one observation row as a sum of terms, with the sum of their magnitudes (Eq. M29a).
  struct RowSum {
    double q = 0.0;
    double magnitude = 0.0;
    void add(double term) {
      q += term;
      magnitude += std::abs(term);
    }
  };
  // Row r of observation block k over the whole Qxx of a small problem.
  [[nodiscard]] RowSum row_sum_over_whole(Eigen::MatrixXd const& Q, model::Linearization const& lin,
                                          std::uint32_t k, Eigen::Index r) const;
  // Row r of observation block k over the cached blocks Q_pp, Q(p, loc_p) and Q_ss.
  [[nodiscard]] RowSum row_sum_over_blocks(model::Linearization const& lin, std::uint32_t k,
                                           Eigen::Index r) const;
  // The sum, or the point's own form where the sum has cancelled (Eq. M29a).
  [[nodiscard]] double checked(model::Linearization const& lin, std::uint32_t k, Eigen::Index r,
                               RowSum const& sum) const;
  // The eliminated point observation block `ob` touches, or −1.
  [[nodiscard]] int eliminated_point(model::ObservationBlock const& ob) const;
  // a Q aᵀ of row r of observation block k, which touches eliminated point e, in the point's own
  // form (Eqs. M21b, M29a): precise where the sum over Q's blocks cancels.
  [[nodiscard]] double point_row(model::Linearization const& lin, std::uint32_t k, Eigen::Index r,
                                 std::size_t e) const;
  // The network's structure, copied: a Covariance outlives moves of the Network it came from.
  std::vector<model::ParameterBlock> parameter_blocks_;
  std::vector<model::ObservationBlock> blocks_;
  std::vector<std::uint32_t> block_of_row_;
  std::shared_ptr<Elimination const> elimination_;
  ReducedInverse Qss_;
  std::vector<Eigen::Matrix3d> Qpp_;    // per eliminated point (Eq. M21b)
  std::vector<Eigen::MatrixXd> K_;      // R⁺ R_ps per eliminated point (3 × local_dim)
  std::vector<Eigen::Matrix3d> Rpinv_;  // R⁺ per eliminated point
  std::vector<Eigen::MatrixXd> Qps_;    // Q(p, loc_p) = −K Q_loc per eliminated point (Eq. M21c)
  // All of Qxx for a small problem (kDenseCovarianceUpTo), formed once on first use; else empty.
  [[nodiscard]] Eigen::MatrixXd const* whole() const;
  bool small_ = false;
  mutable std::once_flag whole_once_;
  mutable Eigen::MatrixXd whole_;
};

}  // namespace leverarm::solve
