// The core of blocks (issue 7): the eliminated-points solver against the dense normal equations,
// the kinds added as one file each (hdist, dh), targets near the zenith, larger networks.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include "leverarm/io/read_project.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/stats/testing.hpp"
#include "solve/column_kernel.hpp"
#include "solve/covariance_impl.hpp"
#include "solve/normal_equations.hpp"
#include "support/independent_solver.hpp"
#include "support/numdiff.hpp"
#include "support/synthetic_network.hpp"
#include "support/synthetic_survey.hpp"

namespace leverarm {
namespace {

// The dense reference: N = AᵀPA from the dense Jacobian, inverted by a pivoted LDLᵀ, and the
// redundancy numbers r_i = 1 − p_i a_i N⁻¹ a_iᵀ (Eq. M30) from it. Both sides compute the same
// quantities by different factorizations; their rounding differs by ~cond·ε ≈ 1e-12 relative
// for these surveys, so 1e-9 relative leaves three orders of margin.
constexpr double kDenseAgreement = 1e-9;

struct DenseReference {
  Eigen::MatrixXd Qxx;
  Eigen::VectorXd redundancy;
};

DenseReference dense_reference(model::Network const& net, solve::Adjustment const& adj) {
  Eigen::MatrixXd const A = net.dense_jacobian(*adj.linearization);
  Eigen::MatrixXd const N = A.transpose() * adj.weight.asDiagonal() * A;
  DenseReference ref;
  ref.Qxx = N.ldlt().solve(Eigen::MatrixXd::Identity(N.rows(), N.cols()));
  ref.redundancy.resize(A.rows());
  for (Eigen::Index i = 0; i < A.rows(); ++i)
    ref.redundancy[i] = 1.0 - adj.weight[i] * A.row(i) * ref.Qxx * A.row(i).transpose();
  return ref;
}

double relative(double a, double b) { return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300}); }

TEST(BlockCore, EliminatedPointsEqualDenseNormalEquations) {
  int compared = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    test::SyntheticOptions opt;
    opt.seed = 700 + seed;
    opt.stations = 1 + static_cast<int>(seed % 4);
    opt.sensors = 1 + static_cast<int>(seed % 3);
    opt.noise = true;
    opt.tilt = seed % 3 == 0 ? Tilt::Mode::free : (seed % 3 == 1 ? Tilt::Mode::observed : Tilt::Mode::level);
    opt.roll_rad = 0.01;
    opt.pitch_rad = -0.02;
    opt.marker_sigma_m = seed % 2 ? 0.5e-3 : 0.0;
    test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
    model::Network const net = model::Network::from_survey(syn.survey);
    solve::Adjustment const adj = solve::adjust(net, solve::initial_values(net).x, {});
    ASSERT_TRUE(adj.summary.usable()) << "seed " << seed << ": " << adj.summary.message;
    DenseReference const ref = dense_reference(net, adj);
    Eigen::MatrixXd const Q = adj.covariance->dense();
    for (Eigen::Index j = 0; j < Q.rows(); ++j) {
      // σ of every parameter, and every covariance relative to the σ of its pair.
      EXPECT_LT(relative(std::sqrt(Q(j, j)), std::sqrt(ref.Qxx(j, j))), kDenseAgreement)
          << "seed " << seed << " j " << j;
      for (Eigen::Index k = 0; k < Q.cols(); ++k) {
        double const scale = std::sqrt(ref.Qxx(j, j) * ref.Qxx(k, k));
        EXPECT_LT(std::abs(Q(j, k) - ref.Qxx(j, k)) / scale, kDenseAgreement);
      }
    }
    for (std::size_t i = 0; i < net.observations().size(); ++i) {
      double const r =
          1.0 - adj.weight[static_cast<Eigen::Index>(i)] * adj.covariance->observation(*adj.linearization, i);
      EXPECT_LT(std::abs(r - ref.redundancy[static_cast<Eigen::Index>(i)]), kDenseAgreement)
          << "seed " << seed << " row " << i;
    }
    ++compared;
  }
  EXPECT_EQ(compared, 12);
}

TEST(BlockCore, SyntheticNetworkEqualsDenseAndRecoversSigma0) {
  // 12 stations: a reduced system of 48 (Eigen's Cholesky); 30 stations: 120 (LAPACK's).
  for (int stations : {12, 30}) {
    test::NetworkSize size;
    size.stations = stations;
    size.fixed = 60;
    size.unknown = 15;
    size.k = 12;
    size.m = 6;
    size.side_m = 80.0;
    Survey const s = test::make_synthetic_network(size);
    Result const r = solve_survey(s);
    ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
    // S stations × 18 rows × 3 values, 4S + 15·3 unknowns; σ̂0 of a survey drawn from its own σ
    // lies within 1 ± 3·sqrt(1/(2f)) (3 standard errors): ±0.09 for f = 555, ±0.056 for 1 455.
    Eigen::Index const dof = 54 * stations - (4 * stations + 45);
    EXPECT_EQ(r.adjustment.dof, dof);
    EXPECT_NEAR(*r.sigma0, 1.0, 3.0 * std::sqrt(1.0 / (2.0 * static_cast<double>(dof))));
    DenseReference const ref = dense_reference(r.network, r.adjustment);
    for (std::size_t i = 0; i < r.tests.size(); ++i)
      EXPECT_LT(std::abs(r.tests[i].redundancy - ref.redundancy[static_cast<Eigen::Index>(i)]),
                kDenseAgreement);
    EXPECT_LT(
        (r.adjustment.covariance->dense() - ref.Qxx).cwiseAbs().maxCoeff() / ref.Qxx.diagonal().maxCoeff(),
        kDenseAgreement);
  }
}

// Q·g for a g on a few blocks and on every block (the diagnosis' Q g and gᵀQg, Eqs. M49, M50),
// and A·X for one and several columns, against the dense Q and A: a small problem (Qxx held
// whole) and a large one (Qxx from the factors, kDenseCovarianceUpTo exceeded), its reduced
// system dense and sparse.
TEST(BlockCore, CovarianceTimesAndJacobianTimesEqualDenseProducts) {
  struct Case {
    int stations;
    solve::ReducedStorage storage;
  };
  for (auto const [stations, storage] :
       {Case{3, solve::ReducedStorage::automatic}, Case{30, solve::ReducedStorage::dense},
        Case{30, solve::ReducedStorage::sparse}}) {
    test::NetworkSize size;
    size.stations = stations;
    size.fixed = 40;
    size.unknown = 4;  // each station sees all: every point is determined
    size.k = 10;
    size.m = 4;
    size.side_m = 60.0;
    model::Network const net = model::Network::from_survey(test::make_synthetic_network(size));
    solve::SolveOptions options;
    options.reduced_storage = storage;
    solve::Adjustment const adj = solve::adjust(net, solve::initial_values(net).x, options);
    ASSERT_TRUE(adj.summary.usable()) << adj.summary.message;
    EXPECT_EQ(net.parameter_count() <= solve::kDenseCovarianceUpTo, stations == 3);
    Eigen::MatrixXd const Q = adj.covariance->dense();
    Eigen::MatrixXd const A = net.dense_jacobian(*adj.linearization);
    auto const u = static_cast<Eigen::Index>(net.parameter_count());
    auto const blocks = static_cast<std::uint32_t>(net.parameter_blocks().size());
    // g on the first, a middle and the last block; then on every block.
    std::vector<std::vector<std::uint32_t>> supports{{0U, blocks / 2, blocks - 1}, {}};
    for (std::uint32_t b = 0; b < blocks; ++b) supports.back().push_back(b);
    Eigen::VectorXd g_full, want;
    for (auto const& support : supports) {
      std::vector<std::pair<std::uint32_t, model::BlockVector>> g;
      g_full = Eigen::VectorXd::Zero(u);
      for (std::uint32_t b : support) {
        auto const& pb = net.parameter_blocks()[b];
        model::BlockVector gb = model::BlockVector::LinSpaced(pb.dim, 1.0, -0.5 * b);
        g_full.segment(static_cast<Eigen::Index>(pb.offset), pb.dim) = gb;
        g.emplace_back(b, gb);
      }
      want = Q * g_full;
      EXPECT_LT((adj.covariance->times(g) - want).cwiseAbs().maxCoeff(),
                kDenseAgreement * want.cwiseAbs().maxCoeff())
          << stations << " stations, g on " << support.size() << " blocks";
    }
    Eigen::MatrixXd X(u, 3);
    X.col(0) = g_full;
    X.col(1) = want;
    X.col(2) = Eigen::VectorXd::LinSpaced(u, -1.0, 1.0);
    Eigen::MatrixXd const AX = A * X;
    // The same products summed in another order: rounding only (1e-15 of their scale).
    constexpr double kSameSums = 1e-12;
    EXPECT_LT((net.jacobian_times(*adj.linearization, X) - AX).cwiseAbs().maxCoeff(),
              kSameSums * AX.cwiseAbs().maxCoeff());
    Eigen::VectorXd const x2 = X.col(2);
    EXPECT_LT((net.jacobian_times(*adj.linearization, x2) - AX.col(2)).cwiseAbs().maxCoeff(),
              kSameSums * AX.col(2).cwiseAbs().maxCoeff());
  }
}

// The sparse reduced system (Eq. M18d, M21d) against the dense one on the same network: the
// solution, Qxx, the redundancy numbers and a point's rows of Q (external reliability). Both
// paths factorize the same matrix, in different orders; 1e-9 is kDenseAgreement's margin.
// The adjustment from the closed-form start with the reduced system held as `storage`.
solve::Adjustment adjust_stored(model::Network const& net, solve::ReducedStorage storage) {
  solve::SolveOptions options;
  options.reduced_storage = storage;
  return solve::adjust(net, solve::initial_values(net).x, options);
}

void expect_sparse_equals_dense(model::Network const& net, std::string const& what) {
  solve::Adjustment const d = adjust_stored(net, solve::ReducedStorage::dense);
  solve::Adjustment const s = adjust_stored(net, solve::ReducedStorage::sparse);
  ASSERT_TRUE(d.summary.usable()) << what << ": " << d.summary.message;
  ASSERT_TRUE(s.summary.usable()) << what << ": " << s.summary.message;
  EXPECT_LT((d.x - s.x).cwiseAbs().maxCoeff(), kDenseAgreement) << what;  // m, and rad (≪ 1e-9 m at 1 m)
  Eigen::MatrixXd const Qd = d.covariance->dense(), Qs = s.covariance->dense();
  for (Eigen::Index j = 0; j < Qd.rows(); ++j) {
    for (Eigen::Index k = 0; k < Qd.cols(); ++k)
      ASSERT_LT(std::abs(Qd(j, k) - Qs(j, k)) / std::sqrt(Qd(j, j) * Qd(k, k)), kDenseAgreement)
          << what << " Q(" << j << ", " << k << ")";
  }
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const ii = static_cast<Eigen::Index>(i);
    EXPECT_LT(std::abs(d.weight[ii] * d.covariance->observation(*d.linearization, i) -
                       s.weight[ii] * s.covariance->observation(*s.linearization, i)),
              kDenseAgreement)
        << what << " row " << i;
  }
  for (std::size_t b = 0; b < net.parameter_blocks().size(); ++b) {
    Eigen::MatrixXd const rd = d.covariance->rows_of(b), rs = s.covariance->rows_of(b);
    double const scale = Qd.diagonal().cwiseSqrt().maxCoeff() * std::sqrt(Qd.diagonal().maxCoeff());
    EXPECT_LT((rd - rs).cwiseAbs().maxCoeff() / scale, kDenseAgreement) << what << " block " << b;
  }
  // Stacked rows of every block, in reverse order (one pass over the points for all), against
  // Qxx assembled from its blocks.
  std::vector<std::size_t> blocks(net.parameter_blocks().size());
  for (std::size_t b = 0; b < blocks.size(); ++b) blocks[b] = blocks.size() - 1 - b;
  for (solve::Adjustment const* a : {&d, &s}) {
    Eigen::MatrixXd const stacked = a->covariance->rows_of(blocks);
    Eigen::Index row = 0;
    for (std::size_t b : blocks) {
      auto const& pb = net.parameter_blocks()[b];
      for (int c = 0; c < pb.dim; ++c, ++row) {
        auto const j = static_cast<Eigen::Index>(pb.offset) + c;
        for (Eigen::Index k = 0; k < Qd.cols(); ++k)
          ASSERT_LT(std::abs(stacked(row, k) - Qd(j, k)) / std::sqrt(Qd(j, j) * Qd(k, k)), kDenseAgreement)
              << what << " stacked Q(" << j << ", " << k << ")";
      }
    }
  }
}

TEST(BlockCore, SparseReducedSystemEqualsDense) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    test::SyntheticOptions opt;
    opt.seed = 900 + seed;
    opt.stations = 1 + static_cast<int>(seed % 4);
    opt.sensors = 1 + static_cast<int>(seed % 3);
    opt.noise = true;
    opt.tilt = seed % 3 == 0 ? Tilt::Mode::free : (seed % 3 == 1 ? Tilt::Mode::observed : Tilt::Mode::level);
    opt.roll_rad = 0.01;
    opt.pitch_rad = -0.02;
    opt.marker_sigma_m = seed % 2 ? 0.5e-3 : 0.0;
    expect_sparse_equals_dense(model::Network::from_survey(test::make_synthetic_survey(opt).survey),
                               fmt::format("survey {}", seed));
  }
  // A network of random visibility, and one of local visibility (a sparse reduced system).
  test::NetworkSize size;
  size.stations = 20;
  size.fixed = 60;
  size.unknown = 15;
  size.k = 12;
  size.m = 6;
  size.side_m = 80.0;
  expect_sparse_equals_dense(model::Network::from_survey(test::make_synthetic_network(size)), "network");
  size.stations = 40;
  size.fixed = 300;
  size.unknown = 60;
  size.side_m = 200.0;
  size.sight_m = 40.0;
  expect_sparse_equals_dense(model::Network::from_survey(test::make_synthetic_network(size)),
                             "local network");
}

TEST(BlockCore, SparsePathIsChosenForLocalVisibilityOnly) {
  // 400 stations that each see points within 40 m of a 1 km square: the reduced system's factor
  // stays sparse, and the predicted work picks the sparse path; with visibility over the whole
  // square every pair of stations shares points, and the dense path is kept.
  test::NetworkSize size;
  size.stations = 400;
  size.fixed = 4000;
  size.unknown = 800;
  size.k = 12;
  size.m = 6;
  size.side_m = 1000.0;
  size.sight_m = 40.0;
  solve::Elimination const local =
      solve::Elimination::of(model::Network::from_survey(test::make_synthetic_network(size)));
  EXPECT_TRUE(local.pattern->sparse);
  EXPECT_LT(local.pattern->sparse_flops * 8.0, local.pattern->dense_flops);
  size.sight_m = 0.0;
  solve::Elimination const global =
      solve::Elimination::of(model::Network::from_survey(test::make_synthetic_network(size)));
  EXPECT_FALSE(global.pattern->sparse);
}

TEST(BlockCore, SparseNullDirectionsNameTheSameDefect) {
  // A station that sees only two fixed points in one vertical line can turn about that line:
  // distances and zenith angles stay, the orientation absorbs the directions (one defect).
  test::NetworkSize size;
  size.stations = 12;
  size.fixed = 80;
  size.unknown = 10;
  size.k = 12;
  size.m = 6;
  size.side_m = 80.0;
  Survey s = test::make_synthetic_network(size);
  Eigen::Vector3d const top(30.0, 30.0, -9.0), bottom(30.0, 30.0, -1.0), station(36.0, 34.0, -1.5);
  s.markers.push_back({"TOP", top, Eigen::Vector3d::Zero(), {}});
  s.markers.push_back({"BOTTOM", bottom, Eigen::Vector3d::Zero(), {}});
  leverarm::Setup setup;
  setup.name = "LONELY";
  setup.approx_m = station + Eigen::Vector3d(0.02, -0.01, 0.01);
  for (auto const& [name, p] : {std::pair{"TOP", top}, std::pair{"BOTTOM", bottom}}) {
    Eigen::Vector3d const polar = test::exact_polar(MarkerFrame::FRD, 0.0, 0.0, station, 0.3, p);
    Pointing row;
    row.target = name;
    row.distance_m = polar[0];
    row.direction_rad = polar[1];
    row.zenith_rad = polar[2];
    setup.pointings.push_back(row);
  }
  s.stations.push_back(setup);
  model::Network const net = model::Network::from_survey(s);
  solve::Adjustment const d = adjust_stored(net, solve::ReducedStorage::dense);
  solve::Adjustment const sp = adjust_stored(net, solve::ReducedStorage::sparse);
  ASSERT_EQ(d.summary.termination, solve::Termination::rank_deficient) << d.summary.message;
  ASSERT_EQ(sp.summary.termination, solve::Termination::rank_deficient) << sp.summary.message;
  EXPECT_EQ(d.summary.undetermined_sets, sp.summary.undetermined_sets);
  ASSERT_EQ(sp.summary.undetermined_sets.size(), 1U);
  for (std::size_t j : sp.summary.undetermined_sets[0]) {
    EXPECT_EQ(net.parameters()[j].owner, model::ParameterInfo::Owner::station);
    EXPECT_EQ(net.parameters()[j].index, s.stations.size() - 1);
  }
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

TEST(BlockCore, NotConvergedMessageNamesACorrectionAboveTheLimit) {
  test::SyntheticOptions opt;
  opt.seed = 3;
  opt.approximations = false;
  test::SyntheticSurvey const syn = test::make_synthetic_survey(opt);
  model::Network const net = model::Network::from_survey(syn.survey);
  solve::SolveOptions options;
  options.max_iterations = 1;
  options.convergence_m = 1e-12;
  Eigen::VectorXd x0 = solve::initial_values(net).x;
  x0.head<3>() += Eigen::Vector3d(0.05, -0.03, 0.02);
  solve::Adjustment const adj = solve::adjust(net, x0, options);
  ASSERT_EQ(adj.summary.termination, solve::Termination::max_iterations);
  double const printed = std::stod(adj.summary.message.substr(adj.summary.message.find("correction ") + 11));
  EXPECT_GE(printed, options.convergence_m) << adj.summary.message;
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

// A hopeless file is refused by counting before any numerics (Eq. M19b), naming five stations and
// counting the rest, instead of building a normal matrix of 80 000 unknowns.
TEST(BlockCore, HopelessSurveyIsRefusedByCounting) {
  Survey s;
  s.source = "hopeless";
  s.angle_unit = AngleUnit::deg;
  s.instrument.distance_m = 1e-3;
  s.instrument.direction_rad = s.instrument.zenith_rad = kArcsecond_rad;
  s.markers.push_back({"A", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), {}});
  s.markers.push_back({"B", Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d::Zero(), {}});
  constexpr int kStations = 20000;
  for (int i = 0; i < kStations; ++i) {
    leverarm::Setup setup;
    setup.name = "S" + std::to_string(i);
    Pointing row;
    row.target = "A";
    row.distance_m = 10.0;
    row.direction_rad = 0.2;
    row.zenith_rad = 1.6;
    setup.pointings.push_back(row);
    s.stations.push_back(std::move(setup));
  }
  Result const r = solve_survey(s);
  EXPECT_FALSE(r.usable());
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::rank_deficient);
  std::vector<std::string> const problems = report::describe(r.problems, r.network);
  ASSERT_EQ(problems.size(), 6u);
  EXPECT_NE(
      problems[0].find("station S0: its position and orientation are not determined: it sees one marker"),
      std::string::npos)
      << problems[0];
  EXPECT_EQ(problems[5], "... and 19995 more stations");
  EXPECT_EQ(r.problems[0].kind, FindingKind::undetermined);
  EXPECT_EQ(r.problems[0].subject, Finding::Subject::station);
  EXPECT_EQ(r.problems[0].value("markers_seen"), 1.0);
  EXPECT_EQ(r.adjustment.dof, 3 * kStations - 4 * kStations);
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

// A 1-gon or 10-gon direction blunder in any row of the van example converges, is the largest |w|
// of least squares and the first observation data snooping removes. With σ following every
// iterate 10 of these 30 rows did not converge at 1 gon (σ is now held during the iterations and
// renewed at the solution, Eq. M20'); at 10 gon Gauss–Newton converged only linearly and 7 of 30
// did not converge in the file's 50 iterations (Newton's second-order terms, Eq. M19'').
TEST(BlockCore, DirectionBlunderInAnyVanRowIsFoundNotFatal) {
  Survey const base = io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
  int rows = 0;
  for (std::size_t st = 0; st < base.stations.size(); ++st) {
    for (std::size_t k = 0; k < base.stations[st].pointings.size(); ++k) {
      if (!base.stations[st].pointings[k].direction_rad) continue;
      for (double blunder_gon : {1.0, 10.0}) {
        Survey s = base;
        double& direction = *s.stations[st].pointings[k].direction_rad;
        direction = wrap_two_pi(direction + blunder_gon * kPi / 200.0);
        for (Estimator e : {Estimator::lsq, Estimator::snooping}) {
          s.options.estimator = e;
          Result const r = solve_survey(s);
          ASSERT_TRUE(r.usable()) << blunder_gon << " gon in row " << k << " of " << s.stations[st].name
                                  << ": " << r.adjustment.summary.message;
          // The blundered observation: the direction of that row.
          std::optional<std::size_t> blunder;
          for (std::size_t i = 0; i < r.network.observations().size(); ++i) {
            auto const& o = r.network.observations()[i];
            if (o.kind == model::ObservationKind::direction &&
                o.where.line == s.stations[st].pointings[k].where.line)
              blunder = i;
          }
          ASSERT_TRUE(blunder.has_value());
          std::string const where = fmt::format("{} gon in {} row {}", blunder_gon, s.stations[st].name, k);
          // Under snooping a blunder far beyond any noise (0.1 m at its point: 10 gon, and 1 gon
          // at 7 m) may be set aside before it (Eq. M26a); it is then out of the solution.
          bool const set_aside =
              std::any_of(r.set_aside.begin(), r.set_aside.end(),
                          [&](SetAsideRow const& row) { return row.observation == *blunder; });
          if (set_aside) {
            EXPECT_EQ(e, Estimator::snooping) << where;
            EXPECT_EQ(r.adjustment.factor[static_cast<Eigen::Index>(*blunder)], 0.0) << where;
            continue;
          }
          // Exit 1 while a test fails; 0 once snooping has removed what failed (FORMAT.md).
          EXPECT_EQ(r.exit_code(), e == Estimator::lsq ? 1 : (r.any_outlier() || !r.global.passed ? 1 : 0))
              << where;
          ASSERT_FALSE(r.suspects.empty()) << where;
          if (blunder_gon == 1.0) {
            EXPECT_EQ(r.suspects.front().observation, *blunder) << where;
          }
          if (e == Estimator::snooping) {
            ASSERT_FALSE(r.snooping.empty());
            // At 1 gon it goes first. At 10 gon (1 m across a 7 m sight) the linearized w-test of
            // a target seen once from each station can point at another of its observations
            // first (TS2 -> S1: TS1's distance, |w| 1144), and what remains cannot isolate the
            // direction: telling confounded observations apart is the report's job (suspects).
            if (blunder_gon == 1.0) {
              EXPECT_EQ(r.snooping.front().observation, *blunder) << where;
            }
          } else {
            EXPECT_TRUE(r.tests[*blunder].outlier) << where;
            std::size_t worst = 0;
            for (std::size_t i = 0; i < r.tests.size(); ++i) {
              if (r.tests[i].w &&
                  (!r.tests[worst].w || std::abs(*r.tests[i].w) > std::abs(*r.tests[worst].w)))
                worst = i;
            }
            if (blunder_gon == 1.0) {
              EXPECT_EQ(worst, *blunder) << where;
            }
          }
        }
      }
      ++rows;
    }
  }
  EXPECT_EQ(rows, 30);
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

// Free tilt with markers within ±1 mm of a line: the roll about the line is known to tens of
// degrees only. Each survey converges to its minimum or is refused naming that reason.
TEST(BlockCore, FreeTiltWithMarkersNearlyInALineConvergesOrSaysWhy) {
  int refused = 0;
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    test::SyntheticOptions opt;
    opt.seed = seed;
    opt.stations = 2;
    opt.tilt = Tilt::Mode::free;
    opt.roll_rad = 0.02;
    opt.pitch_rad = -0.01;
    test::SyntheticSurvey syn = test::make_synthetic_survey(opt);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> off(-1e-3, 1e-3);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (auto& m : syn.survey.markers) {
      m.xyz_m.y() = off(rng);
      m.xyz_m.z() = off(rng);
      syn.truth[m.name] = m.xyz_m;
    }
    for (std::size_t st = 0; st < syn.survey.stations.size(); ++st) {
      for (Pointing& row : syn.survey.stations[st].pointings) {
        Eigen::Vector3d const p =
            test::exact_polar(syn.survey.frame, opt.roll_rad, opt.pitch_rad, syn.station_truth[st],
                              syn.orientation_truth[st], syn.truth.at(row.target));
        if (row.distance_m) row.distance_m = p[0] + 1e-3 * noise(rng);
        if (row.direction_rad) row.direction_rad = p[1] + kArcsecond_rad * noise(rng);
        if (row.zenith_rad) row.zenith_rad = p[2] + kArcsecond_rad * noise(rng);
      }
    }
    Result const r = solve_survey(syn.survey);
    if (r.usable()) continue;
    ++refused;
    std::string all;
    for (auto const& p : report::describe(r.problems, r.network)) all += p + "\n";
    EXPECT_NE(all.find("the markers lie within"), std::string::npos) << all;
    EXPECT_NE(all.find("observe the tilt"), std::string::npos) << all;
  }
  EXPECT_GT(refused, 0);  // the case the hint is for does occur
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

TEST(Settings, OneNameTableAndValidate) {
  for (Estimator e : kEstimators) EXPECT_EQ(parse_estimator(name(e)), e);
  EXPECT_FALSE(parse_estimator("grad").has_value());
  EXPECT_TRUE(Options{}.validate().empty());
  Options bad;
  bad.alpha = 1.5;
  bad.max_iterations = 0;
  std::vector<std::string> const errors = bad.validate();
  ASSERT_EQ(errors.size(), 3u);  // alpha, power not above alpha, max_iterations
  EXPECT_EQ(errors[0], "alpha 1.5 is outside 1e-09 to 0.5");
  EXPECT_EQ(errors[1], "power 0.8 does not exceed alpha 1.5");
  // The solver's and the tests' defaults are the project file's.
  EXPECT_EQ(solve::SolveOptions{}.max_iterations, Options{}.max_iterations);
  EXPECT_EQ(stats::TestingOptions{}.alpha, Options{}.alpha);
}

}  // namespace
}  // namespace leverarm

namespace leverarm {
namespace {

// The column kernel (one of its instruction-set clones, the one this machine runs) against the
// plain loop in the same order: bit for bit, since neither contracts o + a·q into a fused
// multiply-add. Sizes that are no multiple of any vector width, strides larger than the rows,
// repeated columns.
TEST(BlockCore, ColumnKernelSumsScaledColumnsExactly) {
  std::mt19937 random(5);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  for (std::ptrdiff_t const rows : {1, 3, 7, 48, 61, 2002}) {
    std::ptrdiff_t const stride = rows + 5;
    int const columns = 9, count = 6, outputs = 3;
    std::vector<double> Q(static_cast<std::size_t>(stride * columns));
    for (double& q : Q) q = value(random);
    std::vector<std::ptrdiff_t> const cols = {4, 0, 8, 4, 2, 7};
    std::vector<double> coef(static_cast<std::size_t>(outputs * count));  // column-major 3 × 6
    for (double& c : coef) c = value(random);
    std::ptrdiff_t const out_stride = rows + 2;
    std::vector<double> out(static_cast<std::size_t>(out_stride * outputs));
    for (double& o : out) o = value(random);
    std::vector<double> expected = out;
    for (int r = 0; r < outputs; ++r) {
      for (int c = 0; c < count; ++c) {
        double const a = coef[static_cast<std::size_t>(r) +
                              static_cast<std::size_t>(c) * static_cast<std::size_t>(outputs)];
        for (std::ptrdiff_t i = 0; i < rows; ++i) {
          auto& e = expected[static_cast<std::size_t>(r * out_stride + i)];
          double const product =
              a * Q[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)] * stride + i)];
          e = e + product;
        }
      }
    }
    solve::add_column_combination({Q.data(), rows, stride}, cols.data(), count, coef.data(), 1, outputs,
                                  outputs, out.data(), out_stride);
    for (std::size_t k = 0; k < out.size(); ++k)
      ASSERT_EQ(out[k], expected[k]) << "rows " << rows << " at " << k;
  }
}

// A solve handed over before its variance components (leverarm solve forms its residual rows
// meanwhile): the partial result already holds every other number of the whole job, and once
// complete, from two threads at once, it equals solve_survey's to the bit.
TEST(SolveInProgress, ThePartialResultLacksOnlyTheComponentsAndCompletesToTheWholeJob) {
  test::NetworkSize size;  // 1 620 observations: the components run on a second core
  size.stations = 30;
  size.fixed = 60;
  size.unknown = 8;
  size.k = 12;
  size.m = 6;
  size.side_m = 60.0;
  Survey const survey = test::make_synthetic_network(size);
  Result const whole = solve_survey(survey);
  ASSERT_TRUE(whole.usable());
  ASSERT_FALSE(whole.variance_components.empty());

  SolveInProgress solving = start_solve(survey);
  Result const& partial = solving.result();
  ASSERT_TRUE(partial.usable());
  EXPECT_TRUE(partial.variance_components.empty());  // until complete()
  ASSERT_EQ(partial.tests.size(), whole.tests.size());
  for (std::size_t i = 0; i < whole.tests.size(); ++i) {
    EXPECT_EQ(partial.tests[i].redundancy, whole.tests[i].redundancy) << i;
    EXPECT_EQ(partial.tests[i].w, whole.tests[i].w) << i;
  }
  EXPECT_EQ(partial.adjustment.residual, whole.adjustment.residual);
  ASSERT_EQ(partial.sensors.size(), whole.sensors.size());
  for (std::size_t k = 0; k < whole.sensors.size(); ++k) {
    EXPECT_EQ(partial.sensors[k].lever_arm_imu_m, whole.sensors[k].lever_arm_imu_m);
    EXPECT_EQ(partial.sensors[k].mdb_effect_imu_m, whole.sensors[k].mdb_effect_imu_m);
  }

  Result const* completed[2] = {nullptr, nullptr};
  {
    std::jthread other([&] { completed[1] = &solving.complete(); });
    completed[0] = &solving.complete();
  }
  EXPECT_EQ(completed[0], &partial);  // completed in place
  EXPECT_EQ(completed[1], &partial);
  ASSERT_EQ(partial.variance_components.size(), whole.variance_components.size());
  for (std::size_t g = 0; g < whole.variance_components.size(); ++g) {
    EXPECT_EQ(partial.variance_components[g].group, whole.variance_components[g].group);
    EXPECT_EQ(partial.variance_components[g].factor, whole.variance_components[g].factor);
  }
  ASSERT_EQ(partial.findings.size(), whole.findings.size());
  for (std::size_t f = 0; f < whole.findings.size(); ++f) {
    EXPECT_EQ(partial.findings[f].kind, whole.findings[f].kind) << f;
    EXPECT_EQ(partial.findings[f].group, whole.findings[f].group) << f;
  }
  Result const taken = std::move(solving).take();
  EXPECT_EQ(taken.variance_components.size(), whole.variance_components.size());
}

}  // namespace
}  // namespace leverarm
