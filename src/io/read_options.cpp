// The `options` of a project file (docs/format.md, "Project file"): the estimator, the test
// sizes and power, the convergence limit, the iterations and the robust tuning constants.
#include "project_reader.hpp"

namespace leverarm::io::detail {

Options read_options(Reader const& r, yaml::Node const& node) {
  r.require_map(node, "options");
  r.check_keys(node,
               {"estimator", "decision", "alpha", "alpha_global", "power", "convergence_mm", "max_iterations",
                "confidence", "huber_k", "danish_k"},
               "options");
  Options o;
  if (auto const& n = node["estimator"]; n) {
    std::string const e = r.string(n, "options estimator");
    auto const estimator = parse_estimator(e);
    if (!estimator)
      r.fail(n, fmt::format("options estimator: '{}' is not lsq, snooping, huber or danish", e));
    o.estimator = *estimator;
  }
  if (auto const& n = node["alpha"]; n) o.alpha = r.in_range(n, "options alpha", limits::kAlpha, "");
  // A file that sizes each test itself asks for the single rule (docs/method.md M36a).
  if (node["alpha"]) o.decision = Decision::single;
  if (auto const& n = node["decision"]; n) {
    std::string const d = r.string(n, "options decision");
    auto const decision = parse_decision(d);
    if (!decision) {
      std::string const hint = did_you_mean(d, {"family", "single"});
      r.fail(n, fmt::format("options decision: '{}' is not family or single{}", d,
                            hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
    }
    if (*decision == Decision::family && node["alpha"])
      r.fail(node["alpha"],
             "options alpha sizes each single test, which `decision: family` derives from alpha_global "
             "and the number of tests: drop alpha, or write `decision: single`");
    o.decision = *decision;
  }
  if (auto const& n = node["alpha_global"]; n)
    o.alpha_global = r.in_range(n, "options alpha_global", limits::kAlpha, "");
  if (auto const& n = node["power"]; n) o.power = r.in_range(n, "options power", limits::kPower, "");
  // Under `family` α0 is at most alpha_global/2 (one test): the power must exceed that.
  double const largest_alpha0 = o.decision == Decision::single ? o.alpha : o.alpha_global / 2.0;
  if (!(o.power > largest_alpha0)) {
    yaml::Node const& at = node["power"]   ? node["power"]
                           : node["alpha"] ? node["alpha"]
                                           : node["alpha_global"];
    r.fail(at, o.decision == Decision::single
                   ? fmt::format("options power {:g} must exceed alpha {:g}: a test of size alpha detects "
                                 "nothing with a probability below alpha (typical: alpha 0.001, power 0.8)",
                                 o.power, o.alpha)
                   : fmt::format("options power {:g} must exceed alpha_global/2 = {:g}, the largest size a "
                                 "single test can have under `decision: family` (typical: power 0.8)",
                                 o.power, o.alpha_global / 2.0));
  }
  if (auto const& n = node["confidence"]; n)
    o.confidence = r.in_range(n, "options confidence", limits::kConfidence, "");
  if (auto const& n = node["convergence_mm"]; n)
    o.convergence_m = r.in_range(n, "options convergence_mm", limits::kConvergence_mm, "mm") * kMm;
  if (auto const& n = node["huber_k"]; n)
    o.huber_k = r.in_range(n, "options huber_k", limits::kTuningConstant, "");
  if (auto const& n = node["danish_k"]; n)
    o.danish_k = r.in_range(n, "options danish_k", limits::kTuningConstant, "");
  if (auto const& n = node["max_iterations"]; n) {
    double const v = r.number(n, "options max_iterations");
    if (v < 1.0 || v > 10000.0 || v != std::floor(v))
      r.fail(n, "options max_iterations: a whole number from 1 to 10000");
    o.max_iterations = static_cast<int>(v);
  }
  return o;
}

}  // namespace leverarm::io::detail
