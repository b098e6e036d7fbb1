// Horizontal direction (Eqs. M6, M10).
#include <cmath>

#include "kinds.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/model/network.hpp"

namespace leverarm::model {

Linearized azimuth(Eigen::Vector3d const& d_level) {
  Linearized out;
  double const h2 = d_level.x() * d_level.x() + d_level.y() * d_level.y();
  out.value = wrap_two_pi(std::atan2(d_level.y(), d_level.x()));  // Eq. M6
  if (h2 > 0.0) out.J_value_d = Eigen::RowVector3d(-d_level.y() / h2, d_level.x() / h2, 0.0);
  return out;
}

namespace kinds {
namespace {
// Eq. M10: σ_r² = σ_r,0² + (c / h)², the centring seen across the horizontal sight h.
double variance(Observation const& o, Eigen::Vector3d const& d) {
  double const h2 = d.x() * d.x() + d.y() * d.y();
  double v = o.sigma_base * o.sigma_base;
  if (h2 > 0.0) v += o.centering_m * o.centering_m / h2;
  return v;
}
}  // namespace
PolarKind const kDirection{"direction", true, true,
                           [](Observation const&, Eigen::Vector3d const& d) { return azimuth(d); },
                           &variance};
}  // namespace kinds

}  // namespace leverarm::model
