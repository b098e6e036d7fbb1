// The lever arms of general surveys (lever/lever_arm.hpp): vehicle-like layouts over many seeds,
// uncertain markers, IMU axes and sensor offsets, prism constants and the fuller stochastic model.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <iostream>

#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_project.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// 200 seeded vehicle-like surveys: 2–6 stations, 1–5 sensors, tilt observed or free, face-two
// rows, missing distances, FLU and gon variants. Every sensor coordinate lies within 4 a priori
// σ of the truth (probability 6e-5 each to fail by chance: ~0.1 expected in ~1800), and the
// global test passes in 1 − α = 95 % of them (±4 %, 2.6 sd of 200 Bernoulli trials).
TEST(GeneralSurveys, SyntheticVehicleLayoutsRecoverTheTruth) {
  constexpr int kSeeds = 200;
  int passed_global = 0, coordinates = 0;
  for (int k = 0; k < kSeeds; ++k) {
    auto const seed = static_cast<std::uint32_t>(30000 + k);
    test::SyntheticOptions opt;
    opt.seed = seed;
    opt.stations = 2 + k % 5;
    opt.sensors = 1 + (k / 5) % 5;
    opt.noise = true;
    opt.tilt = k % 2 == 0 ? Tilt::Mode::observed : Tilt::Mode::free;
    opt.roll_rad = 0.004 * (k % 7 - 3);
    opt.pitch_rad = -0.003 * (k % 5 - 2);
    opt.face_two = k % 3 == 0;
    opt.missing_distances = k % 4 == 0 ? 0.25 : 0.0;
    opt.frame = k % 5 == 0 ? MarkerFrame::FLU : MarkerFrame::FRD;
    opt.approximations = k % 6 != 0;
    test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
    Survey const survey = k % 2 == 0
                              ? io::parse_project(io::write_project(syn.survey, AngleUnit::gon), "gon.yaml")
                              : syn.survey;
    Result const r = solve_survey(survey);
    ASSERT_TRUE(r.usable()) << "seed " << seed << ": " << r.adjustment.summary.message;
    passed_global += r.global.passed ? 1 : 0;
    for (SensorResult const& s : r.sensors) {
      Eigen::Vector3d const truth = syn.truth.at(s.name) - survey.imu.origin_m;
      Eigen::Vector3d const sd = s.cov_apriori_imu.diagonal().cwiseSqrt();
      for (int c = 0; c < 3; ++c) {
        ++coordinates;
        EXPECT_LT(std::abs(s.lever_arm_imu_m[c] - truth[c]), 4.0 * sd[c]) << "seed " << seed << " " << s.name;
      }
    }
  }
  std::cout << "global test passed in " << passed_global << " of " << kSeeds << " surveys; " << coordinates
            << " coordinates within 4 sigma\n";
  EXPECT_NEAR(passed_global / static_cast<double>(kSeeds), 0.95, 0.04);
}

// Uncertain markers: the lever arm's covariance includes the drawing tolerance. Checked against
// the scatter of 400 simulated surveys whose drawings are off by N(0, 0.5 mm) per coordinate: the
// empirical covariance's trace matches the reported one within 15 % (the estimate's own relative
// sd is sqrt(2/400) ≈ 7 %), and ignoring the tolerance would understate it.
TEST(GeneralSurveys, MarkerToleranceEntersTheLeverArmCovariance) {
  constexpr int kTrials = 400;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero(), reported = Eigen::Matrix3d::Zero();
  double fixed_trace = 0.0;
  // The adjustment alone (no tests, no variance components): only x̂ and Qxx are compared here.
  auto adjust = [](Survey const& survey) {
    model::Network net = model::Network::from_survey(survey);
    solve::Adjustment adj = solve::adjust(net, solve::initial_values(net).x, {});
    EXPECT_TRUE(adj.summary.usable());
    auto const j = static_cast<Eigen::Index>(*net.points()[*net.find_point("S1")].parameter);
    return std::make_pair(Eigen::Vector3d(adj.x.segment<3>(j)),
                          Eigen::Matrix3d(adj.Q(static_cast<std::size_t>(j), 3)));
  };
  for (int t = 0; t < kTrials; ++t) {
    test::SyntheticOptions opt;
    opt.seed = static_cast<std::uint32_t>(40000 + t);
    opt.stations = 2;
    opt.noise = true;
    opt.marker_sigma_m = 0.5e-3;
    test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
    auto const [estimate, cov] = adjust(syn.survey);
    Eigen::Vector3d const error = estimate - syn.truth.at("S1");
    scatter += error * error.transpose() / kTrials;
    reported += cov / kTrials;
    if (t == 0) {
      Survey fixed = syn.survey;
      for (auto& m : fixed.markers) m.sigma_m.setZero();
      fixed_trace = adjust(fixed).second.trace();
    }
  }
  std::cout << "lever arm sd (mm): empirical " << 1e3 * std::sqrt(scatter.trace()) << ", reported "
            << 1e3 * std::sqrt(reported.trace()) << ", fixed markers " << 1e3 * std::sqrt(fixed_trace)
            << "\n";
  EXPECT_NEAR(scatter.trace() / reported.trace(), 1.0, 0.15);
  EXPECT_LT(fixed_trace, 0.5 * reported.trace());
}

// IMU axes and sensor offsets, by hand: yaw 90° turns the IMU's x axis onto the marker frame's
// y axis, so l_imu = [Δy, −Δx, Δz] + offset for Δ = p − o (docs/method.md Eqs. M2, M37).
TEST(GeneralSurveys, ImuAxesAndSensorOffsets) {
  test::SyntheticOptions opt;
  opt.seed = 51;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  syn.survey.imu.rpy_rad = Eigen::Vector3d(0.0, 0.0, kPi / 2);
  syn.survey.sensors[0].offset_imu_m = Eigen::Vector3d(0.01, -0.02, 0.15);
  syn.survey.options.convergence_m = 1e-10;
  Result const r = solve_survey(syn.survey);
  ASSERT_TRUE(r.usable());
  Eigen::Vector3d const d = syn.truth.at("S1") - syn.survey.imu.origin_m;
  Eigen::Vector3d const expected = Eigen::Vector3d(d.y(), -d.x(), d.z()) + Eigen::Vector3d(0.01, -0.02, 0.15);
  EXPECT_LT((r.sensors[0].lever_arm_imu_m - expected).norm(), 1e-9);
  // The covariance turns with the axes: σ_x(imu) is σ_y(marker).
  auto const j = *r.network.points()[r.sensors[0].point].parameter;
  EXPECT_NEAR(r.sensors[0].cov_apriori_imu(0, 0), r.adjustment.Q(j, 3)(1, 1), 1e-15);
}

TEST(GeneralSurveys, PrismConstantIsAddedToTheDistance) {
  test::SyntheticOptions opt;
  opt.seed = 52;
  opt.stations = 2;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  for (auto& st : syn.survey.stations) {
    for (auto& p : st.pointings) {
      *p.distance_m += 0.0344;       // the instrument read 34.4 mm long ...
      p.prism_constant_m = -0.0344;  // ... and the prism's absolute constant says so
    }
  }
  syn.survey.options.convergence_m = 1e-10;
  Result const r = solve_survey(syn.survey);
  ASSERT_TRUE(r.usable());
  EXPECT_LT((r.sensors[0].lever_arm_imu_m - (syn.truth.at("S1") - syn.survey.imu.origin_m)).norm(), 1e-9);
}

// The a priori σ of Eq. M10, by hand, with a station override and row overrides.
TEST(GeneralSurveys, StochasticModelByHand) {
  Survey const s = io::parse_project(R"(format: leverarm/1
angle_unit: deg
instrument: {distance_mm: 1, distance_ppm: 2, direction_arcsec: 1, zenith_arcsec: 2, centering_mm: 0.5}
markers: {A: [0, 0, 0], B: [0, 1, 0]}
targets: {R: [5, 5, -1]}
stations:
  - name: S
    approx: [-10, 0, -1]
    instrument: {direction_arcsec: 3}
    observations:
      - [A, 10.05, 0.0, 95.7]
      - {target: B, distance: 10.1, direction: 5.7, zenith: 95.7, sigma_distance_mm: 4, sigma_zenith_arcsec: 7}
      - [R, 15.8, 18.4, 86.4]
)",
                                     "m10.yaml");
  model::Network const net = model::Network::from_survey(s);
  Eigen::VectorXd x(7);
  x << -10.0, 0.0, -1.0, 0.0, 5.0, 5.0, -1.0;  // station S, ω = 0, target R
  model::Linearization const lin = net.linearize(x);
  // The same formulas evaluated twice: equal up to rounding (1e-15 of σ's ~1e-5).
  double const c = 0.5e-3, as = kArcsecond_rad;
  double const D_A = std::sqrt(101.0), h_A = 10.0, D_B = std::sqrt(102.0), h_B = std::sqrt(101.0);
  // Row A: distance (1 mm, 2 ppm of the observed 10.05 m, centring), direction (station's 3″),
  // zenith (project's 2″), each with centring over the sight (h for directions, D for zeniths).
  EXPECT_NEAR(lin.sigma[0], std::sqrt(1e-6 + std::pow(2e-6 * 10.05, 2) + c * c), 1e-15);
  EXPECT_NEAR(lin.sigma[1], std::sqrt(std::pow(3 * as, 2) + std::pow(c / h_A, 2)), 1e-15);
  EXPECT_NEAR(lin.sigma[2], std::sqrt(std::pow(2 * as, 2) + std::pow(c / D_A, 2)), 1e-15);
  // Row B: its own σ_D replaces a and b; its own σ_z; centring still applies.
  EXPECT_NEAR(lin.sigma[3], std::sqrt(16e-6 + c * c), 1e-15);
  EXPECT_NEAR(lin.sigma[4], std::sqrt(std::pow(3 * as, 2) + std::pow(c / h_B, 2)), 1e-15);
  EXPECT_NEAR(lin.sigma[5], std::sqrt(std::pow(7 * as, 2) + std::pow(c / D_B, 2)), 1e-15);
}

}  // namespace
}  // namespace leverarm
