// Real-time code allocates nothing: the avoidance cycle for each of the four laws, with a scripted ball and
// with a tracked person (its sensing model and placement in the scene included), in and out of avoidance;
// and the whole simulation loop after its set-up, for every law on both plants, with a ball and with a
// person. The counter counts every heap allocation of the process (alloc_counter.hpp).
#include <gtest/gtest.h>

#include <cstdio>
#include <optional>
#include <string>

#include "alloc_counter.hpp"
#include "riskspace/avoidance.hpp"
#include "riskspace/mujoco_plant.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/simulator.hpp"

namespace riskspace {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

const std::string kScenarios = std::string(RISKSPACE_SOURCE_DIR) + "/scenarios";
constexpr AvoidanceKind kLaws[] = {AvoidanceKind::None, AvoidanceKind::VirtualImpedance, AvoidanceKind::TransposeJacobian,
                                   AvoidanceKind::VelocityLevel, AvoidanceKind::Ssm};

struct CycleCounts {
  std::size_t allocations = 0;
  long cycles = 0, avoiding = 0, outside = 0;
};

// Runs `steps` cycles of a controller built from a scenario, the scene moved by `move` (before the counter
// is armed the first cycle runs once, as a driver's warm-up would not need to).
template <class Move>
CycleCounts runCycles(const SimulationConfig& c, AvoidanceKind law, int steps, double dt, Move move, long* saturated = nullptr) {
  AvoidanceConfig cfg = controllerConfig(c);
  cfg.law = law;
  const AvoidanceController ctrl(c.model, c.scene, c.risk, cfg);
  AvoidanceWorkspace ws(ctrl);
  SceneState scene(ctrl.scene());
  RobotState state(ctrl.dof());
  References refs(ctrl.dof());
  Command cmd(ctrl.dof());
  state.q = c.q0;
  refs.q = c.q0;
  KinematicsWorkspace kin(c.model);
  forwardKinematics(c.model, kin, c.q0);
  refs.cartesian.position = ctrl.cartesianTask().toolPosition(kin);
  VectorXd qd_c = VectorXd::Zero(ctrl.dof());
  CycleCounts out;
  std::optional<test::AllocationCounter> counter;
  for (int k = 0; k < steps; ++k) {
    const double t = k * dt;
    move(t, scene);
    cycle(ctrl, ws, state, scene, refs, cmd);
    integrateVelocity(ctrl, cmd, dt, qd_c);
    state.qd = qd_c;
    state.q += dt * qd_c;
    out.avoiding += cmd.telemetry.m > 0;
    out.outside += cmd.telemetry.m == 0;
    if (saturated) *saturated += cmd.telemetry.saturated;
    ++out.cycles;
    if (k == 0) counter.emplace();
  }
  out.allocations = counter->count();
  return out;
}

TEST(Alloc, CycleWithABallAllocatesNothingForEveryLaw) {
  // The UR5e holding home while a ball passes its elbow and leaves again.
  SimulationConfig c = loadScenario(kScenarios + "/paper/sim3.yaml");
  for (const AvoidanceKind law : kLaws) {
    const CycleCounts n = runCycles(c, law, 3000, 1e-3, [&](double t, SceneState& st) {
      st.time = t;
      st.setRigid(0, Isometry3d(Eigen::Translation3d(Vector3d(0.60, -0.17 + 1.2 - 0.8 * t, 0.49))), Vector3d(0, -0.8, 0),
                  Vector3d::Zero());
    });
    std::printf("[ alloc    ] %-18s ball:   %zu allocations in %ld cycles (%ld avoiding, %ld outside)\n", avoidanceKindName(law),
                n.allocations, n.cycles, n.avoiding, n.outside);
    EXPECT_EQ(n.allocations, 0u) << avoidanceKindName(law);
    EXPECT_GT(n.avoiding, 100) << avoidanceKindName(law);
    EXPECT_GT(n.outside, 100) << avoidanceKindName(law);
  }
}

TEST(Alloc, CycleWithATrackedPersonAllocatesNothingForEveryLaw) {
  // The demo's recorded person (Kinect v2) reaching into the UR5e's workspace: its sensed state (arrivals,
  // prediction, inferred joints, staleness) placed in the scene every cycle.
  SimulationConfig c = loadScenario(kScenarios + "/demo.yaml");
  ASSERT_EQ(c.humans.size(), 1u);
  const HumanBodies& person = c.humans[0];
  for (const AvoidanceKind law : kLaws) {
    HumanSnapshot snap;
    const CycleCounts n = runCycles(c, law, 4000, 2e-3, [&](double t, SceneState& st) {
      st.time = t;
      person.track->sensed(t, snap);
      placePerson(person, c.scene, snap, st);
      st.stale = snap.status == HumanStatus::Stale;
    });
    std::printf("[ alloc    ] %-18s person: %zu allocations in %ld cycles (%ld avoiding, %ld outside)\n", avoidanceKindName(law),
                n.allocations, n.cycles, n.avoiding, n.outside);
    EXPECT_EQ(n.allocations, 0u) << avoidanceKindName(law);
    EXPECT_GT(n.avoiding, 50) << avoidanceKindName(law);
    EXPECT_GT(n.outside, 50) << avoidanceKindName(law);
  }
}

TEST(Alloc, CycleWithBindingLimitsAllocatesNothingForEveryLaw) {
  // The UR5e given tight limits (5 rad/s², 0.3 rad/s) while the ball passes: the priority saturation holds
  // joints and solves the avoidance again, or clamps the velocity-level command, in many cycles.
  SimulationConfig c = loadScenario(kScenarios + "/paper/sim3.yaml");
  for (int d = 0; d < c.model.dof(); ++d)
    c.model = c.model.withLimit(d, Model::Limit::Acceleration, 5.0).withLimit(d, Model::Limit::Velocity, 0.3);
  for (const AvoidanceKind law : kLaws) {
    long saturated = 0;
    const CycleCounts n = runCycles(c, law, 3000, 1e-3, [&](double t, SceneState& st) {
      st.time = t;
      st.setRigid(0, Isometry3d(Eigen::Translation3d(Vector3d(0.60, -0.17 + 1.2 - 0.8 * t, 0.49))), Vector3d(0, -0.8, 0),
                  Vector3d::Zero());
    }, &saturated);
    std::printf("[ alloc    ] %-18s limits: %zu allocations in %ld cycles (%ld avoiding, %ld saturated)\n", avoidanceKindName(law),
                n.allocations, n.cycles, n.avoiding, saturated);
    EXPECT_EQ(n.allocations, 0u) << avoidanceKindName(law);
    if (law != AvoidanceKind::None && law != AvoidanceKind::Ssm) {  // (none, ssm: holding still, nothing to limit or slow)
      EXPECT_GT(saturated, 100) << avoidanceKindName(law);
    }
  }
}

// Arms the counter at the first sample (the loop has started: everything before is set-up) and reads it at
// the end of the run. Records nothing itself.
struct LoopWatch : SimulationObserver {
  std::optional<test::AllocationCounter> counter;
  std::size_t allocations = 0;
  long samples = 0, active = 0, saturated = 0;
  void onSample(const Sample& s) override {
    if (!counter) counter.emplace();
    ++samples;
    active += s.m > 0;
    saturated += s.saturated;
  }
  void onFinish(const SimulationSummary&) override {
    allocations = counter ? counter->count() : 0;
    counter.reset();
  }
};

TEST(Alloc, TheWholeSimulationLoopAllocatesNothing) {
  struct Case {
    const char* file;
    double duration;
  };
  long total_saturated = 0;
  for (const Case& cs : {Case{"/paper/sim3.yaml", 2.5}, Case{"/demo.yaml", 4.0}}) {
    for (const PlantKind plant : {PlantKind::Kinematic, PlantKind::MuJoCo}) {
      if (plant == PlantKind::MuJoCo && !haveMujoco()) continue;
      for (const AvoidanceKind law : kLaws) {
        SimulationConfig c = loadScenario(kScenarios + cs.file);
        c.duration = cs.duration;
        c.avoidance = law;
        c.plant = plant;
        c.rates.control = 5000;
        LoopWatch watch;
        const SimulationSummary sum = simulate(c, &watch);
        std::printf("[ alloc    ] %-22s %-9s %-18s %zu allocations in %ld control cycles (%ld of %ld samples active, %ld saturated)\n",
                    cs.file, plantKindName(plant), avoidanceKindName(law), watch.allocations, sum.control_cycles, watch.active,
                    watch.samples, watch.saturated);
        EXPECT_EQ(watch.allocations, 0u) << cs.file << " " << plantKindName(plant) << " " << avoidanceKindName(law);
        EXPECT_GT(watch.active, 5) << cs.file << " " << plantKindName(plant) << " " << avoidanceKindName(law);
        total_saturated += watch.saturated;
      }
    }
  }
  EXPECT_GT(total_saturated, 50);  // the priority saturation ran too
}

}  // namespace
}  // namespace riskspace
