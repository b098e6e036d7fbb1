// ObservationKind → its model. Marker coordinates (Eq. M13) and an observed tilt (Eq. M14) are
// parameter kinds: f = x_b[axis], ∂f/∂x_b = e_axis, σ as given (network.cpp).
#include "kinds.hpp"

namespace leverarm::model {

PolarKind const* polar_kind(ObservationKind kind) {
  switch (kind) {
    case ObservationKind::distance:
      return &kinds::kSlantDistance;
    case ObservationKind::direction:
      return &kinds::kDirection;
    case ObservationKind::zenith:
      return &kinds::kZenith;
    case ObservationKind::hdist:
      return &kinds::kHorizontalDistance;
    case ObservationKind::dh:
      return &kinds::kHeightDifference;
    case ObservationKind::coordinate:
    case ObservationKind::tilt:
      return nullptr;
  }
  return nullptr;
}

char const* name(ObservationKind kind) {
  if (PolarKind const* polar = polar_kind(kind)) return polar->name;
  return kind == ObservationKind::coordinate ? "coordinate" : "tilt";
}

bool angular(ObservationKind kind) {
  if (PolarKind const* polar = polar_kind(kind)) return polar->angular;
  return kind == ObservationKind::tilt;
}

}  // namespace leverarm::model
