#pragma once
/// @file
/// Observation equations of a levelled total station (docs/method.md Eqs. M5–M7b) as
/// functions of the level-frame vector d = level_R_marker · (p_marker − s_marker) from the
/// instrument's centre to the target (Eq. M4). Each returns the value and its gradient J_value_d
/// (row, 1/m or rad/m); the chain rule to points, stations and tilt is in network.cpp (Eq. M11).
/// Each lives in its kind's file under src/model/kinds/.

#include <Eigen/Core>

namespace leverarm::model {

struct Linearized {
  double value = 0.0;
  Eigen::RowVector3d J_value_d = Eigen::RowVector3d::Zero();
};

/// Slant distance |d| in metres (Eq. M5). Gradient dᵀ/|d|; zero at d = 0.
[[nodiscard]] Linearized slant_distance(Eigen::Vector3d const& d_level);
/// Azimuth of d, clockwise from level x seen from above (z down), in [0, 2π) rad (Eq. M6). The
/// horizontal direction read is azimuth + orientation. Gradient zero when d is vertical.
[[nodiscard]] Linearized azimuth(Eigen::Vector3d const& d_level);
/// Zenith angle of d in [0, π] rad, 0 straight up (Eq. M7). Gradient zero when d is vertical.
[[nodiscard]] Linearized zenith_angle(Eigen::Vector3d const& d_level);
/// One level-frame component (`axis` 0 x, 1 y) of a vertical sight's offset from the plumb line
/// through the instrument, as the angle seen from the pole (`up`: the zenith, else the nadir):
/// θ·d_axis/h with θ the angle between d and the pole, in rad (Eq. M7c). Smooth at h = 0.
[[nodiscard]] Linearized plumb_offset(Eigen::Vector3d const& d_level, bool up, int axis);
/// Horizontal distance sqrt(d_x² + d_y²) in metres (Eq. M7a). Gradient zero when d is vertical.
[[nodiscard]] Linearized horizontal_distance(Eigen::Vector3d const& d_level);
/// Height of the target above the instrument's trunnion axis, −d_z, in metres (Eq. M7b).
[[nodiscard]] Linearized height_difference(Eigen::Vector3d const& d_level);

}  // namespace leverarm::model
