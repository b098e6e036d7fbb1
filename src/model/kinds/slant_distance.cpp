// Slant distance (Eqs. M5, M10).
#include <cmath>

#include "kinds.hpp"
#include "leverarm/model/network.hpp"

namespace leverarm::model {

Linearized slant_distance(Eigen::Vector3d const& d_level) {
  Linearized out;
  out.value = d_level.norm();  // Eq. M5
  if (out.value > 0.0) out.J_value_d = d_level.transpose() / out.value;
  return out;
}

namespace kinds {
// Eq. M10: σ_D² = σ_base² + c², σ_base² = a² + (b·1e-6·D)² fixed when the model is built.
double distance_variance(Observation const& o, Eigen::Vector3d const&) {
  return o.sigma_base * o.sigma_base + o.centering_m * o.centering_m;
}
PolarKind const kSlantDistance{"distance", false, false,
                               [](Observation const&, Eigen::Vector3d const& d) { return slant_distance(d); },
                               &distance_variance};
}  // namespace kinds

}  // namespace leverarm::model
