#pragma once
/// @file
/// Diagnosis beyond the single-observation tests (docs/method.md §10, Eqs. M48–M52): the
/// one-parameter extension of the model (a blunder in one observation, a constant error on the
/// distances to one point, a sign error), the correlation of two such tests, and from them the
/// ranked suspects and the findings `prism_constant` and `tilt_sign`. Pure functions of an
/// adjustment; the words are report/'s.

#include <Eigen/Core>
#include <boost/container/small_vector.hpp>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "leverarm/core/findings.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/testing.hpp"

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

/// A observation most likely to hold a blunder (Eq. M51).
struct Suspect {
  std::size_t observation = 0;
  double w = 0.0;            ///< its w-test, in the sense of Result::tests (adjusted minus observed)
  double estimate = 0.0;     ///< the blunder ∇̂ = −v / r (observed minus true) [m or rad]
  double estimate_sd = 0.0;  ///< σ(∇̂) = σ / sqrt(r), σ0 = 1
  /// Observations whose w-tests correlate with this one's beyond kConfounded: the tests cannot
  /// tell which of them holds the blunder.
  std::vector<std::size_t> confounded_with;
  bool removed = false;  ///< data snooping took it out
};

/// Two w-tests correlated beyond this cannot be told apart: a blunder in one gives the other at
/// least 90 % of its w (Förstner 1983's separability; Knight, Wang & Rizos 2010 use 0.9 too).
inline constexpr double kConfounded = 0.9;

/// The single-observation extensions of one adjustment (each observation's w-test as Eq. M49
/// sees it), each formed on first use and kept with its Q·g: the model-error ranking and the
/// suspects' ranking of one adjustment ask for the same flagged observations.
class SingleExtensions {
 public:
  SingleExtensions(model::Network const& network, solve::Adjustment const& adj)
      : network_(&network), adj_(&adj) {}
  [[nodiscard]] model::Network const& network() const { return *network_; }
  [[nodiscard]] solve::Adjustment const& adjustment() const { return *adj_; }
  /// Observation i's extension {(i, 1)}.
  [[nodiscard]] ExtensionAnalysis const& of(std::size_t i);
  /// rank_extensions over the extensions of `observations` (in that order), kept: without a
  /// distance constant the model-error ranking asks for the suspects' pool, critical value and
  /// limit, and the pool's correlation matrix is its cost.
  [[nodiscard]] std::vector<Chosen> const& ranking(std::vector<std::size_t> const& observations,
                                                   double critical, std::size_t limit);

 private:
  struct Ranking {
    std::vector<std::size_t> observations;
    double critical = 0.0;
    std::size_t limit = 0;
    std::vector<Chosen> chosen;
  };
  model::Network const* network_;
  solve::Adjustment const* adj_;
  std::unordered_map<std::size_t, ExtensionAnalysis> made_;  // node-based: references stay valid
  std::optional<Ranking> ranked_;                            // the last ranking asked for
};

/// The suspect observation i of `adj` (which holds it with full weight): its blunder estimate and
/// the observations confounded with it. Cost: one Q·g, then one short dot product per observation.
[[nodiscard]] Suspect suspect(model::Network const& network, solve::Adjustment const& adj,
                              std::vector<ObservationTest> const& tests, std::size_t i);

/// The suspects among `candidates` (observations of `adj` that fail their w-test) in the order of
/// rank_extensions, with their conditional w, estimate and sd.
[[nodiscard]] std::vector<Suspect> rank_suspects(SingleExtensions& singles,
                                                 std::vector<ObservationTest> const& tests,
                                                 std::vector<std::size_t> const& candidates, double critical,
                                                 std::size_t limit);

/// A constant error on every active distance to one point (prism constant, Eq. M52) where the
/// greedy ranking over these constants and the flagged single observations chooses it; a tilt
/// observation chosen there that fits with the opposite sign (Eq. M52'). Computed on the
/// least-squares adjustment with all observations, before snooping or reweighting hides the
/// pattern.
[[nodiscard]] std::vector<Finding> model_error_findings(SingleExtensions& singles,
                                                        std::vector<ObservationTest> const& tests,
                                                        double alpha);

}  // namespace leverarm::stats
