#include "leverarm/simulate.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <exception>
#include <map>
#include <random>
#include <thread>
#include <tuple>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"

namespace leverarm {

namespace {

// SplitMix64 (Steele, Lea & Flood 2014): independent, well-mixed seeds for consecutive trials.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27U)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31U);
}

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
      bare.zenith_rad =
          p.zenith_rad ? std::optional(*p.zenith_rad > kPi ? 1.5 * kPi : 0.5 * kPi) : std::nullopt;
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
  std::vector<Eigen::Vector3d> estimate;
  std::vector<bool> covered;
};

}  // namespace

SimulationResult simulate(Survey survey, SimulateOptions const& options) {
  if (options.trials < 1)
    throw Error(fmt::format("simulate: --trials {} is not a positive count", options.trials));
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
  Survey const& exact = out.truth.survey;  // every value exact
  model::Network const& net = out.truth.network;
  // σ of each value at the truth, by (station, row line, kind).
  std::map<std::tuple<std::size_t, int, model::ObservationKind>, double> sigma;
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& o = net.observations()[i];
    if (o.polar())
      sigma[{o.station, o.where.line, o.kind}] = out.truth.adjustment.sigma[static_cast<Eigen::Index>(i)];
  }
  std::size_t const sensors = out.truth.sensors.size();
  out.trials = options.trials;
  out.seed = options.seed;
  out.level = survey.options.confidence;

  auto run_trial = [&](int index) {
    std::mt19937_64 rng(splitmix64(options.seed ^ splitmix64(static_cast<std::uint64_t>(index))));
    std::normal_distribution<double> normal;
    Survey s = exact;
    for (std::size_t st = 0; st < s.stations.size(); ++st) {
      for (Pointing& p : s.stations[st].pointings) {
        auto noise = [&](model::ObservationKind kind) {
          return sigma.at({st, p.where.line, kind}) * normal(rng);
        };
        if (p.distance_m) *p.distance_m += noise(model::ObservationKind::distance);
        if (p.direction_rad)
          p.direction_rad = wrap_two_pi(*p.direction_rad + noise(model::ObservationKind::direction));
        if (p.zenith_rad) {
          double const e = noise(model::ObservationKind::zenith);
          *p.zenith_rad += *p.zenith_rad > kPi ? -e : e;  // a face-two value runs the other way (M8)
        }
        if (p.hdist_m) *p.hdist_m += noise(model::ObservationKind::hdist);
        if (p.dh_m) *p.dh_m += noise(model::ObservationKind::dh);
      }
    }
    for (Marker& m : s.markers) {
      for (int a = 0; a < 3; ++a) m.xyz_m[a] += m.sigma_m[a] * normal(rng);
    }
    if (s.tilt.mode == Tilt::Mode::observed) {
      s.tilt.roll_rad += s.tilt.sigma_rad * normal(rng);
      s.tilt.pitch_rad += s.tilt.sigma_rad * normal(rng);
    }
    Trial t;
    Result const r = solve_survey(std::move(s));
    if (!r.usable() || r.sensors.size() != sensors) return t;
    t.usable = true;
    t.sigma0 = r.sigma0.value_or(1.0);
    for (std::size_t k = 0; k < sensors; ++k) {
      SensorResult const& sr = r.sensors[k];
      Eigen::Vector3d const e = sr.lever_arm_imu_m - out.truth.sensors[k].lever_arm_imu_m;
      Eigen::Matrix3d const C = sr.cov_apriori_imu * r.variance_factor();
      double const q = e.dot(C.ldlt().solve(e));
      t.estimate.push_back(sr.lever_arm_imu_m);
      t.covered.push_back(q <= sr.region.scale * sr.region.scale);  // inside the reported ellipsoid (M42)
    }
    return t;
  };

  std::vector<Trial> trials(static_cast<std::size_t>(options.trials));
  int const threads = std::max(
      1, options.threads > 0 ? options.threads : static_cast<int>(std::thread::hardware_concurrency()));
  {
    std::vector<std::thread> pool;
    int const workers = std::min(threads, options.trials);
    pool.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        for (int i = w; i < options.trials; i += threads) {
          // An exception must not leave a worker thread (std::terminate): the trial counts as not
          // usable, which `usable` reports.
          try {
            trials[static_cast<std::size_t>(i)] = run_trial(i);
          } catch (std::exception const&) {
            trials[static_cast<std::size_t>(i)] = Trial{};
          }
        }
      });
    }
    for (auto& th : pool) th.join();
  }

  // Aggregated in trial order: the same numbers for any thread count.
  std::vector<double> s0;
  out.sensors.resize(sensors);
  std::vector<Eigen::Vector3d> sum(sensors, Eigen::Vector3d::Zero()), sum2(sensors, Eigen::Vector3d::Zero());
  std::vector<int> covered(sensors, 0);
  for (Trial const& t : trials) {
    if (!t.usable) continue;
    ++out.usable;
    s0.push_back(t.sigma0);
    for (std::size_t k = 0; k < sensors; ++k) {
      Eigen::Vector3d const e = t.estimate[k] - out.truth.sensors[k].lever_arm_imu_m;
      sum[k] += e;
      sum2[k] += e.cwiseProduct(e);
      covered[k] += t.covered[k] ? 1 : 0;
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
  return out;
}

}  // namespace leverarm
