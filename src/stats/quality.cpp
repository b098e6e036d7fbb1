// Confidence regions (Eqs. M42–M44), observation groups and variance components (Eqs. M45–M47).
#include "leverarm/stats/quality.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>

#include "distributions.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::stats {

Ellipse2D standard_ellipse(Eigen::Matrix2d const& cov) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> const eig(cov);
  Ellipse2D e;
  e.semi_major_m = std::sqrt(std::max(eig.eigenvalues()[1], 0.0));
  e.semi_minor_m = std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
  Eigen::Vector2d const major = eig.eigenvectors().col(1);
  e.angle_rad = std::atan2(major.y(), major.x());
  if (e.angle_rad < 0.0) e.angle_rad += kPi;  // an axis, not a direction: fold into [0, π)
  if (e.angle_rad >= kPi) e.angle_rad -= kPi;
  return e;
}

ConfidenceRegion confidence_region(Eigen::Matrix3d const& cov, double level,
                                   std::optional<Eigen::Index> dof) {
  ConfidenceRegion region;
  region.level = level;
  region.posterior = dof.has_value() && *dof > 0;
  if (region.posterior) {
    // Eq. M43: with σ0 estimated, (x − x̂)ᵀ C⁻¹ (x − x̂) / 3 ~ F(3, f).
    stats::FisherF const F(3.0, static_cast<double>(*dof));
    region.scale = std::sqrt(3.0 * boost::math::quantile(F, level));
  } else {
    // Eq. M42: with σ0 known, the quadratic form is χ²(3).
    region.scale = std::sqrt(boost::math::quantile(stats::ChiSquared(3.0), level));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> const eig(cov);
  for (int j = 0; j < 3; ++j) {
    region.semi_axes_m[j] = region.scale * std::sqrt(std::max(eig.eigenvalues()[2 - j], 0.0));
    region.axes.col(j) = eig.eigenvectors().col(2 - j);
  }
  // Eq. M44: 1σ ellipses of the plan (x, y) and side (x, z) views.
  Eigen::Matrix2d plan, side;
  plan << cov(0, 0), cov(0, 1), cov(1, 0), cov(1, 1);
  side << cov(0, 0), cov(0, 2), cov(2, 0), cov(2, 2);
  region.plan = standard_ellipse(plan);
  region.side = standard_ellipse(side);
  return region;
}

std::vector<std::pair<std::string, std::vector<std::size_t>>> observation_groups(
    model::Network const& network, Eigen::VectorXd const& factor) {
  // Eq. M45: polar observations by kind, per station when there are several.
  std::vector<std::pair<std::string, std::vector<std::size_t>>> groups;
  bool const per_station = network.stations().size() > 1;
  // Group of (kind, station) in order of first appearance; a non-polar kind has one group.
  std::size_t const slots = network.stations().size() + 1;
  std::vector<std::size_t> group_of(model::kObservationKindCount * slots, std::size_t(-1));
  for (std::size_t i = 0; i < network.observations().size(); ++i) {
    auto const& o = network.observations()[i];
    if (factor[static_cast<Eigen::Index>(i)] <= 0.0) continue;
    bool const by_station = o.polar() && per_station;
    std::size_t& g = group_of[static_cast<std::size_t>(o.kind) * slots + (by_station ? o.station + 1 : 0)];
    if (g == std::size_t(-1)) {
      g = groups.size();
      std::string label = model::name(o.kind);
      if (by_station) label += " @ " + network.stations()[o.station].name;
      groups.emplace_back(std::move(label), std::vector<std::size_t>{});
    }
    groups[g].second.push_back(i);
  }
  return groups;
}

namespace {

// v_gᵀ P_g v_g and r_g = Σ r_i over a group's active members in `a` (Eqs. M30, M46); `redundancy`,
// when given, holds a's r_i as test_observations computed them.
std::pair<double, double> group_sums(solve::Adjustment const& a, std::vector<std::size_t> const& members,
                                     std::span<double const> redundancy) {
  double vtpv = 0.0, r = 0.0;
  for (std::size_t i : members) {
    auto const ii = static_cast<Eigen::Index>(i);
    vtpv += a.weight[ii] * a.residual[ii] * a.residual[ii];
    if (a.factor[ii] <= 0.0) continue;
    if (!redundancy.empty()) {
      r += redundancy[i];
      continue;
    }
    double const q = a.covariance->observation(*a.linearization, i);
    r += std::clamp(1.0 - a.weight[ii] * q, 0.0, 1.0);
  }
  return {vtpv, r};
}

// Eqs. M47', M47'': each tested group's statistic against χ²(r_g)/r_g, the m groups as one family
// under `family` (α_g = 1 − (1 − α)^(1/m)). Its own sd (which grows with the estimate) would call
// 34 ± 18 "realistic".
void test_groups(std::vector<VarianceComponent>& components, TestingOptions const& testing) {
  auto const tested = static_cast<double>(
      std::count_if(components.begin(), components.end(), [](auto const& c) { return c.tested(); }));
  double const alpha = testing.decision == Decision::family
                           ? sidak_share(testing.alpha_global, std::max(1.0, tested))
                           : testing.alpha_global;
  for (VarianceComponent& c : components) {
    if (!c.tested()) continue;
    double const r0 = c.statistic_dof;
    stats::ChiSquared const chi2(r0);
    c.alpha = alpha;
    c.lower = boost::math::quantile(chi2, alpha / 2.0) / r0;
    c.upper = boost::math::quantile(chi2, 1.0 - alpha / 2.0) / r0;
    c.realistic = c.lower <= c.statistic && c.statistic <= c.upper;
    double const below = boost::math::cdf(chi2, c.statistic * r0);
    c.p = std::min(1.0, 2.0 * std::min(below, 1.0 - below));
    c.chance = chance_of_any(c.p, tested);
  }
}

}  // namespace

std::vector<VarianceComponent> group_tests(model::Network const& network, solve::Adjustment const& adj,
                                           TestingOptions const& testing,
                                           std::span<double const> redundancy) {
  LEVERARM_ASSERT(redundancy.empty() || redundancy.size() == static_cast<std::size_t>(adj.residual.size()),
                  "one redundancy number per observation");
  std::vector<VarianceComponent> components;
  for (auto const& [label, members] : observation_groups(network, adj.factor)) {
    VarianceComponent& c = components.emplace_back();
    c.group = label;
    c.members = members;
    auto const [vtpv, r] = group_sums(adj, c.members, redundancy);
    c.redundancy = r;
    // A group with less than one redundant observation cannot estimate its own variance.
    if (r < 1.0) continue;
    c.statistic = vtpv / r;  // at H0's weights (Eq. M47')
    c.statistic_dof = r;
  }
  test_groups(components, testing);
  return components;
}

std::vector<VarianceComponent> variance_components(model::Network const& network,
                                                   solve::Adjustment const& adj,
                                                   solve::SolveOptions const& options,
                                                   TestingOptions const& testing,
                                                   std::span<double const> redundancy) {
  std::vector<VarianceComponent> components = group_tests(network, adj, testing, redundancy);
  // Förstner's iteration: σ̂_g² = v_gᵀ P_g v_g / r_g, then P_g /= σ̂_g², until every σ̂_g² ≈ 1 (Eq. M46).
  constexpr int kMaxVceIterations = 50;
  // Settled when each factor changed by less than 1 % of its own sd sqrt(2/r_g) (Eq. M47), or by
  // less than 1e-4 (the printed digits) where that sd is tiny.
  constexpr double kVceShareOfSd = 0.01;
  constexpr double kVceTolerance = 1e-4;
  std::vector<double> total(components.size(), 1.0);
  // The adjustment being reweighted: the given one, then each reweighting's (not a copy of it).
  std::optional<solve::Adjustment> latest;
  solve::Adjustment const* current = &adj;
  for (int iteration = 0; iteration < kMaxVceIterations; ++iteration) {
    Eigen::VectorXd factor = current->factor;
    double change_over_tolerance = 0.0;
    for (std::size_t g = 0; g < components.size(); ++g) {
      auto const [vtpv, r] = group_sums(*current, components[g].members,
                                        iteration == 0 ? redundancy : std::span<double const>());
      components[g].redundancy = r;
      if (r < 1.0) continue;
      double const estimate = vtpv / r;
      total[g] *= estimate;
      double const tolerance = std::max(kVceTolerance, kVceShareOfSd * std::sqrt(2.0 / r));
      change_over_tolerance = std::max(change_over_tolerance, std::abs(estimate - 1.0) / tolerance);
      for (std::size_t i : components[g].members) factor[static_cast<Eigen::Index>(i)] /= estimate;
    }
    if (change_over_tolerance < 1.0) break;
    solve::Adjustment next = solve::reweighted(network, *current, factor, options);
    if (!next.summary.usable()) break;
    latest = std::move(next);
    current = &*latest;
  }
  for (std::size_t g = 0; g < components.size(); ++g) {
    VarianceComponent& c = components[g];
    if (c.redundancy < 1.0 || !c.tested()) continue;  // not estimable: factor stays empty
    c.factor = total[g];
    c.factor_sd = total[g] * std::sqrt(2.0 / c.redundancy);  // Eq. M47
  }
  return components;
}

}  // namespace leverarm::stats
