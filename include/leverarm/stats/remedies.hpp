#pragma once
/// @file
/// Why observations are poorly controlled, and what would help (docs/method.md Eq. M53): for each
/// adjusted point with poorly controlled or uncontrolled observations, the geometric cause (one
/// station, or sight lines that cross at a small angle) and the best of the remedies "measure it
/// again in face two from station s", "add a station at (x, y, z)", "move station s to (x, y, z)",
/// judged by the smallest redundancy of the point's observations and the point's largest sd, with
/// the stations held fixed. A `poor_geometry` finding per point whose remedy gains.

#include <vector>

#include "leverarm/core/findings.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::stats {

[[nodiscard]] std::vector<Finding> remedy_findings(model::Network const& network,
                                                   solve::Adjustment const& adj,
                                                   std::vector<ObservationTest> const& tests);

}  // namespace leverarm::stats
