#pragma once
/// @file
/// The parts of build_normal_equations (Eqs. M18a, M18a', M19''): the reduced rows of the
/// observation blocks, summed in small groups (ReducedRows, normal_equations.cpp), and the
/// eliminated points, one variant per kind of point (PointEliminator, point_eliminator.cpp).
/// A private header of the solver.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

#include "leverarm/model/network.hpp"
#include "normal_equations.hpp"

namespace leverarm::solve {

// Per observation block, the second-order terms of its rows (Eq. M19'').
using Curved = std::unordered_map<std::uint32_t, std::vector<Curvature const*>>;

// Offset of touched block t in a Curvature's stacked parameters.
inline int stacked_offset(std::vector<model::ParameterBlock> const& pblocks,
                          model::ObservationBlock const& ob, std::size_t t) {
  int offset = 0;
  for (std::size_t u = 0; u < t; ++u) offset += pblocks[ob.parameter_blocks[u]].dim;
  return offset;
}

// The columns of one group of reduced rows: at most kMaxTouched blocks of kMaxBlockDim.
inline constexpr int kGroupMax = model::kMaxTouched * model::kMaxBlockDim;

// The reduced part of observation blocks (their rows × the reduced blocks they touch, one
// block left out), p_i·a_tᵀa_u and p_i·a_tᵀ(−v_i). Consecutive blocks that touch the same
// reduced blocks (a station's rows to fixed markers, the rows to its points) are summed in a
// small dense group and added to S once: this runs per observation.
class ReducedRows {
 public:
  ReducedRows(model::Network const& network, Elimination const& elimination, model::Linearization const& lin,
              Eigen::VectorXd const& v, Eigen::VectorXd const& weight, NormalEquations& ne)
      : pblocks_(network.parameter_blocks()),
        oblocks_(network.blocks()),
        elimination_(elimination),
        lin_(lin),
        v_(v),
        weight_(weight),
        ne_(ne) {}

  // The rows of observation block k over the reduced blocks it touches, `skip` left out.
  void add(std::uint32_t k, std::optional<std::size_t> skip);
  // Adds the group to S and the rhs.
  void flush();

 private:
  // A new, zero group over `blocks`.
  void start(std::array<std::uint32_t, model::kMaxTouched> const& blocks, std::size_t count);

  std::vector<model::ParameterBlock> const& pblocks_;
  std::vector<model::ObservationBlock> const& oblocks_;
  Elimination const& elimination_;
  model::Linearization const& lin_;
  Eigen::VectorXd const& v_;
  Eigen::VectorXd const& weight_;
  NormalEquations& ne_;
  // The group: N's lower triangle and b over the blocks' columns.
  Eigen::Matrix<double, kGroupMax, kGroupMax> N_;
  Eigen::Matrix<double, kGroupMax, 1> b_;
  std::array<std::uint32_t, model::kMaxTouched> blocks_{};
  std::array<int, model::kMaxTouched> at_{};  // first column of each block in N
  std::size_t count_ = 0;
  int size_ = 0;
  bool filled_ = false;
};

// Well-conditioned points seen from the same reduced blocks (targets seen from the same
// stations) are subtracted together, S_loc −= BᵀB over their stacked R_ps rows: one product
// instead of one per point (at 50 stations, ten 200 × 200 products per build).
class SchurBatch {
 public:
  // Point pf's S_loc −= R_psᵀR_ps (and rhs −= R_psᵀy), over `segments`.
  void add(PointFactor const& pf, Segments& segments, int local_dim, NormalEquations& ne);
  // Subtracts the batch from S and the rhs.
  void flush(NormalEquations& ne);

 private:
  static constexpr Eigen::Index kBatchRows = 48;
  Segments segments_;
  Eigen::MatrixXd B_;
  Eigen::VectorXd y_;
  Eigen::Index rows_ = 0;
  PointFactor const* only_ = nullptr;  // a batch of one point is not copied into B
};

// The eliminated points, one after another (Eq. M18a): each point's whitened rows, then the
// variant its conditioning and curvature call for.
class PointEliminator {
 public:
  PointEliminator(model::Network const& network, Elimination const& elimination,
                  model::Linearization const& lin, Eigen::VectorXd const& v, Eigen::VectorXd const& root_w,
                  double damping, Curved const& curved, ReducedRows& reduced_rows, NormalEquations& ne)
      : pblocks_(network.parameter_blocks()),
        oblocks_(network.blocks()),
        elimination_(elimination),
        lin_(lin),
        v_(v),
        root_w_(root_w),
        damping_(damping),
        curved_(curved),
        reduced_rows_(reduced_rows),
        ne_(ne) {}

  void eliminate(std::size_t e);
  // Subtracts what is still batched.
  void finish() { batch_.flush(ne_); }

 private:
  // The point's own whitened columns and b, [A_p | b] (rows × 4), with `damping_rows` rows below
  // for λ·diag(N_pp) (Eq. M19'), and its column norms into pf.
  [[nodiscard]] Eigen::MatrixXd point_rows(Elimination::Eliminated const& el, int rows, int damping_rows,
                                           PointFactor& pf) const;
  // A_pᵀA_loc (3 × local_dim) from the point's whitened rows Mp, accumulated row by row.
  [[nodiscard]] Eigen::MatrixXd cross_products(Elimination::Eliminated const& el,
                                               Eigen::MatrixXd const& Mp) const;
  // Eq. M18a': R_ps = R_pp⁻ᵀ F, S_loc −= R_psᵀR_ps in a batch.
  void explicit_schur(Elimination::Eliminated const& el, Eigen::Matrix3d const& R_pp,
                      Eigen::Matrix4d const& Tp, Eigen::MatrixXd const& F, Segments& segments,
                      PointFactor& pf);
  // Eq. M19'': the point in normal form with the second-order terms.
  void newton(Elimination::Eliminated const& el, Eigen::Matrix3d const& R_pp, Eigen::Matrix4d const& Tp,
              Eigen::MatrixXd F, Segments const& segments, PointFactor& pf);
  // Eq. M18a: the QR of all the point's columns [A_p | A_loc | b].
  void by_qr(Elimination::Eliminated const& el, Eigen::MatrixXd const& Mp, int rows, int damping_rows,
             Segments const& segments, PointFactor& pf);

  std::vector<model::ParameterBlock> const& pblocks_;
  std::vector<model::ObservationBlock> const& oblocks_;
  Elimination const& elimination_;
  model::Linearization const& lin_;
  Eigen::VectorXd const& v_;
  Eigen::VectorXd const& root_w_;
  double damping_;
  Curved const& curved_;
  ReducedRows& reduced_rows_;
  NormalEquations& ne_;
  SchurBatch batch_;
};

}  // namespace leverarm::solve
