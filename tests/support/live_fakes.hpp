// Stand-ins for the live loop's tests without a network: a robot arm in this process (its own thread at the
// robot's rate, velocity or position commands followed within its acceleration limits), and a person whose
// frames come from a recording at the recording's own timing.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "riskspace/human_skeleton.hpp"
#include "riskspace/live.hpp"
#include "riskspace/model.hpp"
#include "riskspace/rt_channel.hpp"
#include "riskspace/timing.hpp"

namespace riskspace::test {

class FakeRobot : public RobotPort {
 public:
  FakeRobot(const Model& model, const Eigen::VectorXd& q0, double rate_hz = 500.0)
      : n_(model.dof()), rate_(rate_hz), acc_(model.accelerationLimits()) {
    for (int j = 0; j < n_; ++j) q_[static_cast<size_t>(j)] = q0[j];
  }
  ~FakeRobot() override { close(); }
  int dof() const noexcept override { return n_; }
  void connect(double) override {
    running_ = true;
    health_ = PortHealth::Connected;
    thread_ = std::thread([this] { run(); });
  }
  bool readState(RobotPortState& out) noexcept override {
    if (!state_.update()) return false;
    out = state_.front();
    return true;
  }
  void send(const RobotPortCommand& c) noexcept override {
    if (c.mode == PortCommandMode::Stop && stop_sent_at_.load() == 0.0) stop_sent_at_ = monotonicSeconds();
    command_.write(c);
  }
  PortHealth health() const noexcept override { return health_.load(); }
  std::string lastError() const override { return health_ == PortHealth::Lost ? "the fake robot was killed" : ""; }
  void close() noexcept override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  std::string describe() const override { return "fake robot (in-process)"; }

  /// The robot dies: no more states, the port reports Lost (when `report`) or just falls silent.
  void kill(bool report) {
    silent_ = true;
    if (report) health_ = PortHealth::Lost;
    killed_at_ = monotonicSeconds();
  }
  /// The arm stops moving whatever it is told (a brake engaged, a drive fault).
  void freeze() { frozen_ = true; }
  double killedAt() const { return killed_at_.load(); }
  /// When the controller first sent a Stop (0: never).
  double stopSentAt() const { return stop_sent_at_.load(); }
  long stopsReceived() const { return stops_.load(); }
  long commandsReceived() const { return commands_.load(); }
  double speed() const { return speed_.load(); }

 private:
  void run() {
    const double dt = 1.0 / rate_;
    double next = monotonicSeconds();
    std::uint64_t seq = 0, last_cmd = 0;
    PortCommandMode mode = PortCommandMode::Velocity;
    std::array<double, kMaxPortJoints> target{};
    while (running_) {
      next += dt;
      std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
          std::chrono::duration<double>(next))));
      if (command_.update()) {
        const RobotPortCommand& c = command_.front();
        if (c.sequence != last_cmd) {
          last_cmd = c.sequence;
          ++commands_;
          mode = c.mode;
          target = c.value;
          if (mode == PortCommandMode::Stop) ++stops_;
        }
      }
      double sp = 0;
      for (int j = 0; j < n_; ++j) {
        const size_t jj = static_cast<size_t>(j);
        const double amax = std::isfinite(acc_[j]) && acc_[j] > 0 ? acc_[j] : 25.0;
        double want = 0;
        if (mode == PortCommandMode::Velocity) want = target[jj];
        else if (mode == PortCommandMode::Position) want = (target[jj] - q_[jj]) / dt;
        if (frozen_) want = 0, qd_[jj] = 0;
        const double dv = std::clamp(want - qd_[jj], -amax * dt, amax * dt);
        qd_[jj] += dv;
        if (frozen_) qd_[jj] = 0;
        q_[jj] += qd_[jj] * dt;
        sp = std::max(sp, std::abs(qd_[jj]));
      }
      speed_ = sp;
      if (silent_) continue;
      RobotPortState& s = state_.back();
      s.dof = n_;
      s.q = q_;
      s.qd = qd_;
      s.robot_time = static_cast<double>(++seq) * dt;
      s.received = monotonicSeconds();
      s.sequence = seq;
      s.safety_status = 1;
      s.safety_normal = true;
      state_.publish();
    }
  }

  int n_;
  double rate_;
  Eigen::VectorXd acc_;
  std::array<double, kMaxPortJoints> q_{}, qd_{};
  LatestValue<RobotPortState> state_;
  LatestValue<RobotPortCommand> command_;
  std::atomic<bool> running_{false}, silent_{false}, frozen_{false};
  std::atomic<PortHealth> health_{PortHealth::Disconnected};
  std::atomic<double> killed_at_{-1}, speed_{0}, stop_sent_at_{0.0};
  std::atomic<long> stops_{0}, commands_{0};
  std::thread thread_;
};

/// A person whose frame k "arrives" at start + (t_k − t_0) + latency (sensor time start + t_k − t_0), computed
/// on demand from the monotonic clock (wait-free); silent from `silence_at` [s after start] on.
class RecordingSource : public FrameSource {
 public:
  RecordingSource(const HumanRecording& rec, double start, double skip_s = 0.0, double latency = 0.0)
      : rec_(rec), start_(start), skip_(skip_s), latency_(latency) {
    while (next_ < rec_.frames.size() && rec_.frames[next_].t - rec_.frames.front().t < skip_) ++next_;
  }
  bool latest(SkeletonFrame& out) noexcept override {
    const double now = monotonicSeconds();
    const double t0 = rec_.frames.front().t + skip_;
    size_t k = next_;
    bool any = false;
    while (k < rec_.frames.size() && start_ + (rec_.frames[k].t - t0) + latency_ <= now && now - start_ < silence_at_) {
      ++k;
      any = true;
    }
    if (!any) return false;
    next_ = k;
    const HumanFrame& f = rec_.frames[k - 1];
    out.frame = static_cast<long>(k - 1);
    out.sensor_time = start_ + (f.t - t0);
    out.arrival_time = out.sensor_time + latency_;
    out.position = f.position;
    out.state = f.state;
    out.sequence = k;
    ++delivered_;
    return true;
  }
  void silenceAt(double s) { silence_at_ = s; }
  /// Starts the recording's clock again from `start` (before any frame is taken).
  void restart(double start) { start_ = start; }
  long delivered() const { return delivered_.load(); }

 private:
  HumanRecording rec_;
  std::atomic<double> start_;
  double skip_, latency_;
  size_t next_ = 0;
  std::atomic<double> silence_at_{1e300};
  std::atomic<long> delivered_{0};
};

}  // namespace riskspace::test
