// Iterative data snooping (Eq. M36).
#include "leverarm/estimate/snooping.hpp"

#include <cmath>

namespace leverarm::estimate {

namespace {

// The controlled observation with the largest |w| beyond `critical`, if any.
std::optional<std::size_t> worst_failing(std::vector<stats::ObservationTest> const& tests, double critical) {
  std::optional<std::size_t> worst;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    if (tests[i].control == stats::Control::excluded || !tests[i].w || std::abs(*tests[i].w) <= critical)
      continue;
    if (!worst || std::abs(*tests[i].w) > std::abs(*tests[*worst].w)) worst = i;
  }
  return worst;
}

}  // namespace

SnoopingOutcome snoop(model::Network const& network, solve::Adjustment start,
                      solve::SolveOptions const& options, stats::TestingOptions const& testing) {
  SnoopingOutcome out{std::move(start), {}, {}, {}};
  for (;;) {
    solve::Adjustment const& adj = out.adjustment;
    std::vector<stats::ObservationTest> const tests = stats::test_observations(adj, testing);
    // Removed observations stay tested (by their predicted residual): n, and k, do not change.
    double const critical = stats::decision_level(testing, tests).critical;
    std::optional<std::size_t> const worst = worst_failing(tests, critical);
    if (!worst || adj.dof <= 1) return out;
    Eigen::VectorXd factor = adj.factor;
    factor[static_cast<Eigen::Index>(*worst)] = 0.0;
    solve::Adjustment next = solve::adjust(network, adj.x, options, factor);
    if (!next.summary.usable()) {
      Finding& f = out.stopped.emplace();
      f.kind = FindingKind::snooping_stopped;
      f.observations = {*worst};
      f.values = {{"w", std::abs(*tests[*worst].w)}};
      f.message = solve::name(next.summary.termination);
      return out;
    }
    out.steps.push_back({*worst, *tests[*worst].w, critical});
    stats::Suspect removed = stats::suspect(network, adj, tests, *worst);
    removed.removed = true;
    out.removed.push_back(std::move(removed));
    out.adjustment = std::move(next);
  }
}

}  // namespace leverarm::estimate
