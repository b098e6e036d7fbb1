// The global test, redundancy numbers, w- and τ-tests and MDBs of an adjustment (Eqs. M27–M36).
#include "leverarm/stats/testing.hpp"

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
  return test;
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

std::vector<ObservationTest> test_observations(solve::Adjustment const& adj, TestingOptions const& options) {
  LEVERARM_ASSERT(adj.summary.usable(), "testing needs a converged adjustment");
  auto const n = adj.residual.size();
  double const k = w_critical(options.alpha);
  double const delta0 = noncentrality(options.alpha, options.power);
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
      t.outlier = std::abs(*t.w) > k;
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
    t.w = adj.residual[i] / std::sqrt(t.qvv);                       // Eq. M31
    if (s0 && *s0 > 0.0) t.tau = *t.w / *s0;                        // Eq. M32
    t.mdb = delta0 * std::sqrt(1.0 / p) / std::sqrt(t.redundancy);  // Eq. M33
    t.outlier = std::abs(*t.w) > k;
  }
  return tests;
}

}  // namespace leverarm::stats
