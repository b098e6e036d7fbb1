#pragma once
/// @file
/// The readable report of a `Result`: summary and global test, the lever arms first (what the
/// user came for), then points and stations, outlier handling, reliability warnings, variance
/// components and the residual table. Distances in mm, angles in arc-seconds (mgon for gon
/// projects), coordinates in m. Renders a ReportModel, one function per section.

#include <string>
#include <string_view>

#include "leverarm/report/model.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/suggest.hpp"

namespace leverarm::report {

/// The whole report; failure_report's text when there is no usable solution.
[[nodiscard]] std::string text_report(Result const& result);
/// The residual table, the report's last section and the bulk of a large survey's: it needs
/// neither the variance components nor the findings, so a SolveInProgress's can be formed
/// before complete(). Empty when there is no usable solution.
[[nodiscard]] std::string text_residuals(ReportModel const& model);
/// The report with `residuals` (text_residuals of the same model) as its last section. Its
/// warnings and variance components are read from the result: a SolveInProgress's must be
/// complete.
[[nodiscard]] std::string text_report(ReportModel const& model, std::string_view residuals);

/// The short explanation of a failed run (exit 3): what is undetermined or did not converge.
[[nodiscard]] std::string failure_report(Result const& result);

/// `leverarm simulate`'s summary: per sensor the coverage of the reported ellipsoids, the bias
/// and the empirical against the predicted sd; σ̂0's quantiles.
[[nodiscard]] std::string simulation_report(SimulationResult const& simulation);
/// `leverarm plan --suggest`'s ranking of the candidate set-ups and what would help the best one.
[[nodiscard]] std::string suggestion_report(Suggestion const& suggestion);

}  // namespace leverarm::report
