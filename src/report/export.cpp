/// @file
/// The export targets' names and `export_lever_arms`, which hands a result to its target's writer:
/// the targets themselves are in export/, one file per vendor (their syntax from
/// ../shared/reference/FORMATS.md §4 and docs/exports.md), and share export/writer.hpp.

#include "leverarm/report/export.hpp"

#include <fmt/format.h>

#include "export/writer.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/report/gama_xml.hpp"

namespace leverarm::report {

char const* name(ExportTarget target) {
  switch (target) {
    case ExportTarget::novatel:
      return "novatel";
    case ExportTarget::ros_tf:
      return "ros-tf";
    case ExportTarget::ros_urdf:
      return "ros-urdf";
    case ExportTarget::ublox:
      return "ublox";
    case ExportTarget::septentrio:
      return "septentrio";
    case ExportTarget::sbg:
      return "sbg";
    case ExportTarget::vectornav:
      return "vectornav";
    case ExportTarget::applanix:
      return "applanix";
    case ExportTarget::imar:
      return "imar";
    case ExportTarget::microstrain:
      return "microstrain";
    case ExportTarget::gama_xml:
      return "gama-xml";
    case ExportTarget::csv:
      return "csv";
    case ExportTarget::json:
      return "json";
  }
  return "?";
}

std::optional<ExportTarget> parse_export_target(std::string_view text) {
  for (ExportTarget t : kExportTargets)
    if (text == name(t)) return t;
  return std::nullopt;
}

namespace {

// The lever arms in `target`'s syntax: its writer (export/), or the whole survey for gama-xml.
std::string target_text(detail::Writer& w, ExportTarget target, Result const& result) {
  switch (target) {
    case ExportTarget::novatel:
      return detail::novatel(w);
    case ExportTarget::ros_tf:
      return detail::ros_tf(w);
    case ExportTarget::ros_urdf:
      return detail::ros_urdf(w);
    case ExportTarget::ublox:
      return detail::ublox(w);
    case ExportTarget::septentrio:
      return detail::septentrio(w);
    case ExportTarget::sbg:
      return detail::sbg(w);
    case ExportTarget::vectornav:
      return detail::vectornav(w);
    case ExportTarget::applanix:
      return detail::applanix(w);
    case ExportTarget::imar:
      return detail::imar(w);
    case ExportTarget::microstrain:
      return detail::microstrain(w);
    case ExportTarget::gama_xml:
      return gama_local_xml(result);
    case ExportTarget::csv:
      return detail::csv(w);
    case ExportTarget::json:
      return detail::json(w);
  }
  return {};
}

// A warning for each option the target does not use (docs/exports.md, "Uncertainty").
void warn_unused_options(detail::Writer& w, ExportTarget target, ExportOptions const& options) {
  if (options.rotation_sd_rad && target != ExportTarget::novatel)
    w.warn(fmt::format("--rotation-sd-deg is for NovAtel's RBV; {} takes no rotation sd", name(target)));
  if (options.sd_floor_m &&
      (target == ExportTarget::ros_tf || target == ExportTarget::ros_urdf || target == ExportTarget::ublox ||
       target == ExportTarget::septentrio || target == ExportTarget::sbg ||
       target == ExportTarget::microstrain || target == ExportTarget::gama_xml ||
       target == ExportTarget::csv || target == ExportTarget::json))
    w.warn(fmt::format("--sd-floor-mm: {} writes no standard deviation{}", name(target),
                       target == ExportTarget::csv || target == ExportTarget::json
                           ? " floor (its covariance is the survey's, exact)"
                           : ""));
}

}  // namespace

std::vector<std::string> ExportOptions::validate() const {
  using detail::kDegPerRad;
  using detail::kMmPerM;
  std::vector<std::string> out;
  // A floor above 1 m is no lever arm's; NovAtel takes 0.25-45 degrees for a rotation's sd.
  if (sd_floor_m && !(*sd_floor_m >= 0.0 && *sd_floor_m <= 1.0))
    out.push_back(fmt::format("--sd-floor-mm {:g} is not in [0, 1000] mm", *sd_floor_m * kMmPerM));
  if (rotation_sd_rad && !(*rotation_sd_rad >= 0.25 / kDegPerRad && *rotation_sd_rad <= 45.0 / kDegPerRad))
    out.push_back(fmt::format("--rotation-sd-deg {:g} is not in [0.25, 45] degrees (NovAtel's range)",
                              *rotation_sd_rad * kDegPerRad));
  return out;
}

Exported export_lever_arms(Result const& result, ExportTarget target, ExportOptions const& options) {
  LEVERARM_ASSERT(result.usable(), "an export needs a usable result");
  LEVERARM_ASSERT(options.validate().empty(), "export options out of range");
  detail::Writer w(result, target, options);
  Exported out;
  out.text = target_text(w, target, result);
  warn_unused_options(w, target, options);
  out.notes = w.notes();
  out.warnings = w.warnings();
  return out;
}

}  // namespace leverarm::report
