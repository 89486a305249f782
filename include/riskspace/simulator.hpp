// Closed-loop simulation: a robot under the avoidance controller and its nominal task, in a scene whose
// bodies move along scripts, with the paper's three rates (control 20 kHz, position commands to the robot
// 200 Hz, sensing of the environment 30 Hz).
//
// Plants:
//   Kinematic  the commanded acceleration is integrated (semi-implicit Euler) into a joint command at the
//              control rate; the robot follows the position commands at the command rate (zero-order hold).
//   MuJoCo     torques by computed torque (Eq. 13, corrected) from MuJoCo's own mass matrix and bias forces,
//              at the control rate; MuJoCo's contacts between robot and environment are recorded as an
//              independent collision check.
// Each control cycle is the avoidance cycle object's (avoidance.hpp): the simulator adds the plant, the
// scripted and sensed scene, the truth metrics and the observer. Commands respect the model's velocity and
// acceleration limits where known: saturation scales the whole command (keeping its direction) and the
// saturated cycles are counted.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "riskspace/avoidance.hpp"
#include "riskspace/baselines.hpp"
#include "riskspace/controller.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/human.hpp"
#include "riskspace/nominal.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/trajectory.hpp"
#include "riskspace/enum_names.hpp"

namespace riskspace {

enum class PlantKind { Kinematic, MuJoCo };
const char* plantKindName(PlantKind kind);
template <>
struct EnumNames<PlantKind> {
  static constexpr std::array<NamedValue<PlantKind>, 2> table{{{PlantKind::Kinematic, "kinematic"}, {PlantKind::MuJoCo, "mujoco"}}};
};

/// Bounds of a simulation (docs/reliability.md): the longest run, the control rates, the work a run may
/// take (control cycles, log rows) and the largest length (radii, buffers) a scenario may give.
inline constexpr double kMaxDuration = 86400.0;      ///< [s] one day
inline constexpr double kMinControlRate = 10.0;      ///< [Hz]
inline constexpr double kMaxControlRate = 1e6;       ///< [Hz]
inline constexpr double kMaxControlCycles = 2e8;     ///< duration × control rate (2 h 47 min at 20 kHz)
inline constexpr double kMaxLogRows = 2e6;           ///< duration × log rate (about 3.4 GB of timeseries.csv)
inline constexpr double kMaxLength = 10.0;           ///< [m] radii, buffers, inflation

struct Rates {
  double control = 20000.0;  ///< [Hz] controller and integration
  double command = 200.0;    ///< [Hz] position commands to the robot (kinematic plant)
  double sensing = 30.0;     ///< [Hz] environment samples the controller sees (zero-order hold)
  double log = 200.0;        ///< [Hz] rows of the time series
};

/// How one environment body moves during a simulation.
struct BodyScript {
  /// Position of the body frame's origin over time (dimension 3, world); orientation stays the rest pose's.
  std::optional<Trajectory> path;
  double appear_at = -std::numeric_limits<double>::infinity();    ///< hidden (far away) before
  double disappear_at = std::numeric_limits<double>::infinity();  ///< hidden after
  /// >= 0: the body is a segment of person `human` (SimulationConfig::humans), moved by its track; the
  /// path and the appear/disappear times are not used.
  int human = -1;
};

/// The nominal task (its controller: NominalTaskParams) and its references over time.
struct NominalTask : NominalTaskParams {
  std::optional<Trajectory> joint_path;      ///< joint reference over time; else hold `joint_setpoint`
  Eigen::VectorXd joint_setpoint;            ///< default: the initial configuration
  std::optional<Trajectory> cartesian_path;  ///< tool position over time (world); else hold the initial one
};

/// The part of a run the summary's metrics measure (e.g. after a set-up transient): [from, to] in seconds.
struct MetricsWindow {
  double from = 0.0;
  double to = std::numeric_limits<double>::infinity();
  bool contains(double t) const noexcept { return t >= from && t <= to; }
};

struct SimulationConfig {
  std::string name;
  std::string source;  ///< scenario file, for the summary
  Model model;         ///< with its base placed in the world
  std::string urdf_text, urdf_source;  ///< for the MuJoCo plant (empty for DH models)
  Scene scene;
  std::vector<BodyScript> scripts;  ///< one per scene body
  /// Tracked people (docs/humans.md); their segments are scene bodies with scripts[b].human set. The truth
  /// scene takes each track's truth every control cycle, the controller's scene its sensed state every
  /// control cycle (the track has its own arrival times: these bodies are not sampled at `rates.sensing`).
  std::vector<HumanBodies> humans;
  RiskOptions risk;
  AvoidanceKind avoidance = AvoidanceKind::VirtualImpedance;
  VicParams vic;
  TransposeJacobianParams transpose_jacobian;
  VelocityLevelParams velocity_level;
  /// Speed and separation monitoring: measured in every run, and the ssm law's parameters. Its `bodies`:
  /// the tracked people's segments (the loader sets them); empty: every moving body.
  SsmParams ssm;
  NominalTask nominal;
  Eigen::VectorXd q0, qd0;
  double duration = 5.0;
  Rates rates;
  PlantKind plant = PlantKind::Kinematic;
  double torque_gain = 50.0;  ///< G of the computed torque [1/s] (MuJoCo plant)
  double velocity_gain = 50.0; ///< [1/s]: the velocity-level baseline's q̇ command becomes q̈ = K (q̇_VL − q̇) on the MuJoCo plant
  bool saturate = true;
  Saturation saturation = Saturation::Priority;  ///< how the limits are met (avoidance.hpp)
  bool record_pairs = true;   ///< keep the active pairs' witness points per logged sample
  MetricsWindow metrics;      ///< the part of the run the summary measures
  /// What the scenario loader found implausible but not wrong (a recorded person's placement checks,
  /// riskspace/human_placement.hpp): `riskspace run` prints them and records them in run.json; with --strict
  /// the first is the error.
  std::vector<InputError> warnings;
};

/// One logged sample (at the log rate).
struct Sample {
  double t = 0;
  ControlStatus status = ControlStatus::Ok;
  Region region = Region::Outside;
  int m = 0, in_layer = 0;
  double r_plus_norm = 0, min_distance = 0, min_self_distance = 0, min_joint_margin = 0;
  double sigma_min = 0, b_f = 1, tracking_error = 0;
  bool saturated = false;
  int contacts = 0;  ///< MuJoCo robot-environment contacts (MuJoCo plant)
  bool stale = false;  ///< some tracked person's data is stale: the robot is braked
  /// SSM (ssm.hpp): the least ssm_margin over robot body × person body pairs, and that pair's separation
  /// and distance (+inf, NaN, NaN when no person is visible); the ssm law's speed override.
  double ssm_margin = std::numeric_limits<double>::infinity();
  double ssm_separation = std::numeric_limits<double>::quiet_NaN(), ssm_distance = std::numeric_limits<double>::quiet_NaN();
  double speed_scale = 1.0;
  Eigen::VectorXd q, qd, qdd;
  Eigen::Vector3d tool = Eigen::Vector3d::Zero(), tool_ref = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> body_points;  ///< per environment body: two world points (capsule ends, or the pose origin twice)
  std::vector<bool> body_visible;
};

/// The active pairs of one logged sample (for replays: the lines between witness points).
struct PairSample {
  double t;
  int pair;
  double r_plus, distance;
  Eigen::Vector3d point_a, point_b;
};

struct RegionTimes {
  double outside = 0, protected_ = 0, boundary = 0;
};

/// One kind of safety violation over a run.
struct SafetyCount {
  long events = 0;        ///< episodes: times the robot went from safe into violation
  long samples = 0;       ///< command-rate samples in violation
  double time_s = 0;      ///< time in violation (samples × the command period)
  double first_s = -1;    ///< when the first episode began (-1: never)
  double worst = 0;       ///< deepest penetration [m] (contacts), or largest excess [rad, m] (joint limits)
};

/// A quantity's median, 99th percentile and largest value over `count` samples.
struct LoopStats {
  double median = 0, p99 = 0, max = 0;
  long count = 0;
};

/// A live person's stream over a live run.
struct LivePersonReport {
  std::string name, endpoint;
  long frames_used = 0;              ///< frames the control thread took (the newest when it looked)
  double first_frame_s = -1;         ///< [s] run time when the first was taken (-1: none)
  long first_frame_number = -1;      ///< its frame number (the publisher's: > 0 when earlier ones were missed)
  LoopStats frame_to_command_ms;     ///< a frame's arrival to the first command computed with it handed to the robot port
  long received = 0, accepted = 0;   ///< messages received, frames accepted (the subscriber's checks)
  std::vector<std::pair<std::string, long>> faults;  ///< rejected or repaired messages per fault kind
  long joints_dropped_by_jump = 0;
  LoopStats interarrival_ms;         ///< between accepted frames
  LoopStats latency_ms;              ///< arrival − the frame's stamp (on one clock; see docs/live.md)
  long stale_episodes = 0;           ///< times the person went stale (then the robot braked)
  double first_stale_s = -1;         ///< when it first did
  double arrival_before_stale_s = -1;  ///< [s] run time the last frame before that arrived
  double first_brake_command_s = -1;   ///< [s] run time the first command computed on the stale data went out
};

/// The live loop's own figures (a live run's summary only).
struct LiveReport {
  std::string exit;        ///< completed, stopped, robot_lost, robot_not_following, robot_safety_stop
  std::string message;     ///< why, in words
  std::string robot;       ///< the robot port
  std::string scheduling;  ///< what the control thread got (SCHED_FIFO, memory lock, CPU), or why not
  bool realtime = false;   ///< SCHED_FIFO was granted
  double control_rate_hz = 0, period_us = 0;
  LoopStats lateness_us;   ///< each cycle's start after its deadline
  LoopStats compute_us;    ///< each cycle's work (from its start to the command and the log record handed on)
  long overruns = 0;       ///< cycles whose work ended after the next cycle's deadline
  long resyncs = 0;        ///< times the loop fell more than 10 ms behind and restarted its schedule
  long robot_states = 0;
  LoopStats robot_state_interval_ms;
  double max_following_error_rad = 0;  ///< measured vs commanded joint position
  long commands_sent = 0;
  long log_dropped = 0;    ///< log records the full queue refused (the files miss those rows)
  double brake_started_s = -1, stopped_s = -1;
  std::vector<LivePersonReport> people;

  /// Whether the loop kept its schedule well enough for the run to show the controller's behaviour: no
  /// restart of the schedule and a cycle-start lateness p99 within 1 ms (a fifth of a 200 Hz command
  /// period). A run that did not is flagged in its summary (`live.schedule_kept`) and warned about: on a
  /// loaded machine the commands come late in bursts, and the avoidance acts on a late world (docs/live.md).
  bool scheduleKept() const noexcept { return resyncs == 0 && !(lateness_us.p99 > 1000.0); }
};

struct SimulationSummary {
  std::string scenario, robot, controller, plant;
  double duration_s = 0;
  MetricsWindow metrics;  ///< what the metrics below measure (the cycle counts and times are the whole run)
  double min_distance_m = 0, min_distance_time_s = 0, min_self_distance_m = 0, min_joint_limit_margin_rad = 0;
  double max_risk_norm = 0;
  double tracking_error_rms_m = 0, tracking_error_max_m = 0;
  RegionTimes time_in_region_s;
  int region_transitions = 0;
  double time_in_buffer_s = 0;  ///< time with some robot body closer than d_C to a visible environment body (true distances)
  double max_joint_acc_rad_s2 = 0;
  /// Speed and separation monitoring (ISO/TS 15066), at the command rate: the least ssm_margin (+inf: no
  /// person was ever visible) and when; episodes and time with the margin < 0 (worst: the deepest shortfall).
  double ssm_least_margin_m = std::numeric_limits<double>::infinity(), ssm_least_margin_time_s = 0;
  SafetyCount ssm_violation;
  /// The task's progress under a speed override (the ssm law; 0 for the others): time slowed (α < 1), time
  /// stopped (α = 0) and how far the references' time fell behind the run's.
  double task_slowed_s = 0, task_stopped_s = 0, task_delay_s = 0;
  /// Safety, measured on the robot as the plant has it (not on the command), at the command rate:
  /// robot–environment contact (true distance < 0, or a MuJoCo contact), self contact (a self pair of the
  /// risk space at distance < 0) and joint-limit violations (a joint beyond its position limit).
  SafetyCount environment_contact, self_contact, joint_limit;
  long safety_violations = 0;  ///< events of all three kinds
  long mujoco_contact_cycles = 0;  ///< MuJoCo: control cycles with a robot–environment contact
  long mujoco_warnings = 0;        ///< MuJoCo: its warnings (MujocoPlant::warningCount); > 0: not physical
  std::string mujoco_warning_text;  ///< which kinds, e.g. "unstable simulation (bad QACC): 1"
  /// MuJoCo: the computed torque is clipped at the effort limits (what the motors deliver): cycles in which
  /// it was, the largest |τ_j| applied [N m], and the largest |τ_j| asked for over τ_max,j (> 1: clipped).
  /// NaN on the kinematic plant (no torques).
  long torque_saturated_cycles = 0;
  double max_joint_torque_nm = std::numeric_limits<double>::quiet_NaN();
  double max_torque_ratio = std::numeric_limits<double>::quiet_NaN();
  long nonfinite_commands = 0;
  long saturated_cycles = 0;
  long control_cycles = 0;
  long stale_cycles = 0;         ///< control cycles braked because a tracked person's data was stale
  long human_frames_used = 0;    ///< recording frames that arrived at the controller (all people)
  long human_hidden_cycles = 0;  ///< control cycles with a segment of a present person hidden (joint missing, or dropped)
  double cycle_time_us_median = 0, cycle_time_us_p99 = 0, cycle_time_us_max = 0;
  double wall_time_s = 0, realtime_factor = 0;  ///< simulated seconds per wall second
  std::optional<LiveReport> live;  ///< a live run's loop and streams (docs/live.md)
};

/// Receives what a simulation produces (files, arrays, plots are up to the observer).
class SimulationObserver {
 public:
  virtual ~SimulationObserver() = default;
  virtual void onStart(const SimulationConfig&, const RiskSpace&) {}
  virtual void onSample(const Sample&) {}
  virtual void onPairs(const std::vector<PairSample>&) {}
  virtual void onProgress(double /*t*/, double /*duration*/) {}
  virtual void onFinish(const SimulationSummary&) {}
};

/// The avoidance controller's configuration of a simulation (its law, nominal task, limits, rates).
AvoidanceConfig controllerConfig(const SimulationConfig& config);

/// The scripted environment bodies at time t (paths, appear/disappear windows; tracked people are left as
/// they are). Allocation-free.
void scriptScene(const SimulationConfig& config, double t, SceneState& scene);
/// The nominal task's references at time t (the joint path or `joint_setpoint`, the Cartesian path if any).
/// Allocation-free.
void sampleReferences(const SimulationConfig& config, double t, const Eigen::VectorXd& joint_setpoint, References& refs);

/// The robot measured against a scene (the truth offline; what the controller senses in a live run).
struct RobotMeasurement {
  double min_env = 0;    ///< [m] least distance of a robot body to a visible environment body
  double min_self = 0;   ///< [m] least distance of a self pair of the risk space
  double margin = 0;     ///< least distance of a joint to its position limit [rad or m] (negative: beyond)
  double excess = 0;     ///< largest excess beyond a position limit (0: none)
  double tracking = 0;   ///< [m] tool position error against its reference
  bool in_buffer = false;  ///< some robot body is closer than its environment body's buffer (d_C)
  /// SSM: the least ssm_margin [m] over robot body × person body pairs (+inf: no person visible), and that
  /// pair's ssm_separation and distance (NaN when none).
  double ssm_margin = std::numeric_limits<double>::infinity();
  double ssm_separation = std::numeric_limits<double>::quiet_NaN(), ssm_distance = std::numeric_limits<double>::quiet_NaN();
  /// SSM: every joint slower than ssm.standstill_speed (a margin below 0 is then no violation).
  bool robot_standstill = false;
  Eigen::Vector3d tool = Eigen::Vector3d::Zero(), tool_ref = Eigen::Vector3d::Zero();
};
/// Every robot body against every visible environment body (exact distances), the self pairs, the joint
/// limits and the tool error, at q_robot; the SSM margin of every robot body against every visible person
/// body, with the robot moving at qd_robot. `moving[b]`: body b moves (a static body is not measured against
/// the robot's base bodies).
void measureRobot(const SimulationConfig& config, const RiskSpace& space, const CartesianImpedance& task,
                  KinematicsWorkspace& kin_robot, KinematicsWorkspace& kin_ref, const std::vector<bool>& moving,
                  const Eigen::VectorXd& q_robot, const Eigen::VectorXd& qd_robot, const SceneState& scene,
                  const References& refs, RobotMeasurement& out);

/// Sizes a Sample for the config's model and scene (once, before the run: then fillSample allocates nothing).
void prepareSample(const SimulationConfig& config, Sample& sample);
/// One logged sample: the cycle's telemetry, the measurement, the robot's q, q̇ and the commanded q̈, and
/// every environment body's ends in `scene`. Allocation-free once prepared.
void fillSample(const SimulationConfig& config, const RiskSpace& space, const SceneState& scene, double t,
                const CycleTelemetry& telemetry, const RobotMeasurement& meas, bool saturated, int contacts,
                const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, Sample& sample);

/// The safety and tracking metrics of a summary, one measurement (command-rate tick) at a time.
class SummaryAccumulator {
 public:
  explicit SummaryAccumulator(SimulationSummary& summary);
  /// One tick of `tick` seconds at time t; `contact`: an independent contact (MuJoCo) since the last tick;
  /// `counts_time`: the tick counts towards time_in_buffer_s.
  void addTick(const RobotMeasurement& m, double t, double tick, bool contact, bool counts_time);
  /// safety_violations and the tracking error's RMS.
  void finish();

 private:
  SimulationSummary& sum_;
  bool in_contact_ = false, in_self_contact_ = false, beyond_limit_ = false, ssm_violating_ = false;
  double track_sq_ = 0;
  long track_n_ = 0;
};

/// Runs a simulation to its end. InputError for a configuration it cannot run (e.g. MuJoCo without a URDF).
SimulationSummary simulate(const SimulationConfig& config, SimulationObserver* observer = nullptr);

}  // namespace riskspace
