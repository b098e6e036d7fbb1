/// @file
/// The result JSON's Monte Carlo fields (simulation_json.hpp; FORMAT.md "Plan and simulate JSON").
#include "simulation_json.hpp"

namespace leverarm::report {

// The Monte Carlo's fields (simulate): trials, seed, σ̂0's quantiles and histogram, the blunder.
void simulation_json(json::Json& j, SimulationResult const& sim) {
  j.key("trials").integer(sim.trials);
  j.key("trials_usable").integer(sim.usable);
  j.key("seed").unsigned_integer(sim.seed);  // up to 2^64 − 1, not wrapped to a negative
  j.key("sigma0_quantiles").begin_object();
  j.key("5").number(sim.sigma0_q05);
  j.key("50").number(sim.sigma0_q50);
  j.key("95").number(sim.sigma0_q95);
  j.end_object();
  j.key("sigma0_histogram").begin_object();
  j.key("edges").begin_array();
  for (double e : sim.sigma0_histogram.edges) j.number(e);
  j.end_array();
  j.key("counts").begin_array();
  for (int c : sim.sigma0_histogram.counts) j.integer(c);
  j.end_array();
  j.key("expected").begin_array();
  for (double e : sim.sigma0_histogram.expected) j.number(e);
  j.end_array();
  j.end_object();
  if (auto const& f = sim.false_alarms) {
    j.key("false_alarms").begin_object();
    j.key("global_test").number(f->global_test);
    j.key("suspects").number(f->suspects);
    j.key("sigma_realism").number(f->sigma_realism);
    j.key("exit_1").number(f->exit_1);
    j.key("alpha_global").number(sim.truth.level.alpha_global);
    j.key("exit_chance").number(sim.truth.level.exit_chance);
    j.end_object();
  }
  if (!sim.blunder) return;
  BlunderSimulation const& b = *sim.blunder;
  j.key("blunder").begin_object();
  j.key("size_mdb").number(b.size_mdb);
  j.key("trials").integer(b.trials);
  j.key("detected").number(b.detected);
  j.key("identified").number(b.identified);
  j.key("planned_power").number(b.planned_power);
  j.key("by_kind").begin_array();
  for (auto const& [kind, count, found] : b.by_kind) {
    j.begin_object();
    j.key("kind").string(kind);
    j.key("trials").integer(count);
    j.key("detected").integer(found);
    j.end_object();
  }
  j.end_array();
  j.end_object();
}

}  // namespace leverarm::report
