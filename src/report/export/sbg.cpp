/// @file
/// The `sbg` export: SBG ELLIPSE settings as sbg_ros2_driver YAML, the IMU's axis directions plus
/// the residual misalignment (docs/method.md M61d) and the lever arms in the vehicle frame.
/// Syntax: ../shared/reference/FORMATS.md §4.3, docs/exports.md "`sbg`".

#include <fmt/format.h>

#include <Eigen/LU>

#include "leverarm/core/frames.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

namespace {

/// SbgEComAxisDirection of a unit vehicle-FRD axis: FORWARD 0, BACKWARD 1, LEFT 2, RIGHT 3, UP 4, DOWN 5.
int sbg_direction(Eigen::Vector3d const& v) {
  Eigen::Index k = 0;
  v.cwiseAbs().maxCoeff(&k);
  int const positive[] = {0, 3, 5}, negative[] = {1, 2, 4};
  return v[k] > 0.0 ? positive[k] : negative[k];
}
char const* sbg_direction_name(int code) {
  char const* names[] = {"FORWARD", "BACKWARD", "LEFT", "RIGHT", "UP", "DOWN"};
  return names[code];
}

/// The 90°-step orientation (a signed permutation of determinant +1) nearest to R: the largest
/// trace(Aᵀ R) over the 24.
Eigen::Matrix3d nearest_axis_turn(Eigen::Matrix3d const& R) {
  Eigen::Matrix3d best = Eigen::Matrix3d::Identity();
  double best_score = -4.0;
  int const perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (auto const& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
      for (int c = 0; c < 3; ++c) A(p[c], c) = (signs >> c & 1) != 0 ? -1.0 : 1.0;
      if (A.determinant() < 0.0) continue;
      double const score = (A.transpose() * R).trace();
      if (score > best_score + 1e-12) {
        best_score = score;
        best = A;
      }
    }
  }
  return best;
}

}  // namespace

std::string sbg(Writer& w) {
  // M61d: vehicle_R_imu = M · A, A the nearest axis turn (axisDirectionX/Y are its first two
  // columns), M = Rz(misYaw)·Ry(misPitch)·Rx(misRoll) the residual.
  Eigen::Matrix3d const R = w.vehicle_frd_R_imu();
  Eigen::Matrix3d const A = nearest_axis_turn(R);
  Eigen::Vector3d const mis = rpy_from_rotation(R * A.transpose());
  int const dx = sbg_direction(A.col(0)), dy = sbg_direction(A.col(1));
  std::string out =
      "# sbg_ros2_driver (ELLIPSE, confWithRos: true): vehicle frame x forward, y right, z down; metres, "
      "radians\n";
  out += fmt::format(
      "imuAlignementLeverArm:\n  axisDirectionX: {}  # {}\n  axisDirectionY: {}  # {}\n  misRoll: {}\n  "
      "misPitch: {}\n  misYaw: {}\n",
      dx, sbg_direction_name(dx), dy, sbg_direction_name(dy), rad6(mis.x()), rad6(mis.y()), rad6(mis.z()));
  std::vector<SensorResult const*> const ants = w.antennas(2);
  out += "gnss:\n";
  char const* which[] = {"primary", "secondary"};
  char const* axes[] = {"X", "Y", "Z"};
  for (std::size_t k = 0; k < ants.size(); ++k) {
    Arm const a = w.arm(*ants[k], Axes::vehicle_frd, ReferencePoint::phase_centre);
    for (int c = 0; c < 3; ++c) out += fmt::format("  {}LeverArm{}: {:.4f}\n", which[k], axes[c], a.l_m[c]);
    if (k == 0) out += "  primaryLeverPrecise: true\n";
  }
  // SbgEComGnssInstallationMode: 1 single antenna (the driver's default), 4 dual, precise.
  out += fmt::format("  secondaryLeverMode: {}\n", ants.size() == 2 ? 4 : 1);
  if (SensorResult const* odo = w.first(SensorType::odometer)) {
    Arm const a = w.arm(*odo, Axes::vehicle_frd, ReferencePoint::reference);
    out += "odom:\n";
    for (int c = 0; c < 3; ++c) out += fmt::format("  leverArm{}: {:.4f}\n", axes[c], a.l_m[c]);
  }
  w.note(
      "SBG alignment: axisDirectionX/Y say where the IMU's X and Y axes point in the vehicle; "
      "misRoll/misPitch/misYaw are the rest of the IMU's attitude in the vehicle frame (roll, then pitch, "
      "then yaw), radians");
  if (mis.cwiseAbs().maxCoeff() >= 0.5e-6)  // what rad6 prints as other than 0
    w.note(
        "the sign of SBG's misalignment angles is inferred from SBG's text (docs/exports.md): check the "
        "heading SBG reports against the vehicle's before relying on them");
  w.vehicle_note();
  w.note(
      "origin: SBG measures from the IMU's centre of measurement (its drawing): imu.origin must be that "
      "point. imuAlignementLeverArm.leverArm (to the vehicle's centre of rotation) is not written: leverarm "
      "does not know that point");
  w.unwritten(antennas_taken(w.target(), 2), "SBG takes one odometer (the first `type: odometer` sensor)",
              "SBG's driver has no field for it");
  return out;
}

}  // namespace leverarm::report::detail
