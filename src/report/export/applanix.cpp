/// @file
/// The `applanix` export: Applanix POS (POSView) installation parameters, the reference frame being
/// the vehicle frame at the IMU's origin (docs/method.md M61e), with the GAMS baseline.
/// Syntax: ../shared/reference/FORMATS.md §4.2, docs/exports.md "`applanix`".

#include <fmt/format.h>

#include "leverarm/core/frames.hpp"
#include "leverarm/core/text.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

std::string applanix(Writer& w) {
  std::string out =
      "# POSView installation parameters: reference frame = vehicle frame (x forward, y right, z down) at "
      "the IMU's reference target; metres, degrees\n";
  auto field = [](char const* name, Eigen::Vector3d const& v) {
    return fmt::format("{}: X {:.4f} Y {:.4f} Z {:.4f}\n", name, v.x(), v.y(), v.z());
  };
  out += field("Reference to IMU lever arm", Eigen::Vector3d::Zero());
  // M61e: reference_R_imu = Rz(z)·Ry(y)·Rx(x).
  Eigen::Vector3d const m = rpy_from_rotation(w.vehicle_frd_R_imu());
  out += fmt::format("IMU frame w.r.t. reference frame mounting angles: X {} Y {} Z {}\n", deg3(m.x()),
                     deg3(m.y()), deg3(m.z()));
  out += "Reference frame w.r.t. vehicle frame mounting angles: X 0.000 Y 0.000 Z 0.000\n";
  std::vector<SensorResult const*> const ants = w.antennas(2);
  Arm const primary = w.arm(*ants[0], Axes::vehicle_frd, ReferencePoint::phase_centre);
  out += field("Reference to Primary GNSS lever arm", primary.l_m);
  if (ants.size() == 2) {
    // GAMS: the baseline primary → secondary phase centre, in the IMU frame (Core message 21).
    Arm const secondary = w.arm(*ants[1], Axes::imu, ReferencePoint::phase_centre);
    Arm const primary_imu = w.arm(*ants[0], Axes::imu, ReferencePoint::phase_centre);
    Eigen::Vector3d const b = secondary.l_m - primary_imu.l_m;
    Eigen::Vector3d sd = difference_cov_m2(w.result(), primary_imu, secondary, w.R(Axes::imu))
                             .diagonal()
                             .cwiseMax(0.0)
                             .cwiseSqrt();
    if (w.options().sd_floor_m) sd = sd.cwiseMax(*w.options().sd_floor_m);
    out += field("GAMS antenna baseline vector (IMU frame)", b);
    Eigen::Vector3d const bv = w.vehicle_frd_R_imu() * b;
    out += fmt::format("# the same baseline in the vehicle frame: X {:.4f} Y {:.4f} Z {:.4f}\n", bv.x(),
                       bv.y(), bv.z());
    out += fmt::format("GAMS baseline vector standard deviation: {:.4f}\n", rounded_up_sd(sd).maxCoeff());
    w.note(
        "GAMS: enter the IMU-frame baseline, as Core message 21 defines it (the protocol POSView sends); the "
        "POS MV guide words it in the vessel frame, the comment's value, which agrees when the IMU's "
        "mounting angles are 0. A standard deviation below 0.01 m tells GAMS the baseline is known (no "
        "calibration)");
    w.sd_note();
  }
  if (SensorResult const* dmi = w.first(SensorType::odometer))
    out += field("Reference to DMI lever arm", w.arm(*dmi, Axes::vehicle_frd, ReferencePoint::reference).l_m);
  int sensor = 0;
  for (SensorResult const& s : w.result().sensors) {
    if ((s.type != SensorType::lidar && s.type != SensorType::camera) || sensor == 2) continue;
    ++sensor;
    out += field(fmt::format("Reference to Sensor {} lever arm", sensor).c_str(),
                 w.arm(s, Axes::vehicle_frd, ReferencePoint::reference).l_m);
    w.note(fmt::format("Sensor {} is {}; its mounting angles are not surveyed (a point has no orientation)",
                       sensor, printable(s.name, kNameChars)));
  }
  w.note(
      "IMU mounting angles: the IMU frame w.r.t. the reference frame, z, then y, then x about the rotated "
      "axes, degrees; the reference frame is the vehicle frame (its angles w.r.t. the vehicle frame 0)");
  w.vehicle_note();
  w.note(
      "origin: the reference point is imu.origin, which must be the target on top of the IMU that POSView "
      "measures to (POSView adds the offset to the IMU's sensing centre). The antennas' lever arms end at "
      "their phase centres");
  w.unwritten(antennas_taken(w.target(), 2), "POS takes one DMI (the first `type: odometer` sensor)",
              "POS has no field for a sensor of type other",
              "POS takes two sensors (Sensor 1 and 2: the first two lidar or camera sensors)");
  return out;
}

}  // namespace leverarm::report::detail
