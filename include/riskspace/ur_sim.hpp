// A simulated Universal Robots controller on 127.0.0.1: a TEST STAND-IN that speaks the protocols UrRobotPort
// speaks (RTDE version 2, the program text on the script port, the reverse interface), so that the port and
// the control loop can be tested without a robot. It is not a robot: the compatibility test is a real UR
// (or UR's own URSim). What it simulates and what it does not: docs/ur.md.
//
//   RTDE server      version negotiation (version 2 only), the controller's version, output setup (NOT_FOUND
//                    for names it does not have, as the real one answers), START / PAUSE, data packages at
//                    the recipe's frequency; inputs are answered NOT_FOUND (none simulated)
//   script listener  receives the program text, finds the reverse host and port in it, connects back
//   the program      what data/ur/external_control.urscript does, each 2 ms step: reads the messages that
//                    arrived; speedj and servoj targets; a step without a message (a missed cycle) keeps the
//                    last command (servoj extrapolates at the arm's speed); no message within the read
//                    timeout, or MODE_STOPPED, or the computer closing the connection: the arm brakes
//                    (stopj's 4 rad/s²) and the program ends (a new program can be sent)
//   the arm          a SimArm: kinematic (the model's velocity, acceleration and position limits) or MuJoCo
//                    (computed torque within the effort limits)
// Paced by the monotonic clock (one step every 2 ms, absolute deadlines).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "riskspace/model.hpp"
#include "riskspace/robot_port.hpp"
#include "riskspace/ur_protocol.hpp"

namespace riskspace {

namespace detail {
struct ArmProfile;  // the commanded motion within the limits (ur_sim.cpp)
}

/// The arm a simulated controller drives, one control step at a time (six joints).
struct SimArm {
  virtual ~SimArm() = default;
  /// Advances by `dt` [s]. Velocity: `target` are joint velocities [rad/s]; Position: joint positions [rad];
  /// Stop: brake to rest (`target` unused).
  virtual void step(double dt, PortCommandMode mode, const double* target) = 0;
  virtual void state(double* q, double* qd) const = 0;
};

/// STOPJ_ACCELERATION of UR's program and of data/ur/external_control.urscript [rad/s²].
constexpr double kStopjDeceleration = 4.0;

/// Follows the commands exactly, within the model's limits: velocity, acceleration (an unknown one: 1e6 rad/s²),
/// and the position limits (it brakes at the acceleration limit so as to stop at a limit, and is clamped there).
/// Position commands are approached as fast as the limits allow without overshoot; Stop brakes at
/// min(stop_deceleration, acceleration limit).
class KinematicArm final : public SimArm {
 public:
  /// InputError unless the model has six dofs and q0 six values inside the limits.
  KinematicArm(const Model& model, const Eigen::VectorXd& q0, double stop_deceleration = kStopjDeceleration);
  ~KinematicArm() override;
  void step(double dt, PortCommandMode mode, const double* target) override;
  void state(double* q, double* qd) const override;

 private:
  std::unique_ptr<detail::ArmProfile> profile_;
  double q_[6]{}, qd_[6]{};
};

/// The MuJoCo plant (mujoco_plant.hpp) under computed torque: the commanded motion is shaped within the limits
/// as KinematicArm does (q̇_c, q̈_c), and τ = M (q̈_c + K (q̇_c − q̇)) + F, clipped at the effort limits.
class MujocoArm final : public SimArm {
 public:
  /// InputError when this build has no MuJoCo or MuJoCo rejects the robot (see MujocoPlant).
  MujocoArm(const Model& model, const std::string& urdf_text, const std::string& urdf_source, const Eigen::VectorXd& q0,
            double timestep = 0.002, double velocity_gain = 50.0, double stop_deceleration = kStopjDeceleration);
  ~MujocoArm() override;
  void step(double dt, PortCommandMode mode, const double* target) override;
  void state(double* q, double* qd) const override;
  /// Steps in which some joint's torque was clipped at its effort limit.
  std::uint64_t torqueSaturatedSteps() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct UrSimOptions {
  int rtde_port = ur::kRtdePort;         ///< 0: any free port (UrSimServer::rtdePort() says which)
  int script_port = ur::kSecondaryPort;  ///< 0: any free port
  double step = 1.0 / ur::kEseriesFrequency;  ///< [s] the controller's cycle (e-Series: 2 ms)
  /// What GET_URCONTROL_VERSION answers (major 5: e-Series, RTDE up to 500 Hz).
  ur::UrcontrolVersion version{5, 0, 0, 0};
  /// SCHED_FIFO priority of the simulated controller's threads (its cycle, RTDE, the program's reads) when the
  /// system permits it, as a robot's controller runs in real time; 0: plain scheduling.
  int thread_priority = 0;
};

struct UrSimCounters {
  std::uint64_t steps = 0;          ///< controller steps run
  std::uint64_t programs = 0;       ///< programs received that connected back
  std::uint64_t messages = 0;       ///< reverse-interface messages received
  std::uint64_t missed_cycles = 0;  ///< steps of a running speedj/servoj program without a new message
  std::uint64_t timeouts = 0;       ///< programs ended by the read timeout
  std::uint64_t stops = 0;          ///< programs ended by MODE_STOPPED
  std::uint64_t disconnects = 0;    ///< programs ended because the computer closed the connection
  std::uint64_t bad_messages = 0;   ///< messages with an unknown mode (taken as MODE_IDLE)
  std::uint64_t rtde_clients = 0;   ///< RTDE connections accepted
  std::uint64_t data_packages = 0;  ///< RTDE data packages sent
};

class UrSimServer {
 public:
  /// Binds 127.0.0.1 on both ports and starts serving; ConnectionError when a port cannot be bound.
  explicit UrSimServer(std::unique_ptr<SimArm> arm, UrSimOptions options = {});
  ~UrSimServer();  ///< stop()
  UrSimServer(const UrSimServer&) = delete;
  UrSimServer& operator=(const UrSimServer&) = delete;

  int rtdePort() const noexcept;
  int scriptPort() const noexcept;
  /// Ends serving: the threads stop within a few milliseconds and every connection closes. Idempotent.
  void stop() noexcept;
  bool stopped() const noexcept;

  UrSimCounters counters() const noexcept;
  /// The arm as simulated now (the truth, not what RTDE last sent).
  void armState(double* q, double* qd) const;
  /// [s] the controller's clock (RTDE `timestamp`).
  double robotTime() const;
  /// A program is running (connected to the computer).
  bool programRunning() const noexcept;
  /// The running program's mode (Stopped when none runs).
  ur::ControlMode controlMode() const noexcept;
  /// What RTDE reports as safety_status and safety_mode (1: normal; 3: protective stop, ...).
  void setSafetyStatus(std::int32_t status) noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace riskspace
