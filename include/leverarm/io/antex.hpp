#pragma once
/// @file
/// Phase-centre offsets from an ANTEX 1.4 file (IGS, "ANTEX: The Antenna Exchange Format"): the
/// receiver antenna's mean phase centre relative to its antenna reference point, north, east and
/// up, for one frequency. Only what a lever arm needs is read: TYPE / SERIAL NO, START OF
/// FREQUENCY and NORTH / EAST / UP; the phase-centre variations are not used (docs/exports.md,
/// "The phase centre").

#include <Eigen/Core>
#include <string>

namespace leverarm::io {

/// The PCO [m] (north, east, up) of receiver antenna `type` ("NAME RADOME"; a missing radome
/// is NONE) at `frequency` (e.g. G01) in ANTEX text `text` read from `source_name`. A
/// type-mean entry (blank serial number) is preferred over an individual antenna's. Throws
/// InputError naming the file and line for a malformed record, and naming the antennas or
/// frequencies the file has when the wanted one is not there.
[[nodiscard]] Eigen::Vector3d antex_pco_neu_m(std::string const& text, std::string const& source_name,
                                              std::string const& type, std::string const& frequency);

}  // namespace leverarm::io
