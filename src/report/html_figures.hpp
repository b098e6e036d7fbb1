#pragma once
/// @file
/// The HTML report's figures as inline SVG: the plan and side views of the geometry, bar charts
/// of the tests, the Monte Carlo's σ̂0 histogram and the candidate set-ups. Private to the
/// report library (html_report.cpp).

#include <string>
#include <string_view>
#include <vector>

#include "leverarm/core/text.hpp"
#include "leverarm/report/model.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/suggest.hpp"

namespace leverarm::report::html {

inline constexpr double kMmPerM = 1000.0;

/// Text as HTML character data.
inline std::string esc(std::string_view text) { return markup_escaped(text); }

/// One view of stations, markers, targets, lines of sight and the sensors' exaggerated error
/// ellipses: plan (axes 0 and 1) or side (axes 0 and 2).
[[nodiscard]] std::string geometry_svg(ReportModel const& model, int a, int b, bool plan);

struct Bar {
  double value;
  std::string color;
  std::string title;
};
/// A bar chart of values with ±critical lines (signed) or a critical line (|w|).
[[nodiscard]] std::string bar_chart(std::vector<Bar> const& bars, double critical, bool is_signed,
                                    std::string const& label);

/// σ̂0 of the trials: bars of counts, and the χ²(f)/f prediction as a line over them.
[[nodiscard]] std::string sigma0_histogram_svg(Sigma0Histogram const& hist);

/// Plan view of the candidate set-ups (M56), coloured by their rank.
[[nodiscard]] std::string candidates_svg(Survey const& survey, Suggestion const& sug);

}  // namespace leverarm::report::html
