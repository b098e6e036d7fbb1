#pragma once
/// @file
/// Screening for gross errors (docs/method.md Eq. M26a): an adjustment from a start formed with
/// the pointings that disagree grossly with the rest set aside; each set-aside row is then tested
/// against it as an observation it did not use, and those that agree join again.

#include <vector>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::estimate {

/// A row the screening set aside before the adjustment (Eq. M26a) and that the adjustment did not
/// take back: tested as an observation the solution did not use.
struct SetAsideRow {
  std::size_t observation = 0;
  double w = 0.0;  ///< v / sqrt(σ² + a Q aᵀ), in the sense of Result::tests (adjusted − observed)
  double estimate = 0.0;     ///< observed minus what the adjustment gives [m or rad]
  double estimate_sd = 0.0;  ///< sqrt(σ² + a Q aᵀ), σ0 = 1
  double critical = 0.0;     ///< the single test's critical value it exceeds
};

struct Screened {
  solve::Adjustment adjustment;
  std::vector<SetAsideRow> set_aside;  ///< in row order; empty when nothing stayed out
};

/// Screens `network` when the adjustment `unscreened` failed, or before snooping. `use_given`:
/// the start may use the file's approximations. `only_gross`: only rows more than
/// solve::kGrossOffset_m off at their point stay out (before snooping, which judges the rest
/// with the others); else every row whose test fails. Returns `unscreened` unchanged when the
/// start sets nothing aside or the screened adjustment fails too.
[[nodiscard]] Screened screened_adjustment(model::Network const& network, solve::Adjustment unscreened,
                                           bool use_given, bool only_gross,
                                           solve::SolveOptions const& options,
                                           stats::TestingOptions const& testing);

}  // namespace leverarm::estimate
