// The covariance of the parameters (solve/covariance_impl.hpp): its products Q·g and the Jacobian's
// A·X against the dense Q and A, with Qxx held whole or formed from the factors.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdint>
#include <utility>
#include <vector>

#include "leverarm/model/network.hpp"
#include "leverarm/solve/adjustment.hpp"
#include "leverarm/solve/initial_values.hpp"
#include "solve/covariance_impl.hpp"
#include "support/synthetic_network.hpp"

namespace leverarm {
namespace {

// The solver's products against the dense ones: both sides compute the same quantities by
// different factorizations; their rounding differs by ~cond·ε ≈ 1e-12 relative for these
// networks, so 1e-9 relative leaves three orders of margin.
constexpr double kDenseAgreement = 1e-9;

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

}  // namespace
}  // namespace leverarm
