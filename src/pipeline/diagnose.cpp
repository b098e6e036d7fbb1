// The diagnosis of a usable adjustment (Eqs. M51, M52): model errors from the least-squares
// adjustment, the suspects ranked by how much of the flags each explains, the blunder findings
// among them, and too many flags for blunders.
#include <algorithm>
#include <cmath>

#include "findings.hpp"

namespace leverarm::pipeline {

namespace {

// The suspects listed, and the blunder findings among them.
constexpr std::size_t kMaxSuspects = 10;
constexpr std::size_t kMaxBlunderFindings = 3;
// Flagged observations that the greedy ranking (Eq. M51') considers: its cost grows with their
// square; a survey with more flags than this has a model error, not blunders.
constexpr std::size_t kSuspectCandidates = 50;
// A robust weight factor below this rejects its observation.
constexpr double kRejected = 0.1;

using Ranked = std::vector<std::pair<double, std::size_t>>;  // (size, observation), largest first

void sort_largest_first(Ranked& ranked) {
  std::sort(ranked.begin(), ranked.end(), [](auto const& a, auto const& b) { return a.first > b.first; });
}

std::vector<std::size_t> first_candidates(Ranked const& ranked) {
  std::vector<std::size_t> candidates;
  for (auto const& [size, i] : ranked) {
    if (candidates.size() < kSuspectCandidates) candidates.push_back(i);
  }
  return candidates;
}

// What the final tests still flag, most significant first: removing the observation with the
// largest |w| lowers vᵀPv most (by w²).
Ranked flagged_by_final_tests(DiagnosisInput const& in) {
  Ranked flagged;
  for (std::size_t i = 0; i < in.tests.size(); ++i) {
    auto const& t = in.tests[i];
    if (!t.outlier || t.control == stats::Control::excluded) continue;
    double const size = in.robust.used ? std::abs(in.robust.normalized[static_cast<Eigen::Index>(i)])
                                       : std::abs(t.w.value_or(0.0));
    flagged.emplace_back(size, i);
  }
  sort_largest_first(flagged);
  return flagged;
}

// What the robust estimator down-weighted, and what least squares flags, ranked where each was
// tested with full weight: a good observation that a blunder dragged below the robust threshold
// drops out once the blunder is accounted for.
std::vector<stats::Suspect> robust_suspects(DiagnosisInput const& in, stats::SingleExtensions& ls_singles,
                                            double critical) {
  Ranked pool;
  for (std::size_t i = 0; i < in.ls_tests.size(); ++i) {
    bool const robust_flag = in.tests[i].outlier && in.tests[i].control != stats::Control::excluded;
    if (in.ls_tests[i].w && in.ls_tests[i].control != stats::Control::excluded &&
        (in.ls_tests[i].outlier || robust_flag))
      pool.emplace_back(std::abs(*in.ls_tests[i].w), i);
  }
  sort_largest_first(pool);
  return stats::rank_suspects(ls_singles, in.ls_tests, first_candidates(pool), critical, kMaxSuspects);
}

// Rejected (weight below a tenth) but no suspect: the estimator may have thrown out good data.
std::optional<Finding> robust_disagrees(DiagnosisInput const& in,
                                        std::vector<stats::Suspect> const& suspects) {
  Finding f = finding(FindingKind::robust_disagrees);
  for (std::size_t i = 0; i < in.ls_tests.size(); ++i) {
    double const factor = in.adjustment.factor[static_cast<Eigen::Index>(i)];
    bool const suspected = std::any_of(suspects.begin(), suspects.end(),
                                       [&](stats::Suspect const& s) { return s.observation == i; });
    if (factor > 0.0 && factor < kRejected && !suspected) f.observations.push_back(i);
  }
  if (f.observations.empty()) return std::nullopt;
  return f;
}

// A suspect that a model error explains is not reported as a blunder of its own.
std::vector<Finding> blunder_findings(std::vector<stats::Suspect> const& suspects,
                                      std::vector<Finding> const& model_errors) {
  auto explained = [&](std::size_t i) {
    for (Finding const& f : model_errors)
      if (std::find(f.observations.begin(), f.observations.end(), i) != f.observations.end()) return true;
    return false;
  };
  std::vector<Finding> blunders;
  for (stats::Suspect const& s : suspects) {
    if (blunders.size() >= kMaxBlunderFindings) break;
    if (explained(s.observation)) continue;
    Finding f = finding(FindingKind::blunder);
    f.observations = {s.observation};
    f.observations.insert(f.observations.end(), s.confounded_with.begin(), s.confounded_with.end());
    f.values = {{"w", s.w},
                {"estimate", s.estimate},
                {"estimate_sd", s.estimate_sd},
                {"removed", s.removed ? 1.0 : 0.0},
                {"chance", s.chance},
                {"rank", static_cast<double>(blunders.size() + 1)}};
    blunders.push_back(std::move(f));
  }
  return blunders;
}

// Many flags from one blunder smeared over its neighbours, or from one constant, are explained;
// many independent explanations (the ranking's limit, or a tenth of the tests) are a model error.
std::optional<Finding> many_outliers(DiagnosisInput const& in, std::size_t suspects,
                                     std::size_t model_errors) {
  std::size_t flagged_count = 0, testable = 0;
  for (auto const& t : in.tests) {
    if (t.control == stats::Control::excluded || !t.w) continue;
    ++testable;
    if (t.outlier) ++flagged_count;
  }
  flagged_count += in.snooped;
  std::size_t const tested = testable + in.snooped;
  std::size_t const explanations = suspects + model_errors;
  if (testable == 0 || 10 * flagged_count <= tested ||
      (suspects < kMaxSuspects && 10 * explanations <= tested))
    return std::nullopt;
  Finding f = finding(FindingKind::many_outliers);
  f.values = {{"flagged", static_cast<double>(flagged_count)},
              {"tested", static_cast<double>(tested)},
              {"explanations", static_cast<double>(explanations)}};
  return f;
}

}  // namespace

// `least_squares` is where a constant error or a sign shows whole, and where a robust
// estimator's down-weighted observation is tested with full weight.
Diagnosis diagnose(DiagnosisInput const& in, std::vector<stats::Suspect> suspects,
                   stats::TestingOptions const& testing) {
  double const critical = stats::decision_level(testing, in.ls_tests).critical;
  bool const same = !in.robust.used && in.snooped == 0;  // the final adjustment is least squares'
  // The flagged observations' single extensions, shared by the model-error and the suspects'
  // rankings where both read the least-squares adjustment.
  stats::SingleExtensions ls_singles(in.network, in.least_squares);
  std::vector<Finding> model_errors = stats::model_error_findings(ls_singles, in.ls_tests, critical);
  Ranked const flagged = flagged_by_final_tests(in);
  Diagnosis out;
  if (in.robust.used) {
    suspects = robust_suspects(in, ls_singles, critical);
    if (auto f = robust_disagrees(in, suspects)) out.trailing.push_back(std::move(*f));
  } else if (suspects.size() < kMaxSuspects) {
    std::optional<stats::SingleExtensions> final_singles;
    if (!same) final_singles.emplace(in.network, in.adjustment);
    for (stats::Suspect& s :
         stats::rank_suspects(same ? ls_singles : *final_singles, in.tests, first_candidates(flagged),
                              critical, kMaxSuspects - suspects.size()))
      suspects.push_back(std::move(s));
  }
  std::size_t const tested = stats::tested_count(in.ls_tests);
  for (stats::Suspect& s : suspects) s.chance = stats::chance_of_largest(s.w, tested);
  std::vector<Finding> const blunders = blunder_findings(suspects, model_errors);
  if (auto f = many_outliers(in, suspects.size(), model_errors.size())) out.trailing.push_back(std::move(*f));
  out.leading = std::move(model_errors);
  out.leading.insert(out.leading.end(), blunders.begin(), blunders.end());
  out.suspects = std::move(suspects);
  return out;
}

}  // namespace leverarm::pipeline
