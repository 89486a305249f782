// The robot port for Universal Robots controllers (CB3 and e-Series), over the interfaces UR's own drivers
// use (docs/ur.md):
//   RTDE (TCP 30004, protocol version 2)       the state: timestamp, actual_q, actual_qd, safety_status,
//                                              robot_mode, runtime_state, at rtde_frequency (500 Hz e-Series)
//   secondary interface (TCP 30002)            the URScript program data/ur/external_control.urscript is sent
//                                              there as text when connecting (headless: no URCap needed)
//   reverse interface (TCP reverse_port, 50001) the program connects back to this computer and reads one
//                                              command message per robot cycle (speedj or servoj); when none
//                                              arrives within read_timeout_ms it stops the arm and ends
//
// Threads: connect() does the set-up (RTDE negotiation and recipe, the program's upload, the robot's
// connection back) and starts two threads: the RTDE reader (state into a LatestValue, the state timeout) and
// the command thread (each new command onto the reverse interface as soon as it is handed over, at most one
// per robot cycle on average). The real-time thread's readState() and send() only touch those wait-free
// channels: no system call, no lock, no allocation. The command thread sends each command once: when the
// control loop stops handing commands over, the robot's own read timeout stops the arm, as it does when the
// network fails.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "riskspace/robot_port.hpp"
#include "riskspace/ur_protocol.hpp"

namespace riskspace {

struct UrRobotOptions {
  std::string host = "127.0.0.1";  ///< the robot's controller
  int rtde_port = ur::kRtdePort;
  /// Where the program is sent as text: the secondary interface, as UR's drivers do in headless mode.
  int script_port = ur::kSecondaryPort;
  /// This computer's address as the robot sees it (the program connects back to it). Empty: the local address
  /// of the RTDE connection, which is the interface that reaches the robot (127.0.0.1 for a local robot).
  std::string reverse_host;
  int reverse_port = ur::kReversePort;  ///< 0: any free port (reversePort() says which)
  /// [Hz] the RTDE output rate and the command period: 500 on e-Series (at most), 125 on CB3 (at most).
  double rtde_frequency = ur::kEseriesFrequency;
  /// What the controller commands: Velocity (speedj) or Position (servoj). A command in the other motion mode
  /// is refused and sent as a stop (invalidCommands() counts it); Stop is always accepted.
  PortCommandMode command_mode = PortCommandMode::Velocity;
  /// [ms] the robot stops the arm and ends the program when no command arrives for this long: one robot cycle
  /// (1000 / rtde_frequency) to 200, as UR's drivers allow for real-time modes.
  int read_timeout_ms = ur::kDefaultReadTimeoutMs;
  double servoj_lookahead_time = 0.03;  ///< [s] 0.03 .. 0.2 (UR's range; the drivers' default)
  double servoj_gain = 2000;            ///< 100 .. 2000 (UR's range; the drivers' default)
  double state_timeout_s = 0.05;        ///< no state for this long: Lost (the robot is not following)
  /// SCHED_FIFO priority of the port's two network threads (the state in, the commands out) when the system
  /// permits it; 0: plain scheduling (the default, and what `riskspace live` uses: docs/live.md says why).
  int thread_priority = 0;
};

/// `ur://HOST[:RTDE_PORT][?key=value&...]` with keys reverse_port, script_port, reverse_host, frequency,
/// read_timeout_ms, mode (velocity or position), state_timeout_s, lookahead_time, gain. InputError naming the
/// address, the part and the value for a bad one.
UrRobotOptions parseUrAddress(const std::string& address);

class UrRobotPort : public RobotPort {
 public:
  /// InputError for options out of range (naming the option and the value).
  explicit UrRobotPort(UrRobotOptions options);
  ~UrRobotPort() override;  ///< close()
  UrRobotPort(const UrRobotPort&) = delete;
  UrRobotPort& operator=(const UrRobotPort&) = delete;

  int dof() const noexcept override { return 6; }
  /// RTDE (version 2, the state recipe, start), the program's upload, the robot's connection back, the first
  /// state: all within `timeout_s`, else ConnectionError naming the address and the step that failed.
  void connect(double timeout_s) override;
  bool readState(RobotPortState& out) noexcept override;
  void send(const RobotPortCommand& command) noexcept override;
  /// Lost when a socket fails, the robot closes a connection (its program ended), or no state arrived for
  /// state_timeout_s; it stays Lost until close().
  PortHealth health() const noexcept override;
  std::string lastError() const override;
  /// Sends MODE_STOPPED (the program stops the arm and ends), closes the connections, joins the threads.
  void close() noexcept override;
  std::string describe() const override;

  // Beyond RobotPort: what the connection found and did.
  const UrRobotOptions& options() const noexcept;
  /// The reverse interface's port as bound (after connect; reverse_port when it was not 0).
  int reversePort() const noexcept;
  /// The controller's software version (after connect).
  ur::UrcontrolVersion controllerVersion() const noexcept;
  /// Command messages sent to the robot so far.
  std::uint64_t commandsSent() const noexcept;
  /// Commands refused (wrong mode or joint count, values not finite or out of range) and sent as a stop.
  std::uint64_t invalidCommands() const noexcept;
  /// The newest RTDE text message from the controller ("" when none), with its level and source.
  std::string lastControllerMessage() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace riskspace
