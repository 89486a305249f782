// Speed and separation monitoring (ISO/TS 15066:2016, 5.5.4.2.3): the protective separation distance of
// one robot point and one person point, and the speed toward the person it allows (docs/math.md §8,
// docs/safety.md).
//
//   ssm_separation = S_h + S_r + S_s + C + Z_d + Z_r
//     S_h = v_h (T_r + T_s)   the person's approach while the robot reacts and stops
//     S_r = v_r T_r           the robot's approach while it reacts
//     S_s = v_r T_s / 2       the robot's stopping distance under constant deceleration
//   ssm_margin = distance − ssm_separation   (>= 0: the robot can stop before the person reaches it)
//
// v_h is the person point's speed toward the robot point (measured, or a fixed speed such as the
// standard's 1.6 m/s), v_r the robot point's speed toward the person, T_s the robot's stopping time (from
// the model's joint acceleration limits, or v_r / a_s for a configured deceleration a_s). The names keep
// these apart from the region S_P of the virtual impedance law.
//
// Everything here but checkSsmParams is allocation-free and noexcept (the ssm law calls it in the
// control cycle).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "riskspace/model.hpp"

namespace riskspace {

struct SsmParams {
  double reaction_time = 0.1;  ///< T_r [s]: sensing, the controller's reaction and the command to the robot
  /// a_s [m/s²] of a robot point toward the person; NaN (the default, `deceleration: limits`): the stopping
  /// time is the model's, T_s = max_j |q̇_j| / q̈_max,j (every joint braked at its limit, in proportion)
  double deceleration = std::numeric_limits<double>::quiet_NaN();
  double intrusion = 0.0;           ///< C [m] (see docs/safety.md for why 0 is the default here)
  double sensor_uncertainty = 0.0;  ///< Z_d [m]
  double robot_uncertainty = 0.0;   ///< Z_r [m]
  /// v_h [m/s]: NaN (the default, `human_speed: measured`): each person point's measured speed toward the
  /// robot point (0 when it moves away); a number: that speed, whatever the person does (ISO/TS 15066: 1.6)
  double human_speed = std::numeric_limits<double>::quiet_NaN();
  /// The ssm law: how fast its speed override may grow back [1/s] (1/resume_rate: from stop to full speed)
  double resume_rate = 2.0;
  /// [rad/s] A robot whose joints all move slower than this is at standstill: ISO/TS 15066 lets a person
  /// come into the protective separation distance of a stopped robot (the robot stops, the person may
  /// approach it), so a margin below 0 counts as a violation only while some joint moves at least this fast.
  double standstill_speed = 0.01;
  /// The people: scene body indices the separation is measured to. Empty: every moving body.
  std::vector<int> bodies;

  bool measuredHumanSpeed() const noexcept { return !(human_speed >= 0); }
  bool decelerationFromLimits() const noexcept { return !(deceleration > 0); }
  /// C + Z_d + Z_r
  double fixedTerms() const noexcept { return intrusion + sensor_uncertainty + robot_uncertainty; }
};

/// Throws InputError (source, field) for negative times or distances, a non-positive deceleration or
/// resume rate, non-finite values; and a deceleration from the limits on a model without them.
void checkSsmParams(const SsmParams& p, const Model& model, const std::string& source);

/// The terms of one pair's protective separation distance.
struct SsmTerms {
  double s_h = 0, s_r = 0, s_s = 0;  ///< [m]
  double separation = 0;             ///< S_h + S_r + S_s + C + Z_d + Z_r [m]
};
/// v_h, v_r [m/s] toward each other (negative values count as 0), T_s [s].
SsmTerms ssmSeparation(const SsmParams& p, double v_h, double v_r, double stop_time) noexcept;

/// T_s [s] of the robot moving at q̇ whose point moves toward the person at v_r: max_j |q̇_j| / q̈_max,j
/// (joints without a limit left out), or v_r / a_s.
double ssmStopTime(const SsmParams& p, const Model& model, const Eigen::Ref<const Eigen::VectorXd>& qd, double v_r) noexcept;

/// The largest speed toward the person [m/s] that keeps the margin >= 0 at distance D, with the person at
/// v_h and a deceleration a (ISO/TS 15066 solved for v_r, with T_s = v_r / a):
///   v_max = −(a T_r + v_h) + sqrt(a² T_r² + v_h² + 2 a (D − C − Z_d − Z_r)).
/// Negative when even a robot at rest is too close (D − C − Z_d − Z_r < v_h T_r): stop.
double ssmAllowedSpeed(const SsmParams& p, double distance, double v_h, double deceleration) noexcept;

}  // namespace riskspace
