#include "riskspace/live.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <thread>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/rt_channel.hpp"
#include "riskspace/timing.hpp"

namespace riskspace {

int liveExitStatus(LiveExit exit) {
  switch (exit) {
    case LiveExit::Completed:
    case LiveExit::Stopped: return 0;
    case LiveExit::RobotLost:
    case LiveExit::RobotNotFollowing:
    case LiveExit::RobotSafetyStop: return 5;
    case LiveExit::NoPerson: return 6;
  }
  return 5;
}

namespace {

using Eigen::Vector3d;
using Eigen::VectorXd;

// One logged control cycle, handed from the control thread to the log thread. Its vectors are sized once
// (the queue's slots are copies of a sized prototype), so that filling one allocates nothing.
struct Record {
  double t = 0, t_now = 0;
  CycleTelemetry tel;
  bool saturated = false;
  VectorXd q, qd, qdd;  // measured q, q̇; commanded q̈
  References refs;
  std::vector<BodyMotion> bodies;
};

LoopStats statsOf(const LatencyHistogram& h, double scale = 1.0) {
  LoopStats s;
  s.count = h.count();
  s.median = h.quantile(0.5) * scale;
  s.p99 = h.quantile(0.99) * scale;
  s.max = h.max() * scale;
  return s;
}

timespec toTimespec(double seconds) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(std::floor(seconds));
  ts.tv_nsec = static_cast<long>((seconds - std::floor(seconds)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ++ts.tv_sec;
    ts.tv_nsec -= 1000000000L;
  }
  return ts;
}

// Real-time scheduling for the calling thread, as far as permitted; returns what it got.
std::string makeRealtime(const LiveOptions& o, bool& granted) {
  granted = false;
  if (!o.realtime) return "plain scheduling (real-time scheduling not asked for)";
  std::string out;
  sched_param sp{};
  sp.sched_priority = std::clamp(o.priority, 1, 99);
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) {
    granted = true;
    out = "SCHED_FIFO priority " + std::to_string(sp.sched_priority);
  } else {
    out = std::string("plain scheduling (SCHED_FIFO refused: ") + std::strerror(rc) + ")";
  }
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  const int cpu = o.cpu >= 0 ? o.cpu : static_cast<int>(cpus > 0 ? cpus - 1 : 0);
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (pthread_setaffinity_np(pthread_self(), sizeof(set), &set) == 0) out += ", pinned to CPU " + std::to_string(cpu);
  else out += ", not pinned (CPU " + std::to_string(cpu) + " refused)";
  return out;
}

}  // namespace

SimulationSummary runLive(const SimulationConfig& c, RobotPort& robot, const std::vector<FrameSource*>& people,
                          const LiveOptions& o, SimulationObserver* obs, const std::atomic<bool>* stop) {
  const Model& model = c.model;
  const int n = model.dof();
  const std::string src = c.source.empty() ? c.name : c.source;
  // ---- checks (set-up: errors are InputErrors) ----
  if (robot.dof() != n)
    throw InputError(src, 0, "robot", robot.describe(),
                     "the robot has " + std::to_string(robot.dof()) + " joints, the scenario's model " + std::to_string(n));
  if (n > kMaxPortJoints) throw InputError(src, 0, "robot", model.name(), "more joints than a robot port carries");
  if (c.scripts.size() != c.scene.bodies.size()) throw InputError(src, 0, "environment", "", "one script per body is needed");
  std::vector<int> live_index(c.humans.size(), -1);
  int live_people = 0;
  for (size_t h = 0; h < c.humans.size(); ++h)
    if (c.humans[h].live) live_index[h] = live_people++;
  if (static_cast<int>(people.size()) != live_people)
    throw InputError(src, 0, "environment", std::to_string(people.size()) + " sources",
                     "the scenario has " + std::to_string(live_people) + " live people (source: tcp://...)");
  for (FrameSource* p : people)
    if (!p) throw InputError(src, 0, "environment", "", "a live person without a frame source");
  if (!(c.rates.control > 0 && c.rates.command > 0 && c.rates.log > 0 && std::isfinite(c.rates.control)))
    throw InputError(src, 0, "rates", "", "all rates must be positive");
  if (!(o.duration > 0)) throw InputError(src, 0, "duration", formatNumber(o.duration), "must be positive");
  if (!(o.state_timeout > 0) || !(o.connect_timeout > 0) || !(o.following_tolerance > 0) || !(o.brake_time_max > 0))
    throw InputError(src, 0, "live options", "", "the timeouts, the tolerance and the braking time must be positive");
  if (o.command_mode == PortCommandMode::Stop) throw InputError(src, 0, "command", "stop", "the robot needs velocity or position commands");

  // ---- the controller, as offline ----
  AvoidanceConfig acfg = controllerConfig(c);
  acfg.velocity_gain = 0.0;  // the robot takes the velocity (speedj) or the position (servoj) itself
  const AvoidanceController ctrl(model, c.scene, c.risk, acfg);
  const RiskSpace& space = ctrl.space();
  const Scene& scene = space.scene();
  const CartesianImpedance& task = ctrl.cartesianTask();
  AvoidanceWorkspace ws(ctrl);
  RobotState state(n);
  References refs(n);
  Command cmd(n);
  SceneState sensed(scene), scripted(scene);
  std::vector<HumanSnapshot> snaps(c.humans.size());
  std::vector<bool> moving(c.scene.bodies.size(), false);
  for (size_t b = 0; b < c.scene.bodies.size(); ++b) moving[b] = c.scripts[b].path.has_value() || c.scripts[b].human >= 0;

  // ---- the robot's first state ----
  RobotPortState rs;
  const double wait_until = monotonicSeconds() + o.connect_timeout;
  while (!robot.readState(rs)) {
    if (robot.health() == PortHealth::Lost) throw ConnectionError(robot.describe() + ": " + robot.lastError());
    if (monotonicSeconds() > wait_until)
      throw ConnectionError(robot.describe() + ": no robot state within " + formatNumber(o.connect_timeout) + " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  VectorXd q_meas(n), qd_meas(n);
  for (int j = 0; j < n; ++j) {
    q_meas[j] = rs.q[static_cast<size_t>(j)];
    qd_meas[j] = rs.qd[static_cast<size_t>(j)];
  }
  if (!q_meas.allFinite() || !qd_meas.allFinite()) throw ConnectionError(robot.describe() + ": the robot's first state is not finite");
  state.q = q_meas;
  state.qd = qd_meas;
  KinematicsWorkspace kin(model), kin_ref(model);
  const VectorXd joint_setpoint = c.nominal.joint_setpoint.size() == n ? c.nominal.joint_setpoint : q_meas;
  forwardKinematics(model, kin, q_meas);
  refs.cartesian.position = task.toolPosition(kin);
  refs.cartesian.orientation = Eigen::Quaterniond(kin.links[static_cast<size_t>(task.link())].pose.linear());

  // ---- the log queue and thread ----
  Record proto;
  proto.q = proto.qd = proto.qdd = VectorXd::Zero(n);
  proto.refs = refs;
  proto.bodies = sensed.bodies;
  const double dt = 1.0 / c.rates.control;
  const long command_every = std::max(1L, std::lround(c.rates.control / c.rates.command));
  const long log_every = std::max(1L, std::lround(c.rates.control / c.rates.log));
  SpscQueue<Record> queue(o.log_queue, proto);
  std::atomic<bool> control_done{false};
  const double run_end = o.duration;

  SimulationSummary sum;
  sum.scenario = c.name;
  sum.robot = model.name();
  sum.controller = avoidanceKindName(c.avoidance);
  sum.plant = "live";
  sum.metrics = c.metrics;
  LiveReport rep;
  rep.robot = robot.describe();
  rep.control_rate_hz = c.rates.control;
  rep.period_us = 1e6 * dt;
  for (size_t h = 0; h < c.humans.size(); ++h)
    if (c.humans[h].live) {
      LivePersonReport pr;
      pr.name = c.humans[h].name;
      pr.endpoint = c.humans[h].endpoint;
      rep.people.push_back(pr);
    }

  if (obs) obs->onStart(c, space);
  std::thread logger([&] {
    SummaryAccumulator acc(sum);
    KinematicsWorkspace kin_log(model), kin_log_ref(model);
    SceneState scene_log(scene);
    RobotMeasurement meas;
    Sample sample;
    prepareSample(c, sample);
    const double tick = static_cast<double>(log_every) * dt;
    long rows = 0;
    for (;;) {
      Record* r = queue.front();
      if (!r) {
        if (control_done.load(std::memory_order_acquire) && queue.empty()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      scene_log.bodies = r->bodies;
      scene_log.time = r->t_now;
      measureRobot(c, space, task, kin_log, kin_log_ref, moving, r->q, r->qd, scene_log, r->refs, meas);
      // The braking after the run's end is logged, not measured (as offline, the run ends at its duration).
      if (c.metrics.contains(r->t) && r->t <= run_end) acc.addTick(meas, r->t, tick, false, true);
      if (obs) {
        fillSample(c, space, scene_log, r->t, r->tel, meas, r->saturated, 0, r->q, r->qd, r->qdd, sample);
        obs->onSample(sample);
        if (++rows % 200 == 0) obs->onProgress(r->t, std::isfinite(o.duration) ? o.duration : r->t);
      }
      queue.pop();
    }
    acc.finish();
  });

  // ---- the control thread ----
  LatencyHistogram lateness, compute, state_interval;
  std::vector<LatencyHistogram> f2c(static_cast<size_t>(live_people));
  std::vector<long> frames_used(static_cast<size_t>(live_people), 0);
  std::vector<double> first_frame(static_cast<size_t>(live_people), -1.0);
  std::vector<long> first_number(static_cast<size_t>(live_people), -1);
  std::vector<double> pending_arrival(static_cast<size_t>(live_people), -1.0);
  std::vector<long> stale_episodes(c.humans.size(), 0);
  std::vector<double> first_stale(c.humans.size(), -1.0);
  std::vector<bool> was_stale(c.humans.size(), false);
  std::vector<double> last_arrival(c.humans.size(), -1.0), arrival_before_stale(c.humans.size(), -1.0),
      first_brake_command(c.humans.size(), -1.0);
  std::vector<char> brake_pending(c.humans.size(), 0);
  std::vector<SkeletonFrame> frame(static_cast<size_t>(live_people));
  LiveExit exit = LiveExit::Completed;
  std::string exit_message;
  double t_end = 0, t_braked = -1;
  double t_task = 0;  // the references' time (the ssm law advances it by its speed override)
  if (o.realtime && mlockall(MCL_CURRENT | MCL_FUTURE) != 0) rep.scheduling = "memory not locked (mlockall refused); ";

  // The commanded positions of the last 100 ms (at least 4 commands), for the following check.
  std::vector<VectorXd> history(static_cast<size_t>(std::max(4L, std::lround(0.1 * c.rates.command))), state.q);
  int history_next = 0, history_used = 0;
  double mono0 = monotonicSeconds();
  std::vector<char> first_pending(static_cast<size_t>(live_people), 0);
  double last_wait_state = rs.received;
  std::thread control([&] {
    rep.scheduling += makeRealtime(o, rep.realtime);
    // Waiting for the people (a replay that starts when the person appears): the run's clock starts at the
    // last of their first frames; the robot stands meanwhile (no command yet), its state watched.
    if (o.wait_for_people && live_people > 0) {
      int have = 0;
      const double limit = monotonicSeconds() + o.people_timeout;
      while (have < live_people) {
        for (size_t i = 0; i < frame.size(); ++i)
          if (!first_pending[i] && people[i]->latest(frame[i])) {
            first_pending[i] = 1;
            ++have;
          }
        if (robot.readState(rs)) last_wait_state = rs.received;
        const double now = monotonicSeconds();
        if (robot.health() == PortHealth::Lost || now - last_wait_state > o.state_timeout) {
          exit = LiveExit::RobotLost;
          break;
        }
        if (now > limit) {
          exit = LiveExit::NoPerson;
          break;
        }
        timespec ts{0, 500000};
        nanosleep(&ts, nullptr);
      }
      mono0 = monotonicSeconds();
    }
    if (exit != LiveExit::Completed) {
      control_done.store(true, std::memory_order_release);
      return;
    }
    double last_state_received = last_wait_state;
    double next = mono0;
    bool braking = false;
    double brake_from = 0;
    RobotPortCommand out;
    out.dof = n;
    out.mode = o.command_mode;
    std::uint64_t sequence = 0;
    long k = 0;
    if (o.control_thread_hook) o.control_thread_hook(true);
    for (;; ++k) {
      // Wait for this cycle's deadline (the only system call of the loop).
      const timespec ts = toTimespec(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      const double start = monotonicSeconds();
      const double late = start - next;
      lateness.add(1e6 * late);
      const double t = static_cast<double>(k) * dt;  // the schedule's time: references, integration
      const double t_now = start - mono0;             // the clock's: arrivals, stale checks, prediction

      // The robot.
      if (robot.readState(rs)) {
        ++rep.robot_states;
        if (rep.robot_states > 1) state_interval.add(1e6 * (rs.received - last_state_received));
        last_state_received = rs.received;
        for (int j = 0; j < n; ++j) {
          q_meas[j] = rs.q[static_cast<size_t>(j)];
          qd_meas[j] = rs.qd[static_cast<size_t>(j)];
        }
        if (!rs.safety_normal) {
          exit = LiveExit::RobotSafetyStop;
          break;
        }
        // The robot's state is some milliseconds old when it arrives (its cycle, the network): compare it
        // with the commands of the last `history` command periods and take the nearest.
        double err = std::numeric_limits<double>::infinity();
        for (int i = 0; i < history_used; ++i) {
          double e = 0;
          for (int j = 0; j < n; ++j) e = std::max(e, std::abs(q_meas[j] - history[static_cast<size_t>(i)][j]));
          err = std::min(err, e);
        }
        {
          double e = 0;
          for (int j = 0; j < n; ++j) e = std::max(e, std::abs(q_meas[j] - state.q[j]));
          err = std::min(err, e);
        }
        if (std::isnan(q_meas.sum())) err = std::numeric_limits<double>::quiet_NaN();
        if (!(err <= o.following_tolerance)) {  // NaN too
          rep.max_following_error_rad = std::isfinite(err) ? std::max(rep.max_following_error_rad, err) : err;
          exit = LiveExit::RobotNotFollowing;
          break;
        }
        rep.max_following_error_rad = std::max(rep.max_following_error_rad, err);
      }
      if (robot.health() == PortHealth::Lost || start - last_state_received > o.state_timeout) {
        exit = LiveExit::RobotLost;
        break;
      }

      // The scene: scripted bodies at t, each person as sensed now.
      scriptScene(c, t, sensed);
      sensed.time = t_now;
      bool stale = false;
      for (size_t h = 0; h < c.humans.size(); ++h) {
        const HumanBodies& hb = c.humans[h];
        if (hb.live) {
          const size_t i = static_cast<size_t>(live_index[h]);
          const bool first_one = first_pending[i] != 0;
          first_pending[i] = 0;
          if (first_one || people[i]->latest(frame[i])) {
            const SkeletonFrame& f = frame[i];
            const double arrival = f.arrival_time - mono0;
            const double frame_time = hb.sensor_clock ? f.sensor_time - mono0 : arrival - hb.live->options().sensing.latency;
            if (hb.live->addFrame(frame_time, arrival, f.position, f.state)) {
              last_arrival[h] = arrival;
              if (frames_used[i]++ == 0) {
                first_frame[i] = t_now;
                first_number[i] = f.frame;
              }
              if (pending_arrival[i] < 0) pending_arrival[i] = f.arrival_time;
            }
          }
          hb.live->sensed(t_now, snaps[h]);
        } else {
          hb.track->sensed(t, snaps[h]);
        }
        placePerson(hb, scene, snaps[h], sensed);
        const bool st = snaps[h].status == HumanStatus::Stale;
        if (st && !was_stale[h]) {
          ++stale_episodes[h];
          if (first_stale[h] < 0) {
            first_stale[h] = t_now;
            arrival_before_stale[h] = last_arrival[h];
            brake_pending[h] = 1;
          }
        }
        was_stale[h] = st;
        stale |= st;
      }
      // The end: the duration ran out or a stop was asked for: brake to rest (as on stale data).
      if (!braking && (t >= o.duration || (stop && stop->load(std::memory_order_relaxed)))) {
        braking = true;
        brake_from = t_now;
        rep.brake_started_s = t_now;
        t_braked = t;
        if (t < o.duration) exit = LiveExit::Stopped;
      }
      sensed.stale = stale || braking;

      sampleReferences(c, c.avoidance == AvoidanceKind::Ssm ? t_task : t, joint_setpoint, refs);

      // The cycle, and the integrated command.
      cycle(ctrl, ws, state, sensed, refs, cmd);
      t_task += cmd.telemetry.speed_scale * dt;
      const bool saturated = integrateVelocity(ctrl, cmd, dt, state.qd) || cmd.telemetry.saturated;
      state.q += dt * state.qd;
      if (c.metrics.contains(t) && t <= run_end) {
        ++sum.control_cycles;
        if (stale) ++sum.stale_cycles;
        if (cmd.telemetry.status != ControlStatus::Ok) ++sum.nonfinite_commands;
        sum.saturated_cycles += saturated ? 1 : 0;
        sum.max_joint_acc_rad_s2 = std::max(sum.max_joint_acc_rad_s2, cmd.qdd.cwiseAbs().maxCoeff());
        sum.max_risk_norm = std::max(sum.max_risk_norm, cmd.telemetry.r_plus_norm);
        const Region region = cmd.telemetry.region;
        if (region == Region::Outside) sum.time_in_region_s.outside += dt;
        else if (region == Region::Protected) sum.time_in_region_s.protected_ += dt;
        else sum.time_in_region_s.boundary += dt;
      }

      // The command, at the command rate.
      if (k % command_every == 0) {
        history[static_cast<size_t>(history_next)] = state.q;
        history_next = (history_next + 1) % static_cast<int>(history.size());
        history_used = std::min(history_used + 1, static_cast<int>(history.size()));
        out.sequence = ++sequence;
        for (int j = 0; j < n; ++j)
          out.value[static_cast<size_t>(j)] = o.command_mode == PortCommandMode::Velocity ? state.qd[j] : state.q[j];
        robot.send(out);
        ++rep.commands_sent;
        const double sent = monotonicSeconds();
        for (size_t h = 0; h < brake_pending.size(); ++h)
          if (brake_pending[h]) {
            first_brake_command[h] = sent - mono0;
            brake_pending[h] = 0;
          }
        for (size_t i = 0; i < pending_arrival.size(); ++i)
          if (pending_arrival[i] >= 0) {
            f2c[i].add(1e6 * (sent - pending_arrival[i]));
            pending_arrival[i] = -1.0;
          }
      }
      // The log record, at the log rate.
      if (k % log_every == 0) {
        if (Record* r = queue.beginPush()) {
          r->t = t;
          r->t_now = t_now;
          r->tel = cmd.telemetry;
          r->saturated = saturated;
          r->q = q_meas;
          r->qd = qd_meas;
          r->qdd = cmd.qdd;
          r->refs = refs;
          r->bodies = sensed.bodies;
          queue.commitPush();
        }
      }
      const double end = monotonicSeconds();
      compute.add(1e6 * (end - start));
      next += dt;
      if (end > next) ++rep.overruns;
      if (end - next > 0.01) {  // more than 10 ms behind: restart the schedule from now
        ++rep.resyncs;
        next = end;
      }
      t_end = t_now;
      if (braking) {
        double speed = 0;
        for (int j = 0; j < n; ++j) speed = std::max(speed, std::abs(state.qd[j]));
        if (speed < 1e-3 || t_now - brake_from > o.brake_time_max) break;
      }
    }
    if (o.control_thread_hook) o.control_thread_hook(false);
    // Stop the robot (its own stop) whatever ended the loop.
    out.mode = PortCommandMode::Stop;
    out.sequence = ++sequence;
    out.value.fill(0.0);
    robot.send(out);
    rep.stopped_s = monotonicSeconds() - mono0;
    control_done.store(true, std::memory_order_release);
  });
  control.join();
  logger.join();

  // ---- the summary ----
  rep.exit = enumName(exit);
  switch (exit) {
    case LiveExit::Completed: exit_message = "the run's duration ran out; braked to rest"; break;
    case LiveExit::Stopped: exit_message = "stopped on request; braked to rest"; break;
    case LiveExit::RobotLost:
      exit_message = robot.health() == PortHealth::Lost ? "the robot's connection broke: " + robot.lastError()
                                                        : "no robot state for longer than " + formatNumber(1e3 * o.state_timeout) + " ms";
      break;
    case LiveExit::RobotNotFollowing:
      exit_message = "the robot did not follow: a joint " + formatSignificant(rep.max_following_error_rad, 3) +
                     " rad from every command of the last 100 ms (tolerance " + formatNumber(o.following_tolerance) + " rad)";
      break;
    case LiveExit::NoPerson:
      exit_message = "no frame from every live person within " + formatNumber(o.people_timeout) + " s (the robot was not moved)";
      break;
    case LiveExit::RobotSafetyStop:
      exit_message = "the robot reports safety status " + std::to_string(rs.safety_status) + " (not normal): stopped";
      break;
  }
  rep.message = exit_message;
  rep.lateness_us = statsOf(lateness);
  rep.compute_us = statsOf(compute);
  rep.robot_state_interval_ms = statsOf(state_interval, 1e-3);
  rep.log_dropped = static_cast<long>(queue.dropped());
  for (size_t h = 0, i = 0; h < c.humans.size(); ++h) {
    if (!c.humans[h].live) continue;
    LivePersonReport& pr = rep.people[i];
    pr.frames_used = frames_used[i];
    pr.first_frame_s = first_frame[i];
    pr.first_frame_number = first_number[i];
    pr.frame_to_command_ms = statsOf(f2c[i], 1e-3);
    pr.stale_episodes = stale_episodes[h];
    pr.first_stale_s = first_stale[h];
    pr.arrival_before_stale_s = arrival_before_stale[h];
    pr.first_brake_command_s = first_brake_command[h];
    people[i]->report(pr);
    sum.human_frames_used += frames_used[i];
    ++i;
  }
  sum.duration_s = t_braked >= 0 ? t_braked : t_end;  // the run's time, without the braking at its end
  sum.cycle_time_us_median = rep.compute_us.median;
  sum.cycle_time_us_p99 = rep.compute_us.p99;
  sum.cycle_time_us_max = rep.compute_us.max;
  sum.wall_time_s = monotonicSeconds() - mono0;
  sum.realtime_factor = sum.wall_time_s > 0 ? t_end / sum.wall_time_s : 0.0;
  if (!std::isfinite(sum.min_distance_m)) sum.min_distance_m = std::numeric_limits<double>::infinity();
  sum.live = rep;
  if (obs) obs->onFinish(sum);
  if (o.realtime) munlockall();
  return sum;
}

}  // namespace riskspace
