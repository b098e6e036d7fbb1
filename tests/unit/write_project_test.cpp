// The project writer (io::write_project) read back, and equivalent encodings of one survey: they
// give the same lever arms (to 1e-9 m) in any angle unit, marker frame, face or order, after a
// rigid motion of the whole survey, with and without approximate values.
#include "leverarm/io/write_project.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "leverarm/io/read_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Rounding only: 17-digit text, unit conversions (~1e-16 relative) and a converged solution
// (Gauss–Newton steps below 1e-10 m, quadratic convergence) leave lever arms 2 m long equal to far better
// than 1e-9 m.
constexpr double kSame_m = 1e-9;

Survey reference_survey(Tilt::Mode tilt = Tilt::Mode::level) {
  test::SyntheticOptions opt;
  opt.seed = 2024;
  opt.stations = 3;
  opt.sensors = 2;
  opt.noise = true;
  opt.tilt = tilt;
  opt.roll_rad = 0.01;
  opt.pitch_rad = -0.015;
  Survey s = test::make_synthetic_survey(opt).survey;
  s.imu.rpy_rad = Eigen::Vector3d(0.02, -0.01, 0.3);
  s.sensors[1].offset_imu_m = Eigen::Vector3d(0.0, 0.05, -0.12);
  s.options.convergence_m = 1e-10;
  return s;
}

std::vector<Eigen::Vector3d> lever_arms(Survey const& s) {
  Result const r = solve_survey(s);
  EXPECT_TRUE(r.usable()) << r.adjustment.summary.message;
  std::vector<Eigen::Vector3d> out;
  for (auto const& sensor : r.sensors) out.push_back(sensor.lever_arm_imu_m);
  return out;
}

void expect_same(std::vector<Eigen::Vector3d> const& a, std::vector<Eigen::Vector3d> const& b,
                 char const* what) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_LT((a[i] - b[i]).norm(), kSame_m) << what << " sensor " << i;
}

// Rigid motion of the marker frame's coordinates: p' = M·p + t, IMU axes carried along.
Survey moved(Survey s, Eigen::Matrix3d const& M, Eigen::Vector3d const& t) {
  for (auto& m : s.markers) m.xyz_m = M * m.xyz_m + t;
  for (auto& target : s.targets) {
    if (target.approx_m) target.approx_m = M * *target.approx_m + t;
  }
  for (auto& st : s.stations) {
    if (st.approx_m) st.approx_m = M * *st.approx_m + t;
  }
  s.imu.origin_m = M * s.imu.origin_m + t;
  s.imu.rpy_rad = rpy_from_rotation(M * rotation_from_rpy(s.imu.rpy_rad));
  return s;
}

TEST(Encodings, AngleUnitsRoundTripThroughTheFile) {
  Survey const s = reference_survey();
  auto const reference = lever_arms(s);
  for (AngleUnit unit : {AngleUnit::deg, AngleUnit::gon, AngleUnit::rad}) {
    Survey const again = io::parse_project(io::write_project(s, unit), "written.yaml");
    EXPECT_EQ(again.angle_unit, unit);
    expect_same(reference, lever_arms(again), std::string(name(unit)).c_str());
  }
}

// The decision rule survives the file: `family` without alpha, `single` with it (Eq. M36a).
TEST(Encodings, DecisionRuleRoundTripsThroughTheFile) {
  Survey s = reference_survey();
  Survey const family = io::parse_project(io::write_project(s, AngleUnit::deg), "written.yaml");
  EXPECT_EQ(family.options.decision, Decision::family);
  s.options.decision = Decision::single;
  s.options.alpha = 0.002;
  Survey const single = io::parse_project(io::write_project(s, AngleUnit::deg), "written.yaml");
  EXPECT_EQ(single.options.decision, Decision::single);
  EXPECT_DOUBLE_EQ(single.options.alpha, 0.002);
}

TEST(Encodings, FluIsFrdWithYAndZFlipped) {
  for (Tilt::Mode tilt : {Tilt::Mode::level, Tilt::Mode::observed, Tilt::Mode::free}) {
    Survey const frd = reference_survey(tilt);
    Survey flu = moved(frd, Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal(), Eigen::Vector3d::Zero());
    flu.frame = MarkerFrame::FLU;
    // The same physical tilt in FLU axes: roll unchanged, pitch negated (docs/method.md Eq. M3).
    flu.tilt.pitch_rad = -frd.tilt.pitch_rad;
    expect_same(lever_arms(frd),
                lever_arms(io::parse_project(io::write_project(flu, AngleUnit::gon), "f.yaml")), "FLU");
  }
}

TEST(Encodings, FaceTwoRowsGiveTheSameLeverArm) {
  Survey const s = reference_survey();
  Survey face_two = s;
  for (auto& st : face_two.stations) {
    for (auto& p : st.pointings) {
      p.direction_rad = wrap_two_pi(*p.direction_rad + kPi);
      p.zenith_rad = 2.0 * kPi - *p.zenith_rad;
    }
  }
  expect_same(lever_arms(s), lever_arms(face_two), "face two");
}

TEST(Encodings, OrderOfRowsAndStationsDoesNotMatter) {
  Survey const s = reference_survey();
  Survey shuffled = s;
  std::mt19937 rng(5);
  for (auto& st : shuffled.stations) std::shuffle(st.pointings.begin(), st.pointings.end(), rng);
  std::reverse(shuffled.stations.begin(), shuffled.stations.end());
  std::reverse(shuffled.markers.begin(), shuffled.markers.end());
  expect_same(lever_arms(s), lever_arms(shuffled), "reordered");
}

TEST(Encodings, RotatingAndTranslatingTheWholeSurvey) {
  Survey const s = reference_survey();
  // About the vertical only, so that the marker frame stays level (the file's `tilt: level`).
  Survey const m = moved(s, rotation_z(1.1), Eigen::Vector3d(12.5, -3.25, 0.75));
  expect_same(lever_arms(s), lever_arms(m), "rotated and translated");
}

TEST(Encodings, WithAndWithoutApproximateValues) {
  Survey const s = reference_survey();
  Survey bare = s;
  for (auto& t : bare.targets) t.approx_m.reset();
  for (auto& st : bare.stations) st.approx_m.reset();
  expect_same(lever_arms(s), lever_arms(bare), "no approximations");
}

TEST(Encodings, SeedPaperRoundTripsThroughTheWriter) {
  Survey const s = io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/corrected.yaml");
  expect_same(lever_arms(s), lever_arms(io::parse_project(io::write_project(s, AngleUnit::rad), "r.yaml")),
              "paper");
}

}  // namespace
}  // namespace leverarm
