// Angles and frames (core/angle.hpp, core/frames.hpp, Eqs. M1–M4, M60): units, wrapping, rotations and Euler
// sequences.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>
#include <vector>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/frames.hpp"
#include "leverarm/core/survey.hpp"
#include "support/numdiff.hpp"

namespace leverarm {
namespace {

TEST(Angle, UnitsConvertExactly) {
  EXPECT_DOUBLE_EQ(to_rad(180.0, AngleUnit::deg), kPi);
  EXPECT_DOUBLE_EQ(to_rad(200.0, AngleUnit::gon), kPi);
  EXPECT_DOUBLE_EQ(to_rad(1.5, AngleUnit::rad), 1.5);
  EXPECT_DOUBLE_EQ(from_rad(kPi / 2, AngleUnit::gon), 100.0);
  EXPECT_NEAR(kArcsecond_rad, 4.84813681109536e-6, 1e-20);
}

TEST(Angle, WrapStaysInRange) {
  for (double a : {-7.0, -kPi, -1e-18, 0.0, 1.0, kPi, 2 * kPi, 13.0}) {
    double const w = wrap_two_pi(a);
    EXPECT_GE(w, 0.0);
    EXPECT_LT(w, 2 * kPi);
    double const p = wrap_pi(a);
    EXPECT_GT(p, -kPi);
    EXPECT_LE(p, kPi);
    EXPECT_NEAR(std::remainder(p - a, 2 * kPi), 0.0, 1e-15);
  }
}

// The fast paths of wrap_two_pi (no fmod in [−2π, 4π)) give fmod's results to the last bit, and
// wrap_pi returns an angle already in (−π, π] unchanged.
TEST(Angle, WrapEqualsFmodToTheBit) {
  auto by_fmod = [](double a) {
    double w = std::fmod(a, 2.0 * kPi);
    if (w < 0.0) w += 2.0 * kPi;
    return w >= 2.0 * kPi ? 0.0 : w;
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-5.0 * kPi, 5.0 * kPi);
  std::vector<double> angles = {
      -2.0 * kPi, std::nextafter(-2.0 * kPi, 0.0), -1e-300,   -0.0, 0.0, std::nextafter(2.0 * kPi, 0.0),
      2.0 * kPi,  std::nextafter(4.0 * kPi, 0.0),  4.0 * kPi, -kPi, kPi};
  for (int i = 0; i < 10000; ++i) angles.push_back(wide(rng));
  for (double a : angles) {
    EXPECT_EQ(wrap_two_pi(a), by_fmod(a)) << a;
    if (a > -kPi && a <= kPi) {
      EXPECT_EQ(wrap_pi(a), a) << a;
    }
  }
  EXPECT_EQ(wrap_pi(-1e-17), -1e-17);  // the round trip through [0, 2π) gave −4.4e-16
}

TEST(Frames, RpyIsZyxAndOrthonormal) {
  Eigen::Vector3d const rpy(0.1, -0.2, 0.3);
  Eigen::Matrix3d const R = rotation_from_rpy(rpy);
  EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  // Hand-expanded element (Titterton & Weston, C_b^n(3,1) = −sin θ).
  EXPECT_NEAR(R(2, 0), -std::sin(-0.2), 1e-15);
  EXPECT_NEAR(R(0, 0), std::cos(-0.2) * std::cos(0.3), 1e-15);
  // A positive yaw turns x toward y (forward toward right in FRD).
  EXPECT_GT((rotation_from_rpy({0, 0, 0.1}) * Eigen::Vector3d::UnitX()).y(), 0.0);
}

// Every Tait–Bryan sequence (Eq. M60'): a hand-expanded element, then the round trip through
// angles for random rotations, and the gimbal-locked middle angle of ±90°.
TEST(Frames, EulerSequencesRoundTrip) {
  // z-x-y (NovAtel's RBV), hand-expanded: R = Rz(a)·Rx(b)·Ry(c) has R(2, 1) = sin b.
  Eigen::Vector3d const abc(0.7, -0.4, 2.1);
  EXPECT_NEAR(rotation_from_euler(kEulerZXY, abc)(2, 1), std::sin(-0.4), 1e-15);
  // z-y-x is rotation_from_rpy with the angles in (yaw, pitch, roll) order.
  EXPECT_LT(
      (rotation_from_euler(kEulerZYX, Eigen::Vector3d(0.3, -0.2, 0.1)) - rotation_from_rpy({0.1, -0.2, 0.3}))
          .norm(),
      1e-15);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  int const all[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (auto const& a : all) {
    EulerSequence const seq{{a[0], a[1], a[2]}};
    for (int t = 0; t < 200; ++t) {
      Eigen::Matrix3d const R = rotation_from_euler(seq, {angle(rng), angle(rng) / 2.0, angle(rng)});
      Eigen::Vector3d const back = euler_from_rotation(seq, R);
      // Rounding of a few products of unit-size entries.
      EXPECT_LT((rotation_from_euler(seq, back) - R).cwiseAbs().maxCoeff(), 1e-13);
      EXPECT_LE(std::abs(back[1]), kPi / 2.0);
    }
    Eigen::Matrix3d const locked = rotation_from_euler(seq, {0.5, kPi / 2.0, 0.25});
    Eigen::Vector3d const back = euler_from_rotation(seq, locked);
    EXPECT_EQ(back[2], 0.0);
    EXPECT_LT((rotation_from_euler(seq, back) - locked).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// The antenna frame (Eq. M58): north, east, up in vehicle axes; east is right of north when up is up.
TEST(Frames, AntennaNeuAxesInVehicleAxes) {
  Antenna a;
  a.pco_neu_m = Eigen::Vector3d(1.0, 2.0, 3.0);
  EXPECT_LT((pco_vehicle_m(a, MarkerFrame::FRD) - Eigen::Vector3d(1.0, 2.0, -3.0)).norm(), 1e-15);
  EXPECT_LT((pco_vehicle_m(a, MarkerFrame::FLU) - Eigen::Vector3d(1.0, -2.0, 3.0)).norm(), 1e-15);
  // On a side bracket, up pointing right, north forward: east is then down (FRD).
  a.axis_vehicle = Eigen::Vector3d(0.0, 1.0, 0.0);
  a.north_vehicle = Eigen::Vector3d(1.0, 0.0, 0.0);
  EXPECT_LT((pco_vehicle_m(a, MarkerFrame::FRD) - Eigen::Vector3d(1.0, 3.0, 2.0)).norm(), 1e-15);
  // A rough north is taken across the axis.
  a.north_vehicle = Eigen::Vector3d(1.0, 0.3, 0.0).normalized();
  EXPECT_LT((pco_vehicle_m(a, MarkerFrame::FRD) - Eigen::Vector3d(1.0, 3.0, 2.0)).norm(), 1e-15);
}

TEST(Frames, LevelFromFluFlipsYandZ) {
  Eigen::Matrix3d const R = level_R_marker(MarkerFrame::FLU, 0.0, 0.0);
  EXPECT_EQ(R * Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, -2, -3));
  EXPECT_EQ(level_R_marker(MarkerFrame::FRD, 0.0, 0.0), Eigen::Matrix3d::Identity());
}

TEST(Frames, TiltDerivativesMatchCentralDifferences) {
  // h = 1e-6 rad; truncation h²/6 ~ 2e-13 and rounding ε/h ~ 2e-10 for unit-size entries.
  constexpr double kTol = 1e-9;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.3, 0.3);
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    for (int k = 0; k < 20; ++k) {
      double const roll = angle(rng), pitch = angle(rng);
      auto flat = [&](Eigen::VectorXd const& rp) {
        Eigen::Matrix3d const R = level_R_marker(frame, rp[0], rp[1]);
        return Eigen::VectorXd(Eigen::Map<Eigen::VectorXd const>(R.data(), 9));
      };
      Eigen::MatrixXd const J = test::central_diff(flat, Eigen::Vector2d(roll, pitch), 1e-6);
      Eigen::Matrix3d const d_roll = d_level_R_marker_d_roll(frame, roll, pitch);
      Eigen::Matrix3d const d_pitch = d_level_R_marker_d_pitch(frame, roll, pitch);
      EXPECT_LT((J.col(0) - Eigen::Map<Eigen::VectorXd const>(d_roll.data(), 9)).cwiseAbs().maxCoeff(), kTol);
      EXPECT_LT((J.col(1) - Eigen::Map<Eigen::VectorXd const>(d_pitch.data(), 9)).cwiseAbs().maxCoeff(),
                kTol);
    }
  }
}

}  // namespace
}  // namespace leverarm
