#pragma once
// The kinds' models, one per file in this folder; table.cpp maps ObservationKind to them.
#include "leverarm/model/observation_kind.hpp"

namespace leverarm::model::kinds {
extern PolarKind const kSlantDistance;
extern PolarKind const kDirection;
extern PolarKind const kZenith;
extern PolarKind const kHorizontalDistance;
extern PolarKind const kHeightDifference;
}  // namespace leverarm::model::kinds
