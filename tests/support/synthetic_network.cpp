// Large synthetic networks with known truth (synthetic_network.hpp).
#include "support/synthetic_network.hpp"

#include <algorithm>
#include <numeric>
#include <random>

#include "support/synthetic_survey.hpp"

namespace leverarm::test {

Survey make_synthetic_network(NetworkSize const& size) {
  std::mt19937 rng(size.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random_point = [&] {
    return Eigen::Vector3d(size.side_m * uniform(rng), size.side_m * uniform(rng), -10.0 * uniform(rng));
  };
  constexpr double kSigmaDistance_m = 3e-3;
  constexpr double kSigmaAngle_rad = 3.0 * 4.84813681109536e-6;
  constexpr double kApproxOff_m = 0.05;
  Survey s;
  s.source = "synthetic network";
  s.title = "synthetic network";
  s.instrument.distance_m = kSigmaDistance_m;
  s.instrument.direction_rad = kSigmaAngle_rad;
  s.instrument.zenith_rad = kSigmaAngle_rad;
  std::vector<Eigen::Vector3d> truth;
  for (int f = 0; f < size.fixed; ++f) {
    Eigen::Vector3d const p = random_point();
    s.markers.push_back({"F" + std::to_string(f + 1), p, Eigen::Vector3d::Zero(), {}});
    truth.push_back(p);
  }
  for (int u = 0; u < size.unknown; ++u) {
    Eigen::Vector3d const p = random_point();
    Eigen::Vector3d const off =
        Eigen::Vector3d::NullaryExpr([&] { return kApproxOff_m * (2.0 * uniform(rng) - 1.0); });
    s.targets.push_back({"U" + std::to_string(u + 1), p + off, {}});
    truth.push_back(p);
  }
  auto pick = [&](int count, int first, int n, Eigen::Vector3d const& station) {
    std::vector<int> all;
    for (int p = first; p < first + n; ++p) {
      if (size.sight_m <= 0.0 ||
          (truth[static_cast<std::size_t>(p)] - station).head<2>().norm() <= size.sight_m)
        all.push_back(p);
    }
    std::shuffle(all.begin(), all.end(), rng);
    all.resize(std::min(static_cast<std::size_t>(count), all.size()));
    return all;
  };
  for (int st = 0; st < size.stations; ++st) {
    Setup setup;
    setup.name = "S" + std::to_string(st + 1);
    Eigen::Vector3d const station = random_point();
    double const orientation = 2.0 * kPi * uniform(rng);
    setup.approx_m =
        station + Eigen::Vector3d::NullaryExpr([&] { return kApproxOff_m * (2.0 * uniform(rng) - 1.0); });
    std::vector<int> seen = pick(size.k, 0, size.fixed, station);
    for (int u : pick(size.m, size.fixed, size.unknown, station)) seen.push_back(u);
    for (int p : seen) {
      Eigen::Vector3d const polar =
          exact_polar(MarkerFrame::FRD, 0.0, 0.0, station, orientation, truth[static_cast<std::size_t>(p)]);
      Pointing row;
      row.target = p < size.fixed ? s.markers[static_cast<std::size_t>(p)].name
                                  : s.targets[static_cast<std::size_t>(p - size.fixed)].name;
      row.distance_m = polar[0] + kSigmaDistance_m * normal(rng);
      row.direction_rad = wrap_two_pi(polar[1] + kSigmaAngle_rad * normal(rng));
      row.zenith_rad = polar[2] + kSigmaAngle_rad * normal(rng);
      setup.pointings.push_back(row);
    }
    s.stations.push_back(std::move(setup));
  }
  return s;
}

}  // namespace leverarm::test
