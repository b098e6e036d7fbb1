// Screening for gross errors (Eq. M26a): after a failed first adjustment, and before snooping.
#include "leverarm/estimate/screening.hpp"

#include <cmath>

#include "leverarm/solve/initial_values.hpp"

namespace leverarm::estimate {

namespace {

// Row i tested against an adjustment that did not use it: w = v / sqrt(σ² + a Q aᵀ).
SetAsideRow tested(solve::Adjustment const& a, std::size_t i, double critical) {
  auto const ii = static_cast<Eigen::Index>(i);
  double const sd = std::sqrt(a.sigma[ii] * a.sigma[ii] + a.covariance->observation(*a.linearization, i));
  return SetAsideRow{i, a.residual[ii] / sd, -a.residual[ii], sd, critical};
}

// How far a row is off, in metres at its point (an angle times the sight).
double off_m(model::Network const& net, solve::Adjustment const& a, std::size_t i) {
  auto const& o = net.observations()[i];
  double const off = std::abs(a.residual[static_cast<Eigen::Index>(i)]);
  if (!o.angular()) return off;
  auto const j = static_cast<Eigen::Index>(net.stations()[o.station].parameter);
  return off * (net.point_position(a.x, o.point) - a.x.segment<3>(j)).norm();
}

}  // namespace

// A gross error may pull the adjustment from the start off (a distance and a direction swapped:
// not converged in 50 iterations). Under the other estimators a survey whose adjustment converges
// is not screened: its blunders are the tests' and the estimator's.
Screened screened_adjustment(model::Network const& network, solve::Adjustment unscreened, bool use_given,
                             bool only_gross, solve::SolveOptions const& options,
                             stats::TestingOptions const& testing) {
  solve::InitialValues const start = solve::initial_values(network, use_given, true);
  if (start.set_aside.empty()) return {std::move(unscreened), {}};
  Eigen::VectorXd factor = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(network.observations().size()));
  for (std::size_t i : start.set_aside) factor[static_cast<Eigen::Index>(i)] = 0.0;
  solve::Adjustment adj = solve::adjust(network, start.x, options, factor);
  if (!adj.summary.usable()) return {std::move(unscreened), {}};
  // The decision level of the survey's tests (M36a), counting every row: the few that the
  // adjustment will find uncontrolled hardly move a Šidák critical value.
  double const critical = stats::decision_level(testing, network.observations().size()).critical;
  bool back = false;
  for (std::size_t i : start.set_aside) {
    bool const keep_out = only_gross ? off_m(network, adj, i) > solve::kGrossOffset_m
                                     : std::abs(tested(adj, i, critical).w) > critical;
    if (keep_out) continue;
    factor[static_cast<Eigen::Index>(i)] = 1.0;
    back = true;
  }
  if (back) {
    solve::Adjustment again = solve::adjust(network, adj.x, options, factor);
    if (again.summary.usable()) adj = std::move(again);
  }
  Screened out{std::move(adj), {}};
  for (std::size_t i : start.set_aside)
    if (out.adjustment.factor[static_cast<Eigen::Index>(i)] == 0.0)
      out.set_aside.push_back(tested(out.adjustment, i, critical));
  return out;
}

}  // namespace leverarm::estimate
