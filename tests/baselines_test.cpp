// The baselines against a direct dense evaluation of Eq. 34 and Eq. 35-36 (pseudoinverses from a complete
// orthogonal decomposition, no shared code beyond the risk space's J and r_+).
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>

#include "mannequin.hpp"
#include "random_model.hpp"
#include "riskspace/baselines.hpp"
#include "riskspace/robots.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

Eigen::MatrixXd pinv(const MatrixXd& A) { return A.completeOrthogonalDecomposition().pseudoInverse(); }

TEST(Baselines, MatchDenseEvaluationsOfEq34AndEq35) {
  const Model m = loadBuiltinRobot("ur5e");
  Scene scene;
  Eigen::Isometry3d person = Eigen::Isometry3d::Identity();
  person.translation() = Vector3d(0.75, 0.1, -0.3);
  person.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitZ()).toRotationMatrix();
  test::addMannequin(scene, person);
  const auto shared = std::make_shared<const RiskSpace>(m, scene);
  const RiskSpace& space = *shared;
  RiskWorkspace ws(space);
  SceneState st(scene);
  const TransposeJacobianParams tp;
  const VelocityLevelParams vp;
  const TransposeJacobianLaw tj_law(shared, tp);
  const VelocityLevelLaw vl_law(shared, vp);
  TransposeJacobianWorkspace tj_ws(tj_law);
  VelocityLevelWorkspace vl_ws(vl_law);
  std::mt19937_64 rng(test::seed());
  Eigen::Matrix3Xd Jx(3, 6), ja(3, 6);
  double err_tj = 0, err_vl = 0;
  int checked = 0, inside = 0;
  for (int s = 0; s < 100; ++s) {
    const VectorXd q = test::randomConfiguration(m, rng), qd = test::randomVelocity(m, rng) * 0.3;
    evaluateRisk(space, ws, q, qd, st);
    const Vector3d x = ws.kinematics.links[static_cast<size_t>(m.flange())].pose.translation();
    pointJacobian(m, ws.kinematics, m.flange(), x, Jx);
    const Vector3d xe = Vector3d::Random() * 0.1, xde = Vector3d::Random() * 0.1;
    // Eq. 34.
    VectorXd tj(6);
    command(tj_law, tj_ws, ws, Jx, xe, xde, tj);
    VectorXd dense = Jx.transpose() * (-tp.k_x * xe - tp.b_x * xde);
    if (ws.m > 0) {
      const MatrixXd J = ws.J.topRows(ws.m);
      // J⁺J, with the same rank convention (singular values below 1e-9 of the largest span nothing):
      // near-inactive pairs have rows scaled by φ'(r) ≈ 0.
      Eigen::JacobiSVD<MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
      svd.setThreshold(tp.rank_tolerance);
      const MatrixXd JpJ = svd.solve(J);
      dense = J.transpose() * (-tp.k_r * ws.r_plus.head(ws.m) - tp.b_r * ws.rdot_plus.head(ws.m)) +
              (MatrixXd::Identity(6, 6) - JpJ) * dense;
    }
    err_tj = std::max(err_tj, (tj - dense).cwiseAbs().maxCoeff() / (1 + dense.norm()));
    // Eq. 35-36: the closest robot-environment pair, found here by brute force.
    VectorXd vl(6);
    command(vl_law, vl_ws, ws, Jx, xe, vl);
    double dmin = 1e300, d_c = 0;
    DistanceResult g;
    int body = -1;
    for (const RiskPair& p : space.pairs()) {
      if (p.kind != PairKind::Environment) continue;
      const DistanceResult r = distance(robotWorldShape(space, ws.kinematics, p.body_a), environmentWorldShape(space, st, p.body_b));
      if (r.distance < dmin) {
        dmin = r.distance;
        g = r;
        body = p.body_a;
        d_c = p.buffer;
      }
    }
    EXPECT_NEAR(vl_ws.closest, dmin, 1e-12);
    pointJacobian(m, ws.kinematics, space.robotBodies()[static_cast<size_t>(body)].link, g.core_a, ja);
    const MatrixXd Jd = -(g.normal.transpose() * ja);  // ∂d/∂q: the environment side does not move
    // Active within the closest pair's buffer d_C only (the paper's activation distance).
    const double lambda = dmin > d_c ? 0.0 : (dmin >= vp.d_m ? std::pow(vp.d_m / dmin, vp.n) : 1.0);
    inside += dmin <= d_c;
    const VectorXd vdense = lambda * pinv(Jd) * VectorXd::Constant(1, vp.v0) +
                            (MatrixXd::Identity(6, 6) - lambda * pinv(Jd) * Jd) * pinv(Jx) * (-vp.k_x * xe);
    err_vl = std::max(err_vl, (vl - vdense).cwiseAbs().maxCoeff() / (1 + vdense.norm()));
    EXPECT_NEAR(vl_ws.lambda, lambda, 1e-12);
    ++checked;
  }
  std::printf("[ baseline ] %d states (%d with VL active, inside d_C): TJ vs dense Eq. 34 %.2e, VL vs dense Eq. 35 %.2e (relative)\n",
              checked, inside, err_tj, err_vl);
  EXPECT_GT(inside, checked / 10) << "too few states with the velocity level active to test it";
  EXPECT_LT(inside, checked) << "no state beyond d_C: its cut-off is untested";
  EXPECT_LT(err_tj, 1e-9);
  EXPECT_LT(err_vl, 1e-9);
}

}  // namespace
}  // namespace riskspace
