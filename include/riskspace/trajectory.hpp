// Time-parameterized waypoint paths with continuous velocity and acceleration, for joint or Cartesian
// targets of the nominal controllers. Built once (allocates); sample() allocates nothing.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>
#include "riskspace/enum_names.hpp"

namespace riskspace {

enum class TrajectoryBlend {
  RestToRest,      ///< a quintic (minimum-jerk) segment between consecutive waypoints, stopping at each
  Spline,          ///< a C² spline through the waypoints (cubic inside, quintic end segments), at rest
                   ///< (zero velocity and acceleration) at both ends
  PeriodicSpline,  ///< a C² cubic spline through a closed loop (the first waypoint is appended at the end);
                   ///< sample() wraps the time around
};
const char* trajectoryBlendName(TrajectoryBlend blend);
template <>
struct EnumNames<TrajectoryBlend> {
  static constexpr std::array<NamedValue<TrajectoryBlend>, 3> table{{{TrajectoryBlend::RestToRest, "rest_to_rest"}, {TrajectoryBlend::Spline, "spline"}, {TrajectoryBlend::PeriodicSpline, "periodic_spline"}}};
};

/// The most waypoints a trajectory takes, and the least time between two (docs/reliability.md).
inline constexpr std::size_t kMaxWaypoints = 100000;
inline constexpr double kMinWaypointInterval = 1e-3;  ///< [s]

class Trajectory {
 public:
  /// `points` (at least 2, all of one dimension) reached at strictly increasing `times` [s]; for
  /// PeriodicSpline, `times` has one more entry: when the loop closes back at points[0].
  /// InputError for inconsistent input.
  Trajectory(std::vector<Eigen::VectorXd> points, std::vector<double> times, TrajectoryBlend blend);

  /// Times from speed limits: each segment lasts long enough that a rest-to-rest quintic along it stays
  /// within `max_velocity` and `max_acceleration` (in the points' units), starting at `start`.
  static Trajectory timed(std::vector<Eigen::VectorXd> points, double max_velocity, double max_acceleration,
                          TrajectoryBlend blend, double start = 0.0);

  int dimension() const noexcept { return dim_; }
  double startTime() const noexcept { return times_.front(); }
  double endTime() const noexcept { return times_.back(); }
  TrajectoryBlend blend() const noexcept { return blend_; }
  const std::vector<double>& times() const noexcept { return times_; }

  /// Position, velocity, acceleration at time t (held at the ends; wrapped for PeriodicSpline).
  void sample(double t, Eigen::Ref<Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> a) const;

 private:
  int dim_ = 0;
  TrajectoryBlend blend_;
  std::vector<double> times_;
  Eigen::MatrixXd coeffs_;  // rows: 6 * dim (c0..c5 of each dimension), columns: segments
};

}  // namespace riskspace
