// The normal equations with the points eliminated (solve/normal_equations.hpp, Eqs. M18–M21): the
// solution, Qxx and the redundancy numbers against the dense normal equations, the sparse reduced
// system against the dense one, the choice between them, and the column kernel.
#include "solve/normal_equations.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "leverarm/solve_survey.hpp"
#include "solve/column_kernel.hpp"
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

}  // namespace
}  // namespace leverarm
