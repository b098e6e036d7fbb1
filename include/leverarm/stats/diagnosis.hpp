#pragma once
/// @file
/// Diagnosis beyond the single-observation tests (docs/method.md, Eqs. M48–M52'): the
/// one-parameter extension of the model (a blunder in one observation, a constant error on the
/// distances to one point, a sign error), the correlation of two such tests, and from them the
/// ranked suspects and the findings `prism_constant` and `tilt_sign`. Pure functions of an
/// adjustment; the words are report/'s. The extensions themselves are the diagnosis' own
/// (src/stats/extension_analysis.hpp).

#include <cstddef>
#include <memory>
#include <vector>

#include "leverarm/core/findings.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::stats {

/// One observation's, or a set of observations', extension of the model and its test (Eqs.
/// M48–M50), and one choice of the greedy ranking (Eq. M51'): src/stats/extension_analysis.hpp.
class ExtensionAnalysis;
struct Chosen;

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
  /// The chance that a clean survey's largest |w| reaches this one's (Eq. M36b).
  double chance = 1.0;
};

/// Two w-tests correlated beyond this cannot be told apart: a blunder in one gives the other at
/// least 90 % of its w (Förstner 1983's separability; Knight, Wang & Rizos 2010 use 0.9 too).
inline constexpr double kConfounded = 0.9;

/// The single-observation extensions of one adjustment (each observation's w-test as Eq. M49
/// sees it), each formed on first use and kept with its Q·g: the model-error ranking and the
/// suspects' ranking of one adjustment ask for the same flagged observations.
class SingleExtensions {
 public:
  SingleExtensions(model::Network const& network, solve::Adjustment const& adj);
  SingleExtensions(SingleExtensions&&) noexcept;
  SingleExtensions& operator=(SingleExtensions&&) noexcept;
  ~SingleExtensions();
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
  struct Made;  // the extensions and the last ranking (src/stats/extension_analysis.hpp)
  model::Network const* network_;
  solve::Adjustment const* adj_;
  std::unique_ptr<Made> made_;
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
                                                        double critical);

}  // namespace leverarm::stats
