// Robust M-estimation by iteratively reweighted least squares (Eqs. M40–M41).
#include "leverarm/estimate/robust.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "leverarm/stats/quality.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm::estimate {

double robust_factor(Loss loss, double standardized, double k) {
  double const u = std::abs(standardized);
  switch (loss) {
    case Loss::huber:
      return u <= k ? 1.0 : k / u;  // Eq. M40
    case Loss::danish:
      return u <= k ? 1.0 : std::exp(1.0 - (u / k) * (u / k));  // Eq. M41
  }
  return 1.0;
}

namespace {

// IRLS stops once no weight factor changes by more than this between iterations; 1e-6 moves a
// lever arm by far less than a micrometre at these weights.
constexpr double kFactorTolerance = 1e-6;
constexpr int kMaxRobustIterations = 100;
// The median absolute deviation of a normal variable is 0.6745 σ, so σ ≈ 1.4826 · MAD.
constexpr double kMadToSigma = 1.4826;
// A floor for the robust scale, so that an exact fit (all ū ≈ 0) does not divide by zero.
constexpr double kMinRobustScale = 1e-9;
constexpr double kMinRobustFactor = 1e-10;
// A median of fewer than 5 values is too erratic to scale a group by.
constexpr std::size_t kMinGroupForScale = 5;

// One iteration's view of the observations: which take part, and their ū.
struct Standardized {
  Eigen::VectorXd const& fixed;  // the fixed factors; 0 stays 0
  std::vector<stats::ObservationTest> tests;
  Eigen::VectorXd u;

  [[nodiscard]] bool takes_part(Eigen::Index i) const {
    return fixed[i] > 0.0 && tests[static_cast<std::size_t>(i)].control != stats::Control::uncontrolled;
  }
};

// ū with the original σ and the current redundancy (Eq. M40'): a down-weighted blunder keeps its
// large residual and so its small weight.
Standardized standardized_residuals(solve::Adjustment const& adj, Eigen::VectorXd const& fixed) {
  Standardized s{fixed, stats::test_observations(adj, {}), Eigen::VectorXd::Zero(adj.residual.size())};
  for (Eigen::Index i = 0; i < s.u.size(); ++i) {
    if (!s.takes_part(i)) continue;
    s.u[i] = adj.residual[i] / (adj.sigma[i] * std::sqrt(s.tests[static_cast<std::size_t>(i)].redundancy));
  }
  return s;
}

// 1.4826 · median |ū| of a group's members that take part (Eq. M40''); empty for too few.
std::optional<double> mad_scale(Standardized const& s, std::vector<std::size_t> const& members) {
  std::vector<double> magnitudes;
  for (std::size_t i : members) {
    auto const ii = static_cast<Eigen::Index>(i);
    if (s.takes_part(ii)) magnitudes.push_back(std::abs(s.u[ii]));
  }
  if (magnitudes.size() < kMinGroupForScale) return std::nullopt;
  auto const middle = magnitudes.begin() + static_cast<std::ptrdiff_t>(magnitudes.size() / 2);
  std::nth_element(magnitudes.begin(), middle, magnitudes.end());
  return std::max(kMadToSigma * *middle, kMinRobustScale);
}

// Robust scale per observation group (Eq. M40''): 1.4826 · median |ū| estimates each group's σ0
// unaffected by blunders, so that k counts in realistic standard deviations even when the a
// priori σ of one kind are too optimistic. Small groups use the pooled scale. Empty when even
// the pool is too small; fills summary.scales.
std::optional<Eigen::VectorXd> group_scales(model::Network const& network, Standardized const& s,
                                            RobustSummary& summary) {
  std::vector<std::size_t> everything(static_cast<std::size_t>(s.u.size()));
  std::iota(everything.begin(), everything.end(), std::size_t{0});
  std::optional<double> const pooled = mad_scale(s, everything);
  if (!pooled) return std::nullopt;
  Eigen::VectorXd scale = Eigen::VectorXd::Constant(s.u.size(), *pooled);
  summary.scales.clear();
  for (auto const& [label, members] : stats::observation_groups(network, s.fixed)) {
    double const s_g = mad_scale(s, members).value_or(*pooled);
    for (std::size_t i : members) scale[static_cast<Eigen::Index>(i)] = s_g;
    summary.scales.emplace_back(label, s_g);
  }
  return scale;
}

// The weight factors from the normalized residuals. Floored so that a rejected observation stays
// in the adjustment (weight 1e-10: nil for the solution) and keeps its residual, redundancy and
// test instead of becoming "removed".
Eigen::VectorXd weight_factors(Standardized const& s, Eigen::VectorXd const& normalized, Loss loss,
                               double k) {
  Eigen::VectorXd factor = s.fixed;
  for (Eigen::Index i = 0; i < factor.size(); ++i) {
    if (!s.takes_part(i)) continue;
    factor[i] = s.fixed[i] * std::max(robust_factor(loss, normalized[i], k), kMinRobustFactor);
  }
  return factor;
}

}  // namespace

solve::Adjustment robust_adjust(model::Network const& network, solve::Adjustment const& start,
                                solve::SolveOptions const& options, Loss loss, double k,
                                RobustSummary& summary) {
  summary = RobustSummary{};
  summary.used = true;
  summary.loss = loss;
  summary.k = k;
  Eigen::VectorXd const fixed = start.factor;
  solve::Adjustment adj = start;
  for (int iteration = 1; iteration <= kMaxRobustIterations; ++iteration) {
    Standardized const s = standardized_residuals(adj, fixed);
    std::optional<Eigen::VectorXd> const scale = group_scales(network, s, summary);
    if (!scale) {
      summary.message = "too few controlled observations to estimate a robust scale";
      summary.converged = true;
      return adj;
    }
    summary.normalized = s.u.cwiseQuotient(*scale);
    Eigen::VectorXd const factor = weight_factors(s, summary.normalized, loss, k);
    double const change = (factor - adj.factor).cwiseAbs().maxCoeff();
    summary.steps.push_back({iteration, change});
    summary.iterations = iteration;
    if (change < kFactorTolerance) {
      summary.converged = true;
      summary.message =
          fmt::format("robust weights settled after {} iteration{}", iteration, iteration == 1 ? "" : "s");
      return adj;
    }
    solve::Adjustment next = solve::adjust(network, adj.x, options, factor);
    if (!next.summary.usable()) {
      summary.message = fmt::format("robust iteration {} failed: {}", iteration, next.summary.message);
      return next;
    }
    adj = std::move(next);
  }
  summary.message = fmt::format("robust weights still changing after {} iterations", kMaxRobustIterations);
  return adj;
}

}  // namespace leverarm::estimate
