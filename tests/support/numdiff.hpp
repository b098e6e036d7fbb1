#pragma once
// Central differences, for checking analytic Jacobians.
#include <Eigen/Core>
#include <functional>

namespace leverarm::test {

/// ∂f/∂x at x by central differences with step h: error O(h²·|f'''|) + O(ε·|f|/h).
inline Eigen::MatrixXd central_diff(std::function<Eigen::VectorXd(Eigen::VectorXd const&)> const& f,
                                    Eigen::VectorXd const& x, double h) {
  Eigen::VectorXd const f0 = f(x);
  Eigen::MatrixXd J(f0.size(), x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    J.col(j) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

}  // namespace leverarm::test
