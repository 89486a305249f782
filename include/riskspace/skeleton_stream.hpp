// Live skeleton frames over ZeroMQ (docs/skeleton-stream.md): a person tracker publishes one JSON object per
// message (docs/skeleton-frame.schema.json), the controller's process subscribes and hands the newest frame to
// its real-time thread without waiting.
//
//   SkeletonFrame            one frame: the canonical skeleton (human_skeleton.hpp) in the sensor's frame; fixed
//                            size, so that copying one allocates nothing
//   encode/decodeSkeletonFrame   the message and its checks (each rejected message is one FrameFault)
//   SkeletonFrameValidator   the checks across frames (order, joints that jump)
//   SkeletonSubscriber       SUB socket and its receive thread; latest() is wait-free for the real-time thread
//   SkeletonPublisher        PUB socket; streamRecording plays a HumanRecording through one at its own timing
//
// Part of riskspace::live (libzmq and nlohmann_json private).
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

#include "riskspace/enum_names.hpp"
#include "riskspace/human_skeleton.hpp"
#include "riskspace/timing.hpp"

namespace riskspace {

/// One skeleton frame as it travels. Positions in metres in the sensor's frame; a Missing joint's position is
/// meaningless (zero after decoding).
struct SkeletonFrame {
  long body_id = 0;
  long frame = -1;                                                ///< the publisher's frame number (increasing)
  double sensor_time = 0.0;                                       ///< [s] on the sensor's clock
  double sent_time = std::numeric_limits<double>::quiet_NaN();    ///< [s] publisher's monotonicSeconds(), NaN if not sent
  double arrival_time = 0.0;                                      ///< [s] monotonicSeconds() on arrival (the subscriber sets it)
  std::array<Eigen::Vector3d, kHumanJoints> position;
  std::array<JointState, kHumanJoints> state;
  std::uint64_t sequence = 0;                                     ///< frames the subscriber had accepted, this one included (0: none)
  SkeletonFrame() {
    position.fill(Eigen::Vector3d::Zero());
    state.fill(JointState::Missing);
  }
};

/// Why a message was not taken as it came (docs/skeleton-stream.md, "Faults"). Jump keeps the frame (the
/// joints that jumped made Missing); every other fault drops it.
enum class FrameFault {
  None,          ///< accepted
  Malformed,     ///< not JSON, not an object, a field missing, of the wrong kind or unknown, a wrong array length
  WrongType,     ///< `type` is not "riskspace.skeleton" or `version` is not 1
  UnknownJoint,  ///< a joint name that is not one of the canonical skeleton's
  NonFinite,     ///< a number too large for a double (1e400), or a non-finite value in a frame to encode or check
  OutOfOrder,    ///< `frame` or `sensor_time` not after the last accepted frame's
  Jump,          ///< a joint moved more than max_joint_jump_m since the last accepted frame (kept, that joint Missing)
  Count
};
template <>
struct EnumNames<FrameFault> {
  static constexpr std::array<NamedValue<FrameFault>, 7> table{{{FrameFault::None, "none"},
                                                                {FrameFault::Malformed, "malformed"},
                                                                {FrameFault::WrongType, "wrong_type"},
                                                                {FrameFault::UnknownJoint, "unknown_joint"},
                                                                {FrameFault::NonFinite, "non_finite"},
                                                                {FrameFault::OutOfOrder, "out_of_order"},
                                                                {FrameFault::Jump, "jump"}}};
};
inline const char* frameFaultName(FrameFault f) noexcept { return enumName(f); }

/// What a subscriber received and did with it.
struct SkeletonFrameCounts {
  long received = 0;   ///< messages
  long accepted = 0;   ///< frames handed on (those with a Jump included)
  std::array<long, static_cast<std::size_t>(FrameFault::Count)> faults{};  ///< messages per fault (None: unused)
  long joints_dropped_by_jump = 0;  ///< joints made Missing by the jump check
  long restarts = 0;                ///< times the validator took the publisher as restarted (restart_after)
  long fault(FrameFault f) const { return faults[static_cast<std::size_t>(f)]; }
};

/// The message of one frame (docs/skeleton-frame.schema.json): every joint that is not Missing, with its
/// position and state; `sent_time` when finite. InputError for a frame that cannot be sent: a non-finite
/// time, or a non-finite position of a joint that is not Missing.
std::string encodeSkeletonFrame(const SkeletonFrame& f);

/// Decodes one message: FrameFault::None with `out` filled (arrival_time and sequence untouched), or the
/// fault with `detail` (if given) saying which field and value: "<field>: <problem> (value: '<value>')".
/// `out` may be partly written when a fault is returned. Never throws (an allocation failure aside).
FrameFault decodeSkeletonFrame(std::string_view message, SkeletonFrame& out, std::string* detail = nullptr);

struct SkeletonStreamOptions {
  double max_joint_jump_m = 1.0;      ///< > 0 (infinity: no jump check)
  long restart_after = 30;            ///< this many OutOfOrder frames in a row: the publisher restarted (≥ 1)
  double receive_poll_s = 0.01;       ///< (0, 1]: the receive thread looks at its stop flag this often
  long max_message_bytes = 1 << 20;   ///< larger messages make ZeroMQ drop the connection (ZMQ_MAXMSGSIZE)
  double latency_window_s = 10.0;     ///< > 0: arrival − stamp outside [0, this] is not a latency on one clock
  /// SCHED_FIFO priority of the receive thread and of ZeroMQ's I/O thread when the system permits it (frames
  /// are stamped on arrival there: a delay behind other work is a delay of the person); 0: plain scheduling.
  int thread_priority = 0;
};

/// The checks across frames (docs/skeleton-stream.md, "Faults"):
///  - OutOfOrder: `frame` not greater than the last accepted frame's, or `sensor_time` not greater: dropped.
///    After `restart_after` of them in a row the publisher is taken as restarted: the checker starts afresh
///    with that frame (accepted, counted in restarts()).
///  - Jump: a joint that is Tracked or Inferred both here and in the last accepted frame of the same body_id
///    and moved more than max_joint_jump_m: made Missing here (the frame is kept; the next frame compares with
///    this one, where the joint is Missing, so a one-frame spike is removed and a real move costs one frame).
///  - NonFinite: a non-finite time, or a non-finite position of a joint that is not Missing: dropped.
class SkeletonFrameValidator {
 public:
  /// InputError for options out of range.
  explicit SkeletonFrameValidator(SkeletonStreamOptions options = {});
  /// None or Jump: `f` accepted (joints that jumped made Missing); otherwise `f` is to be dropped.
  FrameFault check(SkeletonFrame& f) noexcept;
  void reset() noexcept;
  int droppedJoints() const noexcept { return dropped_; }  ///< joints the last check() made Missing
  bool restarted() const noexcept { return restarted_; }   ///< the last check() took the publisher as restarted
  long restarts() const noexcept { return restarts_; }
  const SkeletonStreamOptions& options() const noexcept { return options_; }

 private:
  SkeletonStreamOptions options_;
  bool have_last_ = false;
  long last_body_ = 0, last_frame_ = 0;
  double last_time_ = 0.0;
  std::array<Eigen::Vector3d, kHumanJoints> last_position_;
  std::array<JointState, kHumanJoints> last_state_{};
  long out_of_order_run_ = 0, restarts_ = 0;
  int dropped_ = 0;
  bool restarted_ = false;
};

/// Arrival statistics measured in a subscriber's receive thread, over accepted frames.
struct SkeletonArrivalStats {
  LatencyHistogram interarrival_us;  ///< between consecutive accepted frames
  LatencyHistogram latency_us;       ///< arrival − sent_time (or sensor_time when no sent_time was sent)
  long latency_skipped = 0;          ///< frames whose arrival − stamp was outside [0, latency_window_s]: another clock
  double first_arrival = 0.0;        ///< [s] monotonicSeconds() of the first accepted frame (0: none)
  double last_arrival = 0.0;         ///< [s] of the last
};

/// A ZeroMQ SUB socket connected to a skeleton publisher, with its own receive thread. The socket keeps only
/// the newest message (ZMQ_CONFLATE): a frame that arrives while the previous one is still unread replaces
/// it. The socket connects in the constructor; frames are read once start() runs.
class SkeletonSubscriber {
 public:
  /// InputError for an endpoint that is not tcp://HOST:PORT or options out of range; ConnectionError when
  /// ZeroMQ refuses the endpoint. ZeroMQ connects in the background and again after a broken connection: a
  /// publisher that is not there yet (or a host that does not resolve) is no error, frames come once it is.
  explicit SkeletonSubscriber(std::string endpoint, SkeletonStreamOptions options = {});
  ~SkeletonSubscriber();  ///< stops and joins; closes the socket
  SkeletonSubscriber(const SkeletonSubscriber&) = delete;
  SkeletonSubscriber& operator=(const SkeletonSubscriber&) = delete;

  void start();          ///< starts the receive thread (nothing if it runs)
  void stop() noexcept;  ///< stops it and waits for it (within receive_poll_s); start() resumes

  /// The newest accepted frame if one arrived since the last call that returned true. Wait-free: no lock,
  /// no allocation, no system call (for the real-time thread).
  bool latest(SkeletonFrame& out) noexcept;

  SkeletonFrameCounts counts() const;          ///< a consistent snapshot (locks; not for the real-time thread)
  SkeletonArrivalStats arrivalStats() const;   ///< a consistent snapshot (locks; not for the real-time thread)
  std::string lastFault() const;               ///< the last rejected message's fault and detail, or a receive error
  bool running() const noexcept;               ///< the receive thread runs (false after a receive error)
  const std::string& endpoint() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A ZeroMQ PUB socket bound to an endpoint. Not thread-safe: one thread publishes.
class SkeletonPublisher {
 public:
  /// tcp://HOST:PORT; PORT may be * (or 0) for a free port, which endpoint() then names. InputError for
  /// another form; ConnectionError when the address cannot be bound (in use, not this machine's).
  /// thread_priority: SCHED_FIFO priority of ZeroMQ's I/O thread, which sends, when permitted (0: plain).
  explicit SkeletonPublisher(std::string endpoint, int thread_priority = 0);
  ~SkeletonPublisher();
  SkeletonPublisher(const SkeletonPublisher&) = delete;
  SkeletonPublisher& operator=(const SkeletonPublisher&) = delete;

  void publish(const SkeletonFrame& f);        ///< encodeSkeletonFrame, then publishRaw
  void publishRaw(std::string_view message);   ///< one single-part message, as it is (never blocks)
  const std::string& endpoint() const noexcept;  ///< the bound endpoint (the port chosen for *)
  long published() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct StreamOptions {
  double speed = 1.0;       ///< > 0: 2 plays twice as fast
  bool loop = false;        ///< play again from the start (frame numbers keep increasing)
  long body_id = 0;
  double max_duration_s = std::numeric_limits<double>::infinity();  ///< stop before a frame due later than this after the start
  double start_delay_s = 0.5;  ///< ≥ 0: wait before the first frame (subscribers need time to connect)
  /// [s] ≥ 0: start this far into the recording (the first pass): the frame shown at that time (the last at or
  /// before it) is sent first, at the start, stamped with its own time; the later ones at their times after it.
  /// A scenario's time_offset of −S played live.
  double from_s = 0.0;
  std::function<void(const SkeletonFrame&)> on_sent;  ///< called after each frame is sent (progress output)
  /// SCHED_FIFO priority of the calling thread while it plays, when permitted (a tracker's driver sends on
  /// time); 0: plain scheduling.
  int thread_priority = 0;
};

/// Plays a recording through `pub` at its own timing: frame k of pass n is sent at monotonic time
/// start + (n·P + t_k − t_0) / speed, with start = the call's time + start_delay_s and P the pass length (the
/// recording's duration plus one frame period: 1 / nominal rate, or the median frame interval, or 1 s for a
/// single frame without a rate). sensor_time is that scheduled time and sent_time the time of sending, both
/// on this machine's monotonic clock; frame = the number of frames sent before. Stops after the last frame
/// (never with `loop`), before the first frame due more than max_duration_s after the start, or within 50 ms
/// of *stop becoming true. Returns the frames sent. InputError for a recording without frames or options out of range.
long streamRecording(const HumanRecording& rec, SkeletonPublisher& pub, const StreamOptions& opt,
                     const std::atomic<bool>* stop = nullptr);

}  // namespace riskspace
