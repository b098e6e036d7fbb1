/// @file
/// The `vectornav` export: VectorNav register writes (VNWRG 26 identity, 57 and 93 in the
/// housing's axes) with their NMEA-style checksums. Syntax: ../shared/reference/FORMATS.md §4.4,
/// docs/exports.md "`vectornav`".

#include <fmt/format.h>

#include "writer.hpp"

namespace leverarm::report::detail {

namespace {

// NMEA-style checksum: XOR of the characters between '$' and '*'.
std::string with_checksum(std::string const& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  return fmt::format("${}*{:02X}", body, sum);
}

}  // namespace

std::string vectornav(Writer& w) {
  std::vector<SensorResult const*> const ants = w.antennas(2);
  std::string out = with_checksum("VNWRG,26,1,0,0,0,1,0,0,0,1") + "\n";
  Arm const a = w.arm(*ants[0], Axes::imu, ReferencePoint::phase_centre);
  out += with_checksum(fmt::format("VNWRG,57,{}", xyz(a.l_m, ","))) + "\n";
  if (ants.size() == 2) {
    // VN-300 register 93: antenna B relative to A, with its uncertainty (the difference's sd,
    // correlations of the two points included).
    Arm const b = w.arm(*ants[1], Axes::imu, ReferencePoint::phase_centre);
    Eigen::Vector3d sd =
        difference_cov_m2(w.result(), a, b, w.R(Axes::imu)).diagonal().cwiseMax(0.0).cwiseSqrt();
    if (w.options().sd_floor_m) sd = sd.cwiseMax(*w.options().sd_floor_m);
    out += with_checksum(fmt::format("VNWRG,93,{},{}", xyz(b.l_m - a.l_m, ","), sd_xyz(sd, ","))) + "\n";
    w.sd_note();
  }
  out += with_checksum("VNWNV") + "\n" + with_checksum("VNRST") + "\n";
  w.note(
      "VectorNav: register 26 (reference frame rotation) set to identity, so registers 57 and 93 and the "
      "outputs are in the housing's axes (the IMU frame); then written to flash (VNWNV) and the sensor reset "
      "(VNRST), which register 26 needs");
  w.note(
      "origin: VectorNav measures from the sensor's origin in its drawing: imu.origin must be that point. "
      "The antennas' offsets end at their phase centres");
  w.unwritten(antennas_taken(w.target(), 2),
              "VectorNav's velocity aiding (register 50) takes the velocity at the sensor, with no lever arm",
              "VectorNav has no field for it");
  return out;
}

// ---------------------------------------------------------------------------------------------

}  // namespace leverarm::report::detail
