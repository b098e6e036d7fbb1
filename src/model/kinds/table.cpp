// The kinds' names. Marker coordinates (Eq. M13) and an observed tilt (Eq. M14) are parameter
// kinds: f = x_b[axis], ∂f/∂x_b = e_axis, σ as given (network.cpp).
#include "kinds.hpp"

namespace leverarm::model {

char const* name(ObservationKind kind) {
  if (PolarKind const* polar = polar_kind(kind)) return polar->name;
  return kind == ObservationKind::coordinate ? "coordinate" : "tilt";
}

}  // namespace leverarm::model
