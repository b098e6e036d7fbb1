#include "leverarm/model/observation_equations.hpp"

#include <cmath>

#include "leverarm/core/angle.hpp"

namespace leverarm::model {

Linearized slant_distance(Eigen::Vector3d const& d_level) {
  Linearized out;
  out.value = d_level.norm();  // Eq. M5
  if (out.value > 0.0) out.J_value_d = d_level.transpose() / out.value;
  return out;
}

Linearized azimuth(Eigen::Vector3d const& d_level) {
  Linearized out;
  double const h2 = d_level.x() * d_level.x() + d_level.y() * d_level.y();
  out.value = wrap_two_pi(std::atan2(d_level.y(), d_level.x()));  // Eq. M6
  if (h2 > 0.0) out.J_value_d = Eigen::RowVector3d(-d_level.y() / h2, d_level.x() / h2, 0.0);
  return out;
}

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

}  // namespace leverarm::model
