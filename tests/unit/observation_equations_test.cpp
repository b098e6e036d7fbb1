#include "leverarm/model/observation_equations.hpp"

#include <gtest/gtest.h>

#include <random>

#include "leverarm/model/network.hpp"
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

}  // namespace
}  // namespace leverarm
