// `leverarm simulate` (Eq. M55): on the seed paper's geometry the reported 95 % ellipsoids hold
// the truth 95 % of the time, the estimates are unbiased and σ̂0 is 1; the numbers do not depend
// on the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "leverarm/io/read_project.hpp"
#include "leverarm/simulate.hpp"

namespace leverarm {
namespace {

Survey seed_paper() {
  return io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/corrected.yaml");
}

TEST(Simulate, SeedPaperEllipsoidsHoldTheTruth) {
  constexpr int kTrials = 10000;
  SimulationResult const r = simulate(seed_paper(), {kTrials, 2027, 0});
  ASSERT_EQ(r.usable, kTrials);
  // The coverage of n trials has sd sqrt(0.95·0.05/n) = 0.22 % at n = 10 000: ±1.5 % is 7 sd.
  constexpr double kCoverageTol = 0.015;
  for (SensorSimulation const& s : r.sensors) {
    EXPECT_NEAR(s.coverage, 0.95, kCoverageTol) << s.name;
    for (int a = 0; a < 3; ++a) {
      // Unbiased within 3 standard errors of the mean.
      double const se = s.sd_empirical_imu_m[a] / std::sqrt(static_cast<double>(kTrials));
      EXPECT_LT(std::abs(s.bias_imu_m[a]), 3.0 * se) << s.name << " axis " << a;
      // The empirical sd is the predicted one within 5 % (its own sd is 0.7 % at n = 10 000).
      EXPECT_NEAR(s.sd_empirical_imu_m[a], s.sd_predicted_imu_m[a], 0.05 * s.sd_predicted_imu_m[a]);
    }
  }
  // σ̂0 = sqrt(χ²(50)/50) has its median at 0.993: within 2 % of 1.
  EXPECT_NEAR(r.sigma0_q50, 1.0, 0.02);
  EXPECT_LT(r.sigma0_q05, r.sigma0_q50);
  EXPECT_GT(r.sigma0_q95, r.sigma0_q50);
}

TEST(Simulate, TheSameSeedGivesTheSameNumbersOnAnyThreadCount) {
  SimulationResult const one = simulate(seed_paper(), {200, 5, 1});
  SimulationResult const two = simulate(seed_paper(), {200, 5, 2});
  SimulationResult const three = simulate(seed_paper(), {200, 5, 3});
  ASSERT_EQ(one.sensors.size(), two.sensors.size());
  for (std::size_t k = 0; k < one.sensors.size(); ++k) {
    EXPECT_EQ(one.sensors[k].bias_imu_m, two.sensors[k].bias_imu_m);
    EXPECT_EQ(one.sensors[k].bias_imu_m, three.sensors[k].bias_imu_m);
    EXPECT_EQ(one.sensors[k].sd_empirical_imu_m, three.sensors[k].sd_empirical_imu_m);
    EXPECT_EQ(one.sensors[k].coverage, two.sensors[k].coverage);
  }
  EXPECT_EQ(one.sigma0_q50, three.sigma0_q50);
  SimulationResult const other = simulate(seed_paper(), {200, 6, 2});
  EXPECT_NE(one.sigma0_q50, other.sigma0_q50) << "another seed, other noise";
}

}  // namespace
}  // namespace leverarm
