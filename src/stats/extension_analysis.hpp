#pragma once
/// @file
/// The one-parameter extension of the model (Eq. M48), its test and its correlation with other
/// tests (Eqs. M49, M50), and the greedy ranking of competing extensions (Eq. M51'). A private
/// header of the diagnosis (diagnosis.cpp); the unit tests reach it too.

#include <Eigen/Core>
#include <boost/container/small_vector.hpp>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/diagnosis.hpp"

namespace leverarm::stats {

/// The model extended by one parameter (Eq. M48): l_i = f_i(x) + c_i·∇ + e_i for the listed
/// observations, c_i = 0 for the others. Observations with weight 0 are ignored.
using Extension = std::vector<std::pair<std::size_t, double>>;

/// What the adjustment's residuals say about ∇ (Eq. M49). `w` = ∇̂ / σ(∇̂) with σ0 = 1; a single
/// observation's `w` is its w-test with the opposite sign (∇ is observed minus true).
struct ExtensionTest {
  double estimate = 0.0;  ///< ∇̂ [m or rad]
  double sd = 0.0;        ///< σ(∇̂) for σ0 = 1
  double w = 0.0;
  bool estimable = false;  ///< false when the residuals do not see ∇ (cᵀPQvvPc ≈ 0)
};

/// The extension's test, and its correlation with other extensions' tests (Eqs. M49, M50). The
/// test needs Q only between the few parameter blocks the extension touches; the correlations need
/// Q·g over all parameters, computed on first use.
class ExtensionAnalysis {
 public:
  ExtensionAnalysis(model::Network const& network, solve::Adjustment const& adj,
                    std::span<std::pair<std::size_t, double> const> extension);

  [[nodiscard]] ExtensionTest const& test() const { return test_; }
  /// Correlation of the two tests (Eq. M50); 0 when either is not estimable.
  [[nodiscard]] double correlation_with(ExtensionAnalysis const& other) const;
  /// Correlation with observation j's w-test; 0 for excluded observations.
  [[nodiscard]] double correlation_with(std::size_t j) const;
  /// Q·g over all parameters (u), formed on first use.
  [[nodiscard]] Eigen::VectorXd const& Qg() const;

 private:
  friend Eigen::MatrixXd correlation_matrix(std::vector<ExtensionAnalysis const*> const& pool);
  friend Eigen::MatrixXd observation_correlations(std::vector<ExtensionAnalysis const*> const& analyses,
                                                  Eigen::Ref<Eigen::VectorXd const> const& redundancy);
  // cᵀPc': the weighted products over the observations both extensions name.
  [[nodiscard]] double shared_cPc(ExtensionAnalysis const& other) const;
  model::Network const* network_;
  solve::Adjustment const* adj_;
  // Held in place for a single observation (the diagnosis makes one per flagged observation).
  boost::container::small_vector<std::pair<std::size_t, double>, 1> extension_;  ///< active rows only
  /// g = Σ p_i c_i a_iᵀ per parameter block
  boost::container::small_vector<std::pair<std::uint32_t, model::BlockVector>, model::kMaxTouched> g_;
  mutable Eigen::VectorXd Qg_;  ///< Q·g over all parameters, on demand
  double n_ = 0.0;              ///< cᵀPQvvPc = cᵀPc − gᵀQg
  ExtensionTest test_;
};

/// The correlations of every pair of tests in `pool` (Eq. M50) as a matrix with ones on the
/// diagonal (0 off it where either is not estimable): gᵀ·(Q G) one row at a time instead of
/// one pair at a time.
[[nodiscard]] Eigen::MatrixXd correlation_matrix(std::vector<ExtensionAnalysis const*> const& pool);

/// Column k: the correlations of analysis k's test with every observation's w-test (Eq. M50),
/// from the observations' redundancy numbers r_j (n × m): one product A·[Q g …] for all of them.
/// 0 where r_j ≤ 0 or the observation has no weight. The analyses share one network and adjustment.
[[nodiscard]] Eigen::MatrixXd observation_correlations(std::vector<ExtensionAnalysis const*> const& analyses,
                                                       Eigen::Ref<Eigen::VectorXd const> const& redundancy);

/// One extension chosen by the greedy ranking (Eq. M51'): its position in the pool and its test
/// conditional on the ones chosen before it.
struct Chosen {
  std::size_t index = 0;
  ExtensionTest test;
};

/// Greedy ranking of competing explanations (Eq. M51'): first the extension with the largest |w|;
/// then, each time, the largest |w| conditional on the ones chosen (their parameters estimated
/// along), until none exceeds `critical`. What one large error smears onto its neighbours drops
/// out. At most `limit`.
[[nodiscard]] std::vector<Chosen> rank_extensions(std::vector<ExtensionAnalysis const*> const& pool,
                                                  double critical, std::size_t limit);

/// What SingleExtensions keeps: the extensions made, and the last ranking asked for.
struct SingleExtensions::Made {
  struct Ranking {
    std::vector<std::size_t> observations;
    double critical = 0.0;
    std::size_t limit = 0;
    std::vector<Chosen> chosen;
  };
  std::unordered_map<std::size_t, ExtensionAnalysis> extensions;  // node-based: references stay valid
  std::optional<Ranking> ranked;                                  // the last ranking asked for
};

}  // namespace leverarm::stats
