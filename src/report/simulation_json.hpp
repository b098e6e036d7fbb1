#pragma once
// The result JSON's Monte Carlo fields (`leverarm simulate`, docs/method.md M55–M55''): written by
// ResultJsonWriter into the object it has open.

#include "json_writer.hpp"
#include "leverarm/simulate.hpp"

namespace leverarm::report {

/// trials, seed, σ̂0's quantiles and histogram, the false alarms or the blunder's detection.
void simulation_json(json::Json& j, SimulationResult const& sim);

}  // namespace leverarm::report
