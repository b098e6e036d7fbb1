#pragma once
/// @file
/// Iterative data snooping (Baarda 1968; docs/method.md Eq. M36): the controlled observation with
/// the largest |w| beyond the critical value is removed and the survey adjusted again, until none
/// fails or a removal would leave something undetermined.

#include <optional>
#include <vector>

#include "leverarm/core/findings.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/diagnosis.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::estimate {

/// One step of iterative data snooping: observation `observation` had the largest |w| and went.
struct SnoopingStep {
  std::size_t observation = 0;
  double w = 0.0;
  double critical = 0.0;  ///< the w-test's critical value it exceeded (Eq. M31)
};

struct SnoopingOutcome {
  solve::Adjustment adjustment;         ///< the last usable adjustment
  std::vector<SnoopingStep> steps;      ///< removals, in order
  std::vector<stats::Suspect> removed;  ///< each removal as a suspect (`removed` set), in order
  std::optional<Finding> stopped;       ///< snooping_stopped: the removal that would fail
};

/// Snoops from `start`, a usable adjustment of `network`; re-adjusts with `options`, tests with
/// `testing`. Stops at one degree of freedom left.
[[nodiscard]] SnoopingOutcome snoop(model::Network const& network, solve::Adjustment start,
                                    solve::SolveOptions const& options, stats::TestingOptions const& testing);

}  // namespace leverarm::estimate
