// The global test, redundancy numbers, w- and τ-tests and MDBs of an adjustment (Eqs. M27–M36).
#include "leverarm/stats/testing.hpp"

#include <algorithm>
#include <cmath>

#include "distributions.hpp"

namespace leverarm::stats {

GlobalTest global_test(double vtpv, Eigen::Index dof, double alpha) {
  GlobalTest test;
  test.alpha = alpha;
  test.statistic = vtpv;
  if (dof <= 0) return test;
  stats::ChiSquared const chi2(static_cast<double>(dof));
  test.applicable = true;
  test.lower = boost::math::quantile(chi2, alpha / 2.0);
  test.upper = boost::math::quantile(chi2, 1.0 - alpha / 2.0);
  test.passed = test.lower <= vtpv && vtpv <= test.upper;
  // Eq. M27a: the two-sided p-value, from the nearer tail.
  double const below = boost::math::cdf(chi2, vtpv);
  test.p = std::min(1.0, 2.0 * std::min(below, boost::math::cdf(boost::math::complement(chi2, vtpv))));
  return test;
}

double chance_of_any(double p, double n) { return -std::expm1(n * std::log1p(-p)); }

double sidak_share(double family, double n) { return -std::expm1(std::log1p(-family) / n); }

DecisionLevel decision_level(TestingOptions const& options, std::size_t tested) {
  DecisionLevel level;
  level.decision = options.decision;
  level.tested = tested;
  level.power = options.power;
  level.alpha_global = options.alpha_global;
  auto const n = static_cast<double>(std::max<std::size_t>(tested, 1));
  if (options.decision == Decision::family) {
    // Šidák: n independent tests of size α0 raise no flag with probability (1 − α0)ⁿ = 1 − α_g/2.
    level.alpha0 = sidak_share(options.alpha_global / 2.0, n);
  } else {
    level.alpha0 = options.alpha;
  }
  level.critical = w_critical(level.alpha0);
  level.delta0 = noncentrality(level.alpha0, options.power);
  level.w_family = tested == 0 ? 0.0 : chance_of_any(level.alpha0, n);
  level.global_share =
      options.decision == Decision::family ? options.alpha_global / 2.0 : options.alpha_global;
  level.exit_chance = std::min(1.0, level.global_share + level.w_family);
  return level;
}

double chance_of_largest(double w, std::size_t tested) {
  double const single = 2.0 * boost::math::cdf(stats::Normal(), -std::abs(w));
  return chance_of_any(single, static_cast<double>(std::max<std::size_t>(tested, 1)));
}

std::optional<double> sigma0_posterior(double vtpv, Eigen::Index dof) {
  if (dof <= 0) return std::nullopt;
  return std::sqrt(vtpv / static_cast<double>(dof));
}

double w_critical(double alpha) { return boost::math::quantile(stats::Normal(), 1.0 - alpha / 2.0); }

double noncentrality(double alpha, double power) {
  return w_critical(alpha) + boost::math::quantile(stats::Normal(), power);
}

std::optional<double> tau_critical(double alpha, Eigen::Index dof) {
  if (dof < 2) return std::nullopt;
  // Pope (1976): τ = sqrt(f)·t / sqrt(f − 1 + t²), t the Student quantile with f − 1 degrees.
  auto const f = static_cast<double>(dof);
  double const t = boost::math::quantile(stats::StudentsT(f - 1.0), 1.0 - alpha / 2.0);
  return std::sqrt(f) * t / std::sqrt(f - 1.0 + t * t);
}

char const* name(Control control) {
  switch (control) {
    case Control::controlled:
      return "controlled";
    case Control::poorly_controlled:
      return "poorly controlled";
    case Control::uncontrolled:
      return "uncontrolled";
    case Control::excluded:
      return "excluded";
  }
  return "?";
}

std::vector<double> redundancy_numbers(std::vector<ObservationTest> const& tests) {
  std::vector<double> r;
  r.reserve(tests.size());
  for (auto const& t : tests) r.push_back(t.redundancy);
  return r;
}

std::size_t tested_count(std::vector<ObservationTest> const& tests) {
  return static_cast<std::size_t>(
      std::count_if(tests.begin(), tests.end(), [](ObservationTest const& t) { return t.w.has_value(); }));
}

std::optional<LargestW> largest_w(std::vector<ObservationTest> const& tests) {
  std::optional<LargestW> largest;
  for (std::size_t i = 0; i < tests.size(); ++i) {
    auto const& t = tests[i];
    if (!t.w || t.control == Control::excluded) continue;
    if (!largest || std::abs(*t.w) > std::abs(largest->w)) largest = LargestW{i, *t.w, 1.0};
  }
  if (largest) largest->chance = chance_of_largest(largest->w, tested_count(tests));
  return largest;
}

DecisionLevel decision_level(TestingOptions const& options, std::vector<ObservationTest> const& tests) {
  return decision_level(options, tested_count(tests));
}

std::vector<ObservationTest> test_observations(solve::Adjustment const& adj, TestingOptions const& options) {
  LEVERARM_ASSERT(adj.summary.usable(), "testing needs a converged adjustment");
  auto const n = adj.residual.size();
  std::optional<double> const s0 = sigma0_posterior(adj.vtpv, adj.dof);
  std::vector<ObservationTest> tests(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    ObservationTest& t = tests[static_cast<std::size_t>(i)];
    double const sigma2 = adj.sigma[i] * adj.sigma[i];
    // a_i Qxx a_iᵀ: the variance of the adjusted observation (Eq. M29).
    double const qll_hat = adj.covariance->observation(*adj.linearization, static_cast<std::size_t>(i));
    if (adj.factor[i] <= 0.0) {
      // Excluded: the predicted residual's cofactor is σ_i² + a_i Qxx a_iᵀ (Eq. M35).
      t.control = Control::excluded;
      t.qvv = sigma2 + qll_hat;
      t.w = adj.residual[i] / std::sqrt(t.qvv);
      continue;
    }
    double const p = adj.factor[i] / sigma2;
    t.redundancy = std::clamp(1.0 - p * qll_hat, 0.0, 1.0);  // Eq. M30
    t.qvv = t.redundancy / p;
    if (t.redundancy < kUncontrolled) {
      t.control = Control::uncontrolled;
      continue;
    }
    t.control = t.redundancy < kPoorlyControlled ? Control::poorly_controlled : Control::controlled;
    t.w = adj.residual[i] / std::sqrt(t.qvv);  // Eq. M31
    if (s0 && *s0 > 0.0) t.tau = *t.w / *s0;   // Eq. M32
  }
  // The critical value and δ0 follow from how many were tested (Eq. M36a).
  DecisionLevel const level = decision_level(options, tests);
  for (Eigen::Index i = 0; i < n; ++i) {
    ObservationTest& t = tests[static_cast<std::size_t>(i)];
    if (!t.w) continue;
    t.outlier = std::abs(*t.w) > level.critical;
    if (t.control == Control::excluded) continue;
    double const p = adj.factor[i] / (adj.sigma[i] * adj.sigma[i]);
    t.mdb = level.delta0 * std::sqrt(1.0 / p) / std::sqrt(t.redundancy);  // Eq. M33
  }
  return tests;
}

}  // namespace leverarm::stats
