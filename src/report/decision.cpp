/// @file
/// The decision rule and the alarms' chances in words (decision.hpp; Eqs. M27a, M36a, M36b, M47'').
#include "leverarm/report/decision.hpp"

#include <fmt/format.h>

#include <cmath>

#include "leverarm/report/observation_label.hpp"

namespace leverarm::report {

std::string chance_text(double p) {
  double const percent = 100.0 * p;
  if (percent < 0.01) return "< 0.01 %";
  if (percent < 1.0) return fmt::format("{:.2f} %", percent);
  return fmt::format("{:.{}f} %", percent, percent < 10.0 ? 1 : 0);
}

double expected_false_flags(Result const& r) {
  stats::DecisionLevel const& level = r.level;
  double flags = static_cast<double>(level.tested) * level.alpha0;
  if (r.global.applicable) flags += level.alpha_global;
  for (auto const& c : r.variance_components)
    if (c.factor) flags += c.alpha;
  return flags;
}

namespace {

std::string global_line(Result const& r) {
  stats::GlobalTest const& g = r.global;
  std::string verdict = "passed";
  if (!g.passed) {
    bool const counts = g.alarm(r.level.decision);
    verdict = fmt::format("FAILED, vTPv too {} (chance alone: {}){}", g.too_large() ? "large" : "small",
                          chance_text(g.p),
                          counts ? ""
                                 : ": the observations fit better than their a priori sigma say; the "
                                   "lever arms' sd are conservative, and nothing needs measuring again");
  }
  return fmt::format(
      "global test, chi-square({}) at alpha {}: vTPv = {:.2f}, accepted in [{:.2f}, {:.2f}]: {}",
      r.adjustment.dof, g.alpha, g.statistic, g.lower, g.upper, verdict);
}

std::string rule_line(Result const& r) {
  stats::DecisionLevel const& level = r.level;
  std::string const tau = [&] {
    auto const t = stats::tau_critical(level.alpha0, r.adjustment.dof);
    return t ? fmt::format(", |tau| > {:.2f} with sigma0 estimated", *t) : std::string();
  }();
  std::string const each = fmt::format(
      "each at alpha0 {:.2g}: |w| > {:.2f} with sigma0 known{}; MDB at power {} "
      "(delta0 {:.2f})",
      level.alpha0, level.critical, tau, level.power, level.delta0);
  if (level.decision == Decision::family)
    return fmt::format(
        "decision family-wise (docs/method.md M36a): a clean survey fails its tests in at most {}, the "
        "global test's upper tail {} and the largest of {} w-tests {}; {}",
        chance_text(level.exit_chance), chance_text(level.alpha_global / 2.0), level.tested,
        chance_text(level.w_family), each);
  return fmt::format(
      "decision per test (`alpha` given, docs/method.md M36a): chance alone flags one of the {} w-tests in "
      "{} of clean surveys and fails the survey in up to {}; `decision: family` (the default) holds that "
      "to alpha_global; {}",
      level.tested, chance_text(level.w_family), chance_text(level.exit_chance), each);
}

}  // namespace

std::vector<std::string> decision_lines(Result const& r) {
  std::vector<std::string> lines;
  if (!r.planned && r.global.applicable) lines.push_back(global_line(r));
  lines.push_back(rule_line(r));
  if (r.planned) return lines;
  if (auto const& largest = r.largest) {
    bool const suspect = std::abs(largest->w) > r.level.critical;
    lines.push_back(fmt::format(
        "largest |w| {:.2f} ({}): chance alone gives one that large in {} of clean surveys like this{}",
        std::abs(largest->w), observation_label(largest->observation, r.network).text(),
        chance_text(largest->chance),
        suspect ? ": a suspect (see SUSPECTS)" : ": information, not a suspect"));
  }
  lines.push_back(fmt::format(
      "false flags to expect in a clean survey of this geometry: {:.2f} (the w-tests, the global test "
      "and the sigma-realism groups together)",
      expected_false_flags(r)));
  return lines;
}

}  // namespace leverarm::report
