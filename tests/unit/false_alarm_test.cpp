// Clean surveys, solved as `leverarm solve` solves them: how often the decisions a user acts on
// (exit 1, a suspect, a σ-realism finding) are raised by chance alone (docs/method.md M36a).
#include <gtest/gtest.h>

#include <iostream>

#include "leverarm/core/exit_code.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

struct Rates {
  int trials = 0, exit_1 = 0, suspects = 0, realism = 0, global = 0;
};

Rates clean_surveys(int stations, int trials, std::uint32_t seed0) {
  Rates r;
  for (int t = 0; t < trials; ++t) {
    test::SyntheticOptions opt;
    opt.seed = seed0 + static_cast<std::uint32_t>(t);
    opt.stations = stations;
    opt.sensors = 3;
    opt.face_two = true;
    opt.noise = true;
    Result const res = solve_survey(test::make_synthetic_survey(opt).survey);
    ++r.trials;
    r.exit_1 += res.exit_code() == kExitTestFailed;
    r.suspects += !res.suspects.empty();
    r.global += res.global.applicable && !res.global.passed;
    bool realism = false;
    for (auto const& f : res.findings) realism = realism || f.kind == FindingKind::sigma_realism;
    r.realism += realism;
    if (t == 0) std::cout << "observations " << res.network.observations().size() << "\n";
  }
  return r;
}

TEST(FalseAlarms, Baseline) {
  for (int st : {1, 2, 4}) {
  Rates const r = clean_surveys(st, 2000, 9000);
  std::cout << st << " exit1 " << r.exit_1 << " suspects " << r.suspects << " realism " << r.realism << " global "
            << r.global << " of " << r.trials << "\n";
  }
}

}  // namespace
}  // namespace leverarm
