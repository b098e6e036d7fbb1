// The observation equations (model/observation_equations.hpp, Eqs. M7a–M7c) and their Jacobians:
// directions, distances and zenith angles, hdist and dh, the plumb offsets of a sight near the
// zenith, and the surveys with targets on or near a station's plumb line that they solve.
#include "leverarm/model/observation_equations.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "support/independent_solver.hpp"
#include "support/numdiff.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// Random level vectors 0.5–20 m long, never within 5° of the vertical (where the horizontal
// direction is undefined).
std::vector<Eigen::Vector3d> random_vectors(std::uint32_t seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  while (static_cast<int>(out.size()) < count) {
    double const length = 0.5 + 19.5 * u(rng), az = 2 * kPi * u(rng),
                 zen = (5.0 + 170.0 * u(rng)) * kPi / 180.0;
    out.emplace_back(length * std::sin(zen) * std::cos(az), length * std::sin(zen) * std::sin(az),
                     -length * std::cos(zen));
  }
  return out;
}

TEST(ObservationEquations, JacobiansMatchCentralDifferences) {
  // h = 1e-5 m on sights ≥ 0.5 m (horizontal ≥ 0.04 m): truncation h²·|f'''| ≤ 1e-10·(1/0.04)³ ≈ 2e-6
  // is the worst case; the bound is relative to the gradient's size, |J| ~ 1/h_dist.
  constexpr double kRelTol = 1e-6;
  for (Eigen::Vector3d const& d : random_vectors(42, 300)) {
    for (auto const& f : {&model::slant_distance, &model::azimuth, &model::zenith_angle}) {
      auto value = [&](Eigen::VectorXd const& x) {
        Eigen::VectorXd out(1);
        out[0] = f(x).value;
        return out;
      };
      Eigen::MatrixXd const numeric = test::central_diff(value, d, 1e-5);
      Eigen::RowVector3d const analytic = f(d).J_value_d;
      // The azimuth wraps at 0/2π; a difference across the cut is not a derivative.
      if (std::abs(numeric(0, 0)) > 1e3 || std::abs(numeric(0, 1)) > 1e3) continue;
      EXPECT_LT((numeric - analytic).norm(), kRelTol * std::max(1.0, analytic.norm()))
          << "d = " << d.transpose();
    }
  }
}

TEST(ObservationEquations, ValuesAreTheGeometricOnes) {
  // A target 3 m ahead (x), 4 m to the right (y) and 12 m below (z down): D = 13.
  Eigen::Vector3d const d(3.0, 4.0, 12.0);
  EXPECT_DOUBLE_EQ(model::slant_distance(d).value, 13.0);
  EXPECT_NEAR(model::azimuth(d).value, std::atan2(4.0, 3.0), 1e-15);  // clockwise from x, seen from above
  EXPECT_NEAR(model::zenith_angle(d).value, kPi - std::atan2(5.0, 12.0), 1e-15);  // below the horizon
}

// The full network Jacobian (stations, points, orientation, tilt) against central differences of
// f(x), over synthetic surveys in both frames with tilt free and a weighted marker.
TEST(Network, JacobianMatchesCentralDifferences) {
  // h = 1e-6 (m or rad), sights 3–12 m: truncation ~h²/D² ≈ 1e-13, rounding ε·|f|/h ≈ 1e-9 for
  // angles of order 2π; 1e-7 leaves two orders of margin.
  constexpr double kTol = 1e-7;
  for (MarkerFrame frame : {MarkerFrame::FRD, MarkerFrame::FLU}) {
    for (std::uint32_t seed = 1; seed <= 5; ++seed) {
      test::SyntheticOptions opt;
      opt.seed = seed;
      opt.stations = 3;
      opt.sensors = 2;
      opt.frame = frame;
      opt.tilt = Tilt::Mode::free;
      opt.roll_rad = 0.02;
      opt.pitch_rad = -0.03;
      test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
      syn.survey.markers[3].sigma_m = Eigen::Vector3d(1e-3, 1e-3, 2e-3);
      model::Network const net = model::Network::from_survey(syn.survey);
      Eigen::VectorXd x = Eigen::VectorXd::Random(static_cast<Eigen::Index>(net.parameter_count()));
      for (std::size_t s = 0; s < net.stations().size(); ++s) {
        x.segment<3>(static_cast<Eigen::Index>(net.stations()[s].parameter)) = syn.station_truth[s];
      }
      x.tail<2>() = Eigen::Vector2d(0.02, -0.03);
      auto f = [&](Eigen::VectorXd const& xx) { return Eigen::VectorXd(net.linearize(xx).computed); };
      Eigen::MatrixXd const numeric = test::central_diff(f, x, 1e-6);
      Eigen::MatrixXd const analytic = net.dense_jacobian(net.linearize(x));
      for (Eigen::Index i = 0; i < numeric.rows(); ++i) {
        if (numeric.row(i).cwiseAbs().maxCoeff() > 1e3) continue;  // a direction across the 0/2π cut
        EXPECT_LT((numeric.row(i) - analytic.row(i)).cwiseAbs().maxCoeff(), kTol) << "row " << i;
      }
    }
  }
}

// The adjustment from the closed-form start with the reduced system held as `storage`.
solve::Adjustment adjust_stored(model::Network const& net, solve::ReducedStorage storage) {
  solve::SolveOptions options;
  options.reduced_storage = storage;
  return solve::adjust(net, solve::initial_values(net).x, options);
}

// A two-station lever-arm survey whose first target is moved to station 0 + `offset_m` and
// observed there exactly (its approximation dropped): from both stations, or from station 0 only.
struct MovedTarget {
  test::SyntheticOptions options;
  test::SyntheticSurvey syn;
  std::string name;
  Eigen::Vector3d truth;
};
MovedTarget target_near_station(std::uint32_t seed, Eigen::Vector3d const& offset_m, bool seen_once) {
  MovedTarget m;
  m.options.seed = seed;
  m.options.stations = 2;
  m.options.sensors = 1;
  m.syn = test::make_synthetic_survey(m.options);
  Survey& s = m.syn.survey;
  m.truth = m.syn.station_truth[0] + offset_m;
  m.name = s.targets[0].name;
  m.syn.truth[m.name] = m.truth;
  s.targets[0].approx_m.reset();
  for (std::size_t st = 0; st < s.stations.size(); ++st) {
    auto& rows = s.stations[st].pointings;
    if (st == 1 && seen_once) std::erase_if(rows, [&](Pointing const& row) { return row.target == m.name; });
    for (Pointing& row : rows) {
      if (row.target != m.name) continue;
      Eigen::Vector3d const polar =
          test::exact_polar(s.frame, 0.0, 0.0, m.syn.station_truth[st], m.syn.orientation_truth[st], m.truth);
      row.distance_m = polar[0];
      row.direction_rad = polar[1];
      row.zenith_rad = polar[2];
    }
  }
  return m;
}

// A target straight above or below a station is determined by its distance and zenith angle
// even though its direction's gradient is 1/h: the rank test must not call it undetermined.
TEST(BlockCore, TargetsArcSecondsFromTheZenithAreSolved) {
  for (double offset_arcsec : {1.0, 10.0, 60.0}) {
    for (double up : {1.0, -1.0}) {
      // Put the sensor 1.5 m above (or below) station 1, offset_arcsec from its vertical.
      double const off = 1.5 * std::tan(offset_arcsec * kArcsecond_rad);
      MovedTarget m = target_near_station(41, Eigen::Vector3d(off * 0.6, off * 0.8, -up * 1.5), false);
      Survey& s = m.syn.survey;
      std::string const& name = m.name;
      Eigen::Vector3d const& truth = m.truth;
      s.options.convergence_m = 1e-10;
      Result const r = solve_survey(s);
      ASSERT_TRUE(r.usable()) << offset_arcsec << "\" " << (up > 0 ? "above" : "below") << ": "
                              << r.adjustment.summary.message;
      auto const p = *r.network.find_point(name);
      // Exact observations: the solution is the truth to rounding (1e-9 m, as the round trips).
      EXPECT_LT((r.network.point_position(r.adjustment.x, p) - truth).norm(), 1e-9) << offset_arcsec;
    }
  }
}

// A zenith angle read as exactly 0 or 180° (Eq. M7c): the target is on the plumb line, its
// direction reading means nothing. Seen from that station alone it is determined by its distance
// and the plumb line; seen from two, the second station's rays add to it.
TEST(BlockCore, TargetsExactlyAtTheZenithOrNadirAreSolved) {
  for (double up : {1.0, -1.0}) {
    for (int seen_by : {1, 2}) {
      SCOPED_TRACE(fmt::format("{}, seen from {} station(s)", up > 0 ? "zenith" : "nadir", seen_by));
      double const height_m = 1.5;
      MovedTarget m =
          target_near_station(43, Eigen::Vector3d(0.0, 0.0, -up * height_m), seen_by == 1);  // FRD
      test::SyntheticOptions const& opt = m.options;
      Survey& s = m.syn.survey;
      std::string const& name = m.name;
      Eigen::Vector3d const& truth = m.truth;
      for (Pointing& row : s.stations[0].pointings) {
        if (row.target != name) continue;
        row.direction_rad = 1.234;  // straight up, any reading will do
        row.zenith_rad = up > 0 ? 0.0 : kPi;
      }
      s.options.convergence_m = 1e-10;
      Result const r = solve_survey(s);
      ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
      model::Network const& net = r.network;
      auto const p = *net.find_point(name);
      // Exact observations: the solution is the truth to rounding (1e-9 m, as the round trips).
      EXPECT_LT((net.point_position(r.adjustment.x, p) - truth).norm(), 1e-9);
      // Two rows per vertical sight, no direction (M7c).
      int vertical = 0, directions = 0;
      for (model::Observation const& o : net.observations()) {
        if (o.polar() && o.point == p && o.station == 0) {
          vertical += o.vertical;
          directions += o.kind == model::ObservationKind::direction;
        }
      }
      EXPECT_EQ(vertical, 2);
      EXPECT_EQ(directions, 0);
      if (seen_by == 1) {
        // Closed form: p = s + (D·f_x, D·f_y, ∓D) with f the plumb offsets, so horizontally
        // Q_p = Q_s + D²σ_z²·I and vertically Q_p = Q_s + σ_D² (σ0 = 1; the rows to the target
        // determine nothing else, so they add no correlation with the station).
        Eigen::Matrix3d const Qp = r.adjustment.Q(*net.points()[p].parameter, 3);
        Eigen::Matrix3d const Qs = r.adjustment.Q(net.stations()[0].parameter, 3);
        double const sz = opt.sigma_angle_rad * height_m, sd = opt.sigma_distance_m;
        // Relative to the smallest term: rounding of a well-conditioned inverse, ~1e-12.
        constexpr double kClosedForm = 1e-9;
        EXPECT_NEAR(Qp(0, 0) - Qs(0, 0), sz * sz, kClosedForm * sz * sz);
        EXPECT_NEAR(Qp(1, 1) - Qs(1, 1), sz * sz, kClosedForm * sz * sz);
        EXPECT_NEAR(Qp(2, 2) - Qs(2, 2), sd * sd, kClosedForm * sd * sd);
      }
    }
  }
}

// A target seen from one station only, a few arc-seconds from its vertical: its three rows are
// absorbed by its three coordinates, so each has redundancy 0 exactly (a closed-form fact: A_p
// is square). The sum of Qxx's blocks cancelled here (its direction's terms are ~1e11 times its
// value) and left r ≈ 2e-5, "poorly controlled" with an MDB of 800″; the point's own form of
// a Q aᵀ (Eq. M29a) keeps it at rounding, on both storages of the reduced system.
TEST(BlockCore, ANearZenithTargetSeenOnceHasNoRedundancy) {
  for (double offset_arcsec : {1.0, 20.0, 60.0}) {
    for (double up : {1.0, -1.0}) {
      SCOPED_TRACE(fmt::format("{}\" {}", offset_arcsec, up > 0 ? "above" : "below"));
      double const off = 4.0 * std::tan(offset_arcsec * kArcsecond_rad);
      MovedTarget const m = target_near_station(47, Eigen::Vector3d(off * 0.6, off * 0.8, -up * 4.0), true);
      std::string const& name = m.name;
      Result const r = solve_survey(m.syn.survey);
      ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
      auto const p = *r.network.find_point(name);
      double total = 0.0;
      for (std::size_t i = 0; i < r.tests.size(); ++i) {
        total += r.tests[i].redundancy;
        model::Observation const& o = r.network.observations()[i];
        if (!o.polar() || o.point != p) continue;
        EXPECT_EQ(r.tests[i].control, stats::Control::uncontrolled) << model::name(o.kind);
        EXPECT_FALSE(r.tests[i].mdb.has_value()) << model::name(o.kind);
      }
      // Σ r_i = f (Eq. M30); each r_i is clamped to [0, 1], so rounding shows at ~1e-12.
      EXPECT_NEAR(total, static_cast<double>(r.adjustment.dof), 1e-9);
      for (auto storage : {solve::ReducedStorage::dense, solve::ReducedStorage::sparse}) {
        solve::Adjustment const a = adjust_stored(r.network, storage);
        ASSERT_TRUE(a.summary.usable()) << a.summary.message;
        for (std::size_t i = 0; i < r.network.observations().size(); ++i) {
          model::Observation const& o = r.network.observations()[i];
          if (!o.polar() || o.point != p) continue;
          double const redundancy =
              1.0 - a.weight[static_cast<Eigen::Index>(i)] * a.covariance->observation(*a.linearization, i);
          // Rounding of the point's own QR and of g = a_loc − a_p K, ε·cond(R_pp) ≈ 1e-10 at 1″:
          // a hundredth of the bound below which a test is not defined (stats::kUncontrolled).
          constexpr double kRoundingOfZero = 1e-8;
          EXPECT_LT(std::abs(redundancy), kRoundingOfZero) << model::name(o.kind);
        }
      }
    }
  }
}

// The plumb offsets' Jacobian (Eq. M7c) against central differences, on the plumb line, near it
// (where the series holds), and far from it (the closed form), above and below.
TEST(BlockCore, PlumbOffsetJacobianMatchesCentralDifferences) {
  // Step 1e-6 m on sights of about 2 m: truncation ≈ step²·|f⁽³⁾|/6 ≈ 1e-13, rounding ε/step ≈ 1e-10.
  constexpr double kJacobianTol = 1e-8;
  constexpr double kStep = 1e-6;
  for (bool up : {true, false}) {
    for (double t : {0.0, 1e-6, 3e-3, 0.0099, 0.0101, 0.3, 2.0}) {
      double const w = 1.7;
      Eigen::Vector3d const d(0.6 * t * w, -0.8 * t * w, up ? -w : w);
      for (int axis = 0; axis < 2; ++axis) {
        model::Linearized const f = model::plumb_offset(d, up, axis);
        Eigen::RowVector3d numeric;
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector3d dp = d, dm = d;
          dp[k] += kStep;
          dm[k] -= kStep;
          numeric[k] = (model::plumb_offset(dp, up, axis).value - model::plumb_offset(dm, up, axis).value) /
                       (2.0 * kStep);
        }
        EXPECT_LT((numeric - f.J_value_d).cwiseAbs().maxCoeff(), kJacobianTol)
            << "t " << t << " axis " << axis;
        // The value is the angle from the pole, atan(t), along the offset's horizontal direction.
        EXPECT_NEAR(f.value, (axis == 0 ? 0.6 : -0.8) * std::atan(t), 1e-15) << t;
      }
    }
  }
}

// A noisy survey with a vertical sight, against the independent solver (its own equations,
// numeric Jacobians, QR): the same minimum.
TEST(BlockCore, VerticalSightEqualsIndependentSolver) {
  test::SyntheticOptions opt;
  opt.seed = 44;
  opt.stations = 2;
  opt.sensors = 1;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  Survey& s = syn.survey;
  std::string const name = s.targets[0].name;
  Eigen::Vector3d const truth = syn.station_truth[0] + Eigen::Vector3d(0.0, 0.0, -1.2);
  s.targets[0].approx_m = truth + Eigen::Vector3d(0.01, -0.02, 0.01);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (std::size_t st = 0; st < s.stations.size(); ++st) {
    for (Pointing& row : s.stations[st].pointings) {
      if (row.target != name) continue;
      Eigen::Vector3d const polar =
          test::exact_polar(s.frame, 0.0, 0.0, syn.station_truth[st], syn.orientation_truth[st], truth);
      row.distance_m = polar[0] + opt.sigma_distance_m * noise(rng);
      row.direction_rad = polar[1] + opt.sigma_angle_rad * noise(rng);
      row.zenith_rad = st == 0 ? 0.0 : polar[2] + opt.sigma_angle_rad * noise(rng);
    }
  }
  s.options.convergence_m = 1e-10;
  Result const r = solve_survey(s);
  ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
  test::IndependentSolution const ind = test::independent_adjustment(s);
  ASSERT_TRUE(ind.converged);
  // As in the seed paper's comparison: both minimize the same Σ p v², to 1e-8 m.
  constexpr double kSolverAgreement_m = 1e-8;
  auto const p = *r.network.find_point(name);
  EXPECT_LT((r.network.point_position(r.adjustment.x, p) - ind.targets.at(name)).norm(), kSolverAgreement_m);
  EXPECT_NEAR(r.adjustment.vtpv, ind.vtpv, 1e-6 * ind.vtpv);
}

// hdist and dh (Eqs. M7a, M7b): their Jacobians against central differences, and a survey that
// measures them instead of slant distances and zenith angles solves back to its truth.
TEST(BlockCore, HorizontalDistanceAndHeightDifference) {
  constexpr double kJacobianTol = 1e-8;  // h = 1e-6 m on 3–12 m sights: truncation ~1e-13, rounding ~1e-10
  test::SyntheticOptions opt;
  opt.seed = 5;
  opt.stations = 2;
  opt.sensors = 2;
  test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
  for (std::size_t st = 0; st < syn.survey.stations.size(); ++st) {
    for (Pointing& row : syn.survey.stations[st].pointings) {
      Eigen::Vector3d const d = syn.truth.at(row.target) - syn.station_truth[st];  // FRD, level: z down
      row.hdist_m = std::hypot(d.x(), d.y());
      row.dh_m = -d.z();
      row.distance_m.reset();
      row.zenith_rad.reset();
    }
  }
  syn.survey.options.convergence_m = 1e-10;
  model::Network const net = model::Network::from_survey(syn.survey);
  Eigen::VectorXd x = solve::initial_values(net).x;
  auto f = [&](Eigen::VectorXd const& xx) { return Eigen::VectorXd(net.evaluate(xx).computed); };
  Eigen::MatrixXd const numeric = test::central_diff(f, x, 1e-6);
  Eigen::MatrixXd const analytic = net.dense_jacobian(net.linearize(x));
  for (Eigen::Index i = 0; i < numeric.rows(); ++i) {
    if (net.observations()[static_cast<std::size_t>(i)].kind == model::ObservationKind::direction) continue;
    EXPECT_LT((numeric.row(i) - analytic.row(i)).cwiseAbs().maxCoeff(), kJacobianTol) << "row " << i;
  }
  Result const r = solve_survey(syn.survey);
  ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
  for (SensorResult const& sensor : r.sensors) {
    EXPECT_LT((sensor.lever_arm_imu_m - (syn.truth.at(sensor.name) - syn.survey.imu.origin_m)).norm(), 1e-9);
  }
  // σ_dh defaults to the zenith angle's effect H·σ_z at the current sight (Eq. M10b).
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& o = net.observations()[i];
    if (o.kind != model::ObservationKind::dh) continue;
    double const h = r.adjustment.computed[static_cast<Eigen::Index>(i) - 1];  // its row's hdist
    EXPECT_NEAR(r.adjustment.sigma[static_cast<Eigen::Index>(i)],
                h * syn.survey.instrument.zenith_rad.value(), 1e-15);
  }
}

}  // namespace
}  // namespace leverarm
