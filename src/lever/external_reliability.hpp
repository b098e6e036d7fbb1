#pragma once
// External reliability of the lever arms (Eq. M39), the lever room's private kernel.

#include <Eigen/Core>
#include <span>

#include "leverarm/lever/lever_arm.hpp"

namespace leverarm::lever::detail {

/// Eq. M39 for every sensor whose point has a parameter block: the largest shift a
/// just-undetectable blunder (one MDB) in a controlled observation causes, and which observation
/// (mdb_effect_imu_m, mdb_effect_observation), and the uncontrolled observations that move the
/// sensor unseen. `sensors[k].point` must be set.
void add_external_reliability(model::Network const& network, solve::Adjustment const& adj,
                              std::span<stats::ObservationTest const> tests,
                              Eigen::Matrix3d const& imu_R_marker, std::span<SensorResult> sensors);

}  // namespace leverarm::lever::detail
