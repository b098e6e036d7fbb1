#pragma once
// The steps of one solve (solve_survey.cpp runs them in order): each reads and fills the part of
// the Result it names.

#include <future>
#include <vector>

#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"

namespace leverarm::pipeline {

/// The options of the solver and of the tests, from the file's.
struct Settings {
  explicit Settings(Options const& options)
      : solve{.max_iterations = options.max_iterations, .convergence_m = options.convergence_m},
        testing{options.alpha_global, options.alpha, options.power, options.decision} {}
  solve::SolveOptions solve;
  stats::TestingOptions testing;
};

/// A result with its network; targets nobody observes are left out, each with a finding.
[[nodiscard]] Result new_result(Survey survey, bool plan);
/// A defect that counting shows (Eq. M19b), before any numerics: true, and the result says what.
[[nodiscard]] bool refused_by_counting(Result& result);

struct Start {
  solve::InitialValues values;
  bool closed_form = false;  ///< the start ignores the file's approximations
};
/// The start of the iteration: the file's approximations or the closed form (Eq. M26').
[[nodiscard]] Start choose_start(model::Network const& network);
/// The least-squares adjustment from `start`, screened (Eq. M26a) when it failed or before
/// snooping; fills result.set_aside.
[[nodiscard]] solve::Adjustment first_adjustment(Result& result, Start const& start,
                                                 Settings const& settings);
/// No usable least-squares adjustment: result.adjustment and result.problems say why.
void report_failure(Result& result, solve::Adjustment adj, std::vector<Finding> hints);
/// The reported adjustment from the least-squares one by the estimator's strategy (snooping fills
/// result.snooping and result.suspects; reweighting result.robust).
[[nodiscard]] solve::Adjustment by_strategy(Result& result, solve::Adjustment const& least_squares,
                                            Settings const& settings);
/// σ̂0, the global test and the single tests of result.adjustment (Eqs. M27–M36).
void test_solution(Result& result, stats::TestingOptions const& testing);
/// Under reweighting, the observations whose robustly standardized residual fails.
void mark_robust_outliers(Result& result);
/// The variance components (Eq. M46) of result.adjustment, on a second core in a large survey;
/// empty without redundancy or for a plan. `result` must outlive the future and stay in place.
[[nodiscard]] std::future<std::vector<stats::VarianceComponent>> start_variance_components(
    Result const& result, Settings const& settings);
/// The findings of a usable solution, the diagnosis against `least_squares` among them.
void add_findings(Result& result, solve::Adjustment const& least_squares,
                  stats::TestingOptions const& testing);

}  // namespace leverarm::pipeline
