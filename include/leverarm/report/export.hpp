#pragma once
/// @file
/// The lever arms in a target system's syntax (FORMAT.md "Export syntax"; docs/exports.md gives,
/// per target, its frame, sign, units, rounding, reference point and source). Every target
/// writes the vector from the IMU's origin to the sensor, converted from the IMU frame of the
/// project (FRD or FLU axes, as its `frame`) to the target's axes.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "leverarm/solve_survey.hpp"

namespace leverarm::report {

enum class ExportTarget {
  novatel,
  ros_tf,
  ros_urdf,
  ublox,
  septentrio,
  sbg,
  vectornav,
  applanix,
  imar,
  microstrain,
  gama_xml,
  csv,
  json,
};
/// Every target, in FORMAT.md's order: the one name table.
inline constexpr ExportTarget kExportTargets[] = {
    ExportTarget::novatel,    ExportTarget::ros_tf,      ExportTarget::ros_urdf,  ExportTarget::ublox,
    ExportTarget::septentrio, ExportTarget::sbg,         ExportTarget::vectornav, ExportTarget::applanix,
    ExportTarget::imar,       ExportTarget::microstrain, ExportTarget::gama_xml,  ExportTarget::csv,
    ExportTarget::json};
[[nodiscard]] char const* name(ExportTarget target);
[[nodiscard]] std::optional<ExportTarget> parse_export_target(std::string_view text);

/// Which point of a sensor a target's lever arm ends at.
enum class ReferencePoint {
  reference,     ///< the sensor's point plus its offset (a GNSS antenna's ARP)
  phase_centre,  ///< ARP + PCO for a gnss sensor with an antenna; else the reference point
};

struct Exported {
  std::string text;                   ///< for standard output
  std::vector<std::string> warnings;  ///< for standard error: rounding, assumed reference points
};

/// The usable result `result` in `target`'s syntax. Throws Error when the survey has no sensor of
/// the kind the target needs (e.g. no `type: gnss` sensor for NovAtel).
[[nodiscard]] Exported export_lever_arms(Result const& result, ExportTarget target);

}  // namespace leverarm::report
