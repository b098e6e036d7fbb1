#pragma once
/// @file
/// The decision rule in force and the chance of each alarm, in words (docs/method.md Eqs. M27a,
/// M36a, M36b, M47''): what the text and HTML reports' summaries say about the global test, the
/// single-observation tests, the largest |w| and the false flags a clean survey would raise.

#include <string>
#include <vector>

#include "leverarm/solve_survey.hpp"

namespace leverarm::report {

/// A probability as a percentage for a reader: "31 %", "0.24 %", "< 0.01 %".
[[nodiscard]] std::string chance_text(double p);

/// The summary's lines after σ̂0: the global test with its side and chance, the decision rule with
/// its critical values, the largest |w| with its chance, and the false flags to expect. A plan's
/// (nothing observed) say only the rule and its critical values. Without leading spaces or "\n".
[[nodiscard]] std::vector<std::string> decision_lines(Result const& result);

/// The expected number of false flags in a clean survey of this geometry (Eq. M36b): n·α0 of the
/// w-tests, the global test's share (α_global/2, its upper tail, under `family`; α_global under
/// `single`) and the σ-realism groups' sizes summed. A count, not a chance.
[[nodiscard]] double expected_false_flags(Result const& result);

}  // namespace leverarm::report
