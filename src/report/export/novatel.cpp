/// @file
/// The `novatel` export: NovAtel SPAN (OEM7) commands, SETINSTRANSLATION per antenna in IMU body
/// axes and SETINSROTATION RBV (docs/method.md M61a). Syntax: ../shared/reference/FORMATS.md §4.1,
/// docs/exports.md "`novatel`".

#include <fmt/format.h>

#include <cmath>

#include "leverarm/core/frames.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

namespace {

/// RFU coordinates (NovAtel's vehicle frame: x right, y forward, z up) to FRD: v_frd = P · v_rfu.
Eigen::Matrix3d frd_R_rfu() {
  Eigen::Matrix3d P;
  P << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return P;
}

}  // namespace

std::string novatel(Writer& w) {
  std::string out;
  std::vector<SensorResult const*> const ants = w.antennas(2);
  for (std::size_t k = 0; k < ants.size(); ++k) {
    Arm const a = w.arm(*ants[k], Axes::imu, ReferencePoint::phase_centre);
    out += fmt::format("SETINSTRANSLATION ANT{} {} {} IMUBODY\n", k + 1, xyz(a.l_m), sd_xyz(a.sd_m));
  }
  // M61a: C = imu_R_vehicle(RFU) = Rz(Z)·Rx(X)·Ry(Y), written X Y Z.
  Eigen::Matrix3d const C = w.vehicle_frd_R_imu().transpose() * frd_R_rfu();
  Eigen::Vector3d zxy = euler_from_rotation(kEulerZXY, C);
  // (Z, X, Y) and (Z + 180°, 180° − X, Y + 180°) are one rotation; SPAN takes ±180 on every
  // axis, so the one with the smaller turns is written (an IMU upside down: X 180, not Y 180 Z 180).
  Eigen::Vector3d const other(wrap_pi(zxy[0] + kPi), wrap_pi(kPi - zxy[1]), wrap_pi(zxy[2] + kPi));
  if (other.cwiseAbs().sum() < zxy.cwiseAbs().sum() - 1e-9) zxy = other;
  out += fmt::format("SETINSROTATION RBV {} {} {}", deg3(zxy[1]), deg3(zxy[2]), deg3(zxy[0]));
  if (auto const sd = w.options().rotation_sd_rad) {
    std::string const s = deg3(*sd);
    out += fmt::format(" {} {} {}", s, s, s);
  }
  out += "\n";
  w.note(
      "SETINSROTATION RBV: the rotation from the IMU body frame to NovAtel's vehicle frame (x right, y "
      "forward, z up), Z first, then X, then Y, about the rotated axes, degrees");
  w.vehicle_note();
  if (!w.options().rotation_sd_rad)
    w.note(
        "RBV is written without its sd, so SPAN takes its default 3 degrees; --rotation-sd-deg D writes D");
  w.note(
      "origin: SPAN measures from the IMU's centre of navigation (marked on the enclosure; a CPT7's from its "
      "drawing): imu.origin must be that point. The antennas' lever arms end at their phase centres");
  w.sd_note();
  w.unwritten(
      antennas_taken(w.target(), 2),
      "SPAN takes no lever arm for a DMI (DMICONFIG has no position; the filter estimates the wheel's)",
      "SPAN has no field for it, unless its trigger reaches an event input: then SETINSTRANSLATION MARKn "
      "(and SETINSROTATION MARKn) move MARKnPVA to it, which leverarm does not guess");
  return out;
}

}  // namespace leverarm::report::detail
