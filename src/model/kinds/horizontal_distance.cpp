// Horizontal distance (Eqs. M7a, M10a): what a total station reports as HD, a tape along a
// level line, or a distance already reduced to the horizontal.
#include <cmath>

#include "kinds.hpp"
#include "leverarm/model/network.hpp"

namespace leverarm::model {

Linearized horizontal_distance(Eigen::Vector3d const& d_level) {
  Linearized out;
  out.value = std::hypot(d_level.x(), d_level.y());  // Eq. M7a
  if (out.value > 0.0) out.J_value_d = Eigen::RowVector3d(d_level.x(), d_level.y(), 0.0) / out.value;
  return out;
}

namespace kinds {
// Eq. M10a: σ_H² = σ_base² + c², as for a slant distance: the centring acts in the horizontal.
PolarKind const kHorizontalDistance{
    "hdist", false, false,
    [](Observation const&, Eigen::Vector3d const& d) { return horizontal_distance(d); }, &distance_variance};
}  // namespace kinds

}  // namespace leverarm::model
