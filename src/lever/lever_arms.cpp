// The sensors' lever arms, covariances and confidence regions (Eqs. M37–M38, M42–M44).
#include "external_reliability.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/frames.hpp"
#include "leverarm/lever/lever_arm.hpp"

namespace leverarm::lever {

LeverFrames lever_frames(Survey const& survey) {
  return {rotation_from_rpy(survey.imu.rpy_rad).transpose(),  // Eq. M2: marker_R_imu = Rz·Ry·Rx
          imu_R_vehicle(survey.imu)};                         // Eq. M57
}

std::vector<Sensor> sensors_of(Survey const& survey) {
  std::vector<Sensor> sensors = survey.sensors;
  if (sensors.empty()) {
    for (Target const& t : survey.targets)
      sensors.push_back({t.name, t.name, Eigen::Vector3d::Zero(), t.where, SensorType::other, std::nullopt});
  }
  return sensors;
}

namespace {

// Eqs. M37, M37a, M38, M58: the lever arm of one sensor and its a priori covariance.
SensorResult lever_arm(Survey const& survey, model::Network const& net, solve::Adjustment const& adj,
                       LeverFrames const& frames, Sensor const& sensor) {
  SensorResult s;
  s.name = sensor.name;
  auto const p = net.find_point(sensor.point);
  LEVERARM_ASSERT(p, "Network::from_survey checks every sensor's point");
  s.point = *p;
  s.type = sensor.type;
  s.prism_lever_arm_imu_m = frames.imu_R_marker * (net.point_position(adj.x, *p) - survey.imu.origin_m);
  s.lever_arm_imu_m = s.prism_lever_arm_imu_m + sensor.offset_imu_m;
  if (sensor.antenna) {
    // The offset along the antenna's own axes, which the vehicle defines.
    s.apc_lever_arm_imu_m =
        s.lever_arm_imu_m + frames.imu_R_vehicle * pco_vehicle_m(*sensor.antenna, survey.frame);
  }
  if (auto const q = net.points()[*p].parameter_block) {
    Eigen::Matrix3d const cov_marker = adj.covariance->block(*q, *q);
    Eigen::Matrix3d const cov = frames.imu_R_marker * cov_marker * frames.imu_R_marker.transpose();
    s.cov_apriori_imu = 0.5 * (cov + cov.transpose());  // symmetric to the last digit, as printed
  }
  return s;
}

// The confidence region in the IMU frame and the 1σ ellipses in the marker frame, a posteriori
// when σ0 was estimated (Eqs. M42–M44).
void add_regions(SensorResult& s, Eigen::Matrix3d const& imu_R_marker, double confidence,
                 std::optional<double> sigma0, Eigen::Index dof) {
  double const variance_factor = sigma0 ? *sigma0 * *sigma0 : 1.0;
  Eigen::Matrix3d const cov = s.cov_apriori_imu * variance_factor;
  s.region = stats::confidence_region(cov, confidence, sigma0 ? std::optional(dof) : std::nullopt);
  Eigen::Matrix3d const marker = imu_R_marker.transpose() * cov * imu_R_marker;
  s.plan_marker = stats::standard_ellipse(marker.topLeftCorner<2, 2>());
  Eigen::Matrix2d side;
  side << marker(0, 0), marker(0, 2), marker(2, 0), marker(2, 2);
  s.side_marker = stats::standard_ellipse(side);
}

}  // namespace

std::vector<SensorResult> lever_arms(Survey const& survey, model::Network const& network,
                                     solve::Adjustment const& adj,
                                     std::span<stats::ObservationTest const> tests, LeverFrames const& frames,
                                     std::optional<double> sigma0) {
  std::vector<SensorResult> out;
  for (Sensor const& sensor : sensors_of(survey))
    out.push_back(lever_arm(survey, network, adj, frames, sensor));
  detail::add_external_reliability(network, adj, tests, frames.imu_R_marker, out);  // Eq. M39
  for (SensorResult& s : out) add_regions(s, frames.imu_R_marker, survey.options.confidence, sigma0, adj.dof);
  return out;
}

}  // namespace leverarm::lever
