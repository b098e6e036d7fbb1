#pragma once
/// @file
/// The whole survey as a GNU Gama `gama-local` input (export target `gama-xml`), so that anyone
/// can adjust it with an independent program and compare (docs/validation.md §9). Levelled
/// surveys only: gama-local has no tilt parameters.

#include <string>

#include "leverarm/solve_survey.hpp"

namespace leverarm::report {

/// gama-local XML of `result`'s survey: markers fixed (or, with `sigma_mm`, adjusted with
/// observed coordinates), targets and stations adjusted with leverarm's solution as approximate
/// coordinates, one `<obs>` cluster per station (one orientation each), every observation with
/// the σ leverarm weighted it with, face-two pointings reduced to face one.
/// Axes: gama's x = the level frame's x (the marker frame's forward), y = its right, z = up;
/// directions clockwise (axes-xy="ne", angles="left-handed"); angles in gon, σ in cc and mm.
/// @throws Error for a survey whose tilt is not `level`.
[[nodiscard]] std::string gama_local_xml(Result const& result);

}  // namespace leverarm::report
