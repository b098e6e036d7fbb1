/// @file
/// The `imar` export: iMAR iXCOM parameters in the enclosure's axes, PARIMU_MISALIGN
/// (docs/method.md M61f), the antenna offsets and the odometer lever arm.
/// Syntax: ../shared/reference/FORMATS.md §4.5, docs/exports.md "`imar`".

#include <fmt/format.h>

#include "leverarm/core/frames.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

std::string imar(Writer& w) {
  std::string out;
  // M61f: vehicle_R_enclosure = Rz(z)·Ry(y)·Rx(x), radians.
  Eigen::Vector3d const m = rpy_from_rotation(w.vehicle_frd_R_imu());
  out += fmt::format("PARIMU_MISALIGN rpy [{}, {}, {}]\n", rad6(m.x()), rad6(m.y()), rad6(m.z()));
  std::vector<SensorResult const*> const ants = w.antennas(2);
  char const* antenna[] = {"0 (PRIMARY_INTERN)", "1 (SECONDARY_INTERN)"};
  for (std::size_t k = 0; k < ants.size(); ++k) {
    Arm const a = w.arm(*ants[k], Axes::imu, ReferencePoint::phase_centre);
    out += fmt::format("PARGNSS_ANTOFFSET antenna {} offset [{}] stdDev [{}]\n", antenna[k], xyz(a.l_m, ", "),
                       sd_xyz(a.sd_m, ", "));
  }
  if (SensorResult const* odo = w.first(SensorType::odometer))
    out += fmt::format("PARODO_LEVERARM leverArm [{}]\n",
                       xyz(w.arm(*odo, Axes::imu, ReferencePoint::reference).l_m, ", "));
  w.note(
      "PARIMU_MISALIGN: the enclosure's attitude in the vehicle frame (x forward, y right, z down), z, then "
      "y, then x about the rotated axes, radians (as iMAR's ROS 2 driver reads it; docs/exports.md)");
  w.vehicle_note();
  w.note(
      "origin: iMAR measures from the enclosure reference point of its drawing, in the enclosure's axes: "
      "imu.origin and imu.rpy must be that point and those axes. The antennas' offsets end at their phase "
      "centres");
  w.sd_note();
  w.unwritten(antennas_taken(w.target(), 2), "iXCOM takes one odometer (the first `type: odometer` sensor)",
              "iXCOM has no field for it (PAREKF_VMP moves the output point, which leverarm does not guess)");
  return out;
}

}  // namespace leverarm::report::detail
