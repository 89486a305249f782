// Streaming statistics of a control loop's cycle times: fixed size, no allocation per sample, so that a
// loop of any length can keep them (the simulator's and a live loop's cycle-time summaries).
#pragma once

#include <array>
#include <cstdint>

namespace riskspace {

/// Seconds of the monotonic clock (CLOCK_MONOTONIC: steady, unaffected by clock changes; one clock for every
/// thread of a live run). No allocation; a vDSO call, not a system call, on Linux.
double monotonicSeconds() noexcept;

/// Gives the calling thread SCHED_FIFO scheduling at `priority` (1..99, clamped) when the system permits it
/// (root, CAP_SYS_NICE or an rtprio limit); false, and the thread's scheduling unchanged, when it does not or
/// when priority <= 0. The network and robot threads of a live run use it below the control thread's priority.
bool setThreadRealtimePriority(int priority) noexcept;
/// SCHED_FIFO at `priority` for the calling thread while it lives (when permitted), then its scheduling back.
class ScopedRealtimePriority {
 public:
  explicit ScopedRealtimePriority(int priority) noexcept;
  ~ScopedRealtimePriority();
  ScopedRealtimePriority(const ScopedRealtimePriority&) = delete;
  ScopedRealtimePriority& operator=(const ScopedRealtimePriority&) = delete;
  bool granted() const noexcept { return granted_; }

 private:
  bool granted_ = false;
  int policy_ = 0, priority_ = 0;
};
/// Whether this process may give its threads SCHED_FIFO (tried on the calling thread, then undone).
bool realtimePermitted() noexcept;

/// Quantiles of durations [µs] from a histogram of logarithmic bins, each 1 % wide, from 1 ns to 100 s
/// (values outside fall in the end bins); an estimate within 0.5 % of the true quantile. The largest and
/// smallest values are exact.
class LatencyHistogram {
 public:
  static constexpr int kBinsPerDecade = 230;  ///< 10^(1/230) − 1 ≈ 1 %
  static constexpr int kDecades = 11;         ///< 1e-3 µs .. 1e8 µs
  static constexpr int kBins = kBinsPerDecade * kDecades;

  void add(double us) noexcept;  ///< non-finite or negative values are ignored
  void clear() noexcept;
  std::int64_t count() const noexcept { return count_; }
  double max() const noexcept { return count_ ? max_ : 0.0; }
  double min() const noexcept { return count_ ? min_ : 0.0; }
  /// The p-quantile (0 <= p <= 1), as the sorted sample at index floor(p·count) (capped at the last): the
  /// geometric centre of its bin, clamped to [min, max]. 0 when empty.
  double quantile(double p) const noexcept;

 private:
  std::array<std::int64_t, kBins> bins_{};
  std::int64_t count_ = 0;
  double max_ = 0.0, min_ = 0.0;
};

}  // namespace riskspace
