/// @file
/// The `microstrain` export: MicroStrain 7-series settings as microstrain_inertial_driver YAML,
/// the offsets in the vehicle frame and the sensor-to-vehicle matrix (docs/method.md M61g).
/// Syntax: ../shared/reference/FORMATS.md §4.10, docs/exports.md "`microstrain`".

#include <fmt/format.h>

#include "leverarm/core/frames.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

std::string microstrain(Writer& w) {
  std::string out =
      "# microstrain_inertial_driver (7-series: GQ7, CV7-INS): vehicle frame x forward, y right, z down, "
      "from the sensor origin; metres\n";
  std::vector<SensorResult const*> const ants = w.antennas(2);
  for (std::size_t k = 0; k < ants.size(); ++k)
    out += fmt::format("gnss{0}_antenna_offset_source: 1\ngnss{0}_antenna_offset: [{1}]\n", k + 1,
                       xyz(w.arm(*ants[k], Axes::vehicle_frd, ReferencePoint::phase_centre).l_m, ", "));
  if (SensorResult const* odo = w.first(SensorType::odometer))
    out += fmt::format("filter_speed_lever_arm_source: 1\nfilter_speed_lever_arm: [{}]\n",
                       xyz(w.arm(*odo, Axes::vehicle_frd, ReferencePoint::reference).l_m, ", "));
  // M61g: v_vehicle = M · v_sensor, row-major; the Euler form (yaw, pitch, roll about the sensor's
  // rotated axes) for the reader.
  Eigen::Matrix3d const M = w.vehicle_frd_R_imu();
  Eigen::Vector3d const rpy = rpy_from_rotation(M);
  out += fmt::format("# sensor-to-vehicle transformation, roll pitch yaw [{}, {}, {}] rad\n", rad6(rpy.x()),
                     rad6(rpy.y()), rad6(rpy.z()));
  out += "filter_sensor2vehicle_frame_selector: 2\nfilter_sensor2vehicle_frame_transformation_matrix: [";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out += fmt::format("{}{}", r + c == 0 ? "" : ", ", rad6(M(r, c)));
  out += "]\n";
  w.note(
      "MicroStrain: the sensor-to-vehicle transformation as a matrix (selector 2: exact on the legacy "
      "rotation commands too); the offsets are in the vehicle frame, as the 7-series takes them (a 5-series "
      "GX5 takes the antenna offset in the sensor frame: use `--to imar`'s enclosure-axes numbers there)");
  w.vehicle_note();
  w.note(
      "origin: MicroStrain measures from the sensor origin of its drawing: imu.origin must be that point. "
      "The antennas' offsets end at their phase (RF) centres");
  w.unwritten(
      antennas_taken(w.target(), 2),
      "the driver takes one speed lever arm (the first `type: odometer` sensor)",
      "the driver has no field for it (MIP's aiding frames, 0x13 0x01, are set up with the aiding sensor)");
  return out;
}

}  // namespace leverarm::report::detail
