// The cost of a solve and how it grows with the survey. Run from a Release build:
//   cmake --preset bench && cmake --build --preset bench && build/bench/bench/leverarm_bench
#include <benchmark/benchmark.h>

#include "leverarm/io/read_project.hpp"
#include "leverarm/simulate.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "solve/normal_equations.hpp"
#include "support/synthetic_network.hpp"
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

// The whole job on the seed paper without reading the file: model, start, adjust, tests, VCE,
// lever arm.
void BM_SeedPaperSolveInProcess(benchmark::State& state) {
  Survey const survey =
      io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/corrected.yaml");
  for (auto _ : state) {
    Result r = solve_survey(survey);
    benchmark::DoNotOptimize(r.adjustment.x.data());
  }
}
BENCHMARK(BM_SeedPaperSolveInProcess)->Unit(benchmark::kMicrosecond);

// The synthetic networks 0, 1 and 2 of docs/performance.md, (S, F, U, k, m, L): the adjustment
// alone and the whole job.
test::NetworkSize network_size(std::int64_t which) {
  switch (which) {
    case 0:
      return {50, 200, 10, 40, 10, 60.0, 7};
    case 1:
      return {200, 1000, 200, 40, 10, 300.0, 7};
    default:
      return {500, 2000, 1000, 40, 20, 600.0, 7};
  }
}

// The adjustment alone from the closed-form start, with the problem's size as counters.
void adjust_only(benchmark::State& state, Survey const& survey,
                 solve::ReducedStorage storage = solve::ReducedStorage::automatic) {
  model::Network const net = model::Network::from_survey(survey);
  Eigen::VectorXd const x0 = solve::initial_values(net).x;
  solve::SolveOptions options;
  options.reduced_storage = storage;
  for (auto _ : state) {
    solve::Adjustment adj = solve::adjust(net, x0, options);
    benchmark::DoNotOptimize(adj.x.data());
  }
  auto const pattern = solve::Elimination::of(net, storage).pattern;
  state.counters["unknowns"] = static_cast<double>(net.parameter_count());
  state.counters["observations"] = static_cast<double>(net.observations().size());
  state.counters["sparse"] = pattern->sparse ? 1.0 : 0.0;
  auto const predicted = solve::Elimination::of(net, solve::ReducedStorage::sparse).pattern;
  state.counters["flop_ratio"] = predicted->dense_flops / predicted->sparse_flops;
  state.counters["reduced"] = static_cast<double>(predicted->dim);
  state.counters["fill"] =
      static_cast<double>(predicted->factor_nonzeros) /
      (0.5 * static_cast<double>(predicted->dim) * static_cast<double>(predicted->dim + 1));
}

// Benchmark argument 1: the reduced system dense, 2: sparse.
solve::ReducedStorage storage(std::int64_t arg) {
  return arg == 1 ? solve::ReducedStorage::dense : solve::ReducedStorage::sparse;
}

void BM_NetworkAdjust(benchmark::State& state) {
  adjust_only(state, test::make_synthetic_network(network_size(state.range(0))));
}
BENCHMARK(BM_NetworkAdjust)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

// The same networks with the reduced system forced sparse: what Eq. M18d's choice avoids.
void BM_NetworkAdjustSparse(benchmark::State& state) {
  adjust_only(state, test::make_synthetic_network(network_size(state.range(0))),
              solve::ReducedStorage::sparse);
}
BENCHMARK(BM_NetworkAdjustSparse)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

// Networks of local visibility (each station sees points within 40 m; S stations, 10·S fixed and
// 2·S unknown points in a square of side 50·sqrt(S) m, so the density stays the same), the
// adjustment alone with the reduced system dense (1) or sparse (2): the crossover of Eq. M18d.
void BM_LocalNetworkAdjust(benchmark::State& state) {
  auto const stations = static_cast<int>(state.range(0));
  test::NetworkSize const size{
      stations, 10 * stations, 2 * stations, 12, 6, 50.0 * std::sqrt(double(stations)), 7, 40.0};
  adjust_only(state, test::make_synthetic_network(size), storage(state.range(1)));
}
BENCHMARK(BM_LocalNetworkAdjust)
    ->ArgsProduct({{50, 100, 200, 400, 800}, {1, 2}})
    ->Unit(benchmark::kMillisecond);

void BM_NetworkWholeJob(benchmark::State& state) {
  Survey const s = test::make_synthetic_network(network_size(state.range(0)));
  for (auto _ : state) {
    Result r = solve_survey(s);
    benchmark::DoNotOptimize(r.adjustment.x.data());
  }
}
BENCHMARK(BM_NetworkWholeJob)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

// 300 targets seen from 3 stations (each station sees all 40 fixed points and all targets).
void BM_ThreeHundredTargetsThreeStations(benchmark::State& state) {
  Survey const s = test::make_synthetic_network({3, 40, 300, 40, 300, 30.0, 11});
  for (auto _ : state) {
    Result r = solve_survey(s);
    benchmark::DoNotOptimize(r.adjustment.x.data());
  }
}
BENCHMARK(BM_ThreeHundredTargetsThreeStations)->Unit(benchmark::kMillisecond);

test::SyntheticSurvey survey_of_size(int stations, int sensors) {
  test::SyntheticOptions opt;
  opt.seed = 99;
  opt.stations = stations;
  opt.sensors = sensors;
  opt.noise = true;
  return test::make_synthetic_survey(opt);
}

// Adjustment alone as stations grow: u = 4·stations + 3·sensors
// unknowns, n = 3·stations·(12 + sensors) observations.
void BM_AdjustByStations(benchmark::State& state) {
  adjust_only(state, survey_of_size(static_cast<int>(state.range(0)), 5).survey);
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
    benchmark::DoNotOptimize(lin.computed.data());
  }
}
BENCHMARK(BM_Linearize)->Unit(benchmark::kMicrosecond);

// Monte Carlo trials of the seed paper's geometry on one thread (the target: 20 000 a second);
// the truth's plan is made once per run, as `simulate` does. Reported as trials per second.
void BM_SimulateSeedPaper(benchmark::State& state) {
  Survey const survey =
      io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/corrected.yaml");
  SimulateOptions options;
  options.trials = static_cast<int>(state.range(0));
  options.seed = 2027;
  options.threads = 1;
  for (auto _ : state) {
    SimulationResult const r = simulate(survey, options);
    benchmark::DoNotOptimize(r.sigma0_q50);
  }
  state.counters["trials_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * options.trials, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateSeedPaper)->Arg(2000)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
