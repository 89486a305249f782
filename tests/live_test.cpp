// The live loop (include/riskspace/live.hpp, docs/live.md) against in-process stand-ins: a robot arm on its
// own thread and a person whose frames arrive at the recording's timing. The same scenario as offline; the
// faults (a silent person, a lost or stuck robot, a stop request); no allocation in the control thread.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <thread>

#include "alloc_counter.hpp"
#include "live_fakes.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/live.hpp"
#include "riskspace/scenario.hpp"
#include "riskspace/timing.hpp"
#include "riskspace/simulator.hpp"

namespace riskspace {
namespace {

const std::string kSource = RISKSPACE_SOURCE_DIR;
const std::string kDemo = kSource + "/scenarios/demo.yaml";

struct LiveRun {
  SimulationSummary summary;
  double start = 0;
};

// The demo with its person live, `duration` seconds of it, at `control_hz`.
SimulationConfig liveDemo(double duration, double control_hz) {
  return loadScenario(kDemo, {{"duration", formatNumber(duration)}, {"rates.control", formatNumber(control_hz)}},
                      {{"person", "tcp://127.0.0.1:5599"}});
}

// Keeps each logged sample's time and measured joint positions.
class Trajectory : public SimulationObserver {
 public:
  void onSample(const Sample& s) override {
    t.push_back(s.t);
    q.push_back(s.q);
  }
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q;
};

// The least distance of the robot along a (live) trajectory to the actual person of the offline scenario
// (its recording interpolated: the truth), over [0, until].
double minDistanceToTruth(const SimulationConfig& offline, const Trajectory& traj, double until) {
  const AvoidanceController ctrl(offline.model, offline.scene, offline.risk, controllerConfig(offline));
  KinematicsWorkspace kin(offline.model), kin_ref(offline.model);
  SceneState truth(ctrl.space().scene());
  std::vector<bool> moving(offline.scene.bodies.size(), true);
  References refs(offline.model.dof());
  HumanSnapshot snap;
  RobotMeasurement m;
  double least = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < traj.t.size(); ++i) {
    if (traj.t[i] > until) break;
    offline.humans[0].track->truth(traj.t[i], snap);
    placePerson(offline.humans[0], ctrl.space().scene(), snap, truth);
    measureRobot(offline, ctrl.space(), ctrl.cartesianTask(), kin, kin_ref, moving, traj.q[i],
                 Eigen::VectorXd::Zero(offline.model.dof()), truth, refs, m);
    least = std::min(least, m.min_env);
  }
  return least;
}

TEST(LiveLoop, TheDemoLiveReproducesTheOfflineRun) {
  const SimulationConfig offline_cfg = loadScenario(kDemo);
  const SimulationSummary offline = simulate(offline_cfg);
  // The offline run sees the person through the same sensing model at the same frame times; live, frames
  // are taken at the loop's cycles and the robot follows through its own 2 ms cycle: the differences are the
  // loop's lateness and the robot's lag, a few milliseconds. The demo's clearance depends on that phase
  // (docs/live.md): the live run is compared with the offline runs whose person is shifted by -10 to +10 ms.
  double lo = offline.min_distance_m, hi = lo, rms_lo = offline.tracking_error_rms_m, rms_hi = rms_lo;
  for (const char* offset : {"-1.21", "-1.205", "-1.195", "-1.19"}) {
    const SimulationSummary shifted = simulate(loadScenario(kDemo, {{"environment.0.human.time_offset", offset}}));
    EXPECT_EQ(shifted.safety_violations, 0) << "the offline demo at time_offset " << offset;
    lo = std::min(lo, shifted.min_distance_m);
    hi = std::max(hi, shifted.min_distance_m);
    rms_lo = std::min(rms_lo, shifted.tracking_error_rms_m);
    rms_hi = std::max(rms_hi, shifted.tracking_error_rms_m);
  }
  const SimulationConfig cfg = loadScenario(kDemo, {}, {{"person", "tcp://127.0.0.1:5599"}});
  ASSERT_EQ(cfg.humans.size(), 1u);
  ASSERT_TRUE(cfg.humans[0].live);
  const HumanRecording rec = readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv");
  // One run, checked in full when its loop kept its schedule (LiveReport::scheduleKept); on a loaded
  // machine (the loop milliseconds late in bursts) it is reported, not asserted, and the test skipped with
  // the numbers (docs/live.md). (A second run in the same process has been seen to take a single frame:
  // not understood yet, so there is no retry here; the end-to-end test retries with fresh processes.)
  std::string not_kept;
  for (int attempt = 1; attempt <= 1; ++attempt) {
    SCOPED_TRACE("run " + std::to_string(attempt));
    test::FakeRobot robot(cfg.model, cfg.q0);
    robot.connect(1.0);
    LiveOptions o;
    o.duration = cfg.duration;
    // The recording starts 1.2 s before the run (the demo's time_offset): the stream skips that much.
    test::RecordingSource person(rec, monotonicSeconds(), 1.2);
    o.control_thread_hook = [&](bool first) {
      if (first) person.restart(monotonicSeconds());  // the recording's 1.2 s at the loop's t = 0, as offline
    };
    Trajectory traj;
    const SimulationSummary live = runLive(cfg, robot, {&person}, o, &traj);
    ASSERT_TRUE(live.live);
    const LiveReport& l = *live.live;
    EXPECT_EQ(live.nonfinite_commands, 0);
    // The band assumes shifts of a few milliseconds, not bursts: as in live_e2e_test, lateness p99 within
    // 0.2 ms (idle: about 0.05 ms) on top of the program's own 1 ms flag.
    if (!l.scheduleKept() || l.lateness_us.p99 > 200.0) {
      // (late commands can also end the run as a fault of the robot's: not following, lost; both stop it)
      std::printf("run %d: the loop did not keep its schedule (lateness p99 %.1f us, %ld resyncs): not asserted; exit %s, "
                  "min distance %.4f m, %ld contacts\n",
                  attempt, l.lateness_us.p99, l.resyncs, l.exit.c_str(), live.min_distance_m, live.environment_contact.events);
      not_kept += "run " + std::to_string(attempt) + ": lateness p99 " + formatSignificant(l.lateness_us.p99, 3) + " us, " +
                  std::to_string(l.resyncs) + " resyncs\n";
      continue;
    }
    EXPECT_EQ(l.exit, "completed") << l.message;
    const double live_truth = minDistanceToTruth(offline_cfg, traj, cfg.duration);
    EXPECT_EQ(live.safety_violations, 0);
    EXPECT_EQ(live.environment_contact.events, 0);
    EXPECT_GE(live_truth, lo - 0.01) << "offline band " << lo << " to " << hi << " m";
    EXPECT_LE(live_truth, hi + 0.01) << "offline band " << lo << " to " << hi << " m";
    EXPECT_GT(live_truth, 0.0);
    EXPECT_GE(live.tracking_error_rms_m, rms_lo - 0.02) << "offline band " << rms_lo << " to " << rms_hi << " m";
    EXPECT_LE(live.tracking_error_rms_m, rms_hi + 0.02) << "offline band " << rms_lo << " to " << rms_hi << " m";
    EXPECT_GT(l.people[0].frames_used, 200);
    EXPECT_GT(l.robot_states, 3000);
    EXPECT_LT(l.max_following_error_rad, o.following_tolerance);
    EXPECT_NEAR(live.duration_s, cfg.duration, 0.1);
    EXPECT_LT(robot.speed(), 1e-2);  // braked to rest at the end
    EXPECT_GE(robot.stopsReceived(), 1);
    std::printf("live: min distance to the actual person %.4f m (to the sensed %.4f m)\n", live_truth, live.min_distance_m);
    std::printf("offline: min distance %.4f m, tracking %.4f m; live: %.4f m, %.4f m; lateness p50 %.1f p99 %.1f max %.1f us; "
                "overruns %ld of %ld; frame to command p50 %.3f p99 %.3f ms\n",
                offline.min_distance_m, offline.tracking_error_rms_m, live.min_distance_m, live.tracking_error_rms_m,
                l.lateness_us.median, l.lateness_us.p99, l.lateness_us.max, l.overruns, l.lateness_us.count,
                l.people[0].frame_to_command_ms.median, l.people[0].frame_to_command_ms.p99);
    return;
  }
  GTEST_SKIP() << "the loop did not keep its schedule (a loaded machine):\n" << not_kept;
}

TEST(LiveLoop, APersonFallingSilentBrakesTheRobotWithinTheTimeoutAndOneCommandPeriod) {
  const SimulationConfig cfg = liveDemo(4.0, 2000);
  const HumanRecording rec = readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv");
  test::FakeRobot robot(cfg.model, cfg.q0);
  robot.connect(1.0);
  LiveOptions o;
  o.duration = cfg.duration;
  const double start = monotonicSeconds();
  test::RecordingSource person(rec, start, 1.2);
  const double silence = 2.0;
  person.silenceAt(silence);
  const SimulationSummary s = runLive(cfg, robot, {&person}, o);
  const LivePersonReport& p = s.live->people[0];
  ASSERT_GE(p.first_stale_s, 0.0);
  EXPECT_EQ(p.stale_episodes, 1);
  const double timeout = cfg.humans[0].live->options().sensing.timeout;
  const double command_period = 1.0 / cfg.rates.command;
  // The loop's clock starts a little after `start`: the bound holds on the loop's own clock or earlier.
  EXPECT_LE(p.first_stale_s, silence + timeout + command_period) << "stale at " << p.first_stale_s;
  EXPECT_GE(p.first_stale_s, silence - 0.1);
  EXPECT_GT(s.stale_cycles, 0);
  EXPECT_LT(robot.speed(), 1e-2);
}

TEST(LiveLoop, ALostRobotStopsTheLoopWithin100ms) {
  for (bool reported : {true, false}) {
    const SimulationConfig cfg = liveDemo(10.0, 2000);
    const HumanRecording rec = readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv");
    test::FakeRobot robot(cfg.model, cfg.q0);
    robot.connect(1.0);
    test::RecordingSource person(rec, monotonicSeconds(), 1.2);
    LiveOptions o;
    o.duration = cfg.duration;
    std::thread killer([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(1500));
      robot.kill(reported);
    });
    const SimulationSummary s = runLive(cfg, robot, {&person}, o);
    const double returned = monotonicSeconds();
    killer.join();
    EXPECT_EQ(s.live->exit, "robot_lost") << s.live->message;
    EXPECT_EQ(liveExitStatus(LiveExit::RobotLost), 5);
    // The loop stops (its Stop sent) within 100 ms; runLive returns once the log is written, soon after.
    ASSERT_GT(robot.stopSentAt(), 0.0) << "no stop sent";
    EXPECT_LT(robot.stopSentAt() - robot.killedAt(), 0.1) << (reported ? "reported" : "silent");
    EXPECT_LT(returned - robot.killedAt(), 0.5) << (reported ? "reported" : "silent");
    EXPECT_LT(s.duration_s, 2.0);
  }
}

TEST(LiveLoop, ARobotThatDoesNotFollowStopsTheLoop) {
  const SimulationConfig cfg = liveDemo(10.0, 2000);
  const HumanRecording rec = readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv");
  test::FakeRobot robot(cfg.model, cfg.q0);
  robot.connect(1.0);
  test::RecordingSource person(rec, monotonicSeconds(), 1.2);
  LiveOptions o;
  o.duration = cfg.duration;
  std::thread freezer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    robot.freeze();
  });
  const SimulationSummary s = runLive(cfg, robot, {&person}, o);
  freezer.join();
  EXPECT_EQ(s.live->exit, "robot_not_following") << s.live->message;
  EXPECT_GT(s.live->max_following_error_rad, o.following_tolerance);
  EXPECT_LT(s.duration_s, 9.0);
}

TEST(LiveLoop, AStopRequestBrakesToRestAndTheControlThreadAllocatesNothing) {
  const SimulationConfig cfg = liveDemo(30.0, 4000);
  const HumanRecording rec = readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv");
  test::FakeRobot robot(cfg.model, cfg.q0);
  robot.connect(1.0);
  test::RecordingSource person(rec, monotonicSeconds(), 1.2);
  LiveOptions o;
  o.duration = cfg.duration;
  std::atomic<std::size_t> first{0}, last{0};
  o.control_thread_hook = [&](bool begin) { (begin ? first : last) = test::threadAllocations(); };
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    stop = true;
  });
  const SimulationSummary s = runLive(cfg, robot, {&person}, o, nullptr, &stop);
  stopper.join();
  EXPECT_EQ(s.live->exit, "stopped");
  EXPECT_EQ(liveExitStatus(LiveExit::Stopped), 0);
  EXPECT_GT(s.live->brake_started_s, 2.0);
  EXPECT_LT(s.live->stopped_s - s.live->brake_started_s, o.brake_time_max + 0.05);
  EXPECT_LT(robot.speed(), 1e-2);
  EXPECT_GE(robot.stopsReceived(), 1);
  EXPECT_GT(s.live->people[0].frames_used, 50);
  EXPECT_GT(s.control_cycles, 8000);
  EXPECT_EQ(last.load() - first.load(), 0u) << "allocations in the control thread over " << s.control_cycles << " cycles";
}

TEST(LiveLoop, BadSetUpIsAnInputError) {
  const SimulationConfig cfg = liveDemo(1.0, 1000);
  test::FakeRobot robot(cfg.model, cfg.q0);
  LiveOptions o;
  EXPECT_THROW(runLive(cfg, robot, {}, o), InputError);  // one live person, no source
  const SimulationConfig recorded = loadScenario(kDemo);
  EXPECT_THROW(simulate(cfg), InputError);               // a live person cannot be simulated
  test::RecordingSource none(readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv"), 0);
  EXPECT_THROW(runLive(recorded, robot, {&none}, o), InputError);  // no live person to feed
  EXPECT_THROW(loadScenario(kDemo, {}, {{"nobody", "tcp://127.0.0.1:1"}}), InputError);
  EXPECT_THROW(loadScenario(kDemo, {}, {{"person", "udp://127.0.0.1:1"}}), InputError);
  // No state from the robot within the connect timeout: a ConnectionError naming it.
  o.connect_timeout = 0.05;
  test::RecordingSource person(readRecording(kSource + "/data/humans/kinect2_reach_toward_sensor.csv"), 0);
  try {
    runLive(cfg, robot, {&person}, o);
    ADD_FAILURE() << "no error";
  } catch (const ConnectionError& e) {
    EXPECT_NE(std::string(e.what()).find("fake robot"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace riskspace

TEST(LiveLoop, AScopedRealTimePriorityIsGivenBackAndAThreadRefusedKeepsItsScheduling) {
  std::thread t([] {
    int policy = -1;
    sched_param sp{};
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &sp), 0);
    ASSERT_EQ(policy, SCHED_OTHER);
    {
      const riskspace::ScopedRealtimePriority rt(10);
      ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &sp), 0);
      EXPECT_EQ(rt.granted(), riskspace::realtimePermitted());
      if (rt.granted()) {
        EXPECT_EQ(policy, SCHED_FIFO);
        EXPECT_EQ(sp.sched_priority, 10);
      } else {
        EXPECT_EQ(policy, SCHED_OTHER);
      }
    }
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &sp), 0);
    EXPECT_EQ(policy, SCHED_OTHER) << "the scheduling was not given back";
    EXPECT_FALSE(riskspace::setThreadRealtimePriority(0));  // 0: plain scheduling, nothing asked
    ASSERT_EQ(pthread_getschedparam(pthread_self(), &policy, &sp), 0);
    EXPECT_EQ(policy, SCHED_OTHER);
  });
  t.join();
}
