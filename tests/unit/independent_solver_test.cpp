// The tool's adjustment of the seed paper against a second, independent computation
// (tests/support/independent_solver.cpp: own equations, numeric Jacobians, QR, LM).
#include "support/independent_solver.hpp"

#include <gtest/gtest.h>

#include "leverarm/io/read_project.hpp"
#include "leverarm/solve_survey.hpp"

namespace leverarm {
namespace {

// The bar: every unknown within 1e-7 m (orientations as the arc at the 10.9 m sight).
constexpr double kAgreement_m = 1e-7;
constexpr double kSight_m = 10.9;

void compare(std::string const& file) {
  Survey survey = io::read_project(std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/" + file);
  survey.options.convergence_m = 1e-10;  // both solvers to the minimum, not to the paper's 0.5 mm
  Result const r = solve_survey(survey);
  ASSERT_TRUE(r.usable()) << r.adjustment.summary.message;
  test::IndependentSolution const ind = test::independent_adjustment(survey);
  ASSERT_TRUE(ind.converged);
  EXPECT_NEAR(r.adjustment.vtpv, ind.vtpv, 1e-9 * ind.vtpv);
  for (auto const& [name, xyz] : ind.targets) {
    Eigen::Vector3d const ours = r.network.point_position(r.adjustment.x, *r.network.find_point(name));
    EXPECT_LT((ours - xyz).cwiseAbs().maxCoeff(), kAgreement_m)
        << name << ": " << ours.transpose() << " vs " << xyz.transpose();
  }
  for (std::size_t s = 0; s < ind.stations.size(); ++s) {
    EXPECT_LT((r.network.station_position(r.adjustment.x, s) - ind.stations[s]).cwiseAbs().maxCoeff(),
              kAgreement_m);
    EXPECT_LT(
        std::abs(wrap_pi(r.network.orientation(r.adjustment.x, s) - ind.orientations_rad[s])) * kSight_m,
        kAgreement_m);
  }
}

TEST(IndependentSolver, AgreesOnTheCorrectedPaper) { compare("corrected.yaml"); }
TEST(IndependentSolver, AgreesOnThePaperAsPrinted) { compare("as_printed.yaml"); }

}  // namespace
}  // namespace leverarm
