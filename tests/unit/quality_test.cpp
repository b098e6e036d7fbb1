// Quality measures (stats/quality.hpp): the confidence region of a point.
#include "leverarm/stats/quality.hpp"

#include <gtest/gtest.h>

namespace leverarm {
namespace {

TEST(ConfidenceRegion, AxesOfADiagonalCovariance) {
  Eigen::Matrix3d cov = Eigen::Vector3d(4e-6, 1e-6, 9e-6).asDiagonal();
  stats::ConfidenceRegion const r = stats::confidence_region(cov, 0.95, std::nullopt);
  EXPECT_NEAR(r.semi_axes_m[0], r.scale * 3e-3, 1e-12);
  EXPECT_NEAR(r.semi_axes_m[2], r.scale * 1e-3, 1e-12);
  EXPECT_NEAR(std::abs(r.axes.col(0).z()), 1.0, 1e-12);
  EXPECT_NEAR(r.plan.semi_major_m, 2e-3, 1e-12);
  EXPECT_NEAR(r.plan.angle_rad, 0.0, 1e-12);
  EXPECT_NEAR(r.side.angle_rad, kPi / 2, 1e-12);
}

}  // namespace
}  // namespace leverarm
