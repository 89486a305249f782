// One whole control cycle: kinematics, the risk space against a standing person of 20 capsules close
// enough to activate several pairs (plus self pairs and joint limits), the SVD, the virtual impedance law,
// and the Cartesian impedance nominal controller. The paper's cycle took 50 µs.
//   BM_Cycle_*           the pieces called by hand (evaluate, the nominal, command)
//   BM_AvoidanceCycle_*  the same through the cycle object (avoidance.hpp: cycle()), which adds the stale
//                        and non-finite guards, the limits and the telemetry: the ratio of the two is the
//                        object's cost.
//   BM_AvoidanceCycle_Ssm_*  the cycle object with the ssm law (speed and separation monitoring: every robot
//                        body against every person capsule, docs/safety.md) instead of the virtual
//                        impedance law, on the same scene: the industrial alternative's cost per cycle.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "bench_util.hpp"
#include "mannequin.hpp"
#include "riskspace/avoidance.hpp"
#include "riskspace/controller.hpp"
#include "riskspace/nominal.hpp"
#include "riskspace/robots.hpp"

namespace riskspace::bench {
namespace {

// `moving`: the arm sweeps slowly through 2000 configurations (1 mrad per cycle at most) instead of
// standing still, so the SVD's warm start has work to do every cycle, as in a control loop.
void Cycle(benchmark::State& state, const std::string& robot, bool moving, bool object, AvoidanceKind law) {
  const Model model = loadBuiltinRobot(robot);
  Scene scene;
  Eigen::Isometry3d person = Eigen::Isometry3d::Identity();
  person.translation() = Eigen::Vector3d(0.75, 0.1, -0.3);
  person.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  test::addMannequin(scene, person);
  const VirtualImpedance vic(RiskSpace(model, scene), VicParams{});
  VicWorkspace ws(vic);
  SceneState st(scene);
  for (size_t b = 0; b < scene.bodies.size(); ++b) {
    const auto& c = std::get<Capsule>(scene.bodies[b].shape);
    st.setEnds(static_cast<int>(b), c.a, c.b, Eigen::Vector3d(-0.3, 0.05, 0), Eigen::Vector3d(-0.3, 0.0, 0.1));
  }
  CartesianImpedance cart(model);
  CartesianTarget target;
  std::mt19937_64 rng(3);
  Eigen::VectorXd q = model.home(), qd(model.dof()), qdd_o(model.dof()), qdd(model.dof());
  for (int i = 0; i < model.dof(); ++i) qd[i] = std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
  {
    KinematicsWorkspace kin(model);
    forwardKinematics(model, kin, q);
    target.position = kin.links[static_cast<size_t>(model.flange())].pose.translation() + Eigen::Vector3d(0.05, 0.02, -0.03);
  }
  std::vector<Eigen::VectorXd> path;
  for (int i = 0; i < (moving ? 2000 : 1); ++i) {
    Eigen::VectorXd qi = q;
    if (moving)
      for (int j = 0; j < model.dof(); ++j) qi[j] += 0.3 * std::sin(2 * M_PI * i / 2000.0 + j) - 0.3 * std::sin(j);
    path.push_back(qi);
  }
  // The cycle object with the same law, nominal task and target.
  AvoidanceConfig cfg;
  cfg.law = law;
  cfg.nominal.kind = NominalTaskParams::Kind::CartesianImpedance;
  const AvoidanceController ctrl(model, scene, RiskOptions{}, cfg);
  AvoidanceWorkspace aws(ctrl);
  RobotState rs(model.dof());
  References refs(model.dof());
  Command cmd(model.dof());
  rs.qd = qd;
  refs.cartesian = target;
  Latency lat;
  long active = 0, in_layer = 0, sweeps = 0;
  double speed_scale = 0;
  size_t step = 0;
  for (auto _ : state) {
    const Eigen::VectorXd& qi = path[step];
    step = step + 1 == path.size() ? 0 : step + 1;
    if (object) {
      rs.q = qi;
      lat.start();
      cycle(ctrl, aws, rs, st, refs, cmd);
      lat.stop();
      active += cmd.telemetry.m;
      sweeps += aws.vic.svd.sweeps();
      in_layer += cmd.telemetry.in_layer;
      speed_scale += cmd.telemetry.speed_scale;
      benchmark::DoNotOptimize(cmd.qdd.data());
    } else {
      lat.start();
      evaluate(vic, ws, qi, qd, st);
      cart.compute(model, ws.risk.kinematics, qd, target, qdd_o);
      command(vic, ws, qd, qdd_o, qdd);
      lat.stop();
      active += ws.telemetry.m;
      sweeps += ws.svd.sweeps();
      in_layer += ws.telemetry.in_layer;
      benchmark::DoNotOptimize(qdd.data());
    }
  }
  lat.report(state);
  state.counters["active"] = static_cast<double>(active) / static_cast<double>(state.iterations());
  state.counters["pairs"] = static_cast<double>(vic.space().pairs().size());
  state.counters["sweeps"] = static_cast<double>(sweeps) / static_cast<double>(state.iterations());
  if (law == AvoidanceKind::Ssm) state.counters["speed_scale"] = speed_scale / static_cast<double>(state.iterations());
}

const bool registered = [] {
  for (const bool object : {false, true}) {
    const std::string name = object ? "BM_AvoidanceCycle_" : "BM_Cycle_";
    const AvoidanceKind vic = AvoidanceKind::VirtualImpedance;
    benchmark::RegisterBenchmark((name + "UR5e_Human").c_str(), Cycle, std::string("ur5e"), false, object, vic);
    benchmark::RegisterBenchmark((name + "Panda_Human").c_str(), Cycle, std::string("panda"), false, object, vic);
    benchmark::RegisterBenchmark((name + "UR5e_Human_Moving").c_str(), Cycle, std::string("ur5e"), true, object, vic);
    benchmark::RegisterBenchmark((name + "Panda_Human_Moving").c_str(), Cycle, std::string("panda"), true, object, vic);
  }
  benchmark::RegisterBenchmark("BM_AvoidanceCycle_Ssm_UR5e_Human", Cycle, std::string("ur5e"), false, true, AvoidanceKind::Ssm);
  benchmark::RegisterBenchmark("BM_AvoidanceCycle_Ssm_UR5e_Human_Moving", Cycle, std::string("ur5e"), true, true, AvoidanceKind::Ssm);
  benchmark::RegisterBenchmark("BM_AvoidanceCycle_Ssm_Panda_Human", Cycle, std::string("panda"), false, true, AvoidanceKind::Ssm);
  return true;
}();

}  // namespace
}  // namespace riskspace::bench
