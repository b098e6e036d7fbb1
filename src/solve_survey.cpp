#include "leverarm/solve_survey.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "leverarm/core/angle.hpp"
#include "leverarm/core/frames.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/model/observation_equations.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/stats/remedies.hpp"
#include "solve/column_kernel.hpp"

namespace leverarm {

bool Result::any_outlier() const {
  for (std::size_t i = 0; i < tests.size(); ++i) {
    if (tests[i].outlier && tests[i].control != stats::Control::excluded) return true;
  }
  return false;
}

int Result::exit_code() const {
  if (!usable()) return 3;
  bool const global_failed = global.applicable && !global.passed;
  // Rows set aside are removals the user asked for only under snooping.
  bool const removed_unasked = !set_aside.empty() && survey.options.estimator != Estimator::snooping;
  return global_failed || any_outlier() || removed_unasked ? 1 : 0;
}

namespace {

solve::SolveOptions solve_options(Options const& options) {
  solve::SolveOptions out;
  out.max_iterations = options.max_iterations;
  out.convergence_m = options.convergence_m;
  return out;
}

// Iterative data snooping (Eq. M36): remove the controlled observation with the largest |w| above
// the critical value, re-adjust, repeat. Stops when none is left or a removal leaves something
// undetermined (then that observation stays, and a warning says so).
solve::Adjustment snoop(Result& result, solve::Adjustment adj, solve::SolveOptions const& options,
                        stats::TestingOptions const& testing) {
  double const critical = stats::w_critical(testing.alpha);
  for (;;) {
    std::vector<stats::ObservationTest> const tests = stats::test_observations(adj, testing);
    std::optional<std::size_t> worst;
    for (std::size_t i = 0; i < tests.size(); ++i) {
      if (tests[i].control == stats::Control::excluded || !tests[i].w || std::abs(*tests[i].w) <= critical)
        continue;
      if (!worst || std::abs(*tests[i].w) > std::abs(*tests[*worst].w)) worst = i;
    }
    if (!worst || adj.dof <= 1) return adj;
    Eigen::VectorXd factor = adj.factor;
    factor[static_cast<Eigen::Index>(*worst)] = 0.0;
    solve::Adjustment next = solve::adjust(result.network, adj.x, options, factor);
    if (!next.summary.usable()) {
      result.findings.push_back({FindingKind::snooping_stopped,
                                 Finding::Subject::none,
                                 0,
                                 {},
                                 {*worst},
                                 {{"w", std::abs(*tests[*worst].w)}},
                                 solve::name(next.summary.termination),
                                 {}});
      return adj;
    }
    result.snooping.push_back({*worst, *tests[*worst].w, critical});
    stats::Suspect removed = stats::suspect(result.network, adj, tests, *worst);
    removed.removed = true;
    result.suspects.push_back(std::move(removed));
    adj = std::move(next);
  }
}

// Eq. M26a: when the adjustment from the start fails (or before snooping), a gross error may have
// pulled it off (a distance and a direction swapped: not converged in 50 iterations). The start is
// formed again with the pointings that disagree grossly with the rest set aside, and the rows
// of those left out of an adjustment from it; each is then tested against that adjustment as an
// observation it did not use, w = v / sqrt(σ² + a Q aᵀ), and those that agree join again. The
// rest stay out, in result.set_aside. Under the other estimators a survey whose adjustment
// converges is not screened: its blunders are the tests' and the estimator's.
solve::Adjustment screened_adjustment(Result& result, solve::Adjustment failed, bool use_given,
                                      bool only_gross, solve::SolveOptions const& options,
                                      stats::TestingOptions const& testing) {
  model::Network const& net = result.network;
  solve::InitialValues const start = solve::initial_values(net, use_given, true);
  if (start.set_aside.empty()) return failed;
  Eigen::VectorXd factor = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(net.observations().size()));
  for (std::size_t i : start.set_aside) factor[static_cast<Eigen::Index>(i)] = 0.0;
  solve::Adjustment adj = solve::adjust(net, start.x, options, factor);
  if (!adj.summary.usable()) return failed;
  double const critical = stats::w_critical(testing.alpha);
  auto tested = [&](solve::Adjustment const& a, std::size_t i) {
    auto const ii = static_cast<Eigen::Index>(i);
    double const sd = std::sqrt(a.sigma[ii] * a.sigma[ii] + a.covariance->observation(*a.linearization, i));
    return SetAsideRow{i, a.residual[ii] / sd, -a.residual[ii], sd, critical};
  };
  // How far a row is off, in metres at its point (an angle times the sight): gross beyond 0.1 m.
  auto off_m = [&](solve::Adjustment const& a, std::size_t i) {
    auto const& o = net.observations()[i];
    double const off = std::abs(a.residual[static_cast<Eigen::Index>(i)]);
    if (!o.angular()) return off;
    auto const j = static_cast<Eigen::Index>(net.stations()[o.station].parameter);
    return off * (net.point_position(a.x, o.point) - a.x.segment<3>(j)).norm();
  };
  bool back = false;
  for (std::size_t i : start.set_aside) {
    // Before snooping only the gross stay out: snooping judges the rest with the others.
    bool const keep_out =
        only_gross ? off_m(adj, i) > solve::kGrossOffset_m : std::abs(tested(adj, i).w) > critical;
    if (keep_out) continue;
    factor[static_cast<Eigen::Index>(i)] = 1.0;
    back = true;
  }
  if (back) {
    solve::Adjustment again = solve::adjust(net, adj.x, options, factor);
    if (again.summary.usable()) adj = std::move(again);
  }
  for (std::size_t i : start.set_aside)
    if (adj.factor[static_cast<Eigen::Index>(i)] == 0.0) result.set_aside.push_back(tested(adj, i));
  return adj;
}

// Sensors whose external reliability (Eq. M39) is computed in one pass over the observations:
// their rows of Q are stacked so that each observation's few Jacobian columns update all of
// them with contiguous vector operations.
constexpr std::size_t kSensorBatch = 16;
// An uncontrolled observation concerns a sensor when one sigma of it moves the sensor by more
// than a nanometre: far below any printed digit, far above rounding in Q a_iᵀ.
constexpr double kUncontrolledShift_m = 1e-9;

// From this many observations the variance components run beside the tests (measured: the seed
// paper's 57 took 248 µs a solve with a thread, 220 µs without; 7 500 gain ~15 %).
constexpr std::size_t kParallelComponentsFrom = 1000;

void compute_sensors(Result& result) {
  model::Network const& net = result.network;
  solve::Adjustment const& adj = result.adjustment;
  Survey const& survey = result.survey;
  result.imu_R_marker = rotation_from_rpy(survey.imu.rpy_rad).transpose();  // Eq. M2: marker_R_imu = Rz·Ry·Rx
  result.imu_R_vehicle = imu_R_vehicle(survey.imu);                         // Eq. M57
  std::vector<Sensor> sensors = survey.sensors;
  if (sensors.empty()) {
    for (Target const& t : survey.targets)
      sensors.push_back({t.name, t.name, Eigen::Vector3d::Zero(), t.where, SensorType::other, std::nullopt});
  }
  result.sensors.resize(sensors.size());
  for (std::size_t k = 0; k < sensors.size(); ++k) {
    Sensor const& sensor = sensors[k];
    SensorResult& s = result.sensors[k];
    s.name = sensor.name;
    auto const p = net.find_point(sensor.point);
    if (!p)
      throw InputError(sensor.where, fmt::format("sensor {}: unknown point '{}'", sensor.name, sensor.point));
    s.point = *p;
    // Eq. M37.
    s.type = sensor.type;
    s.prism_lever_arm_imu_m = result.imu_R_marker * (net.point_position(adj.x, *p) - survey.imu.origin_m);
    s.lever_arm_imu_m = s.prism_lever_arm_imu_m + sensor.offset_imu_m;
    if (sensor.antenna) {
      // Eqs. M37a, M58: the offset along the antenna's own axes, which the vehicle defines.
      s.apc_lever_arm_imu_m =
          s.lever_arm_imu_m + result.imu_R_vehicle * pco_vehicle_m(*sensor.antenna, survey.frame);
    }
    if (auto const q = net.points()[*p].parameter_block) {
      Eigen::Matrix3d const cov_marker = adj.covariance->block(*q, *q);
      Eigen::Matrix3d const cov =
          result.imu_R_marker * cov_marker * result.imu_R_marker.transpose();  // Eq. M38
      s.cov_apriori_imu = 0.5 * (cov + cov.transpose());  // symmetric to the last digit, as printed
    }
  }

  // Eq. M39: a blunder ∇_i in observation i moves x by Qxx a_iᵀ p_i ∇_i; per sensor, Q(q, :) a_iᵀ.
  std::vector<std::vector<std::size_t>> batches;  // sensors with a parameter block
  for (std::size_t k = 0; k < sensors.size(); ++k) {
    if (!net.points()[result.sensors[k].point].parameter_block) continue;
    if (batches.empty() || batches.back().size() == kSensorBatch) batches.emplace_back();
    batches.back().push_back(k);
  }
  // Each batch writes only its own sensors' results, from its own rows of Q: the batches run on
  // the machine's cores, with the same numbers for any number of them.
  auto one_batch = [&](std::vector<std::size_t> const& batch) {
    auto const n = static_cast<Eigen::Index>(batch.size());
    std::vector<std::size_t> blocks;
    blocks.reserve(batch.size());
    for (std::size_t k : batch) blocks.push_back(*net.points()[result.sensors[k].point].parameter_block);
    // Q(q, :) of each sensor, stacked component by component (all x rows, then y, then z), so
    // that the squared lengths of a shift are three contiguous vectors' squares.
    Eigen::MatrixXd Q_batch(3 * n, static_cast<Eigen::Index>(net.parameter_count()));
    {
      Eigen::MatrixXd const stacked = adj.covariance->rows_of(blocks);
      for (Eigen::Index b = 0; b < n; ++b)
        for (Eigen::Index c = 0; c < 3; ++c) Q_batch.row(c * n + b) = stacked.row(3 * b + c);
    }
    std::vector<double> largest2(batch.size(), -1.0);  // squared lengths
    Eigen::VectorXd length2(n);
    // Consecutive observation blocks that touch the same parameter blocks (a pointing's distance,
    // direction and zenith angle) are moved together: Σ_k Q(q, block k) J_kᵀ for all their rows.
    constexpr int kGroupRows = 8;
    Eigen::MatrixXd moved(Q_batch.rows(), kGroupRows);
    std::array<Eigen::Matrix<double, kGroupRows, model::kMaxBlockDim>, model::kMaxTouched> coef;
    std::array<std::size_t, kGroupRows> row_of{};
    auto const same_blocks = [&](model::ObservationBlock const& a, model::ObservationBlock const& b) {
      return a.touched == b.touched && a.parameter_blocks == b.parameter_blocks;
    };
    for (std::size_t ob = 0; ob < net.blocks().size();) {
      auto const& first = net.blocks()[ob];
      int rows = 0;
      std::size_t next = ob;
      for (; next < net.blocks().size() && same_blocks(net.blocks()[next], first) &&
             rows + net.blocks()[next].rows <= kGroupRows;
           ++next) {
        auto const& block = net.blocks()[next];
        for (int r = 0; r < block.rows; ++r) {
          std::size_t const i = block.first_row + static_cast<std::size_t>(r);
          auto const& t = result.tests[i];
          if (t.control != stats::Control::uncontrolled && !t.mdb) continue;
          for (int k = 0; k < block.touched; ++k) {
            auto const& Jk = adj.linearization->J[next][static_cast<std::size_t>(k)];
            coef[static_cast<std::size_t>(k)].row(rows).head(Jk.cols()) = Jk.row(r);
          }
          row_of[static_cast<std::size_t>(rows++)] = i;
        }
      }
      ob = next;
      if (rows == 0) continue;
      auto G = moved.leftCols(rows);
      G.setZero();
      for (int k = 0; k < first.touched; ++k) {  // column axpys: contiguous, vectorized
        auto const& pb = net.parameter_blocks()[first.parameter_blocks[static_cast<std::size_t>(k)]];
        std::array<std::ptrdiff_t, model::kMaxBlockDim> cols{};
        for (int c = 0; c < pb.dim; ++c)
          cols[static_cast<std::size_t>(c)] = static_cast<std::ptrdiff_t>(pb.offset) + c;
        auto const& C = coef[static_cast<std::size_t>(k)];
        solve::add_column_combination({Q_batch.data(), Q_batch.rows(), Q_batch.rows()}, cols.data(), pb.dim,
                                      C.data(), 1, C.rows(), rows, G.data(), moved.rows());
      }
      for (int r = 0; r < rows; ++r) {
        std::size_t const i = row_of[static_cast<std::size_t>(r)];
        auto const& t = result.tests[i];
        auto const ii = static_cast<Eigen::Index>(i);
        // The rotation to the IMU frame keeps lengths: the largest shift is found in the marker
        // frame, and only the winner is rotated.
        bool const uncontrolled = t.control == stats::Control::uncontrolled;
        double const scale = adj.weight[ii] * (uncontrolled ? adj.sigma[ii] : *t.mdb);
        auto const g = G.col(r);
        length2 =
            (g.head(n).array().square() + g.segment(n, n).array().square() + g.tail(n).array().square()) *
            (scale * scale);
        for (Eigen::Index b = 0; b < n; ++b) {
          if (uncontrolled) {
            if (length2[b] > kUncontrolledShift_m * kUncontrolledShift_m)
              result.sensors[batch[static_cast<std::size_t>(b)]].uncontrolled_observations.push_back(i);
            continue;
          }
          if (length2[b] > largest2[static_cast<std::size_t>(b)]) {
            SensorResult& s = result.sensors[batch[static_cast<std::size_t>(b)]];
            largest2[static_cast<std::size_t>(b)] = length2[b];
            Eigen::Vector3d const shift(g[b], g[n + b], g[2 * n + b]);
            s.mdb_effect_imu_m = (result.imu_R_marker * shift * scale).cwiseAbs();
            s.mdb_effect_observation = i;
          }
        }
      }
    }
  };
  std::size_t const workers =
      std::min<std::size_t>(batches.size(), std::max(1U, std::thread::hardware_concurrency()));
  std::vector<std::exception_ptr> failed(workers);
  auto work = [&](std::size_t w) {
    try {
      for (std::size_t b = w; b < batches.size(); b += workers) one_batch(batches[b]);
    } catch (...) {  // an exception must not leave a thread (std::terminate): rethrown below
      failed[w] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> pool;
    for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
    if (workers > 0) work(0);
  }
  for (auto const& e : failed)
    if (e) std::rethrow_exception(e);
  for (SensorResult& s : result.sensors) {
    Eigen::Matrix3d const cov = s.cov_apriori_imu * result.variance_factor();
    s.region = stats::confidence_region(cov, survey.options.confidence,
                                        result.sigma0 ? std::optional(result.adjustment.dof) : std::nullopt);
    Eigen::Matrix3d const marker = result.imu_R_marker.transpose() * cov * result.imu_R_marker;
    s.plan_marker = stats::standard_ellipse(marker.topLeftCorner<2, 2>());
    Eigen::Matrix2d side;
    side << marker(0, 0), marker(0, 2), marker(2, 0), marker(2, 2);
    s.side_marker = stats::standard_ellipse(side);
  }
}

// A free tilt known to worse than this (3 degrees) from the markers alone is too weak to linearize.
constexpr double kWeakTilt_rad = 0.05;

using Owner = model::ParameterInfo::Owner;
using OwnerKey = std::pair<Owner, std::size_t>;
// At most this many undetermined stations or points are named one by one; the rest are counted.
constexpr std::size_t kNamedOwners = 5;

// Undetermined owners as findings. What is undetermined comes from the caller (the null space,
// Eq. M19, or the counts, Eq. M19b); one pass over the observations adds why (markers seen,
// what the point was observed by).
std::vector<Finding> undetermined_findings(
    model::Network const& net,
    std::vector<std::pair<OwnerKey, std::vector<int>>>
        owners) {  // NOLINT(performance-unnecessary-value-param): `owners` is sorted in place

  struct PointCounts {
    double directions = 0, zeniths = 0, distances = 0, stations = 0;
    std::optional<std::size_t> last_station;  // observations come station by station
  };
  std::vector<std::vector<Eigen::Vector3d>> markers_seen(net.stations().size());
  std::vector<PointCounts> counts(net.points().size());
  for (auto const& o : net.observations()) {
    if (!o.polar()) continue;
    if (o.kind == model::ObservationKind::direction &&
        net.points()[o.point].role != model::Point::Role::target) {
      auto& seen = markers_seen[o.station];
      Eigen::Vector3d const m = net.points()[o.point].xyz_m;
      if (std::none_of(seen.begin(), seen.end(), [&](auto const& q) { return (q - m).norm() < 1e-6; }))
        seen.push_back(m);
    }
    PointCounts& c = counts[o.point];
    c.directions += o.kind == model::ObservationKind::direction;
    c.zeniths += o.kind == model::ObservationKind::zenith && o.axis == 0;  // a vertical sight's x (M7c)
    c.distances += o.kind == model::ObservationKind::distance || o.kind == model::ObservationKind::hdist ||
                   o.kind == model::ObservationKind::dh;
    if (c.last_station != o.station) ++c.stations, c.last_station = o.station;
  }
  std::vector<Finding> out;
  std::size_t stations = 0, points = 0;
  for (auto& [key, components] : owners) {
    std::sort(components.begin(), components.end());
    auto const [owner, index] = key;
    Finding f{FindingKind::undetermined, Finding::Subject::tilt, index, components, {}, {}, {}, {}};
    if (owner == Owner::station) {
      if (++stations > kNamedOwners) continue;
      f.subject = Finding::Subject::station;
      f.values = {{"markers_seen", static_cast<double>(markers_seen[index].size())}};
      // Markers on one line leave the station free to turn about it: say which line.
      auto const& seen = markers_seen[index];
      if (seen.size() >= 2) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (auto const& m : seen) mean += m;
        mean /= static_cast<double>(seen.size());
        Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
        for (auto const& m : seen) scatter += (m - mean) * (m - mean).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> const eig(scatter);
        // On a line when the spread across it is below 1 % of the spread along it.
        bool const line = eig.eigenvalues()[1] <= 1e-4 * eig.eigenvalues()[2];
        f.values.emplace_back("markers_on_a_line", line ? 1.0 : 0.0);
        if (line) {
          // Within 1° of the vertical (the marker frame's z).
          f.values.emplace_back("line_vertical",
                                std::abs(eig.eigenvectors().col(2).z()) > std::cos(kPi / 180.0) ? 1.0 : 0.0);
        }
      }
    } else if (owner == Owner::point) {
      if (++points > kNamedOwners) continue;
      PointCounts const& c = counts[index];
      f.subject = Finding::Subject::point;
      f.values = {{"directions", c.directions},
                  {"zeniths", c.zeniths},
                  {"distances", c.distances},
                  {"stations", c.stations}};
    }
    out.push_back(std::move(f));
  }
  if (stations > kNamedOwners)
    out.push_back({FindingKind::undetermined,
                   Finding::Subject::more_stations,
                   stations - kNamedOwners,
                   {},
                   {},
                   {},
                   {},
                   {}});
  if (points > kNamedOwners)
    out.push_back({FindingKind::undetermined,
                   Finding::Subject::more_points,
                   points - kNamedOwners,
                   {},
                   {},
                   {},
                   {},
                   {}});
  return out;
}

// Why there is no usable solution. For a rank defect, the null space of the normal matrix says
// *what* is undetermined (Eq. M19); otherwise the adjustment's own message.
std::vector<Finding> failure_findings(model::Network const& net, solve::Summary const& summary,
                                      std::vector<Finding> const& hints) {
  std::vector<Finding> out;
  if (summary.termination == solve::Termination::too_large) {
    out.push_back({FindingKind::too_large, Finding::Subject::none, 0, {}, {}, {}, summary.message, {}});
  } else if (summary.termination != solve::Termination::rank_deficient) {
    out.push_back({FindingKind::not_converged, Finding::Subject::none, 0, {}, {}, {}, summary.message, {}});
  } else {
    std::vector<std::pair<OwnerKey, std::vector<int>>> owners;
    for (auto const& set : summary.undetermined_sets) {
      for (std::size_t j : set) {
        auto const& info = net.parameters()[j];
        auto const key = std::make_pair(info.owner, info.index);
        auto it = std::find_if(owners.begin(), owners.end(), [&](auto const& o) { return o.first == key; });
        if (it == owners.end()) it = owners.insert(owners.end(), {key, {}});
        if (std::find(it->second.begin(), it->second.end(), info.component) == it->second.end())
          it->second.push_back(info.component);
      }
    }
    out = undetermined_findings(net, std::move(owners));
  }
  out.insert(out.end(), hints.begin(), hints.end());
  return out;
}

// Why a free-tilt adjustment may not converge: markers close to one line leave the roll about it
// determined only by their small offsets from the line. With distance σ_D, n markers and an RMS
// offset e, the roll is known to about σ_D / (e·sqrt(n)) (Eq. M25''); beyond a few degrees the
// linearization is meaningless and the iteration wanders.
std::optional<Finding> weak_tilt(Survey const& survey) {
  if (survey.tilt.mode != Tilt::Mode::free || survey.markers.size() < 2) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (Marker const& m : survey.markers) mean += m.xyz_m;
  mean /= static_cast<double>(survey.markers.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (Marker const& m : survey.markers) scatter += (m.xyz_m - mean) * (m.xyz_m - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> const eig(scatter /
                                                           static_cast<double>(survey.markers.size()));
  double const offset_m = std::sqrt(std::max(eig.eigenvalues()[1], 0.0));  // RMS distance from the best line
  double const sigma_m = std::max(survey.instrument.distance_m.value_or(1e-3), 1e-4);
  double const roll_sd_rad =
      sigma_m / (std::max(offset_m, 1e-9) * std::sqrt(static_cast<double>(survey.markers.size())));
  if (roll_sd_rad < kWeakTilt_rad) return std::nullopt;
  return Finding{FindingKind::weak_tilt,
                 Finding::Subject::tilt,
                 0,
                 {0, 1},
                 {},
                 {{"offset_m", offset_m}, {"sigma_m", sigma_m}, {"roll_sd_rad", roll_sd_rad}},
                 {},
                 {}};
}

// Counts before any numerics (Eq. M19b): a station's four parameters appear only in its own
// observations and its orientation only in its directions; a point's three only in the
// observations of it. Fewer than that is a defect no adjustment can mend, found in O(n), so that
// a hopeless file (200 000 one-row stations) is refused at once.
std::vector<std::pair<OwnerKey, std::vector<int>>> counted_defects(model::Network const& net) {
  std::vector<int> station_rows(net.stations().size(), 0), station_directions(net.stations().size(), 0);
  std::vector<int> point_rows(net.points().size(), 0);
  for (auto const& o : net.observations()) {
    if (o.polar()) {
      ++station_rows[o.station];
      station_directions[o.station] += o.kind == model::ObservationKind::direction;
    }
    if (o.kind != model::ObservationKind::tilt) ++point_rows[o.point];
  }
  std::vector<std::pair<OwnerKey, std::vector<int>>> out;
  for (std::size_t s = 0; s < net.stations().size(); ++s) {
    if (station_rows[s] < 4) {
      out.push_back({{Owner::station, s}, {0, 1, 2, 3}});
    } else if (station_directions[s] == 0) {
      out.push_back({{Owner::station, s}, {3}});
    }
  }
  for (std::size_t p = 0; p < net.points().size(); ++p) {
    if (net.points()[p].parameter && point_rows[p] < 3) out.push_back({{Owner::point, p}, {0, 1, 2}});
  }
  return out;
}

// Findings on what the tests cannot see (Eq. M34) and on too many failing tests.
void reliability_findings(Result& result) {
  model::Network const& net = result.network;
  std::vector<std::vector<std::size_t>> uncontrolled(net.points().size());
  std::vector<std::size_t> poorly;
  for (std::size_t i = 0; i < result.tests.size(); ++i) {
    auto const& o = net.observations()[i];
    if (result.tests[i].control == stats::Control::uncontrolled && o.polar())
      uncontrolled[o.point].push_back(i);
    if (result.tests[i].control == stats::Control::poorly_controlled) poorly.push_back(i);
  }
  for (std::size_t p = 0; p < net.points().size(); ++p) {
    if (!uncontrolled[p].empty())
      result.findings.push_back(
          {FindingKind::uncontrolled, Finding::Subject::point, p, {}, uncontrolled[p], {}, {}, {}});
  }
  if (!poorly.empty())
    result.findings.push_back(
        {FindingKind::poorly_controlled, Finding::Subject::none, 0, {}, poorly, {}, {}, {}});
}

// The suspects listed, and the blunder findings among them.
constexpr std::size_t kMaxSuspects = 10;
constexpr std::size_t kMaxBlunderFindings = 3;
// Flagged observations that the greedy ranking (Eq. M51') considers: its cost grows with their
// square; a survey with more flags than this has a model error, not blunders.
constexpr std::size_t kSuspectCandidates = 50;

// Order of the warnings: what explains most first (a model error explains many flags at once,
// a blunder one), then what the tests cannot see.
int priority(FindingKind kind) {
  switch (kind) {
    case FindingKind::prism_constant:
    case FindingKind::tilt_sign:
      return 0;
    case FindingKind::blunder:
      return 1;
    case FindingKind::not_settled:
    case FindingKind::snooping_stopped:
    case FindingKind::robust_disagrees:
      return 2;
    case FindingKind::many_outliers:
    case FindingKind::sigma_realism:
      return 3;
    case FindingKind::uncontrolled:
    case FindingKind::poor_geometry:
      return 4;
    default:
      return 5;
  }
}

// Suspects and model errors (Eqs. M51, M52). `least_squares` is the adjustment of every
// observation with its a priori weight: where a constant error or a sign shows whole, and where
// a robust estimator's down-weighted observation was tested with full weight.
void diagnose(Result& result, solve::Adjustment const& least_squares, stats::TestingOptions const& testing) {
  model::Network const& net = result.network;
  bool const same = !result.robust.used && result.snooping.empty();
  std::vector<stats::ObservationTest> const ls_tests =
      same ? result.tests : stats::test_observations(least_squares, testing);
  // The flagged observations' single extensions, shared by the model-error and the suspects'
  // rankings where both read the least-squares adjustment.
  stats::SingleExtensions ls_singles(net, least_squares);
  std::vector<Finding> model_errors = stats::model_error_findings(ls_singles, ls_tests, testing.alpha);

  // What the final tests still flag, most significant first: removing the observation with the
  // largest |w| lowers vᵀPv most (by w²).
  std::vector<std::pair<double, std::size_t>> flagged;
  for (std::size_t i = 0; i < result.tests.size(); ++i) {
    auto const& t = result.tests[i];
    if (!t.outlier || t.control == stats::Control::excluded) continue;
    double const size = result.robust.used ? std::abs(result.robust.normalized[static_cast<Eigen::Index>(i)])
                                           : std::abs(t.w.value_or(0.0));
    flagged.emplace_back(size, i);
  }
  std::sort(flagged.begin(), flagged.end(), [](auto const& a, auto const& b) { return a.first > b.first; });
  if (result.robust.used) {
    // What the robust estimator down-weighted, and what least squares flags, ranked where each was
    // tested with full weight: a good observation that a blunder dragged below the robust
    // threshold drops out once the blunder is accounted for.
    std::vector<std::pair<double, std::size_t>> pool;
    for (std::size_t i = 0; i < ls_tests.size(); ++i) {
      bool const robust_flag = result.tests[i].outlier && result.tests[i].control != stats::Control::excluded;
      if (ls_tests[i].w && ls_tests[i].control != stats::Control::excluded &&
          (ls_tests[i].outlier || robust_flag))
        pool.emplace_back(std::abs(*ls_tests[i].w), i);
    }
    std::sort(pool.begin(), pool.end(), [](auto const& a, auto const& b) { return a.first > b.first; });
    std::vector<std::size_t> candidates;
    for (auto const& [size, i] : pool) {
      if (candidates.size() < kSuspectCandidates) candidates.push_back(i);
    }
    result.suspects = stats::rank_suspects(ls_singles, ls_tests, candidates, stats::w_critical(testing.alpha),
                                           kMaxSuspects);
    // Reliability is the design's at the a priori weights: a down-weighted observation's own
    // weight (1e-10) would give it an MDB of kilometres.
    for (std::size_t i = 0; i < ls_tests.size(); ++i) result.tests[i].mdb = ls_tests[i].mdb;
    // Rejected (weight below a tenth) but no suspect: the estimator may have thrown out good data.
    constexpr double kRejected = 0.1;
    Finding f;
    f.kind = FindingKind::robust_disagrees;
    for (std::size_t i = 0; i < ls_tests.size(); ++i) {
      double const factor = result.adjustment.factor[static_cast<Eigen::Index>(i)];
      bool const suspected = std::any_of(result.suspects.begin(), result.suspects.end(),
                                         [&](stats::Suspect const& s) { return s.observation == i; });
      if (factor > 0.0 && factor < kRejected && !suspected) f.observations.push_back(i);
    }
    if (!f.observations.empty()) result.findings.push_back(std::move(f));
  } else if (result.suspects.size() < kMaxSuspects) {
    std::vector<std::size_t> candidates;
    for (auto const& [size, i] : flagged) {
      if (candidates.size() < kSuspectCandidates) candidates.push_back(i);
    }
    // Without snooping or reweighting the final adjustment is the least-squares one.
    std::optional<stats::SingleExtensions> final_singles;
    if (!same) final_singles.emplace(net, result.adjustment);
    for (stats::Suspect& s :
         stats::rank_suspects(same ? ls_singles : *final_singles, result.tests, candidates,
                              stats::w_critical(testing.alpha), kMaxSuspects - result.suspects.size()))
      result.suspects.push_back(std::move(s));
  }

  // A suspect that a model error explains is not reported as a blunder of its own.
  auto explained = [&](std::size_t i) {
    for (Finding const& f : model_errors)
      if (std::find(f.observations.begin(), f.observations.end(), i) != f.observations.end()) return true;
    return false;
  };
  std::vector<Finding> blunders;
  for (stats::Suspect const& s : result.suspects) {
    if (blunders.size() >= kMaxBlunderFindings) break;
    if (explained(s.observation)) continue;
    Finding f;
    f.kind = FindingKind::blunder;
    f.observations = {s.observation};
    f.observations.insert(f.observations.end(), s.confounded_with.begin(), s.confounded_with.end());
    f.values = {{"w", s.w},
                {"estimate", s.estimate},
                {"estimate_sd", s.estimate_sd},
                {"removed", s.removed ? 1.0 : 0.0},
                {"rank", static_cast<double>(blunders.size() + 1)}};
    blunders.push_back(std::move(f));
  }
  result.findings.insert(result.findings.begin(), blunders.begin(), blunders.end());

  // Many flags from one blunder smeared over its neighbours, or from one constant, are explained;
  // many independent explanations (the ranking's limit, or a tenth of the tests) are a model error.
  std::size_t flagged_count = 0, testable = 0;
  for (auto const& t : result.tests) {
    if (t.control == stats::Control::excluded || !t.w) continue;
    ++testable;
    if (t.outlier) ++flagged_count;
  }
  flagged_count += result.snooping.size();
  std::size_t const tested = testable + result.snooping.size();
  std::size_t const explanations = result.suspects.size() + model_errors.size();
  if (testable > 0 && 10 * flagged_count > tested &&
      (result.suspects.size() >= kMaxSuspects || 10 * explanations > tested)) {
    Finding f;
    f.kind = FindingKind::many_outliers;
    f.values = {{"flagged", static_cast<double>(flagged_count)},
                {"tested", static_cast<double>(tested)},
                {"explanations", static_cast<double>(explanations)}};
    result.findings.push_back(std::move(f));
  }
  result.findings.insert(result.findings.begin(), model_errors.begin(), model_errors.end());
}

// A group's variance factor that fails its test (Eq. M47').
void realism_findings(Result& result, double alpha) {
  for (auto const& c : result.variance_components) {
    if (!c.factor || c.realistic) continue;
    Finding f;
    f.kind = FindingKind::sigma_realism;
    f.group = c.group;
    f.values = {{"factor", *c.factor},
                {"lower", c.lower},
                {"upper", c.upper},
                {"redundancy", c.redundancy},
                {"sigma_scale", std::sqrt(*c.factor)},
                {"alpha", alpha}};
    result.findings.push_back(std::move(f));
  }
}

}  // namespace

// A solve in progress: the result in a place of its own (the variance components read its
// network and adjustment while the caller reads the rest), and the components' estimation.
struct SolveInProgress::State {
  explicit State(Result r) : result(std::move(r)) {}
  Result result;
  // Destroyed before `result` (members in reverse order): waits for a running estimation.
  std::future<std::vector<stats::VarianceComponent>> components;
  bool ran_to_the_end = false;  // the findings are ordered once complete (not after a failure)
  std::once_flag completed;
  std::exception_ptr failed;
};

namespace {

// Declared targets that no row observes and no sensor sits on: left out of the adjustment, each
// with a finding, instead of leaving the whole survey undetermined (exit 3).
std::vector<Finding> leave_out_unobserved_targets(Survey& survey) {
  std::set<std::string> needed;
  for (Setup const& st : survey.stations)
    for (Pointing const& p : st.pointings) needed.insert(p.target);
  for (Sensor const& s : survey.sensors) needed.insert(s.point);
  if (survey.sensors.empty()) return {};  // every target is then reported as a sensor of its own
  std::vector<Finding> left_out;
  std::erase_if(survey.targets, [&](Target const& t) {
    if (needed.count(t.name) > 0) return false;
    Finding f;
    f.kind = FindingKind::left_out;
    f.message = fmt::format(
        "target {} ({}) is observed from no station and carries no sensor: left out of the "
        "adjustment; observe it, or remove it from targets",
        printable(t.name, 40), t.where.str());
    left_out.push_back(std::move(f));
    return true;
  });
  return left_out;
}

// The whole job; `plan`: the observations are exact values from the planned geometry (Eq. M54),
// so only the a priori quantities (σ0 = 1) mean anything.
std::unique_ptr<SolveInProgress::State> run(Survey survey_in, bool plan) {
  std::vector<Finding> left_out = leave_out_unobserved_targets(survey_in);
  model::Network network = model::Network::from_survey(survey_in);
  auto state = std::make_unique<SolveInProgress::State>(
      Result{std::move(survey_in), std::move(network), {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}});
  Result& result = state->result;
  result.planned = plan;
  result.findings = std::move(left_out);
  Survey const& survey = result.survey;
  Options const& options = survey.options;
  solve::SolveOptions const solve_opts = solve_options(options);
  stats::TestingOptions const testing{options.alpha_global, options.alpha, options.power};
  if (auto defects = counted_defects(result.network); !defects.empty()) {
    result.adjustment.summary.termination = solve::Termination::rank_deficient;
    result.adjustment.summary.message =
        "the observations cannot determine every unknown: some have fewer observations than unknowns";
    result.problems = undetermined_findings(result.network, std::move(defects));
    result.adjustment.active = static_cast<Eigen::Index>(result.network.observations().size());
    result.adjustment.dof =
        result.adjustment.active - static_cast<Eigen::Index>(result.network.parameter_count());
    return state;
  }

  // Two starts when the file gives approximations: as given, and the closed form alone. The one
  // with the smaller weighted sum of squares starts the iteration, so that a bad approximation
  // (tens of metres, 90° off) cannot trap it in a far minimum (Eq. M26').
  solve::InitialValues start = solve::initial_values(result.network, true);
  bool closed_form_started = false;  // the start ignores the file's approximations
  bool const approximations_given =
      std::any_of(
          result.network.points().begin(), result.network.points().end(),
          [](model::Point const& p) { return p.role == model::Point::Role::target && p.has_approx; }) ||
      std::any_of(result.network.stations().begin(), result.network.stations().end(),
                  [](model::Station const& st) { return st.approx_m.has_value(); });
  if (approximations_given) {  // else the closed form is the only start
    solve::InitialValues const closed_form = solve::initial_values(result.network, false);
    auto cost = [&](Eigen::VectorXd const& x) {
      model::Linearization const lin = result.network.evaluate(x);
      Eigen::VectorXd const v = result.network.residuals(lin.computed).cwiseQuotient(lin.sigma);
      return v.squaredNorm();
    };
    bool const closed_form_better = closed_form.complete() == start.complete()
                                        ? cost(closed_form.x) < cost(start.x)
                                        : closed_form.complete();
    if (closed_form_better) start = closed_form;
    closed_form_started = closed_form_better;
  }
  solve::Adjustment adj = solve::adjust(result.network, start.x, solve_opts);
  // Screened when it failed; and always before snooping, which asks for removals: a gross row
  // that the adjustment absorbed (a target seen from two stations) made snooping take out the
  // good rows around it and keep the gross one.
  bool const failed = !adj.summary.usable() &&
                      adj.summary.termination != solve::Termination::rank_deficient &&
                      adj.summary.termination != solve::Termination::too_large;
  if (failed || (adj.summary.usable() && options.estimator == Estimator::snooping))
    adj = screened_adjustment(result, std::move(adj), !closed_form_started, !failed, solve_opts, testing);
  if (!adj.summary.usable()) {
    result.adjustment = std::move(adj);
    std::vector<Finding> hints = start.problems;
    if (auto const weak = weak_tilt(survey);
        weak && !result.adjustment.summary.usable() &&
        result.adjustment.summary.termination != solve::Termination::rank_deficient)
      hints.insert(hints.begin(), *weak);
    result.problems = failure_findings(result.network, result.adjustment.summary, hints);
    return state;
  }
  // The least-squares adjustment, kept for the diagnosis when snooping or reweighting replaces it.
  std::optional<solve::Adjustment> replaced_least_squares;
  if (adj.summary.usable() && options.estimator != Estimator::lsq) {
    replaced_least_squares = adj;
    if (options.estimator == Estimator::snooping) {
      adj = snoop(result, std::move(adj), solve_opts, testing);
    } else {
      double const k = options.estimator == Estimator::huber ? options.huber_k : options.danish_k;
      adj = stats::robust_adjust(result.network, adj, solve_opts, options.estimator, k, result.robust);
    }
  }
  result.adjustment = std::move(adj);
  if (!result.adjustment.summary.usable()) {
    result.problems = failure_findings(result.network, result.adjustment.summary, {});
    return state;
  }

  solve::Adjustment const& a = result.adjustment;
  if (!plan) {
    result.sigma0 = stats::sigma0_posterior(a.vtpv, a.dof);
    result.global = stats::global_test(a.vtpv, a.dof, options.alpha_global);
  }
  result.tests = stats::test_observations(a, testing);
  // The variance components (M46) read only the model and the final adjustment, as the
  // diagnosis does, and start from the tests' redundancy numbers: in a large survey they run on
  // a second core meanwhile, and their findings join after. A thread's start costs more than it
  // saves below kParallelComponentsFrom. They outlive this function (see SolveInProgress): they
  // read the result's own network and adjustment, which nothing changes from here on, and copies.
  if (a.dof > 0 && !plan) {
    bool const parallel = result.network.observations().size() >= kParallelComponentsFrom;
    std::vector<double> redundancy;
    redundancy.reserve(result.tests.size());
    for (auto const& t : result.tests) redundancy.push_back(t.redundancy);
    state->components = std::async(
        parallel ? std::launch::async : std::launch::deferred,
        [&network = result.network, &a, solve_opts, alpha = options.alpha_global, r = std::move(redundancy)] {
          return stats::variance_components(network, a, solve_opts, alpha, r);
        });
  }
  if (result.robust.used && result.robust.normalized.size() == a.residual.size()) {
    // A down-weighted observation's own w is small by construction (its weight is); what marks
    // it as an outlier is its robustly standardized residual |ū|/s beyond the critical value.
    double const critical = stats::w_critical(testing.alpha);
    for (std::size_t i = 0; i < result.tests.size(); ++i) {
      if (std::abs(result.robust.normalized[static_cast<Eigen::Index>(i)]) > critical)
        result.tests[i].outlier = true;
    }
  }
  reliability_findings(result);
  for (Finding& f : stats::remedy_findings(result.network, a, result.tests))
    result.findings.push_back(std::move(f));
  diagnose(result, replaced_least_squares ? *replaced_least_squares : result.adjustment, testing);
  if (result.robust.used && !result.robust.converged) {
    Finding f;
    f.kind = FindingKind::not_settled;
    f.message = result.robust.message;
    f.values = {{"iterations", static_cast<double>(result.robust.iterations)},
                {"change", result.robust.steps.empty() ? 0.0 : result.robust.steps.back().max_factor_change}};
    result.findings.push_back(std::move(f));
  }
  compute_sensors(result);  // while the variance components may still run: it reads what they read
  state->ran_to_the_end = true;
  return state;
}

}  // namespace

SolveInProgress::SolveInProgress(std::unique_ptr<State> state) : state_(std::move(state)) {}
SolveInProgress::SolveInProgress(SolveInProgress&&) noexcept = default;
SolveInProgress& SolveInProgress::operator=(SolveInProgress&&) noexcept = default;
SolveInProgress::~SolveInProgress() = default;

Result const& SolveInProgress::result() const { return state_->result; }

Result const& SolveInProgress::complete() {
  State& s = *state_;
  std::call_once(s.completed, [&s] {
    Result& result = s.result;
    try {
      if (s.components.valid()) {
        result.variance_components = s.components.get();
        realism_findings(result, result.survey.options.alpha_global);
      }
    } catch (...) {  // every caller sees it, not only the first
      s.failed = std::current_exception();
      return;
    }
    if (s.ran_to_the_end) {
      std::stable_sort(
          result.findings.begin(), result.findings.end(),
          [](Finding const& x, Finding const& y) { return priority(x.kind) < priority(y.kind); });
    }
  });
  if (s.failed) std::rethrow_exception(s.failed);
  return s.result;
}

Result SolveInProgress::take() && {
  complete();
  return std::move(state_->result);
}

SolveInProgress start_solve(Survey survey) { return SolveInProgress(run(std::move(survey), false)); }

Result solve_survey(Survey survey) { return std::move(start_solve(std::move(survey))).take(); }

namespace {

// Eq. M54: the survey as planned, each pointing's values computed from the planned geometry.
Survey planned(Survey survey) {
  // Eq. M54: every planned pointing gets the exact distance, direction (orientation 0) and zenith
  // angle from the planned station to the planned point, through the planned tilt.
  std::map<std::string, Eigen::Vector3d> where;
  for (Marker const& m : survey.markers) where[m.name] = m.xyz_m;
  for (Target const& t : survey.targets) {
    if (t.approx_m) where[t.name] = *t.approx_m;
  }
  // A free tilt is planned at the values the survey holds (level unless a caller set them).
  double const roll = survey.tilt.mode != Tilt::Mode::level ? survey.tilt.roll_rad : 0.0;
  double const pitch = survey.tilt.mode != Tilt::Mode::level ? survey.tilt.pitch_rad : 0.0;
  Eigen::Matrix3d const R = level_R_marker(survey.frame, roll, pitch);
  for (Setup& setup : survey.stations) {
    if (!setup.approx_m)
      throw InputError(setup.where,
                       fmt::format("plan: station {} has no position; a plan needs each station's "
                                   "planned position, `approx: [x, y, z]` in metres (marker frame)",
                                   setup.name));
    for (Pointing& p : setup.pointings) {
      auto const it = where.find(p.target);
      if (it == where.end()) {
        bool const target = std::any_of(survey.targets.begin(), survey.targets.end(),
                                        [&](Target const& t) { return t.name == p.target; });
        throw InputError(p.where, target
                                      ? fmt::format("plan: target {} has no coordinates; a plan needs its "
                                                    "planned position (`{}: [x, y, z]` under targets)",
                                                    p.target, p.target)
                                      : fmt::format("plan: '{}' is neither a marker nor a target", p.target));
      }
      Eigen::Vector3d const d = R * (it->second - *setup.approx_m);
      // Below the closest focus of any total station (about 1 m; 1 mm here) a sight is no sight:
      // a station planned on its point gave a "vertical sight" with redundancy 1.
      constexpr double kMinPlannedSight_m = 1e-3;
      if (d.norm() < kMinPlannedSight_m)
        throw InputError(p.where,
                         fmt::format("plan: station {} stands on {} ({:.1e} m away): a sight needs a "
                                     "distance; move the station's approx",
                                     printable(setup.name, 40), printable(p.target, 40), d.norm()));
      bool const face_two = p.zenith_rad && *p.zenith_rad > kPi;
      // A zenith angle given as 0 or π plans a vertical sight (Eq. M7c): it stays one.
      bool const vertical = p.zenith_rad && (*p.zenith_rad == 0.0 || *p.zenith_rad == kPi);
      bool const all = !p.measured_anything();
      double const zenith = model::zenith_angle(d).value, direction = model::azimuth(d).value;
      if (all || p.distance_m) p.distance_m = model::slant_distance(d).value - p.prism_constant_m;
      if (all || p.direction_rad) p.direction_rad = face_two ? wrap_two_pi(direction + kPi) : direction;
      if ((all || p.zenith_rad) && !vertical) p.zenith_rad = face_two ? 2.0 * kPi - zenith : zenith;
      if (p.hdist_m) p.hdist_m = model::horizontal_distance(d).value;
      if (p.dh_m) p.dh_m = model::height_difference(d).value;
    }
  }
  survey.options.estimator = Estimator::lsq;
  return survey;
}

}  // namespace

Survey planned_survey(Survey survey) { return planned(std::move(survey)); }

SolveInProgress start_plan(Survey survey) { return SolveInProgress(run(planned(std::move(survey)), true)); }

Result plan_survey(Survey survey) { return std::move(start_plan(std::move(survey))).take(); }

}  // namespace leverarm
