#pragma once
// The kinds' models, one per file in this folder; table.cpp maps ObservationKind to them.
#include "leverarm/model/observation_kind.hpp"

namespace leverarm::model::kinds {
extern PolarKind const kSlantDistance;
extern PolarKind const kDirection;
extern PolarKind const kZenith;
extern PolarKind const kHorizontalDistance;
extern PolarKind const kHeightDifference;
/// σ² = σ_base² + c² of a distance-like kind (Eqs. M10, M10a), shared by slant and horizontal.
double distance_variance(Observation const& o, Eigen::Vector3d const& d_level);
}  // namespace leverarm::model::kinds
