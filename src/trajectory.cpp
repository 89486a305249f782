#include "riskspace/trajectory.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <string>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

const char* trajectoryBlendName(TrajectoryBlend blend) { return enumName(blend); }

Trajectory::Trajectory(std::vector<Eigen::VectorXd> points, std::vector<double> times, TrajectoryBlend blend) : blend_(blend) {
  const std::string src = "trajectory";
  if (blend == TrajectoryBlend::PeriodicSpline && !points.empty()) points.push_back(points.front());
  if (points.size() < 2) throw InputError(src, 0, "waypoints", std::to_string(points.size()), "at least 2 waypoints are needed");
  if (points.size() > kMaxWaypoints + 1)
    throw InputError(src, 0, "waypoints", std::to_string(points.size()),
                     "more than the " + std::to_string(kMaxWaypoints) + " waypoints a trajectory may have (docs/reliability.md)");
  if (times.size() != points.size())
    throw InputError(src, 0, "times", std::to_string(times.size()),
                     "expected " + std::to_string(points.size()) + " times (one per waypoint" +
                         (blend == TrajectoryBlend::PeriodicSpline ? ", plus the loop's return)" : ")"));
  dim_ = static_cast<int>(points[0].size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].size() != dim_)
      throw InputError(src, 0, "waypoint " + std::to_string(i), std::to_string(points[i].size()) + " values",
                       "expected " + std::to_string(dim_));
    if (!points[i].allFinite()) throw InputError(src, 0, "waypoint " + std::to_string(i), "", "not finite");
    if (!std::isfinite(times[i]) || (i > 0 && !(times[i] > times[i - 1])))
      throw InputError(src, 0, "times[" + std::to_string(i) + "]", formatNumber(times[i]), "times must increase strictly");
    if (i > 0 && times[i] - times[i - 1] < 0.999 * kMinWaypointInterval)  // (timed() spaces them by 1 ms at least)
      throw InputError(src, 0, "times[" + std::to_string(i) + "]", formatNumber(times[i]),
                       "less than 1 ms after the waypoint before (" + formatNumber(times[i - 1]) +
                           " s): no robot follows waypoints closer in time");
  }
  times_ = times;
  const int segs = static_cast<int>(points.size()) - 1;
  coeffs_ = Eigen::MatrixXd::Zero(6 * dim_, segs);
  if (blend == TrajectoryBlend::RestToRest) {
    for (int s = 0; s < segs; ++s) {
      const double h = times_[static_cast<size_t>(s) + 1] - times_[static_cast<size_t>(s)];
      for (int d = 0; d < dim_; ++d) {
        const double delta = points[static_cast<size_t>(s) + 1][d] - points[static_cast<size_t>(s)][d];
        coeffs_(6 * d + 0, s) = points[static_cast<size_t>(s)][d];
        coeffs_(6 * d + 3, s) = 10 * delta / std::pow(h, 3);
        coeffs_(6 * d + 4, s) = -15 * delta / std::pow(h, 4);
        coeffs_(6 * d + 5, s) = 6 * delta / std::pow(h, 5);
      }
    }
    return;
  }
  // Knot velocities from C² continuity of cubic Hermite segments:
  //   v_{i-1}/h_{i-1} + 2 (1/h_{i-1} + 1/h_i) v_i + v_{i+1}/h_i = 3 (Δ_{i-1}/h_{i-1}² + Δ_i/h_i²)
  // clamped (v_0 = v_N = 0) or periodic (v_0 = v_N, the equation at knot 0 wraps around).
  const int N = segs;  // knots 0..N
  std::vector<double> h(static_cast<size_t>(N));
  for (int s = 0; s < N; ++s) h[static_cast<size_t>(s)] = times_[static_cast<size_t>(s) + 1] - times_[static_cast<size_t>(s)];
  const bool periodic = blend == TrajectoryBlend::PeriodicSpline;
  const int unknowns = periodic ? N : N + 1;
  // A is tridiagonal (cyclic when periodic) and strictly diagonally dominant: a sparse LU solves it in time
  // linear in the waypoints (a dense one took 108 s and 415 MB for 5 000).
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(3 * static_cast<size_t>(unknowns));
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(unknowns, dim_);
  auto delta = [&](int s) { return Eigen::VectorXd(points[static_cast<size_t>(s) + 1] - points[static_cast<size_t>(s)]); };
  for (int i = 0; i < unknowns; ++i) {
    if (!periodic && (i == 0 || i == N)) {
      entries.emplace_back(i, i, 1.0);  // at rest at the ends
      continue;
    }
    const int prev = (i - 1 + N) % N;  // segment before knot i
    const int next = i % N;            // segment after knot i
    const double hp = h[static_cast<size_t>(prev)], hn = h[static_cast<size_t>(next)];
    entries.emplace_back(i, (i - 1 + unknowns) % unknowns, 1.0 / hp);  // (duplicates add up: N = 2 periodic)
    entries.emplace_back(i, i, 2.0 * (1.0 / hp + 1.0 / hn));
    entries.emplace_back(i, (i + 1) % unknowns, 1.0 / hn);
    b.row(i) = (3.0 * (delta(prev) / (hp * hp) + delta(next) / (hn * hn))).transpose();
  }
  Eigen::SparseMatrix<double> A(unknowns, unknowns);
  A.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(A);
  if (lu.info() != Eigen::Success) throw InputError(src, 0, "times", "", "the spline's knot equations cannot be solved");
  const Eigen::MatrixXd v = lu.solve(b);
  // Knot accelerations of that cubic spline (continuous at interior knots); zero at the ends of a path
  // that stops, so that holding there is continuous too. Each segment is then the quintic Hermite
  // interpolant of (p, v, a) at its ends: the cubic itself inside, C² through the ends.
  Eigen::MatrixXd acc = Eigen::MatrixXd::Zero(N + 1, dim_);
  for (int s = 0; s < N; ++s) {
    const double hs = h[static_cast<size_t>(s)];
    for (int d = 0; d < dim_; ++d) {
      const double v0 = v(s, d), v1 = v((s + 1) % unknowns, d);
      const double dl = points[static_cast<size_t>(s) + 1][d] - points[static_cast<size_t>(s)][d];
      const double c2 = (3 * dl / hs - 2 * v0 - v1) / hs, c3 = (-2 * dl / hs + v0 + v1) / (hs * hs);
      acc(s, d) = 2 * c2;                   // at the segment's start
      if (s == N - 1) acc(N, d) = 2 * c2 + 6 * c3 * hs;  // at the last knot
    }
  }
  if (!periodic) {
    acc.row(0).setZero();
    acc.row(N).setZero();
  }
  for (int s = 0; s < N; ++s) {
    const double hs = h[static_cast<size_t>(s)];
    for (int d = 0; d < dim_; ++d) {
      const double p0 = points[static_cast<size_t>(s)][d], dl = points[static_cast<size_t>(s) + 1][d] - p0;
      const double v0 = v(s, d), v1 = v((s + 1) % unknowns, d);
      const double a0 = acc(s, d), a1 = acc(s + 1, d);
      coeffs_(6 * d + 0, s) = p0;
      coeffs_(6 * d + 1, s) = v0;
      coeffs_(6 * d + 2, s) = 0.5 * a0;
      coeffs_(6 * d + 3, s) = (20 * dl - (8 * v1 + 12 * v0) * hs - (3 * a0 - a1) * hs * hs) / (2 * std::pow(hs, 3));
      coeffs_(6 * d + 4, s) = (-30 * dl + (14 * v1 + 16 * v0) * hs + (3 * a0 - 2 * a1) * hs * hs) / (2 * std::pow(hs, 4));
      coeffs_(6 * d + 5, s) = (12 * dl - 6 * (v1 + v0) * hs - (a0 - a1) * hs * hs) / (2 * std::pow(hs, 5));
    }
  }
}

Trajectory Trajectory::timed(std::vector<Eigen::VectorXd> points, double max_velocity, double max_acceleration,
                             TrajectoryBlend blend, double start) {
  if (!(max_velocity > 0) || !(max_acceleration > 0))
    throw InputError("trajectory", 0, "max_velocity / max_acceleration", formatNumber(max_velocity), "must be positive");
  std::vector<Eigen::VectorXd> closed = points;
  if (blend == TrajectoryBlend::PeriodicSpline && !closed.empty()) closed.push_back(closed.front());
  std::vector<double> times{start};
  for (size_t i = 1; i < closed.size(); ++i) {
    const double L = (closed[i] - closed[i - 1]).cwiseAbs().maxCoeff();
    // Minimum-jerk peaks: velocity 15/8 L/T, acceleration 10/sqrt(3) L/T².
    const double T = std::max({15.0 / 8.0 * L / max_velocity, std::sqrt(10.0 / std::sqrt(3.0) * L / max_acceleration), 1e-3});
    times.push_back(times.back() + T);
  }
  return Trajectory(std::move(points), std::move(times), blend);
}

void Trajectory::sample(double t, Eigen::Ref<Eigen::VectorXd> p, Eigen::Ref<Eigen::VectorXd> v, Eigen::Ref<Eigen::VectorXd> a) const {
  const double t0 = times_.front(), t1 = times_.back();
  bool held = false;
  if (blend_ == TrajectoryBlend::PeriodicSpline) {
    const double period = t1 - t0;
    t = t0 + std::fmod(std::fmod(t - t0, period) + period, period);
  } else if (t <= t0 || t >= t1) {
    held = true;
    t = std::clamp(t, t0, t1);
  }
  int s = static_cast<int>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin()) - 1;
  s = std::clamp(s, 0, static_cast<int>(coeffs_.cols()) - 1);
  const double x = t - times_[static_cast<size_t>(s)];
  for (int d = 0; d < dim_; ++d) {
    const double* c = &coeffs_(6 * d, s);
    p[d] = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
    v[d] = c[1] + x * (2 * c[2] + x * (3 * c[3] + x * (4 * c[4] + x * 5 * c[5])));
    a[d] = 2 * c[2] + x * (6 * c[3] + x * (12 * c[4] + x * 20 * c[5]));
  }
  if (held) {
    v.setZero();
    a.setZero();
  }
}

}  // namespace riskspace
