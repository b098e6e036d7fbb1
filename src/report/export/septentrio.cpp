/// @file
/// The `septentrio` export: Septentrio AsteRx-i / SBi commands, setIMUOrientation (docs/method.md
/// M61c), the lever arms in the vehicle frame, the antenna types and the heading baseline.
/// Syntax: ../shared/reference/FORMATS.md §4.6, docs/exports.md "`septentrio`".

#include <fmt/format.h>

#include <cmath>

#include "leverarm/core/frames.hpp"
#include "leverarm/core/text.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

std::string septentrio(Writer& w) {
  std::string out;
  // M61c: vehicle(FRD)_R_imu = Rz(θz)·Ry(θy)·Rx(θx).
  Eigen::Vector3d const theta = rpy_from_rotation(w.vehicle_frd_R_imu());
  out += fmt::format("sio, manual, {}, {}, {}\n", deg3(theta.x()), deg3(theta.y()), deg3(theta.z()));
  std::vector<SensorResult const*> const ants = w.antennas(2);
  Arm const main = w.arm(*ants[0], Axes::vehicle_frd, ReferencePoint::reference);
  out += fmt::format("sial, {}\n", xyz(main.l_m, ", "));
  auto antenna_type = [&](SensorResult const& s, char const* which) {
    for (Sensor const& sensor : w.result().survey.sensors) {
      if (sensor.name != s.name) continue;
      if (sensor.antenna && !sensor.antenna->type.empty()) {
        out += fmt::format("sat, {}, \"{}\"\n", which, sensor.antenna->type);
        w.note(
            fmt::format("{}: the receiver adds the phase-centre offset of its own table for \"{}\", not the "
                        "project's (it takes the type's name from its list: lstAntennaInfo)",
                        printable(s.name, kNameChars), printable(sensor.antenna->type, kNameChars)));
      } else {
        w.warn(fmt::format(
            "{}: the lever arm ends at the antenna reference point and the receiver adds the phase-centre "
            "offset of the antenna type it is given (sat, {}, \"TYPE\"); the project names no antenna "
            "type{}, so set the type on the receiver, or its positions are the ARP's",
            printable(s.name, kNameChars), which,
            sensor.antenna ? " (its pco_mm is not used here: Septentrio takes no offset)" : ""));
      }
    }
  };
  antenna_type(*ants[0], "Main");
  if (ants.size() == 2) {
    // The heading antenna: attitude from the baseline Aux1 − Main (ARP to ARP), as offsets from
    // the vehicle's x axis (M61c').
    Arm const aux = w.arm(*ants[1], Axes::vehicle_frd, ReferencePoint::reference);
    Eigen::Vector3d const d = aux.l_m - main.l_m;
    double const heading = std::atan2(d.y(), d.x());
    double const pitch = std::atan2(-d.z(), std::hypot(d.x(), d.y()));
    out += "sga, MultiAntenna\n";
    antenna_type(*ants[1], "Aux1");
    out += fmt::format("sto, {}, {}\n", deg3(heading), deg3(pitch));
    double const off_axis = std::abs(std::remainder(heading, kPi / 2.0)) * kDegPerRad;
    if (off_axis > 5.0)
      w.warn(fmt::format(
          "{}: the baseline Main → Aux1 is {:.1f} degrees off the vehicle's axes; Septentrio advises against "
          "heading offsets more than 5 degrees from the longitudinal axis or its perpendicular",
          printable(ants[1]->name, kNameChars), off_axis));
  }
  if (SensorResult const* odo = w.first(SensorType::odometer))
    out += fmt::format("sivl, VSM1, {}\n",
                       xyz(w.arm(*odo, Axes::vehicle_frd, ReferencePoint::reference).l_m, ", "));
  w.note(
      "sio: the IMU's axes in the vehicle frame (x forward, y right, z down), turned by theta z, then y, "
      "then x about the rotated axes, degrees; all 0 is the IMU's marked axes along the vehicle's");
  w.vehicle_note();
  w.note(
      "origin: Septentrio measures from the IMU reference point marked on the receiver: imu.origin must be "
      "that point. The antenna lever arm ends at the antenna reference point (ARP)");
  w.unwritten(antennas_taken(w.target(), 2),
              "Septentrio takes one velocity sensor (VSM1: the first `type: odometer` sensor)",
              "Septentrio has no field for it (setINSPOILeverArm moves the output point, which leverarm does "
              "not guess)");
  return out;
}

}  // namespace leverarm::report::detail
