// Zenith angle (Eqs. M7, M7', M10).
#include <cmath>

#include "kinds.hpp"
#include "leverarm/model/network.hpp"

namespace leverarm::model {

Linearized zenith_angle(Eigen::Vector3d const& d_level) {
  Linearized out;
  double const h = std::hypot(d_level.x(), d_level.y());
  double const d2 = d_level.squaredNorm();
  out.value = std::atan2(h, -d_level.z());  // Eq. M7: z axis points down, zenith is up
  if (h > 0.0) {
    // Eq. M7': ∂z/∂d = [−d_z·d_x/(h·D²), −d_z·d_y/(h·D²), h/D²]
    out.J_value_d = Eigen::RowVector3d(-d_level.z() * d_level.x() / (h * d2),
                                       -d_level.z() * d_level.y() / (h * d2), h / d2);
  }
  return out;
}

namespace kinds {
namespace {
// Eq. M10: σ_z² = σ_z,0² + (c / D)².
double variance(Observation const& o, Eigen::Vector3d const& d) {
  double const d2 = d.squaredNorm();
  double v = o.sigma_base * o.sigma_base;
  if (d2 > 0.0) v += o.centering_m * o.centering_m / d2;
  return v;
}
}  // namespace
PolarKind const kZenith{"zenith", true, false, &zenith_angle, &variance};
}  // namespace kinds

}  // namespace leverarm::model
