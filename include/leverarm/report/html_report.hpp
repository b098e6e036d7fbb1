#pragma once
/// @file
/// The HTML report (`solve FILE --report OUT.html`): one self-contained page, inline CSS and SVG,
/// no script, font or link to load. What it shows: the verdict, the lever arms with their sd and
/// 95 % ellipsoids, the findings and suspects in words, plan and side views of stations, markers
/// and sensors with lines of sight and exaggerated error ellipses, |w| of every observation
/// against the critical value, the residuals per station, the variance components, and where it
/// came from (input, its SHA-256, program version, date). Renders a ReportModel, one function per
/// section.

#include <string>

#include "leverarm/report/model.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/suggest.hpp"

namespace leverarm::report {

/// What the page says about its origin; the caller reads the clock and hashes the input.
struct HtmlContext {
  std::string input_name;
  std::string input_sha256;  ///< hex
  std::string generated;     ///< ISO 8601 UTC
};

/// With a suggestion (`plan --suggest`), a plan view of the candidates coloured by their rank and
/// the ranking's table follow the lever arms.
[[nodiscard]] std::string html_report(ReportModel const& model, HtmlContext const& context,
                                      Suggestion const* suggestion = nullptr);
/// The same, of a result's model.
[[nodiscard]] std::string html_report(Result const& result, HtmlContext const& context,
                                      Suggestion const* suggestion = nullptr);
/// `simulate --report`: the truth's plan page with the Monte Carlo's section after the lever
/// arms (coverage, bias, sds, the σ̂0 histogram against χ²(f)/f, the blunder detection rate).
[[nodiscard]] std::string html_report(SimulationResult const& simulation, HtmlContext const& context);

}  // namespace leverarm::report
