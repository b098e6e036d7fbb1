#pragma once
/// @file
/// Writes a `Survey` as a project file (`format: leverarm/1`) in a chosen angle unit, every
/// number as the shortest text that reads back exactly, so that read_project(write_project(s))
/// reproduces s up to the rounding of the unit conversion (~1e-16 relative). For importers and
/// tools that generate surveys, and for tests of equivalent encodings.

#include <string>

#include "leverarm/core/survey.hpp"

namespace leverarm::io {

[[nodiscard]] std::string write_project(Survey const& survey, AngleUnit unit);

}  // namespace leverarm::io
