#include "riskspace/ur_sim.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

#include "riskspace/controller.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/mujoco_plant.hpp"
#include "riskspace/timing.hpp"
#include "ur_socket.hpp"

namespace riskspace {

namespace {

constexpr double kUnknownAcceleration = 1e6;  // [rad/s²] stands for an unknown acceleration limit
constexpr double kUnknownVelocity = 1e3;      // [rad/s]
constexpr double kMaxTargetSpeed = 20.0;      // [rad/s] the program ignores servoj targets further than this per step

void checkArm(const Model& model, const Eigen::VectorXd& q0, const char* what) {
  if (model.dof() != 6)
    throw InputError(model.source(), 0, "robot", std::to_string(model.dof()) + " dofs",
                     std::string(what) + " simulates a six-joint Universal Robots arm");
  if (q0.size() != 6) throw InputError(model.source(), 0, "q0", std::to_string(q0.size()) + " values", "expected 6");
  for (int j = 0; j < 6; ++j) {
    if (!std::isfinite(q0[j]) || (model.hasPositionLimits(j) && (q0[j] < model.lowerLimits()[j] || q0[j] > model.upperLimits()[j])))
      throw InputError(model.source(), 0, "q0[" + std::to_string(j) + "]", formatNumber(q0[j]), "outside the joint's limits");
  }
}

}  // namespace

// ---- the arms -------------------------------------------------------------------------------------------

/// The commanded motion within the limits: the velocity reference q̇_c of each joint, moved toward what the
/// command asks by at most a·dt per step.
struct detail::ArmProfile {
  std::array<double, 6> lower{}, upper{}, vmax{}, amax{};
  std::array<bool, 6> limited{};
  double stop_deceleration = kStopjDeceleration;
  std::array<double, 6> qd_ref{};

  ArmProfile(const Model& m, double stop_decel) : stop_deceleration(stop_decel) {
    for (int j = 0; j < 6; ++j) {
      const auto k = static_cast<std::size_t>(j);
      limited[k] = m.hasPositionLimits(j);
      lower[k] = m.lowerLimits()[j];
      upper[k] = m.upperLimits()[j];
      const double v = m.velocityLimits()[j], a = m.accelerationLimits()[j];
      vmax[k] = std::isfinite(v) && v > 0 ? v : kUnknownVelocity;
      amax[k] = std::isfinite(a) && a > 0 ? a : kUnknownAcceleration;
    }
    if (!(stop_deceleration > 0) || !std::isfinite(stop_deceleration))
      throw InputError("KinematicArm", 0, "stop_deceleration", formatNumber(stop_decel), "expected a positive deceleration [rad/s²]");
  }

  /// Updates qd_ref for one step from position q; qdd_out (optional) the acceleration it took.
  void step(double dt, PortCommandMode mode, const double* target, const double* q, double* qdd_out) noexcept {
    for (std::size_t j = 0; j < 6; ++j) {
      double a = amax[j];
      const double v = vmax[j];
      double vd = 0.0;
      if (mode == PortCommandMode::Velocity && target && std::isfinite(target[j])) {
        vd = target[j];
      } else if (mode == PortCommandMode::Position && target && std::isfinite(target[j])) {
        const double e = target[j] - q[j];
        vd = std::copysign(std::min(std::abs(e) / dt, std::sqrt(2.0 * a * std::abs(e))), e);
      } else {
        a = std::min(a, stop_deceleration);
      }
      vd = std::clamp(vd, -v, v);
      if (limited[j]) {  // slow enough to stop at the position limits
        vd = std::min(vd, std::sqrt(2.0 * a * std::max(0.0, upper[j] - q[j])));
        vd = std::max(vd, -std::sqrt(2.0 * a * std::max(0.0, q[j] - lower[j])));
      }
      const double dv = std::clamp(vd - qd_ref[j], -a * dt, a * dt);
      qd_ref[j] += dv;
      if (qdd_out) qdd_out[j] = dv / dt;
    }
  }
};

KinematicArm::KinematicArm(const Model& model, const Eigen::VectorXd& q0, double stop_deceleration) {
  checkArm(model, q0, "KinematicArm");
  profile_ = std::make_unique<detail::ArmProfile>(model, stop_deceleration);
  for (int j = 0; j < 6; ++j) q_[j] = q0[j];
}

KinematicArm::~KinematicArm() = default;

void KinematicArm::step(double dt, PortCommandMode mode, const double* target) {
  if (!(dt > 0)) return;
  profile_->step(dt, mode, target, q_, nullptr);
  for (std::size_t j = 0; j < 6; ++j) {
    qd_[j] = profile_->qd_ref[j];
    q_[j] += qd_[j] * dt;
    if (profile_->limited[j] && (q_[j] >= profile_->upper[j] || q_[j] <= profile_->lower[j])) {
      q_[j] = std::clamp(q_[j], profile_->lower[j], profile_->upper[j]);
      qd_[j] = profile_->qd_ref[j] = 0.0;
    }
  }
}

void KinematicArm::state(double* q, double* qd) const {
  for (int j = 0; j < 6; ++j) {
    q[j] = q_[j];
    qd[j] = qd_[j];
  }
}

struct MujocoArm::Impl {
  Impl(const Model& m, const std::string& urdf, const std::string& source, double timestep, double stop_decel)
      : model(m), plant(m, urdf, source, Scene{}, timestep), profile(m, stop_decel), dt(timestep) {}
  Model model;
  MujocoPlant plant;
  detail::ArmProfile profile;
  double dt;
  double gain = 50.0;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6, 6);
  Eigen::VectorXd F = Eigen::VectorXd::Zero(6), q = Eigen::VectorXd::Zero(6), qd = Eigen::VectorXd::Zero(6),
                  qdd_c = Eigen::VectorXd::Zero(6), qd_c = Eigen::VectorXd::Zero(6), tau = Eigen::VectorXd::Zero(6);
  std::atomic<std::uint64_t> saturated{0};
};

MujocoArm::MujocoArm(const Model& model, const std::string& urdf_text, const std::string& urdf_source,
                     const Eigen::VectorXd& q0, double timestep, double velocity_gain, double stop_deceleration) {
  checkArm(model, q0, "MujocoArm");
  if (urdf_text.empty())
    throw InputError(model.source(), 0, "robot", model.name(), "the MuJoCo arm needs the robot's URDF (not a DH table)");
  if (!(timestep > 0) || !(velocity_gain > 0))
    throw InputError("MujocoArm", 0, "timestep / velocity_gain", formatNumber(timestep) + " / " + formatNumber(velocity_gain),
                     "expected positive values");
  impl_ = std::make_unique<Impl>(model, urdf_text, urdf_source, timestep, stop_deceleration);
  impl_->gain = velocity_gain;
  impl_->plant.setState(q0, Eigen::VectorXd::Zero(6));
  impl_->q = q0;
}

MujocoArm::~MujocoArm() = default;

void MujocoArm::step(double dt, PortCommandMode mode, const double* target) {
  Impl& p = *impl_;
  (void)dt;  // MuJoCo's own timestep (the controller's step)
  p.plant.getState(p.q, p.qd);
  double qdd[6];
  p.profile.step(p.dt, mode, target, p.q.data(), qdd);
  for (int j = 0; j < 6; ++j) {
    p.qd_c[j] = p.profile.qd_ref[static_cast<std::size_t>(j)];
    p.qdd_c[j] = qdd[j];
  }
  p.plant.dynamics(p.M, p.F);
  computedTorque(p.M, p.F, p.qdd_c, p.qd_c, p.qd, p.gain, p.tau);
  bool clipped = false;
  for (int j = 0; j < 6; ++j) {
    const double lim = p.model.effortLimits()[j];
    if (std::isfinite(lim) && lim > 0 && std::abs(p.tau[j]) > lim) {
      p.tau[j] = std::copysign(lim, p.tau[j]);
      clipped = true;
    }
  }
  if (clipped) p.saturated.fetch_add(1, std::memory_order_relaxed);
  p.plant.step(p.tau);
  p.plant.getState(p.q, p.qd);
}

void MujocoArm::state(double* q, double* qd) const {
  for (int j = 0; j < 6; ++j) {
    q[j] = impl_->q[j];
    qd[j] = impl_->qd[j];
  }
}

std::uint64_t MujocoArm::torqueSaturatedSteps() const noexcept { return impl_->saturated.load(); }

// ---- the simulated controller ---------------------------------------------------------------------------

namespace {

using detail::IoResult;
using detail::Socket;

// The RTDE outputs the stand-in has.
enum class Var : std::uint8_t { Timestamp, ActualQ, ActualQd, RobotMode, SafetyMode, SafetyStatus, RuntimeState, SpeedScaling, TargetSpeedFraction };
struct VarInfo {
  Var var;
  const char* name;
  ur::RtdeFieldType type;
};
constexpr std::array<VarInfo, 9> kVars{{
    {Var::Timestamp, "timestamp", ur::RtdeFieldType::Double},
    {Var::ActualQ, "actual_q", ur::RtdeFieldType::Vector6d},
    {Var::ActualQd, "actual_qd", ur::RtdeFieldType::Vector6d},
    {Var::RobotMode, "robot_mode", ur::RtdeFieldType::Int32},
    {Var::SafetyMode, "safety_mode", ur::RtdeFieldType::Int32},
    {Var::SafetyStatus, "safety_status", ur::RtdeFieldType::Int32},
    {Var::RuntimeState, "runtime_state", ur::RtdeFieldType::Uint32},
    {Var::SpeedScaling, "speed_scaling", ur::RtdeFieldType::Double},
    {Var::TargetSpeedFraction, "target_speed_fraction", ur::RtdeFieldType::Double},
}};

struct Snapshot {
  double time = 0.0;
  double q[6]{}, qd[6]{};
  bool program = false;
};

struct RtdeClient {
  Socket socket;
  std::array<std::uint8_t, 8192> rx{};
  std::size_t rx_len = 0;
  bool has_recipe = false, started = false;
  std::uint8_t recipe_id = 0;
  int nvars = 0;
  std::array<Var, ur::RtdeRecipe::kMaxFields> vars{};
  double period = 0.002, next_send = 0.0;
};

constexpr int kMaxRtdeClients = 4;

}  // namespace

struct UrSimServer::Impl {
  UrSimOptions o;
  std::unique_ptr<SimArm> arm;
  Socket rtde_listener, script_listener;
  int rtde_port = 0, script_port = 0;
  std::atomic<bool> stop{false};
  std::thread control_thread, rtde_thread, program_thread;

  // Counters.
  std::atomic<std::uint64_t> steps{0}, programs{0}, messages{0}, missed{0}, timeouts{0}, stops{0}, disconnects{0},
      bad{0}, rtde_clients{0}, data_packages{0};
  std::atomic<bool> program_running{false};
  std::atomic<std::int32_t> mode{static_cast<std::int32_t>(ur::ControlMode::Stopped)};
  std::atomic<std::int32_t> safety_status{ur::kSafetyNormal};

  // The control thread's state, shared with the RTDE thread and the accessors.
  mutable std::mutex snapshot_mutex;
  Snapshot snapshot;

  // A program that connected back, handed from the program thread to the control thread.
  std::mutex handoff_mutex;
  Socket pending_reverse;

  // ---- the control thread: the controller's steps and the running program ----
  void controlLoop() {
    setThreadRealtimePriority(o.thread_priority);
    const double dt = o.step;
    Socket reverse;
    std::array<std::uint8_t, 64 * ur::kReverseMessageSize> rx{};
    std::size_t rx_len = 0;
    ur::ControlMode m = ur::ControlMode::Stopped;
    double read_timeout = 0.0, last_message = 0.0;
    double servo_q[6]{}, speed_qd[6]{}, q[6]{}, qd[6]{};
    bool fresh = false;
    arm->state(q, qd);
    auto endProgram = [&](std::atomic<std::uint64_t>& why) {
      if (reverse.valid()) ::shutdown(reverse.fd(), SHUT_RDWR);
      reverse.reset();
      rx_len = 0;
      m = ur::ControlMode::Stopped;
      program_running.store(false);
      why.fetch_add(1);  // counted last: whoever sees the count sees the program ended
    };
    std::uint64_t tick = 0;
    double next = monotonicSeconds();
    while (!stop.load(std::memory_order_relaxed)) {
      next += dt;
      const double wall = monotonicSeconds();
      // Behind: the cycles run back to back until the arm has caught up with the clock (a real arm does not
      // wait for its controller's computer); far behind (the process was paused): start again.
      if (next < wall - 0.25) next = wall + dt;
      detail::sleepUntil(next);
      const double now = monotonicSeconds();
      {
        std::lock_guard lock(handoff_mutex);
        if (pending_reverse.valid()) {
          if (reverse.valid()) ::shutdown(reverse.fd(), SHUT_RDWR);  // a new program replaces the running one
          reverse = std::move(pending_reverse);
          rx_len = 0;
          m = ur::ControlMode::Uninitialized;
          read_timeout = 0.0;  // the first read waits as long as it takes
          last_message = now;
          program_running.store(true);
        }
      }
      bool got = false;
      if (reverse.valid()) {
        bool closed = false;
        while (rx_len < rx.size()) {
          const ssize_t n = ::recv(reverse.fd(), rx.data() + rx_len, rx.size() - rx_len, MSG_DONTWAIT);
          if (n > 0) {
            rx_len += static_cast<std::size_t>(n);
            continue;
          }
          if (n < 0 && errno == EINTR) continue;
          if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK)) closed = true;
          break;
        }
        std::size_t used = 0;
        while (reverse.valid() && rx_len - used >= ur::kReverseMessageSize) {
          ur::ReverseMessage msg;
          const bool known =
              ur::decodeReverseMessage(std::span<const std::uint8_t, ur::kReverseMessageSize>(rx.data() + used, ur::kReverseMessageSize), msg);
          used += ur::kReverseMessageSize;
          messages.fetch_add(1, std::memory_order_relaxed);
          got = true;
          read_timeout = msg.read_timeout_ms / 1000.0;
          last_message = now;
          const auto mm = static_cast<ur::ControlMode>(msg.mode);
          if (!known) bad.fetch_add(1, std::memory_order_relaxed);
          if (known && mm == ur::ControlMode::Servoj) {
            if (m != ur::ControlMode::Servoj) std::copy(q, q + 6, servo_q);
            bool reachable = true;
            for (std::size_t j = 0; j < 6; ++j) reachable &= std::abs(msg.values[j] - servo_q[j]) / dt <= kMaxTargetSpeed;
            if (reachable) std::copy(msg.values.begin(), msg.values.end(), servo_q);
            fresh = true;
            m = ur::ControlMode::Servoj;
          } else if (known && mm == ur::ControlMode::Speedj) {
            std::copy(msg.values.begin(), msg.values.end(), speed_qd);
            m = ur::ControlMode::Speedj;
          } else if (known && mm == ur::ControlMode::Stopped) {
            endProgram(stops);
          } else {
            m = ur::ControlMode::Idle;
          }
        }
        if (reverse.valid()) {
          std::memmove(rx.data(), rx.data() + used, rx_len - used);
          rx_len -= used;
          if (closed) {
            endProgram(disconnects);
          } else if (!got && read_timeout > 0 && now - last_message > read_timeout) {
            endProgram(timeouts);
          }
        }
      }
      // A missed cycle keeps the last command.
      if (reverse.valid() && !got && (m == ur::ControlMode::Servoj || m == ur::ControlMode::Speedj))
        missed.fetch_add(1, std::memory_order_relaxed);
      if (m == ur::ControlMode::Servoj) {
        if (!fresh)
          for (int j = 0; j < 6; ++j) servo_q[j] += qd[j] * dt;
        fresh = false;
        arm->step(dt, PortCommandMode::Position, servo_q);
      } else if (m == ur::ControlMode::Speedj) {
        arm->step(dt, PortCommandMode::Velocity, speed_qd);
      } else {
        arm->step(dt, PortCommandMode::Stop, nullptr);
      }
      arm->state(q, qd);
      ++tick;
      mode.store(static_cast<std::int32_t>(m), std::memory_order_relaxed);
      steps.store(tick, std::memory_order_relaxed);
      {
        std::lock_guard lock(snapshot_mutex);
        snapshot.time = static_cast<double>(tick) * dt;
        std::copy(q, q + 6, snapshot.q);
        std::copy(qd, qd + 6, snapshot.qd);
        snapshot.program = reverse.valid();
      }
    }
    if (reverse.valid()) ::shutdown(reverse.fd(), SHUT_RDWR);
  }

  // ---- the RTDE thread ----
  static void sendTo(RtdeClient& c, const std::uint8_t* data, std::size_t size) noexcept {
    int err = 0;
    if (size == 0 || !c.socket.valid()) return;
    if (detail::sendAll(c.socket.fd(), data, size, monotonicSeconds() + 0.02, err) != IoResult::Ok) c.socket.reset();
  }

  void handlePackage(RtdeClient& c, const ur::RtdeHeader& h, std::span<const std::uint8_t> payload, std::uint8_t& next_recipe_id) {
    std::array<std::uint8_t, 4096> tx{};
    using T = ur::RtdePackageType;
    switch (static_cast<T>(h.type)) {
      case T::RequestProtocolVersion: {
        std::uint16_t v = 0;
        const bool ok = ur::decodeRequestProtocolVersion(payload, v) && v == ur::kRtdeProtocolVersion;
        sendTo(c, tx.data(), ur::encodeAcceptAnswer(tx, T::RequestProtocolVersion, ok));
        break;
      }
      case T::GetUrcontrolVersion:
        sendTo(c, tx.data(), ur::encodeUrcontrolVersionAnswer(tx, o.version));
        break;
      case T::SetupOutputs: {
        double frequency = 0;
        std::string_view names;
        if (!ur::decodeSetupOutputs(payload, frequency, names)) {
          sendTo(c, tx.data(), ur::encodeTextMessage(tx, "malformed output setup", "riskspace robot-sim", 1));
          break;
        }
        const double max_rate = o.version.major >= 5 ? ur::kEseriesFrequency : ur::kCb3Frequency;
        const bool rate_ok = frequency > 0 && frequency <= max_rate;
        // The answer: one type per name, NOT_FOUND for the names this stand-in has not.
        std::array<char, 64 * 14> types{};
        std::size_t tl = 0;
        int n = 0;
        bool all_found = rate_ok;
        std::array<Var, ur::RtdeRecipe::kMaxFields> vars{};
        for (std::size_t s = 0; s <= names.size() && n < ur::RtdeRecipe::kMaxFields;) {
          const std::size_t comma = names.find(',', s);
          const std::string_view name = names.substr(s, comma == std::string_view::npos ? std::string_view::npos : comma - s);
          s = comma == std::string_view::npos ? names.size() + 1 : comma + 1;
          const char* type = "NOT_FOUND";
          if (rate_ok)
            for (const auto& v : kVars)
              if (name == v.name) {
                type = ur::rtdeFieldTypeName(v.type);
                vars[static_cast<std::size_t>(n)] = v.var;
              }
          if (std::strcmp(type, "NOT_FOUND") == 0) all_found = false;
          const std::size_t len = std::strlen(type);
          if (tl) types[tl++] = ',';
          std::memcpy(types.data() + tl, type, len);
          tl += len;
          ++n;
        }
        if (!rate_ok)
          sendTo(c, tx.data(), ur::encodeTextMessage(tx, "output frequency out of range", "riskspace robot-sim", 1));
        const std::uint8_t id = all_found ? next_recipe_id++ : 0;
        c.has_recipe = all_found;
        c.started = false;
        c.recipe_id = id;
        c.nvars = n;
        c.vars = vars;
        c.period = rate_ok ? 1.0 / frequency : 1.0;
        sendTo(c, tx.data(), ur::encodeSetupAnswer(tx, T::SetupOutputs, id, {types.data(), tl}));
        break;
      }
      case T::SetupInputs: {
        std::string_view names;
        if (!ur::decodeSetupInputs(payload, names)) break;
        // No inputs are simulated: every name is NOT_FOUND.
        std::array<char, 64 * 10> types{};
        std::size_t tl = 0;
        for (std::size_t s = 0, n = 0; s <= names.size() && n < 64; ++n) {
          const std::size_t comma = names.find(',', s);
          s = comma == std::string_view::npos ? names.size() + 1 : comma + 1;
          if (tl) types[tl++] = ',';
          std::memcpy(types.data() + tl, "NOT_FOUND", 9);
          tl += 9;
        }
        sendTo(c, tx.data(), ur::encodeSetupAnswer(tx, T::SetupInputs, 0, {types.data(), tl}));
        break;
      }
      case T::Start:
        c.started = c.has_recipe;
        c.next_send = monotonicSeconds();
        sendTo(c, tx.data(), ur::encodeAcceptAnswer(tx, T::Start, c.started));
        break;
      case T::Pause:
        c.started = false;
        sendTo(c, tx.data(), ur::encodeAcceptAnswer(tx, T::Pause, true));
        break;
      default:  // text messages and input data packages from the client: nothing simulated
        break;
    }
  }

  void sendData(RtdeClient& c, const Snapshot& s) noexcept {
    std::array<std::uint8_t, 4096> tx{};
    ur::RtdeDataWriter w(tx, c.recipe_id);
    const std::int32_t safety = safety_status.load(std::memory_order_relaxed);
    for (int i = 0; i < c.nvars; ++i) {
      switch (c.vars[static_cast<std::size_t>(i)]) {
        case Var::Timestamp: w.putDouble(s.time); break;
        case Var::ActualQ: w.putVector6d(s.q); break;
        case Var::ActualQd: w.putVector6d(s.qd); break;
        case Var::RobotMode: w.putInt32(ur::kRobotModeRunning); break;
        case Var::SafetyMode:
        case Var::SafetyStatus: w.putInt32(safety); break;
        case Var::RuntimeState: w.putUint32(s.program ? ur::kRuntimePlaying : ur::kRuntimeStopped); break;
        case Var::SpeedScaling:
        case Var::TargetSpeedFraction: w.putDouble(1.0); break;
      }
    }
    sendTo(c, tx.data(), w.finish());
    if (c.socket.valid()) data_packages.fetch_add(1, std::memory_order_relaxed);
  }

  void rtdeLoop() {
    setThreadRealtimePriority(o.thread_priority);
    std::array<RtdeClient, kMaxRtdeClients> clients;
    std::uint8_t next_recipe_id = 1;
    while (!stop.load(std::memory_order_relaxed)) {
      std::array<pollfd, kMaxRtdeClients + 1> fds{};
      fds[0] = {rtde_listener.fd(), POLLIN, 0};
      int n = 1;
      double wake = monotonicSeconds() + 0.01;
      std::array<int, kMaxRtdeClients + 1> index{};
      for (int i = 0; i < kMaxRtdeClients; ++i) {
        RtdeClient& c = clients[static_cast<std::size_t>(i)];
        if (!c.socket.valid()) continue;
        fds[static_cast<std::size_t>(n)] = {c.socket.fd(), POLLIN, 0};
        index[static_cast<std::size_t>(n++)] = i;
        if (c.started) wake = std::min(wake, c.next_send);
      }
      const double wait = std::max(0.0, wake - monotonicSeconds());
      timespec ts{static_cast<time_t>(wait), static_cast<long>((wait - std::floor(wait)) * 1e9)};
      if (::ppoll(fds.data(), static_cast<nfds_t>(n), &ts, nullptr) < 0 && errno != EINTR) break;
      if (fds[0].revents & POLLIN) {
        std::string err;
        Socket s = detail::acceptTcp(rtde_listener.fd(), 0.0, nullptr, err);
        if (s.valid()) {
          bool placed = false;
          for (auto& c : clients)
            if (!c.socket.valid()) {
              c = RtdeClient{};
              c.socket = std::move(s);
              placed = true;
              rtde_clients.fetch_add(1);
              break;
            }
          (void)placed;  // a fifth client is closed (s goes out of scope)
        }
      }
      for (int k = 1; k < n; ++k) {
        RtdeClient& c = clients[static_cast<std::size_t>(index[static_cast<std::size_t>(k)])];
        if (!(fds[static_cast<std::size_t>(k)].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const ssize_t got = ::recv(c.socket.fd(), c.rx.data() + c.rx_len, c.rx.size() - c.rx_len, MSG_DONTWAIT);
        if (got == 0 || (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          c.socket.reset();
          continue;
        }
        if (got > 0) c.rx_len += static_cast<std::size_t>(got);
        while (c.socket.valid()) {
          ur::RtdeHeader h;
          const ur::Framing f = ur::frameRtde({c.rx.data(), c.rx_len}, h);
          if (f == ur::Framing::Incomplete) {
            if (c.rx_len == c.rx.size()) c.socket.reset();  // a package larger than anything a client sends
            break;
          }
          if (f == ur::Framing::Malformed) {
            c.socket.reset();
            break;
          }
          handlePackage(c, h, ur::rtdePayload({c.rx.data(), c.rx_len}, h), next_recipe_id);
          std::memmove(c.rx.data(), c.rx.data() + h.size, c.rx_len - h.size);
          c.rx_len -= h.size;
        }
      }
      const double now = monotonicSeconds();
      bool any_due = false;
      for (auto& c : clients) any_due |= c.socket.valid() && c.started && now >= c.next_send;
      if (!any_due) continue;
      Snapshot s;
      {
        std::lock_guard lock(snapshot_mutex);
        s = snapshot;
      }
      for (auto& c : clients) {
        if (!(c.socket.valid() && c.started && now >= c.next_send)) continue;
        sendData(c, s);
        c.next_send += c.period;
        if (c.next_send < now) c.next_send = now + c.period;
      }
    }
  }

  // ---- the program thread: the script port ----
  void programLoop() {
    while (!stop.load(std::memory_order_relaxed)) {
      std::string err;
      Socket conn = detail::acceptTcp(script_listener.fd(), monotonicSeconds() + 0.05, &stop, err);
      if (!conn.valid()) continue;
      // The program: until its closing `end` (a line of its own at the start) or the sender closes.
      std::string text;
      const double deadline = monotonicSeconds() + 2.0;
      std::array<std::uint8_t, 4096> buf{};
      while (!stop.load() && monotonicSeconds() < deadline) {
        std::size_t got = 0;
        int e = 0;
        const IoResult r = detail::recvSome(conn.fd(), buf.data(), buf.size(), got, std::min(deadline, monotonicSeconds() + 0.05), e);
        if (r == IoResult::Ok) {
          text.append(reinterpret_cast<const char*>(buf.data()), got);
          if (text.rfind("def ", 0) == 0 && (text.find("\nend\n") != std::string::npos || text.ends_with("\nend"))) break;
        } else if (r != IoResult::Timeout) {
          break;
        }
      }
      conn.reset();
      std::string host;
      int port = 0;
      if (text.rfind("def ", 0) != 0 || !ur::findReverseAddress(text, host, port)) continue;  // not a program for the reverse interface
      // Connect back: five tries, 0.2 s apart, as the program does.
      for (int attempt = 0; attempt < 5 && !stop.load(); ++attempt) {
        Socket s = detail::connectTcp(host, port, monotonicSeconds() + 0.2, err);
        if (s.valid()) {
          programs.fetch_add(1);
          std::lock_guard lock(handoff_mutex);
          pending_reverse = std::move(s);
          break;
        }
        const double until = monotonicSeconds() + 0.2;
        while (!stop.load() && monotonicSeconds() < until) std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
};

UrSimServer::UrSimServer(std::unique_ptr<SimArm> arm, UrSimOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& p = *impl_;
  if (!arm) throw InputError("UrSimServer", 0, "arm", "null", "expected an arm to drive");
  if (!(options.step > 0 && options.step <= 0.1))
    throw InputError("UrSimServer", 0, "step", formatNumber(options.step), "expected 0 < step <= 0.1 s");
  p.o = options;
  p.arm = std::move(arm);
  std::string err;
  p.rtde_listener = detail::listenTcp("127.0.0.1", options.rtde_port, p.rtde_port, err);
  if (!p.rtde_listener.valid()) throw ConnectionError("robot-sim: cannot serve RTDE on 127.0.0.1:" + std::to_string(options.rtde_port) + ": " + err);
  p.script_listener = detail::listenTcp("127.0.0.1", options.script_port, p.script_port, err);
  if (!p.script_listener.valid())
    throw ConnectionError("robot-sim: cannot listen for programs on 127.0.0.1:" + std::to_string(options.script_port) + ": " + err);
  {
    Snapshot s;
    p.arm->state(s.q, s.qd);
    p.snapshot = s;
  }
  p.control_thread = std::thread([&p] { p.controlLoop(); });
  p.rtde_thread = std::thread([&p] { p.rtdeLoop(); });
  p.program_thread = std::thread([&p] { p.programLoop(); });
}

UrSimServer::~UrSimServer() { stop(); }

int UrSimServer::rtdePort() const noexcept { return impl_->rtde_port; }
int UrSimServer::scriptPort() const noexcept { return impl_->script_port; }

void UrSimServer::stop() noexcept {
  Impl& p = *impl_;
  p.stop.store(true);
  if (p.control_thread.joinable()) p.control_thread.join();
  if (p.rtde_thread.joinable()) p.rtde_thread.join();
  if (p.program_thread.joinable()) p.program_thread.join();
  p.rtde_listener.reset();
  p.script_listener.reset();
  std::lock_guard lock(p.handoff_mutex);
  p.pending_reverse.reset();
}

bool UrSimServer::stopped() const noexcept { return impl_->stop.load(); }

UrSimCounters UrSimServer::counters() const noexcept {
  const Impl& p = *impl_;
  UrSimCounters c;
  c.steps = p.steps.load();
  c.programs = p.programs.load();
  c.messages = p.messages.load();
  c.missed_cycles = p.missed.load();
  c.timeouts = p.timeouts.load();
  c.stops = p.stops.load();
  c.disconnects = p.disconnects.load();
  c.bad_messages = p.bad.load();
  c.rtde_clients = p.rtde_clients.load();
  c.data_packages = p.data_packages.load();
  return c;
}

void UrSimServer::armState(double* q, double* qd) const {
  std::lock_guard lock(impl_->snapshot_mutex);
  std::copy(impl_->snapshot.q, impl_->snapshot.q + 6, q);
  std::copy(impl_->snapshot.qd, impl_->snapshot.qd + 6, qd);
}

double UrSimServer::robotTime() const {
  std::lock_guard lock(impl_->snapshot_mutex);
  return impl_->snapshot.time;
}

bool UrSimServer::programRunning() const noexcept { return impl_->program_running.load(); }

ur::ControlMode UrSimServer::controlMode() const noexcept {
  return static_cast<ur::ControlMode>(impl_->mode.load());
}

void UrSimServer::setSafetyStatus(std::int32_t status) noexcept { impl_->safety_status.store(status); }

}  // namespace riskspace
