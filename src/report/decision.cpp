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

namespace {

double realism_flags(Result const& r) {
  double flags = 0.0;
  for (auto const& c : r.variance_components)
    if (c.tested()) flags += c.alpha;
  return flags;
}

}  // namespace

double expected_false_flags(Result const& r) {
  stats::DecisionLevel const& level = r.level;
  double flags = static_cast<double>(level.tested) * level.alpha0;
  // Under `family` a vᵀPv below the range is information, not a flag: the upper tail counts.
  if (r.global.applicable) flags += level.global_share;
  return flags + realism_flags(r);
}

namespace {

std::string global_line(Result const& r) {
  stats::GlobalTest const& g = r.global;
  std::string verdict = "passed";
  // The chance on the side it fell (half the two-sided p of M27a): what the upper tail's share of
  // the family (α/2) is set against.
  std::string const chance = chance_text(g.p / 2.0);
  if (g.too_large()) {
    verdict = fmt::format("FAILED, vTPv too large (a clean survey gives one this large in {})", chance);
    if (r.suspects.empty())
      verdict +=
          ": the observations fit worse than their a priori sigma say, and no single observation explains "
          "it: sigma optimistic for all (see VARIANCE COMPONENTS), or a small error shared by many (a prism "
          "constant, centring, a wrong instrument height)";
  } else if (!g.passed && g.alarm(r.level.decision)) {
    verdict = fmt::format("FAILED, vTPv too small (a clean survey gives one this small in {})", chance);
  } else if (!g.passed) {
    verdict = fmt::format(
        "below the range, which does not fail the survey: the observations fit better than their a priori "
        "sigma say (a clean survey gives one this small in {}); the lever arms' sd are conservative, and "
        "nothing needs measuring again",
        chance);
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
        chance_text(level.exit_chance), chance_text(level.global_share), level.tested,
        chance_text(level.w_family), each);
  return fmt::format(
      "decision per test (`decision: single`, docs/method.md M36a): chance alone flags one of the {} "
      "w-tests in {} of clean surveys and fails the survey in up to {}; `decision: family` (the default "
      "without `alpha`) holds that to alpha_global; {}",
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
        !suspect                               ? ": information, not a suspect"
        : r.level.decision == Decision::family ? ": a suspect (see SUSPECTS)"
                                               : ": flagged by its single test (see SUSPECTS)"));
  }
  lines.push_back(fmt::format(
      "expected number of false flags in a clean survey of this geometry: {:.3f} (a count: the w-tests' "
      "{:.3f}, the global test's {:.3f}, the sigma-realism groups' {:.3f})",
      expected_false_flags(r), static_cast<double>(r.level.tested) * r.level.alpha0,
      r.global.applicable ? r.level.global_share : 0.0, realism_flags(r)));
  return lines;
}

}  // namespace leverarm::report
