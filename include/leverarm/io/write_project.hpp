#pragma once
/// @file
/// Writes a `Survey` as a project file (`format: leverarm/1`) in a chosen angle unit, every
/// number as the shortest text that reads back exactly, so that read_project(write_project(s))
/// reproduces s up to the rounding of the unit conversion (~1e-16 relative). For importers and
/// tools that generate surveys, and for tests of equivalent encodings.

#include <string>

#include "leverarm/core/survey.hpp"

namespace leverarm::io {

/// How numbers are written: `exact` reads back bit for bit; `rounded` keeps ten decimals of the
/// file's unit (metres, mm, the angle unit), for files that people read (imports).
enum class NumberStyle { exact, rounded };

[[nodiscard]] std::string write_project(Survey const& survey, AngleUnit unit,
                                        NumberStyle number_style = NumberStyle::exact);

}  // namespace leverarm::io
