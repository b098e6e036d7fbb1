#pragma once
/// @file
/// Findings (core/findings.hpp) in plain words, with the remedy where there is one. Used by the
/// text report and the JSON's `problems`, `warnings` and `findings[].message`.

#include <string>
#include <vector>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/findings.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/report/observation_label.hpp"
#include "leverarm/stats/quality.hpp"

namespace leverarm::report {

/// Angles in the sentences are in `unit` (the project file's).
[[nodiscard]] std::string describe(Finding const& finding, model::Network const& network,
                                   AngleUnit unit = AngleUnit::deg);
[[nodiscard]] std::vector<std::string> describe(std::vector<Finding> const& findings,
                                                model::Network const& network,
                                                AngleUnit unit = AngleUnit::deg);
/// A variance component's verdict in words (Eq. M47): realistic, too optimistic or pessimistic
/// (with the suggested factor on σ), or not estimable.
[[nodiscard]] std::string verdict(stats::VarianceComponent const& component);
/// One line per null-space direction of a rank-deficient adjustment (Eq. M19): its parameters,
/// grouped by owner, "station TS2: y, orientation; point S1: x".
[[nodiscard]] std::vector<std::string> undetermined_lines(std::vector<std::vector<std::size_t>> const& sets,
                                                          model::Network const& network);

}  // namespace leverarm::report
