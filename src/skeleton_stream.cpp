// Skeleton frames over ZeroMQ (docs/skeleton-stream.md): the subscriber with its receive thread, the
// publisher, and the player of a recording.
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <mutex>
#include <string>
#include <thread>
#include <vector>
#include <zmq.hpp>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/rt_channel.hpp"
#include "riskspace/skeleton_stream.hpp"
#include "riskspace/timing.hpp"

namespace riskspace {
namespace {

constexpr const char* kSource = "skeleton stream";

// tcp://HOST:PORT, split; false for another form. HOST: a name, an IPv4 address, [IPv6] or *.
bool splitTcp(const std::string& endpoint, std::string& host, std::string& port) {
  const std::string prefix = "tcp://";
  if (endpoint.compare(0, prefix.size(), prefix) != 0) return false;
  const std::string rest = endpoint.substr(prefix.size());
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  host = rest.substr(0, colon);
  port = rest.substr(colon + 1);
  if (host.front() == '[' && host.back() != ']') return false;
  for (char c : host)
    if (c == '/' || c == ' ' || c == '\t' || c == '\n' || c == '\r') return false;
  if (host.front() != '[' && host.find(':') != std::string::npos) return false;
  return true;
}

// The port's number, or -1 when it is not 0..65535 written in digits.
long portNumber(const std::string& port) {
  if (port.empty() || port.size() > 5) return -1;
  long v = 0;
  for (char c : port) {
    if (c < '0' || c > '9') return -1;
    v = 10 * v + (c - '0');
  }
  return v <= 65535 ? v : -1;
}

void checkConnectEndpoint(const std::string& endpoint) {
  std::string host, port;
  if (!splitTcp(endpoint, host, port))
    throw InputError(kSource, 0, "endpoint", endpoint, "expected tcp://HOST:PORT (e.g. tcp://127.0.0.1:5555)");
  if (host == "*") throw InputError(kSource, 0, "endpoint", endpoint, "a subscriber connects to one host: name it instead of *");
  const long p = portNumber(port);
  if (p < 1) throw InputError(kSource, 0, "endpoint", endpoint, "the port must be a number from 1 to 65535");
}

void checkBindEndpoint(const std::string& endpoint) {
  std::string host, port;
  if (!splitTcp(endpoint, host, port))
    throw InputError(kSource, 0, "endpoint", endpoint, "expected tcp://HOST:PORT (e.g. tcp://127.0.0.1:5555; PORT * for a free one)");
  if (port != "*" && portNumber(port) < 0)
    throw InputError(kSource, 0, "endpoint", endpoint, "the port must be a number from 0 to 65535, or * for a free one");
}

timespec toTimespec(double s) {
  timespec ts{};
  const double whole = std::floor(s);
  ts.tv_sec = static_cast<time_t>(whole);
  ts.tv_nsec = static_cast<long>(std::min(999999999.0, (s - whole) * 1e9));
  return ts;
}

// Sleeps on the monotonic clock until `due`, looking at *stop every 50 ms: false if it was set.
bool waitUntil(double due, const std::atomic<bool>* stop) {
  for (;;) {
    if (stop && stop->load(std::memory_order_relaxed)) return false;
    const double now = monotonicSeconds();
    if (now >= due) return true;
    const timespec target = toTimespec(std::min(due, now + 0.05));
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr);  // EINTR: look again
  }
}

}  // namespace

// ---- subscriber ----

struct SkeletonSubscriber::Impl {
  Impl(std::string e, const SkeletonStreamOptions& o) : endpoint(std::move(e)), options(o), validator(o) {}

  std::string endpoint;
  SkeletonStreamOptions options;
  SkeletonFrameValidator validator;  // the receive thread's
  zmq::context_t context{1};
  zmq::socket_t socket;
  LatestValue<SkeletonFrame> channel;
  std::thread thread;
  std::atomic<bool> stop{false}, running{false};

  mutable std::mutex mutex;  // guards what follows
  SkeletonFrameCounts counts;
  SkeletonArrivalStats stats;
  std::string last_fault;

  // The receive thread's own.
  SkeletonFrame scratch;
  std::string detail;
  long last_frame = 0;
  double last_sensor_time = 0.0;

  void run() noexcept;
  void handle(std::string_view message, bool multipart, double arrival);
};

void SkeletonSubscriber::Impl::handle(std::string_view message, bool multipart, double arrival) {
  detail.clear();
  FrameFault fault = FrameFault::None;
  if (multipart) {
    fault = FrameFault::Malformed;
    detail = "message: a multi-part message (a frame is one single-part message)";
  } else {
    fault = decodeSkeletonFrame(message, scratch, &detail);
  }
  if (fault == FrameFault::None) {
    fault = validator.check(scratch);
    if (fault == FrameFault::OutOfOrder)
      detail = "frame " + std::to_string(scratch.frame) + " at sensor_time " + formatNumber(scratch.sensor_time) +
               " s is not after the last accepted frame " + std::to_string(last_frame) + " at " +
               formatNumber(last_sensor_time) + " s";
    else if (fault == FrameFault::NonFinite)
      detail = "frame " + std::to_string(scratch.frame) + ": a non-finite time or position";
    else if (fault == FrameFault::Jump)
      detail = "frame " + std::to_string(scratch.frame) + ": " + std::to_string(validator.droppedJoints()) +
               " joint(s) moved more than " + formatNumber(options.max_joint_jump_m) + " m since frame " +
               std::to_string(last_frame) + " (made missing)";
  }
  const bool accepted = fault == FrameFault::None || fault == FrameFault::Jump;
  {
    std::lock_guard<std::mutex> lock(mutex);
    ++counts.received;
    if (fault != FrameFault::None) {
      ++counts.faults[static_cast<std::size_t>(fault)];
      last_fault = std::string(frameFaultName(fault)) + ": " + detail;
    }
    if (!accepted) return;
    counts.joints_dropped_by_jump += validator.droppedJoints();
    counts.restarts = validator.restarts();
    ++counts.accepted;
    scratch.arrival_time = arrival;
    scratch.sequence = static_cast<std::uint64_t>(counts.accepted);
    if (counts.accepted == 1) stats.first_arrival = arrival;
    else stats.interarrival_us.add(1e6 * (arrival - stats.last_arrival));
    stats.last_arrival = arrival;
    const double stamp = std::isfinite(scratch.sent_time) ? scratch.sent_time : scratch.sensor_time;
    const double latency = arrival - stamp;
    if (latency >= 0 && latency <= options.latency_window_s) stats.latency_us.add(1e6 * latency);
    else ++stats.latency_skipped;
  }
  last_frame = scratch.frame;
  last_sensor_time = scratch.sensor_time;
  channel.write(scratch);
}

void SkeletonSubscriber::Impl::run() noexcept {
  setThreadRealtimePriority(options.thread_priority);
  const long poll_ms = std::max(1L, std::lround(1000.0 * options.receive_poll_s));
  try {
    while (!stop.load(std::memory_order_relaxed)) {
      zmq::pollitem_t item{socket.handle(), 0, ZMQ_POLLIN, 0};
      try {
        zmq::poll(&item, 1, std::chrono::milliseconds(poll_ms));
      } catch (const zmq::error_t& e) {
        if (e.num() == EINTR) continue;
        throw;
      }
      if (!(item.revents & ZMQ_POLLIN)) continue;
      for (int n = 0; n < 1000 && !stop.load(std::memory_order_relaxed); ++n) {  // what is queued, bounded
        zmq::message_t message;
        if (!socket.recv(message, zmq::recv_flags::dontwait)) break;
        const double arrival = monotonicSeconds();
        // With ZMQ_CONFLATE a multi-part message arrives as its last part alone; should parts ever come with
        // the more flag, they are read and the message is counted malformed.
        bool multipart = message.more();
        for (int part = 0; part < 1000 && message.more(); ++part) {
          zmq::message_t rest;
          if (!socket.recv(rest, zmq::recv_flags::dontwait)) break;
          multipart = true;
          if (!rest.more()) break;
        }
        handle(message.to_string_view(), multipart, arrival);
      }
    }
  } catch (const std::exception& e) {
    try {
      std::lock_guard<std::mutex> lock(mutex);
      last_fault = "receive error on " + endpoint + ": " + e.what();
    } catch (...) {
    }
  }
  running.store(false);
}

SkeletonSubscriber::SkeletonSubscriber(std::string endpoint, SkeletonStreamOptions options) {
  checkConnectEndpoint(endpoint);
  impl_ = std::make_unique<Impl>(std::move(endpoint), options);
  Impl& s = *impl_;
  try {
    // Before the first socket (which starts the I/O thread); libzmq aborts if the policy is refused.
    if (options.thread_priority > 0 && realtimePermitted()) {
      s.context.set(zmq::ctxopt::thread_sched_policy, SCHED_FIFO);
      s.context.set(zmq::ctxopt::thread_priority, std::clamp(options.thread_priority, 1, 99));
    }
    s.socket = zmq::socket_t(s.context, zmq::socket_type::sub);
    s.socket.set(zmq::sockopt::linger, 0);
    s.socket.set(zmq::sockopt::conflate, true);  // keep only the newest message
    s.socket.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(options.max_message_bytes));
    s.socket.set(zmq::sockopt::subscribe, "");
    s.socket.connect(s.endpoint);
  } catch (const zmq::error_t& e) {
    throw ConnectionError(s.endpoint + ": cannot connect a skeleton subscriber: " + e.what());
  }
}

SkeletonSubscriber::~SkeletonSubscriber() {
  stop();
  impl_->socket.close();
}

void SkeletonSubscriber::start() {
  Impl& s = *impl_;
  if (s.thread.joinable()) return;
  s.validator.reset();  // after a pause, the last frame is no reference for jumps
  s.stop.store(false);
  s.running.store(true);
  s.thread = std::thread([&s] { s.run(); });
}

void SkeletonSubscriber::stop() noexcept {
  Impl& s = *impl_;
  if (!s.thread.joinable()) return;
  s.stop.store(true);
  s.thread.join();
  s.running.store(false);
}

bool SkeletonSubscriber::latest(SkeletonFrame& out) noexcept {
  if (!impl_->channel.update()) return false;
  out = impl_->channel.front();
  return true;
}

SkeletonFrameCounts SkeletonSubscriber::counts() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counts;
}

SkeletonArrivalStats SkeletonSubscriber::arrivalStats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

std::string SkeletonSubscriber::lastFault() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->last_fault;
}

bool SkeletonSubscriber::running() const noexcept { return impl_->running.load(); }
const std::string& SkeletonSubscriber::endpoint() const noexcept { return impl_->endpoint; }

// ---- publisher ----

struct SkeletonPublisher::Impl {
  std::string endpoint;
  zmq::context_t context{1};
  zmq::socket_t socket;
  long published = 0;
};

SkeletonPublisher::SkeletonPublisher(std::string endpoint, int thread_priority) {
  checkBindEndpoint(endpoint);
  impl_ = std::make_unique<Impl>();
  Impl& p = *impl_;
  try {
    if (thread_priority > 0 && realtimePermitted()) {
      p.context.set(zmq::ctxopt::thread_sched_policy, SCHED_FIFO);
      p.context.set(zmq::ctxopt::thread_priority, std::clamp(thread_priority, 1, 99));
    }
    p.socket = zmq::socket_t(p.context, zmq::socket_type::pub);
    p.socket.set(zmq::sockopt::linger, 0);
    p.socket.bind(endpoint);
    p.endpoint = p.socket.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    throw ConnectionError(endpoint + ": cannot bind a skeleton publisher: " + e.what());
  }
}

SkeletonPublisher::~SkeletonPublisher() { impl_->socket.close(); }

void SkeletonPublisher::publish(const SkeletonFrame& f) { publishRaw(encodeSkeletonFrame(f)); }

void SkeletonPublisher::publishRaw(std::string_view message) {
  try {
    // A PUB socket never blocks: a subscriber that is behind by its high-water mark loses messages.
    (void)impl_->socket.send(zmq::const_buffer(message.data(), message.size()), zmq::send_flags::dontwait);
  } catch (const zmq::error_t& e) {
    throw ConnectionError(impl_->endpoint + ": cannot publish: " + e.what());
  }
  ++impl_->published;
}

const std::string& SkeletonPublisher::endpoint() const noexcept { return impl_->endpoint; }
long SkeletonPublisher::published() const noexcept { return impl_->published; }

// ---- playing a recording ----

namespace {
double frames_end_check(const HumanRecording& rec) { return rec.frames.back().t - rec.frames.front().t; }
}  // namespace

long streamRecording(const HumanRecording& rec, SkeletonPublisher& pub, const StreamOptions& opt,
                     const std::atomic<bool>* stop) {
  const std::string source = rec.source.empty() ? "recording" : rec.source;
  if (rec.frames.empty()) throw InputError(source, 0, "frames", "0", "the recording has no frames to stream");
  if (!(opt.speed > 0) || !std::isfinite(opt.speed))
    throw InputError("stream options", 0, "speed", formatNumber(opt.speed), "must be > 0 and finite");
  if (!(opt.start_delay_s >= 0) || !std::isfinite(opt.start_delay_s))
    throw InputError("stream options", 0, "start_delay_s", formatNumber(opt.start_delay_s), "must be >= 0 and finite");
  if (!(opt.from_s >= 0) || !std::isfinite(opt.from_s))
    throw InputError("stream options", 0, "from_s", formatNumber(opt.from_s), "must be >= 0 and finite");
  if (opt.from_s > frames_end_check(rec))
    throw InputError("stream options", 0, "from_s", formatNumber(opt.from_s), "is past the recording's end");
  if (!(opt.max_duration_s >= 0))
    throw InputError("stream options", 0, "max_duration_s", formatNumber(opt.max_duration_s), "must be >= 0");

  const std::vector<HumanFrame>& frames = rec.frames;
  double period = 1.0;
  if (rec.nominal_rate_hz > 0 && std::isfinite(rec.nominal_rate_hz)) {
    period = 1.0 / rec.nominal_rate_hz;
  } else if (frames.size() > 1) {
    std::vector<double> dt;
    for (std::size_t k = 1; k < frames.size(); ++k) dt.push_back(frames[k].t - frames[k - 1].t);
    std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
    period = dt[dt.size() / 2];
  }
  const double t0 = frames.front().t;
  const double pass_length = frames.back().t - t0 + period;
  const ScopedRealtimePriority realtime(opt.thread_priority);
  const double start = monotonicSeconds() + opt.start_delay_s;

  SkeletonFrame f;
  f.body_id = opt.body_id;
  long sent = 0;
  // Starting `from_s` into the recording: the frame shown then (the last at or before it) goes first, at the
  // start, stamped with its own time (before the start); later frames at their times after from_s.
  std::size_t first = 0;
  while (first + 1 < frames.size() && frames[first + 1].t - t0 <= opt.from_s) ++first;
  for (long pass = 0;; ++pass) {
    for (std::size_t k = pass == 0 ? first : 0; k < frames.size(); ++k) {
      const HumanFrame& hf = frames[k];
      const double offset = (static_cast<double>(pass) * pass_length + hf.t - t0 - opt.from_s) / opt.speed;
      if (offset > opt.max_duration_s) return sent;
      const double stamp = start + offset, due = std::max(stamp, start);
      if (!waitUntil(due, stop)) return sent;
      for (std::size_t j = 0; j < static_cast<std::size_t>(kHumanJoints); ++j) {
        f.state[j] = hf.state[j];
        f.position[j] = hf.state[j] == JointState::Missing ? Eigen::Vector3d::Zero() : hf.position[j];
      }
      f.frame = sent;
      f.sensor_time = stamp;
      f.sent_time = monotonicSeconds();
      pub.publish(f);
      ++sent;
      if (opt.on_sent) opt.on_sent(f);
    }
    if (!opt.loop) return sent;
  }
}

}  // namespace riskspace
