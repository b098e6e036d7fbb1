// The cost of a solve and how it grows with the survey. Run from a Release build:
//   cmake --preset bench && cmake --build --preset bench && build/bench/bench/leverarm_bench
#include <benchmark/benchmark.h>

#include "leverarm/io/read_project.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace {

using namespace leverarm;

// The whole job on the seed paper: read, model, start, adjust, test, VCE, lever arm.
void BM_SeedPaperWholeJob(benchmark::State& state) {
  std::string const path = std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/corrected.yaml";
  for (auto _ : state) {
    Result r = solve_survey(io::read_project(path));
    benchmark::DoNotOptimize(r.adjustment.x.data());
  }
}
BENCHMARK(BM_SeedPaperWholeJob)->Unit(benchmark::kMicrosecond);

test::SyntheticSurvey survey_of_size(int stations, int sensors) {
  test::SyntheticOptions opt;
  opt.seed = 99;
  opt.stations = stations;
  opt.sensors = sensors;
  opt.noise = true;
  return test::make_synthetic_survey(opt);
}

// Adjustment alone (dense normal equations) as stations grow: u = 4·stations + 3·sensors
// unknowns, n = 3·stations·(12 + sensors) observations.
void BM_AdjustByStations(benchmark::State& state) {
  auto const syn = survey_of_size(static_cast<int>(state.range(0)), 5);
  model::Network const net = model::Network::from_survey(syn.survey);
  Eigen::VectorXd const x0 = solve::initial_values(net).x;
  for (auto _ : state) {
    solve::Adjustment adj = solve::adjust(net, x0, {});
    benchmark::DoNotOptimize(adj.x.data());
  }
  state.counters["unknowns"] = static_cast<double>(net.parameter_count());
  state.counters["observations"] = static_cast<double>(net.observations().size());
}
BENCHMARK(BM_AdjustByStations)->RangeMultiplier(2)->Range(1, 32)->Unit(benchmark::kMicrosecond);

// The whole job (tests, reliability, VCE) as sensors grow at 4 stations.
void BM_WholeJobBySensors(benchmark::State& state) {
  auto const syn = survey_of_size(4, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Result r = solve_survey(syn.survey);
    benchmark::DoNotOptimize(r.adjustment.x.data());
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_WholeJobBySensors)
    ->RangeMultiplier(2)
    ->Range(1, 64)
    ->Unit(benchmark::kMillisecond)
    ->Complexity();

// One linearization (f(x), A, σ) of the largest survey above.
void BM_Linearize(benchmark::State& state) {
  auto const syn = survey_of_size(32, 5);
  model::Network const net = model::Network::from_survey(syn.survey);
  Eigen::VectorXd const x0 = solve::initial_values(net).x;
  for (auto _ : state) {
    model::Linearization lin = net.linearize(x0);
    benchmark::DoNotOptimize(lin.J.data());
  }
}
BENCHMARK(BM_Linearize)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
