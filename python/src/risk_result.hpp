// One risk evaluation copied out of a RiskWorkspace (shared by the risk space's evaluate() and the controller's
// cycle results).
#pragma once

#include <vector>

#include "common.hpp"
#include "riskspace/risk.hpp"

namespace riskspace::python {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RiskResult {
  RiskStatus status = RiskStatus::Ok;
  int m = 0;
  std::vector<int> active;
  std::vector<std::string> active_names;
  Eigen::VectorXd r, r_plus, rdot_plus, rdot_env, h, h_fixed;
  RowMatrixXd J, J_r;
  Eigen::MatrixX3d point_a, point_b, normal;  // active Cartesian pairs' witness points (NaN rows for joint-limit pairs)
  Eigen::VectorXd distance;                   // every pair (the buffer when the broad phase skipped it; inf hidden)
  Eigen::VectorXd active_distance;
  double min_evaluated_distance = 0, min_evaluated_self_distance = 0, min_joint_margin = 0;
  int evaluated_pairs = 0;

  static RiskResult from(const RiskSpace& space, const RiskWorkspace& ws) {
    RiskResult out;
    const int m = ws.m, n = space.model().dof();
    out.status = ws.status;
    out.m = m;
    out.active.assign(ws.active.begin(), ws.active.begin() + m);
    for (int i = 0; i < m; ++i) out.active_names.push_back(space.pairs()[static_cast<size_t>(ws.active[static_cast<size_t>(i)])].name);
    out.r = ws.r.head(m);
    out.r_plus = ws.r_plus.head(m);
    out.rdot_plus = ws.rdot_plus.head(m);
    out.rdot_env = ws.rdot_env.head(m);
    out.h = ws.h.head(m);
    out.h_fixed = ws.h_fixed.head(m);
    out.J = ws.J.topRows(m);
    out.J_r = ws.J_r.topRows(m);
    (void)n;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.point_a.setConstant(m, 3, nan);
    out.point_b.setConstant(m, 3, nan);
    out.normal.setConstant(m, 3, nan);
    out.active_distance.resize(m);
    for (int i = 0; i < m; ++i) {
      const size_t k = static_cast<size_t>(ws.active[static_cast<size_t>(i)]);
      const PairState& p = ws.pairs[k];
      out.active_distance[i] = p.distance;
      const PairKind kind = space.pairs()[k].kind;
      if (kind == PairKind::Environment || kind == PairKind::Self) {
        out.point_a.row(i) = p.geometry.point_a.transpose();
        out.point_b.row(i) = p.geometry.point_b.transpose();
        out.normal.row(i) = p.geometry.normal.transpose();
      }
    }
    out.distance.resize(static_cast<Eigen::Index>(ws.pairs.size()));
    for (size_t k = 0; k < ws.pairs.size(); ++k) out.distance[static_cast<Eigen::Index>(k)] = ws.pairs[k].distance;
    out.min_evaluated_distance = ws.min_evaluated_distance;
    out.min_evaluated_self_distance = ws.min_evaluated_self_distance;
    out.min_joint_margin = ws.min_joint_margin;
    out.evaluated_pairs = ws.evaluated_pairs;
    return out;
  }
};

}  // namespace riskspace::python
