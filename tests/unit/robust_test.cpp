// The robust estimators' weight factors (estimate/robust.hpp).
#include "leverarm/estimate/robust.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace leverarm {
namespace {

TEST(Robust, FactorsAreTheDocumentedFunctions) {
  EXPECT_EQ(estimate::robust_factor(estimate::Loss::huber, 1.0, 1.5), 1.0);
  EXPECT_DOUBLE_EQ(estimate::robust_factor(estimate::Loss::huber, -3.0, 1.5), 0.5);
  EXPECT_EQ(estimate::robust_factor(estimate::Loss::danish, 2.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(estimate::robust_factor(estimate::Loss::danish, 4.0, 2.0), std::exp(-3.0));
}

}  // namespace
}  // namespace leverarm
