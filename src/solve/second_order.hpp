#pragma once
/// @file
/// The second-order terms p_i v_i ∇²f_i of the Newton step (Eq. M19''): when they are wanted,
/// the rows' Hessians by forward differences of the analytic Jacobian, and the terms at given
/// residuals and weights. A private header of the solver.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "leverarm/model/network.hpp"
#include "normal_equations.hpp"

namespace leverarm::solve {

// A row's ∇²f_i changes by about |Δx|/d over a move Δx (5 % for 5 cm on a 1 m sight): within
// this distance of where they were formed, the iterations scale the same ones by their p_i v_i
// instead of forming them again. The Newton step is taken only if it lowers vᵀPv, and the
// solution is where the gradient JᵀPv vanishes, whatever Hessian led there.
inline constexpr double kHessianReuse_m = 0.05;

// ∇²f_i of every weighted polar row at x, unscaled (Eq. M19'').
struct RowHessians {
  Eigen::VectorXd x;              // where they were formed
  std::vector<std::size_t> rows;  // observation i of each
  std::vector<Curvature> unit;
};

/// Whether a polar row's residual is large enough for Newton's terms (Eq. M19'').
[[nodiscard]] bool large_residual(model::Network const& net, Eigen::VectorXd const& v,
                                  Eigen::VectorXd const& w);
/// ∇²f_i of every weighted polar row at x (Eq. M19'').
[[nodiscard]] RowHessians row_hessians(model::Network const& net, Eigen::VectorXd const& x,
                                       model::Linearization const& lin, Eigen::VectorXd const& w);
/// The second-order terms p_i v_i ∇²f_i (Eq. M19'').
[[nodiscard]] std::vector<Curvature> curvature_terms(RowHessians const& hessians, Eigen::VectorXd const& v,
                                                     Eigen::VectorXd const& w);

}  // namespace leverarm::solve
