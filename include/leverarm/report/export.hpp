#pragma once
/// @file
/// The lever arms in a target system's syntax (FORMAT.md "Export syntax"; docs/exports.md gives,
/// per target, its frame, direction, reference point, origin, units, companion settings and
/// sources). Every target writes the vector from the IMU's origin to the sensor, in the axes the
/// vendor defines: the IMU's own (NovAtel IMUBODY, VectorNav, iMAR), or the vehicle frame
/// (docs/method.md M57) in the vendor's axis order (Septentrio, SBG, Applanix, MicroStrain,
/// u-blox's installation frame), with the vendor's mounting rotation from vehicle_R_imu
/// (M59-M61) where it has one.
/// Each target's writer is one file of src/report/export/ (writer.hpp there holds what they share).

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

/// What `leverarm export` takes besides the target (docs/exports.md, "Uncertainty").
struct ExportOptions {
  /// --sd-floor-mm: every standard deviation a target writes is at least this [m]; empty: the
  /// survey's own (a posteriori) sd.
  std::optional<double> sd_floor_m;
  /// --rotation-sd-deg: the sd written with a mounting rotation where the target takes one
  /// (NovAtel RBV) [rad]; empty: the target's default applies (NovAtel: 3°).
  std::optional<double> rotation_sd_rad;
  /// What is out of range, one sentence each; empty when valid.
  [[nodiscard]] std::vector<std::string> validate() const;
};

struct Exported {
  std::string text;  ///< for standard output
  /// For standard error: what the output assumes and where it measures from (the vehicle frame
  /// used, the origin the vendor measures from, the companion settings written).
  std::vector<std::string> notes;
  /// For standard error: what may be wrong or is left out (rounding, an assumed reference point,
  /// each sensor the target has no field for).
  std::vector<std::string> warnings;
};

/// The usable result `result` in `target`'s syntax. Throws Error when the survey has no sensor of
/// the kind the target needs (e.g. no `type: gnss` sensor for NovAtel).
[[nodiscard]] Exported export_lever_arms(Result const& result, ExportTarget target,
                                         ExportOptions const& options = {});

}  // namespace leverarm::report
