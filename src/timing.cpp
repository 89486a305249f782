#include "riskspace/timing.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>

#include <pthread.h>
#include <sched.h>

namespace riskspace {

double monotonicSeconds() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
bool setThreadRealtimePriority(int priority) noexcept {
  if (priority <= 0) return false;
  sched_param sp{};
  sp.sched_priority = std::clamp(priority, 1, 99);
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
}

ScopedRealtimePriority::ScopedRealtimePriority(int priority) noexcept {
  sched_param before{};
  if (priority <= 0 || pthread_getschedparam(pthread_self(), &policy_, &before) != 0) return;
  priority_ = before.sched_priority;
  granted_ = setThreadRealtimePriority(priority);
}

ScopedRealtimePriority::~ScopedRealtimePriority() {
  if (!granted_) return;
  sched_param sp{};
  sp.sched_priority = priority_;
  pthread_setschedparam(pthread_self(), policy_, &sp);
}

bool realtimePermitted() noexcept {
  int policy = 0;
  sched_param before{};
  if (pthread_getschedparam(pthread_self(), &policy, &before) != 0) return false;
  sched_param sp{};
  sp.sched_priority = 1;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) return false;
  pthread_setschedparam(pthread_self(), policy, &before);
  return true;
}

namespace {

constexpr double kLowest = 1e-3;  // [µs] lower edge of bin 0

}  // namespace

void LatencyHistogram::add(double us) noexcept {
  if (!(us >= 0) || !std::isfinite(us)) return;
  const double pos = us > kLowest ? std::log10(us / kLowest) * kBinsPerDecade : 0.0;
  const int bin = std::clamp(static_cast<int>(pos), 0, kBins - 1);
  ++bins_[static_cast<size_t>(bin)];
  if (count_ == 0) max_ = min_ = us;
  max_ = std::max(max_, us);
  min_ = std::min(min_, us);
  ++count_;
}

void LatencyHistogram::clear() noexcept {
  bins_.fill(0);
  count_ = 0;
  max_ = min_ = 0.0;
}

double LatencyHistogram::quantile(double p) const noexcept {
  if (count_ == 0) return 0.0;
  const double q = std::clamp(std::isfinite(p) ? p : 0.0, 0.0, 1.0);
  const std::int64_t k = std::min(count_ - 1, static_cast<std::int64_t>(q * static_cast<double>(count_)));
  std::int64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<size_t>(b)];
    if (seen > k) {
      const double centre = kLowest * std::pow(10.0, (b + 0.5) / kBinsPerDecade);
      return std::clamp(centre, min_, max_);
    }
  }
  return max_;
}

}  // namespace riskspace
