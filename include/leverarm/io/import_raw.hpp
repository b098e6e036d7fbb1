#pragma once
/// @file
/// Raw total-station files to project stations (docs/import.md, `leverarm import`). Each importer
/// reads the setups a file holds, in SI units with each pointing's file and line, and says what it
/// applied and where the file leaves a correction unclear. `merge_into` adds them to a BASE
/// project (markers, targets, tilt, IMU and sensors from the drawing).

#include <string>
#include <vector>

#include "leverarm/core/survey.hpp"

namespace leverarm::io {

struct RawImport {
  std::vector<Setup> setups;
  std::vector<std::string> notes;  ///< corrections applied or assumed, and warnings (for stderr)
};

/// Leica GSI-8 and GSI-16 (docs/import.md): measurement blocks (WI 11, 21, 22, 31, 32, 33, 51,
/// 58, 59, 87, 88) and code blocks (WI 41 code 2, 42, 43) or station blocks (WI 84–86, 88 without
/// a measurement) that start a setup. Every unit code is decoded (m, ft, 0.1 and 0.01 mm,
/// 1/10000 ft; gon, degrees, DMS, mil). Without a setup mark the file is one setup named
/// `default_station`. Two faces and repeated sets stay separate pointings.
/// @throws InputError at file:line:column for a malformed word, with what was expected.
[[nodiscard]] RawImport import_gsi(std::string const& text, std::string const& source_name,
                                   std::string const& default_station);

/// Named-column CSV (docs/import.md): a header row of station, target, distance_m,
/// direction_gon|deg|rad, zenith_gon|deg|rad, hdist_m, dh_m, prism_constant_mm, sigma_distance_mm,
/// sigma_direction_arcsec, sigma_zenith_arcsec (any order, ',' ';' or tab; columns x_... are
/// skipped), then one pointing per row; an empty cell is not measured. Without a station column
/// the file is one setup named `default_station`. Values are taken as written.
/// @throws InputError at file:line:column.
[[nodiscard]] RawImport import_csv(std::string const& text, std::string const& source_name,
                                   std::string const& default_station);

/// LandXML 1.2 (docs/import.md): each InstrumentSetup is a setup (its stationName); each
/// RawObservation (status="deleted" left out) a pointing to its TargetPoint, in the file's Units
/// (radians, grads, decimal degrees, decimal dd.mm.ss; meter, millimeter, foot, USSurveyFoot).
/// Slope distances as stored (LandXML does not say what was applied: a note says so).
/// @throws InputError at file:line.
[[nodiscard]] RawImport import_landxml(std::string const& text, std::string const& source_name);

/// Trimble JobXML (docs/import.md): each StationRecord is a setup; each PointRecord with a Circle
/// (not deleted, not a mean of rounds) a pointing. Angles in degrees, distances in metres, always;
/// the raw EDM distance gets the TargetRecord's PrismConstant and the station's AtmosphereRecord
/// PPM (unless ApplyPPMToRawDistances is false).
/// @throws InputError at file:line.
[[nodiscard]] RawImport import_jobxml(std::string const& text, std::string const& source_name);

/// True when the text's first character (after blanks and a BOM) is '<': an XML file given to
/// a line-based reader, so that its message can name the right importer.
[[nodiscard]] bool looks_like_xml(std::string const& text);

/// BASE plus the setups: a point that is neither a marker nor a target of BASE becomes a target
/// without approximate coordinates. A setup whose name BASE already uses is refused (InputError).
[[nodiscard]] Survey merge_into(Survey base, std::vector<Setup> const& setups);

}  // namespace leverarm::io
