#pragma once
/// @file
/// Reads a project file (`format: leverarm/1`, docs/format.md, "Project file") into a `Survey` in
/// SI units. The only place where the file's units (angle_unit, mm, ppm, arcsec) are interpreted.
///
/// @throws InputError for anything the file gets wrong: a YAML syntax error, an unknown key (with
/// a "did you mean"), a value of the wrong type or out of range, a duplicate or unknown name. The
/// message names the file, line and column, the offending value and what was expected.

#include <filesystem>
#include <string>
#include <vector>

#include "leverarm/core/survey.hpp"

namespace leverarm::io {

[[nodiscard]] Survey read_project(std::filesystem::path const& path);

/// The same from text already in memory; `source_name` is used in messages.
[[nodiscard]] Survey parse_project(std::string const& text, std::string const& source_name);

/// A project without stations, as the BASE of an import (markers, targets, tilt, IMU, sensors
/// from the drawing); `stations`, if it has any, are read too.
[[nodiscard]] Survey parse_base(std::string const& text, std::string const& source_name);

/// The closest of `candidates` to `word` if it is plausibly a misspelling, else empty.
[[nodiscard]] std::string did_you_mean(std::string const& word, std::vector<std::string> const& candidates);

}  // namespace leverarm::io
