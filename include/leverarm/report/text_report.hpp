#pragma once
/// @file
/// The readable report of a `Result`: summary and global test, the lever arms first (what the
/// user came for), then points and stations, outlier handling, reliability warnings, variance
/// components and the residual table. Distances in mm, angles in arc-seconds (mgon for gon
/// projects), coordinates in m. Formats only; computes nothing.

#include <functional>
#include <string>

#include "leverarm/simulate.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/suggest.hpp"

namespace leverarm::report {

[[nodiscard]] std::string text_report(Result const& result);
/// The same, for a SolveInProgress's result: the residual table is formed first, then
/// `await_components` is called (it completes the result), then the rest.
[[nodiscard]] std::string text_report(Result const& result, std::function<void()> const& await_components);

/// The short explanation of a failed run (exit 3): what is undetermined or did not converge.
[[nodiscard]] std::string failure_report(Result const& result);

/// `leverarm simulate`'s summary: per sensor the coverage of the reported ellipsoids, the bias
/// and the empirical against the predicted sd; σ̂0's quantiles.
[[nodiscard]] std::string simulation_report(SimulationResult const& simulation);
/// `leverarm plan --suggest`'s ranking of the candidate set-ups and what would help the best one.
[[nodiscard]] std::string suggestion_report(Suggestion const& suggestion);

}  // namespace leverarm::report
