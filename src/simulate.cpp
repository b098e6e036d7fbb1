#include "leverarm/simulate.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <map>
#include <random>
#include <thread>
#include <tuple>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/stats/quality.hpp"
#include "leverarm/stats/testing.hpp"
#include "stats/distributions.hpp"

namespace leverarm {

namespace {

// SplitMix64 (Steele, Lea & Flood 2014): independent, well-mixed seeds for consecutive trials.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27U)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31U);
}

// A trial's random stream: SplitMix64's sequence from the trial's seed (it passes BigCrush).
// Seeding it is one word, where a Mersenne Twister fills 312 per trial.
struct TrialRandom {
  using result_type = std::uint64_t;
  std::uint64_t state;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type operator()() {
    state += 0x9e3779b97f4a7c15ULL;
    return splitmix64(state - 0x9e3779b97f4a7c15ULL);
  }
};

// The plan of the adjusted geometry: stations and targets where the adjustment put them.
Survey plan_of_adjusted(Survey s, Result const& solved) {
  for (std::size_t st = 0; st < s.stations.size(); ++st) {
    s.stations[st].approx_m = solved.network.station_position(solved.adjustment.x, st);
    for (Pointing& p : s.stations[st].pointings) {
      Pointing bare;
      bare.target = p.target;
      bare.where = p.where;
      bare.prism_constant_m = p.prism_constant_m;
      bare.sigma_distance_m = p.sigma_distance_m;
      bare.sigma_direction_rad = p.sigma_direction_rad;
      bare.sigma_zenith_rad = p.sigma_zenith_rad;
      // Keep which kinds the row measured (their values are replaced by the plan).
      bare.distance_m = p.distance_m ? std::optional(0.0) : std::nullopt;
      bare.direction_rad = p.direction_rad ? std::optional(0.0) : std::nullopt;
      // A vertical sight stays one (Eq. M7c): its plan keeps the reading 0 or π.
      bool const vertical = p.zenith_rad && (*p.zenith_rad == 0.0 || *p.zenith_rad == kPi);
      bare.zenith_rad = !p.zenith_rad ? std::nullopt
                        : vertical    ? p.zenith_rad
                                      : std::optional(*p.zenith_rad > kPi ? 1.5 * kPi : 0.5 * kPi);
      p = bare;
    }
  }
  for (Target& t : s.targets) {
    if (auto const p = solved.network.find_point(t.name))
      t.approx_m = solved.network.point_position(solved.adjustment.x, *p);
  }
  if (auto const tp = solved.network.tilt_parameter()) {
    Eigen::Vector2d const rp = solved.network.tilt(solved.adjustment.x);
    s.tilt.roll_rad = rp[0];
    s.tilt.pitch_rad = rp[1];
  }
  return s;
}

struct Trial {
  bool usable = false;
  double sigma0 = 0.0;
  std::vector<Eigen::Vector3d> error_imu_m;  // estimate − truth per sensor
  std::vector<bool> covered;
  std::optional<std::size_t> blundered;  // the observation that carried the blunder
  bool detected = false, identified = false;
};

// What every trial shares: the true model and its structure (read only; Eq. M55).
struct Truth {
  Eigen::VectorXd x, values, sigma;  // x̂ = truth, exact observations l, their σ at the truth
  std::shared_ptr<solve::Elimination const> structure;
  solve::SolveOptions solve_options;
  std::vector<std::optional<std::size_t>> sensor_block;  // parameter block of each sensor's point
  std::vector<std::size_t> sensor_point;
  Eigen::Matrix3d imu_R_marker = Eigen::Matrix3d::Identity();
  double scale2 = 0.0;  // squared scale of the reported ellipsoid: 3·F(3, f) at the level (M43)
  std::vector<std::size_t> blunder_candidates;  // controlled observations, with their MDB
  std::vector<double> mdb;
  stats::TestingOptions testing;
  double critical = 0.0;
};

// One thread's trials: its own copy of the model, whose observed values each trial replaces; the
// elimination order and symbolic analysis are the truth's (Eq. M55).
class Trials {
 public:
  Trials(model::Network network, Truth const& truth, SimulateOptions const& options)
      : network_(std::move(network)), truth_(truth), options_(options) {}

  Trial run(int index) {
    TrialRandom rng{splitmix64(options_.seed ^ splitmix64(static_cast<std::uint64_t>(index)))};
    std::normal_distribution<double> normal;
    auto const n = truth_.values.size();
    for (Eigen::Index i = 0; i < n; ++i)
      network_.set_value(static_cast<std::size_t>(i), truth_.values[i] + truth_.sigma[i] * normal(rng));
    Trial t;
    if (options_.blunder_mdb && !truth_.blunder_candidates.empty()) {
      std::uniform_int_distribution<std::size_t> pick(0, truth_.blunder_candidates.size() - 1);
      std::size_t const k = pick(rng);
      double const sign = std::bernoulli_distribution(0.5)(rng) ? 1.0 : -1.0;
      std::size_t const i = truth_.blunder_candidates[k];
      network_.set_value(i, network_.observations()[i].value + sign * *options_.blunder_mdb * truth_.mdb[k]);
      t.blundered = i;
    }
    // From the truth: the minimum is the one a solve reaches from its closed-form start, in fewer steps.
    solve::Adjustment const adj =
        solve::adjust(network_, truth_.x, truth_.solve_options, {}, truth_.structure);
    if (!adj.summary.usable() || !adj.covariance) return t;
    t.usable = true;
    std::optional<double> const s0 = stats::sigma0_posterior(adj.vtpv, adj.dof);
    t.sigma0 = s0.value_or(1.0);
    for (std::size_t k = 0; k < truth_.sensor_block.size(); ++k) {
      if (!truth_.sensor_block[k]) {  // a fixed marker: known exactly
        t.error_imu_m.emplace_back(Eigen::Vector3d::Zero());
        t.covered.push_back(true);
        continue;
      }
      std::size_t const p = truth_.sensor_point[k];
      Eigen::Vector3d const e_marker =
          network_.point_position(adj.x, p) - network_.point_position(truth_.x, p);
      Eigen::Matrix3d const Q = adj.covariance->block(*truth_.sensor_block[k], *truth_.sensor_block[k]);
      // Inside the reported ellipsoid (M42–M43): eᵀ (σ̂0² Q)⁻¹ e ≤ scale², in any rotated frame.
      double const q = e_marker.dot(Q.ldlt().solve(e_marker)) / (t.sigma0 * t.sigma0);
      t.error_imu_m.emplace_back(truth_.imu_R_marker * e_marker);
      t.covered.push_back(q <= truth_.scale2);
    }
    if (t.blundered) {
      // The w-tests as `solve` computes them (Eq. M31), at this trial's solution.
      std::vector<stats::ObservationTest> const tests = stats::test_observations(adj, truth_.testing);
      std::size_t const i = *t.blundered;
      double largest = 0.0;
      for (auto const& test : tests) {
        if (test.w && test.control != stats::Control::excluded)
          largest = std::max(largest, std::abs(*test.w));
      }
      double const wi = tests[i].w ? std::abs(*tests[i].w) : 0.0;
      t.detected = wi > truth_.critical;
      t.identified = t.detected && wi >= largest;
    }
    return t;
  }

 private:
  model::Network network_;
  Truth const& truth_;
  SimulateOptions const& options_;
};

// σ̂0 of f degrees of freedom: f σ̂0² ~ χ²(f). The bins span the trials' range.
Sigma0Histogram sigma0_histogram(std::vector<double> const& sorted, Eigen::Index dof) {
  Sigma0Histogram h;
  if (sorted.empty() || dof <= 0) return h;
  constexpr int kBins = 40;
  double const lo = std::floor(sorted.front() * 20.0) / 20.0;
  double const hi = std::max(lo + 0.05, std::ceil(sorted.back() * 20.0) / 20.0);
  stats::ChiSquared const chi2(static_cast<double>(dof));
  auto const f = static_cast<double>(dof);
  for (int b = 0; b <= kBins; ++b) h.edges.push_back(lo + (hi - lo) * b / kBins);
  h.counts.assign(kBins, 0);
  for (double s : sorted) {
    auto const b = static_cast<int>((s - lo) / (hi - lo) * kBins);
    ++h.counts[static_cast<std::size_t>(std::clamp(b, 0, kBins - 1))];
  }
  for (int b = 0; b < kBins; ++b) {
    double const a = h.edges[static_cast<std::size_t>(b)], c = h.edges[static_cast<std::size_t>(b) + 1];
    h.expected.push_back(static_cast<double>(sorted.size()) *
                         (boost::math::cdf(chi2, f * c * c) - boost::math::cdf(chi2, f * a * a)));
  }
  return h;
}

}  // namespace

SimulationResult simulate(Survey survey, SimulateOptions const& options) {
  if (options.trials < 1)
    throw Error(fmt::format("simulate: --trials {} is not a positive count", options.trials));
  if (options.blunder_mdb && !(*options.blunder_mdb > 0.0 && std::isfinite(*options.blunder_mdb)))
    throw Error(fmt::format("simulate: --blunder {} is not a positive number of MDBs", *options.blunder_mdb));
  bool planned = false;
  for (Setup const& st : survey.stations) {
    for (Pointing const& p : st.pointings) planned = planned || !p.measured_anything();
  }
  survey.options.estimator = Estimator::lsq;  // the reported ellipsoids are least squares'
  Survey truth_survey = survey;
  if (!planned) {
    Result const solved = solve_survey(survey);
    if (!solved.usable())
      throw Error(survey.source +
                  ": simulate: the survey has no usable solution to simulate around (solve it first)");
    truth_survey = plan_of_adjusted(survey, solved);
  }
  SimulationResult out;
  out.truth = plan_survey(truth_survey);
  if (!out.truth.usable())
    throw Error(survey.source +
                ": simulate: the planned geometry leaves something undetermined (see `leverarm plan`)");
  model::Network const& net = out.truth.network;
  solve::Adjustment const& exact = out.truth.adjustment;
  std::size_t const sensors = out.truth.sensors.size();
  out.trials = options.trials;
  out.seed = options.seed;
  out.level = survey.options.confidence;

  Truth truth;
  truth.x = exact.x;
  truth.sigma = exact.sigma;
  truth.values.resize(static_cast<Eigen::Index>(net.observations().size()));
  for (std::size_t i = 0; i < net.observations().size(); ++i)
    truth.values[static_cast<Eigen::Index>(i)] = net.observations()[i].value;
  truth.structure = exact.covariance->elimination();
  truth.solve_options.max_iterations = survey.options.max_iterations;
  truth.solve_options.convergence_m = survey.options.convergence_m;
  truth.solve_options.covariance_at_last_iterate = true;  // a coverage count cannot see 1e-7 of Q
  truth.imu_R_marker = out.truth.imu_R_marker;
  for (SensorResult const& s : out.truth.sensors) {
    truth.sensor_point.push_back(s.point);
    truth.sensor_block.push_back(net.points()[s.point].parameter_block);
  }
  double const scale = stats::confidence_region(Eigen::Matrix3d::Identity(), out.level,
                                                exact.dof > 0 ? std::optional(exact.dof) : std::nullopt)
                           .scale;
  truth.scale2 = scale * scale;
  stats::TestingOptions const testing{survey.options.alpha_global, survey.options.alpha,
                                      survey.options.power};
  truth.testing = testing;
  truth.critical = stats::w_critical(testing.alpha);
  if (options.blunder_mdb) {
    for (std::size_t i = 0; i < out.truth.tests.size(); ++i) {
      auto const& t = out.truth.tests[i];
      if (t.mdb && t.control != stats::Control::excluded) {
        truth.blunder_candidates.push_back(i);
        truth.mdb.push_back(*t.mdb);
      }
    }
    if (truth.blunder_candidates.empty())
      throw Error(survey.source +
                  ": simulate: --blunder needs a controlled observation, and the plan has none");
  }

  std::vector<Trial> trials(static_cast<std::size_t>(options.trials));
  int const threads = std::max(
      1, options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency()));
  {
    std::atomic<int> done{0};
    std::vector<std::thread> pool;
    int const workers = std::min(threads, options.trials);
    int const every = std::max(1, options.trials / 200);  // progress at every half percent
    pool.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        // An exception must not leave a worker thread (std::terminate): a trial that throws
        // counts as not usable, which `usable` reports.
        try {
          Trials engine(net, truth, options);
          for (int i = w; i < options.trials; i += workers) {
            try {
              trials[static_cast<std::size_t>(i)] = engine.run(i);
            } catch (std::exception const&) {
              trials[static_cast<std::size_t>(i)] = Trial{};
            }
            int const d = ++done;
            if (w == 0 && options.progress && (d % every == 0 || d == options.trials)) options.progress(d);
          }
        } catch (std::exception const&) {
        }
      });
    }
    for (auto& th : pool) th.join();
    if (options.progress) options.progress(options.trials);
  }

  // Aggregated in trial order: the same numbers for any thread count.
  std::vector<double> s0;
  out.sensors.resize(sensors);
  std::vector<Eigen::Vector3d> sum(sensors, Eigen::Vector3d::Zero()), sum2(sensors, Eigen::Vector3d::Zero());
  std::vector<int> covered(sensors, 0);
  BlunderSimulation blunder;
  std::map<std::string, std::pair<int, int>> by_kind;
  int detected = 0, identified = 0;
  for (Trial const& t : trials) {
    if (!t.usable) continue;
    ++out.usable;
    s0.push_back(t.sigma0);
    for (std::size_t k = 0; k < sensors; ++k) {
      Eigen::Vector3d const& e = t.error_imu_m[k];
      sum[k] += e;
      sum2[k] += e.cwiseProduct(e);
      covered[k] += t.covered[k] ? 1 : 0;
    }
    if (t.blundered) {
      ++blunder.trials;
      detected += t.detected ? 1 : 0;
      identified += t.identified ? 1 : 0;
      auto& [count, found] = by_kind[model::name(net.observations()[*t.blundered].kind)];
      ++count;
      found += t.detected ? 1 : 0;
    }
  }
  double const n = std::max(1, out.usable);
  for (std::size_t k = 0; k < sensors; ++k) {
    SensorSimulation& s = out.sensors[k];
    s.name = out.truth.sensors[k].name;
    s.truth_imu_m = out.truth.sensors[k].lever_arm_imu_m;
    s.coverage = covered[k] / n;
    s.bias_imu_m = sum[k] / n;
    Eigen::Vector3d const var =
        (sum2[k] / n - s.bias_imu_m.cwiseProduct(s.bias_imu_m)) * (n / std::max(1.0, n - 1.0));
    s.sd_empirical_imu_m = var.cwiseMax(0.0).cwiseSqrt();
    s.sd_predicted_imu_m = out.truth.sensors[k].cov_apriori_imu.diagonal().cwiseSqrt();
  }
  if (options.blunder_mdb) {
    blunder.size_mdb = *options.blunder_mdb;
    double const m = std::max(1, blunder.trials);
    blunder.detected = detected / m;
    blunder.identified = identified / m;
    // Eq. M55': w ~ N(K·δ0, 1) under a blunder of K MDBs; it is found when |w| > k.
    double const shift = *options.blunder_mdb * stats::noncentrality(testing.alpha, testing.power);
    stats::Normal const standard;
    blunder.planned_power = boost::math::cdf(standard, shift - truth.critical) +
                            boost::math::cdf(standard, -shift - truth.critical);
    for (auto const& [kind, counts] : by_kind)
      blunder.by_kind.emplace_back(kind, counts.first, counts.second);
    out.blunder = blunder;
  }
  std::sort(s0.begin(), s0.end());
  auto quantile = [&](double q) {
    if (s0.empty()) return 0.0;
    double const at = q * static_cast<double>(s0.size() - 1);
    auto const lo = static_cast<std::size_t>(std::floor(at));
    std::size_t const hi = std::min(lo + 1, s0.size() - 1);
    return s0[lo] + (at - static_cast<double>(lo)) * (s0[hi] - s0[lo]);
  };
  out.sigma0_q05 = quantile(0.05);
  out.sigma0_q50 = quantile(0.50);
  out.sigma0_q95 = quantile(0.95);
  out.sigma0_histogram = sigma0_histogram(s0, exact.dof);
  return out;
}

}  // namespace leverarm
