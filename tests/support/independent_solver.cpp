// The independent solver of the tests (independent_solver.hpp): its own equations, numeric Jacobians.
#include "support/independent_solver.hpp"

#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

namespace leverarm::test {

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kPiHere = 3.141592653589793238462643383280;

struct Row {
  std::size_t station;
  std::string point;
  int kind;  // 0 distance, 1 direction, 2 zenith, 3 and 4 a vertical sight's x and y, 5 pole: nadir
  double value;
  double sigma;
};

}  // namespace

IndependentSolution independent_adjustment(Survey const& survey) {
  if (survey.frame != MarkerFrame::FRD || survey.tilt.mode != Tilt::Mode::level) {
    throw std::invalid_argument("independent solver: levelled FRD surveys only");
  }
  std::map<std::string, Eigen::Vector3d> fixed;
  for (auto const& m : survey.markers) fixed[m.name] = m.xyz_m;
  std::map<std::string, int> target_index;
  for (auto const& t : survey.targets) target_index[t.name] = static_cast<int>(target_index.size());

  std::vector<Row> rows;
  for (std::size_t s = 0; s < survey.stations.size(); ++s) {
    Accuracy const acc = survey.stations[s].accuracy.or_else(survey.instrument);
    for (auto const& p : survey.stations[s].pointings) {
      bool const face_two = p.zenith_rad && *p.zenith_rad > kPiHere;
      if (p.distance_m) rows.push_back({s, p.target, 0, *p.distance_m, *acc.distance_m});
      if (p.zenith_rad && (*p.zenith_rad == 0.0 || *p.zenith_rad == kPiHere)) {
        // A vertical sight: the target's offset from the plumb line, observed as zero; the row's
        // direction has no meaning there. Value: the pole (0 zenith, 1 nadir).
        double const nadir = *p.zenith_rad == 0.0 ? 0.0 : 1.0;
        rows.push_back({s, p.target, 3, nadir, *acc.zenith_rad});
        rows.push_back({s, p.target, 4, nadir, *acc.zenith_rad});
        continue;
      }
      if (p.direction_rad) {
        double const r = face_two ? std::fmod(*p.direction_rad + kPiHere, kTwoPi) : *p.direction_rad;
        rows.push_back({s, p.target, 1, r, *acc.direction_rad});
      }
      if (p.zenith_rad)
        rows.push_back({s, p.target, 2, face_two ? kTwoPi - *p.zenith_rad : *p.zenith_rad, *acc.zenith_rad});
    }
  }
  auto const n_st = static_cast<Eigen::Index>(survey.stations.size());
  auto const u = 4 * n_st + 3 * static_cast<Eigen::Index>(target_index.size());
  Eigen::VectorXd x(u);
  for (Eigen::Index s = 0; s < n_st; ++s) {
    auto const& st = survey.stations[static_cast<std::size_t>(s)];
    x.segment<3>(4 * s) = *st.approx_m;
    // Orientation from the first direction to a fixed marker.
    for (auto const& p : st.pointings) {
      if (!fixed.count(p.target) || !p.direction_rad) continue;
      Eigen::Vector3d const d = fixed[p.target] - *st.approx_m;
      x[4 * s + 3] = *p.direction_rad - std::atan2(d.y(), d.x());
      break;
    }
  }
  for (auto const& t : survey.targets)
    x.segment<3>(4 * Eigen::Index{n_st} + 3 * Eigen::Index{target_index[t.name]}) = *t.approx_m;

  auto point = [&](Eigen::VectorXd const& xx, std::string const& name) -> Eigen::Vector3d {
    if (fixed.count(name)) return fixed.at(name);
    return xx.segment<3>(4 * Eigen::Index{n_st} + 3 * Eigen::Index{target_index.at(name)});
  };
  // Weighted residuals e_i = (f_i(x) − l_i)/σ_i.
  auto residuals = [&](Eigen::VectorXd const& xx) {
    Eigen::VectorXd e(static_cast<Eigen::Index>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
      Row const& r = rows[i];
      auto const s = static_cast<Eigen::Index>(r.station);
      Eigen::Vector3d const d = point(xx, r.point) - xx.segment<3>(4 * s);
      double const D = std::sqrt(d.dot(d));
      double f = 0.0, diff = 0.0;
      if (r.kind == 0) {
        f = D;
        diff = f - r.value;
      } else if (r.kind == 1) {
        f = std::atan2(d.y(), d.x()) + xx[4 * s + 3];
        diff = std::remainder(f - r.value, kTwoPi);
      } else if (r.kind == 2) {
        f = std::acos(-d.z() / D);
        diff = f - r.value;
      } else {
        // The angle from the pole by the chord, 2·asin(|u − pole|/2), along the horizontal
        // direction of the offset.
        Eigen::Vector3d const unit = d / D;
        Eigen::Vector3d const pole(0.0, 0.0, r.value == 0.0 ? -1.0 : 1.0);
        double const theta = 2.0 * std::asin((unit - pole).norm() / 2.0);
        double const h = std::hypot(unit.x(), unit.y());
        f = h > 0.0 ? theta * (r.kind == 3 ? unit.x() : unit.y()) / h : 0.0;
        diff = f;
      }
      e[static_cast<Eigen::Index>(i)] = diff / r.sigma;
    }
    return e;
  };

  IndependentSolution out;
  double lambda = 1e-3;
  Eigen::VectorXd e = residuals(x);
  for (int it = 1; it <= 500; ++it) {
    out.iterations = it;
    // Five-point central differences, h = 1e-3 (m or rad), on residuals scaled by 1/σ ≈ 300:
    // truncation h⁴·|e⁽⁵⁾|/30 ≈ 1e-15, rounding ≈ 1.5·ε·|f|/(σ·h) ≈ 5e-10 on entries of ~300. The
    // weak lateral direction of a one-station survey amplifies Jacobian errors (times the large
    // residuals of the as-printed data), so they must be this small.
    constexpr double h = 1e-3;
    Eigen::MatrixXd J(e.size(), u);
    for (Eigen::Index j = 0; j < u; ++j) {
      auto shifted = [&](double by) {
        Eigen::VectorXd xs = x;
        xs[j] += by;
        return residuals(xs);
      };
      J.col(j) = (-shifted(2 * h) + 8.0 * shifted(h) - 8.0 * shifted(-h) + shifted(-2 * h)) / (12.0 * h);
    }
    // Damped step from the augmented system [J; sqrt(λ)·diag(|J_j|)] dx = [−e; 0], by QR.
    Eigen::VectorXd const col_norm = J.colwise().norm().transpose();
    Eigen::MatrixXd Aug(e.size() + u, u);
    Aug << J, Eigen::MatrixXd(std::sqrt(lambda) * col_norm.asDiagonal());
    Eigen::VectorXd rhs(e.size() + u);
    rhs << -e, Eigen::VectorXd::Zero(u);
    Eigen::VectorXd const dx = Aug.colPivHouseholderQr().solve(rhs);
    Eigen::VectorXd const e_new = residuals(x + dx);
    if (e_new.squaredNorm() <= e.squaredNorm()) {
      x += dx;
      e = e_new;
      lambda = std::max(lambda / 10.0, 1e-12);
      if (dx.cwiseAbs().maxCoeff() < 1e-11) {
        out.converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e12) break;
    }
  }
  out.vtpv = e.squaredNorm();
  for (Eigen::Index s = 0; s < n_st; ++s) {
    out.stations.push_back(x.segment<3>(4 * s));
    out.orientations_rad.push_back(x[4 * s + 3]);
  }
  for (auto const& [name, j] : target_index)
    out.targets[name] = x.segment<3>(4 * Eigen::Index{n_st} + 3 * Eigen::Index{j});
  return out;
}

}  // namespace leverarm::test
