// Zenith angle (Eqs. M7, M7', M7c, M10).
#include <cmath>

#include "kinds.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/model/network.hpp"

namespace leverarm::model {

Linearized zenith_angle(Eigen::Vector3d const& d_level) {
  Linearized out;
  // √(x² + y²), not std::hypot: no overflow or underflow at a sight's scale, and hypot's care
  // was a twentieth of a linearization.
  double const h2 = d_level.x() * d_level.x() + d_level.y() * d_level.y();
  double const h = std::sqrt(h2);
  double const d2 = h2 + d_level.z() * d_level.z();
  out.value = std::atan2(h, -d_level.z());  // Eq. M7: z axis points down, zenith is up
  if (h > 0.0) {
    // Eq. M7': ∂z/∂d = [−d_z·d_x/(h·D²), −d_z·d_y/(h·D²), h/D²]
    out.J_value_d = Eigen::RowVector3d(-d_level.z() * d_level.x() / (h * d2),
                                       -d_level.z() * d_level.y() / (h * d2), h / d2);
  }
  return out;
}

Linearized plumb_offset(Eigen::Vector3d const& d_level, bool up, int axis) {
  // Eq. M7c: f = s·d_axis, s = θ/h, θ = atan2(h, w), w the sight's component toward the pole.
  Linearized out;
  double const h2 = d_level.x() * d_level.x() + d_level.y() * d_level.y();
  double const h = std::sqrt(h2);
  double const w = up ? -d_level.z() : d_level.z();
  double const d2 = h2 + w * w;
  if (!(d2 > 0.0) || (h == 0.0 && w < 0.0)) return out;  // no sight, or the opposite pole: no gradient
  double const t = h / w;
  // Below this t the series of q is exact to rounding (its first omitted term is 10t⁸/11) and
  // the closed form loses digits to cancellation (relative error ≈ 1e-16/t²).
  constexpr double kSeriesBelow = 1e-2;
  double s = 0.0, q = 0.0;  // s = θ/h; q = (∂s/∂h)/h
  if (w > 0.0 && t < kSeriesBelow) {
    double const t2 = t * t;
    s = (1.0 - t2 * (1.0 / 3.0 - t2 * (1.0 / 5.0 - t2 / 7.0))) / w;  // atan(t)/(t·w)
    q = (-2.0 / 3.0 + t2 * (4.0 / 5.0 - t2 * (6.0 / 7.0 - t2 * 8.0 / 9.0))) / (w * w * w);
  } else {
    s = std::atan2(h, w) / h;
    q = (w / d2 - s) / h2;
  }
  double const d_axis = d_level[axis];
  out.value = s * d_axis;
  // ∂f/∂d = s·e_axis + q·d_axis·[d_x, d_y, 0] + d_axis·∂s/∂d_z, with ∂s/∂w = −1/D².
  out.J_value_d =
      Eigen::RowVector3d(q * d_axis * d_level.x(), q * d_axis * d_level.y(), d_axis * (up ? 1.0 : -1.0) / d2);
  out.J_value_d[axis] += s;
  return out;
}

namespace kinds {
namespace {
Linearized evaluate(Observation const& o, Eigen::Vector3d const& d) {
  return o.vertical ? plumb_offset(d, o.as_read < kPi / 2, o.axis) : zenith_angle(d);
}
// Eq. M10: σ_z² = σ_z,0² + (c / D)²; at a vertical sight for each component alike.
double variance(Observation const& o, Eigen::Vector3d const& d) {
  double const d2 = d.squaredNorm();
  double v = o.sigma_base * o.sigma_base;
  if (d2 > 0.0) v += o.centering_m * o.centering_m / d2;
  return v;
}
}  // namespace
PolarKind const kZenith{"zenith", true, false, &evaluate, &variance};
}  // namespace kinds

}  // namespace leverarm::model
