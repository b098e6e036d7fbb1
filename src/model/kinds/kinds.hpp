#pragma once
// What the kinds' files share; observation_kind.hpp declares their models and maps ObservationKind
// to them.
#include "leverarm/model/observation_kind.hpp"

namespace leverarm::model::kinds {
/// σ² = σ_base² + c² of a distance-like kind (Eqs. M10, M10a), shared by slant and horizontal.
double distance_variance(Observation const& o, Eigen::Vector3d const& d_level);
}  // namespace leverarm::model::kinds
