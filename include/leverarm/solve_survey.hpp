#pragma once
/// @file
/// The whole job on one survey: model, approximate values, adjustment, outlier handling (data
/// snooping or robust M-estimation), tests and the sensors' lever arms in the IMU frame with
/// their covariance and external reliability. Reports and exports format a `Result`; they
/// compute nothing themselves.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "leverarm/core/findings.hpp"
#include "leverarm/core/survey.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/stats/diagnosis.hpp"
#include "leverarm/stats/quality.hpp"
#include "leverarm/stats/testing.hpp"

namespace leverarm {

/// A sensor's lever arm: l_imu = imu_R_marker · (p_marker − o_marker) + offset_imu (Eq. M37).
struct SensorResult {
  std::string name;
  SensorType type = SensorType::other;
  std::size_t point = 0;  ///< index into Network::points
  /// IMU origin to the sensor's reference point: the surveyed point plus `offset` (Eq. M37); for
  /// a gnss sensor with an antenna, its antenna reference point (ARP).
  Eigen::Vector3d lever_arm_imu_m = Eigen::Vector3d::Zero();
  /// IMU origin to the surveyed point itself (the prism), without the offset.
  Eigen::Vector3d prism_lever_arm_imu_m = Eigen::Vector3d::Zero();
  /// IMU origin to the antenna's phase centre, ARP + imu_R_vehicle · PCO (Eqs. M37a, M58), when
  /// an antenna is given.
  std::optional<Eigen::Vector3d> apc_lever_arm_imu_m;
  Eigen::Matrix3d cov_apriori_imu = Eigen::Matrix3d::Zero();  ///< σ0 = 1 [m²] (Eq. M38)
  /// External reliability (Eq. M39): the largest shift of the lever arm that a just-undetectable
  /// blunder (one MDB) in any single controlled observation causes, and that observation.
  Eigen::Vector3d mdb_effect_imu_m = Eigen::Vector3d::Zero();
  std::optional<std::size_t> mdb_effect_observation;
  /// Observations with r_i < kUncontrolled whose blunder would move this lever arm unseen.
  std::vector<std::size_t> uncontrolled_observations;
  stats::ConfidenceRegion region;  ///< a posteriori (or a priori at zero redundancy)
  /// The surveyed point's 1σ ellipses in the marker frame (x–y and x–z), scaled as `region`:
  /// the plan and side views of the HTML report.
  stats::Ellipse2D plan_marker;
  stats::Ellipse2D side_marker;
};

/// One step of iterative data snooping: observation `observation` had the largest |w| and went.
struct SnoopingStep {
  std::size_t observation = 0;
  double w = 0.0;
  double critical = 0.0;
};

/// A row the screening set aside before the adjustment (Eq. M26a) and that the adjustment did not
/// take back: tested as an observation the solution did not use.
struct SetAsideRow {
  std::size_t observation = 0;
  double w = 0.0;  ///< v / sqrt(σ² + a Q aᵀ), in the sense of Result::tests (adjusted − observed)
  double estimate = 0.0;     ///< observed minus what the adjustment gives [m or rad]
  double estimate_sd = 0.0;  ///< sqrt(σ² + a Q aᵀ), σ0 = 1
  double critical = 0.0;     ///< the single test's critical value it exceeds
};

struct Result {
  Survey survey;
  model::Network network;
  /// When there is no usable solution: what is undetermined or why it failed (report/findings.hpp
  /// words them).
  std::vector<Finding> problems;
  solve::Adjustment adjustment;
  std::optional<double> sigma0;  ///< a posteriori, empty at zero redundancy
  stats::GlobalTest global;
  std::vector<stats::ObservationTest> tests;
  std::vector<SnoopingStep> snooping;
  /// Gross errors set aside before the adjustment (Eq. M26a), in row order; left out of it.
  std::vector<SetAsideRow> set_aside;
  /// The observations most likely to hold a blunder, most likely first (Eq. M51): what snooping
  /// removed, in its order, then what the final tests still flag, by |w|.
  std::vector<stats::Suspect> suspects;
  stats::RobustSummary robust;  ///< filled for huber and danish
  std::vector<stats::VarianceComponent> variance_components;
  std::vector<SensorResult> sensors;
  std::vector<Finding> findings;  ///< what the tests cannot see, model errors, snooping's stops
  Eigen::Matrix3d imu_R_marker = Eigen::Matrix3d::Identity();
  /// The vehicle frame's axes in IMU coordinates (Eq. M57: imu.vehicle_rpy, else the marker
  /// frame's); the vehicle frame has the project's axis convention.
  Eigen::Matrix3d imu_R_vehicle = Eigen::Matrix3d::Identity();
  /// A plan (plan_survey): the observations are exact, σ0 is 1 and only a priori quantities
  /// (sd_apriori, covariance, redundancy, MDB, mdb_effect, remedies) mean anything.
  bool planned = false;

  [[nodiscard]] bool usable() const { return adjustment.summary.usable(); }
  /// σ̂0² when it exists, else 1: the factor that turns Qxx into the a posteriori covariance.
  [[nodiscard]] double variance_factor() const { return sigma0 ? *sigma0 * *sigma0 : 1.0; }
  /// An observation of the final solution fails its test (what snooping removed does not count).
  [[nodiscard]] bool any_outlier() const;
  /// FORMAT.md's exit code: 0 done and the final solution passes its tests (also after snooping
  /// removed observations, or set aside gross errors under `estimator: snooping`), 1 done but a
  /// test still fails or rows were set aside under another estimator, 3 no usable solution.
  [[nodiscard]] int exit_code() const;
};

/// Runs the whole job. Throws InputError for input the model rejects (unknown names, ...);
/// numerical failure is a Result whose usable() is false, with the reason in `problems` or in
/// the adjustment's summary.
[[nodiscard]] Result solve_survey(Survey survey);

/// The whole job, handed over as soon as the adjustment, the tests, the diagnosis and the
/// sensors are done. In a large survey the variance components (Eq. M46, a diagnostic that no
/// other number depends on) are then still being estimated on a second core; meanwhile a caller
/// can form what does not need them (`leverarm solve`: the residual rows of its reports).
/// Until complete() has returned, result() has no variance components, and its findings lack
/// theirs and are not yet in order.
class SolveInProgress {
 public:
  SolveInProgress(SolveInProgress&&) noexcept;
  SolveInProgress& operator=(SolveInProgress&&) noexcept;
  SolveInProgress(SolveInProgress const&) = delete;
  SolveInProgress& operator=(SolveInProgress const&) = delete;
  ~SolveInProgress();

  /// The result so far; its address does not change, and complete() fills it in place.
  [[nodiscard]] Result const& result() const;
  /// Waits for the variance components and adds their findings. Safe to call from several
  /// threads and more than once; rethrows what the estimation threw.
  Result const& complete();
  /// complete(), then the result itself.
  [[nodiscard]] Result take() &&;

  struct State;  ///< the solve's own data (solve_survey.cpp)

 private:
  explicit SolveInProgress(std::unique_ptr<State> state);
  friend SolveInProgress start_solve(Survey survey);
  friend SolveInProgress start_plan(Survey survey);
  std::unique_ptr<State> state_;
};

/// solve_survey, handed over before the variance components are done (see SolveInProgress).
[[nodiscard]] SolveInProgress start_solve(Survey survey);

/// Pre-analysis (`leverarm plan`, Eq. M54): the survey as planned, its rows naming only their
/// target (or holding values, which are replaced), stations at their `approx` positions, markers
/// and targets at their planned coordinates. Throws InputError for a station without a position
/// or a target without coordinates.
[[nodiscard]] Result plan_survey(Survey survey);
/// Eq. M54 alone: the survey with every pointing's values computed from the planned geometry
/// (what plan_survey adjusts). Throws as plan_survey does.
[[nodiscard]] Survey planned_survey(Survey survey);
/// plan_survey as a SolveInProgress (a plan has no variance components: complete() only orders
/// the findings).
[[nodiscard]] SolveInProgress start_plan(Survey survey);

}  // namespace leverarm
