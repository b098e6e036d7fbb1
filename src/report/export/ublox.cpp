/// @file
/// The `ublox` export: u-blox ZED-F9R HPS configuration keys, the lever arms in the installation
/// frame (vehicle FLU) in whole centimetres and the IMU-mount angles (docs/method.md M61b).
/// Syntax: ../shared/reference/FORMATS.md §4.7, docs/exports.md "`ublox`".

#include <fmt/format.h>

#include <cmath>

#include "leverarm/core/frames.hpp"
#include "leverarm/core/text.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

std::string ublox(Writer& w) {
  std::string out;
  auto keys = [&](Arm const& a, char const* prefix) {
    char const* axes[] = {"X", "Y", "Z"};
    Eigen::Vector3d moved_m;
    for (int k = 0; k < 3; ++k) {
      double const cm = a.l_m[k] * kCmPerM;
      out += fmt::format("{}_{} {:.0f}\n", prefix, axes[k], std::round(cm) == 0.0 ? 0.0 : std::round(cm));
      moved_m[k] = std::abs(std::round(cm) - cm) / kCmPerM;
    }
    if ((moved_m.array() > a.sd_m.array()).any())
      w.warn(fmt::format(
          "{}: rounding to whole centimetres (u-blox takes no finer) moves it by {:.1f} / {:.1f} / {:.1f} "
          "mm, more than its standard deviation {:.1f} / {:.1f} / {:.1f} mm",
          printable(a.sensor->name, kNameChars), moved_m.x() * kMmPerM, moved_m.y() * kMmPerM,
          moved_m.z() * kMmPerM, a.sd_m.x() * kMmPerM, a.sd_m.y() * kMmPerM, a.sd_m.z() * kMmPerM));
  };
  keys(w.arm(*w.antennas(1)[0], Axes::vehicle_flu, ReferencePoint::phase_centre), "CFG-SFIMU-IMU2ANT_LA");
  SensorResult const* odo = w.first(SensorType::odometer);
  if (odo != nullptr) keys(w.arm(*odo, Axes::vehicle_flu, ReferencePoint::reference), "CFG-SFODO-IMU2VRP_LA");
  // M61b: installation_R_imu = Rz(yaw)·Ry(pitch)·Rx(roll), in 1e-2 degrees; yaw is U4 in [0, 36000).
  Eigen::Vector3d const rpy = rpy_from_rotation(w.R(Axes::vehicle_flu));
  auto centideg = [](double rad) { return std::round(rad * kDegPerRad * 100.0); };
  double yaw = centideg(rpy.z());
  if (yaw < 0.0) yaw += 36000.0;
  if (yaw >= 36000.0) yaw -= 36000.0;
  double const pitch = centideg(rpy.y()), roll = centideg(rpy.x());
  out += "CFG-SFIMU-AUTO_MNTALG_ENA 0\n";
  out += fmt::format(
      "CFG-SFIMU-IMU_MNTALG_YAW {:.0f}\nCFG-SFIMU-IMU_MNTALG_PITCH {:.0f}\nCFG-SFIMU-IMU_MNTALG_ROLL "
      "{:.0f}\n",
      yaw, pitch == 0.0 ? 0.0 : pitch, roll == 0.0 ? 0.0 : roll);
  w.note(
      "u-blox installation frame: the vehicle's x forward, y left, z up, at the IMU reference point; "
      "CFG-SFIMU-IMU_MNTALG_* turn it into the IMU frame (yaw, then pitch, then roll about the rotated axes, "
      "1e-2 degrees), with the automatic alignment off (AUTO_MNTALG_ENA 0)");
  w.vehicle_note();
  w.note(
      "origin: u-blox measures from the IMU reference point, the centre of the module's IMU chip: imu.origin "
      "must be that point, and imu.rpy the module's IMU axes (z up out of the module's top). The antenna's "
      "lever arm ends at its phase centre");
  if (odo != nullptr)
    w.note(
        fmt::format("{}: u-blox's VRP is the centre of the rear axle, where the ticks or speed are measured",
                    printable(odo->name, kNameChars)));
  w.unwritten("the ZED-F9R takes one antenna", "u-blox takes one VRP (the first `type: odometer` sensor)",
              "u-blox has no field for it (CFG-SFCORE-IMU2CRP_LA moves the output point, which leverarm does "
              "not guess)");
  return out;
}

}  // namespace leverarm::report::detail
