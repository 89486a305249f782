#include "riskspace/ur_robot.hpp"

#include <sys/socket.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/rt_channel.hpp"
#include "riskspace/timing.hpp"
#include "ur_socket.hpp"

namespace riskspace {

namespace {

using detail::IoResult;
using detail::Socket;

std::string hostPort(const std::string& host, int port) { return host + ":" + std::to_string(port); }

void validate(const UrRobotOptions& o, const std::string& source) {
  auto bad = [&](const std::string& field, const std::string& value, const std::string& problem) {
    throw InputError(source, 0, field, value, problem);
  };
  if (o.host.empty()) bad("host", o.host, "the robot's address is empty");
  auto port = [&](const char* field, int p, bool zero_ok) {
    if (p < (zero_ok ? 0 : 1) || p > 65535)
      bad(field, std::to_string(p), zero_ok ? "expected a port 0 .. 65535 (0: any free port)" : "expected a port 1 .. 65535");
  };
  port("rtde_port", o.rtde_port, false);
  port("script_port", o.script_port, false);
  port("reverse_port", o.reverse_port, true);
  if (!(o.rtde_frequency >= 1.0 && o.rtde_frequency <= ur::kEseriesFrequency))
    bad("rtde_frequency", formatNumber(o.rtde_frequency), "expected 1 .. 500 Hz (e-Series at most 500, CB3 at most 125)");
  if (o.command_mode != PortCommandMode::Velocity && o.command_mode != PortCommandMode::Position)
    bad("command_mode", enumName(o.command_mode), "expected velocity (speedj) or position (servoj)");
  const int cycle_ms = static_cast<int>(std::ceil(1000.0 / o.rtde_frequency - 1e-9));
  if (o.read_timeout_ms < cycle_ms || o.read_timeout_ms > ur::kMaxRealtimeReadTimeoutMs)
    bad("read_timeout_ms", std::to_string(o.read_timeout_ms),
        "expected one robot cycle (" + std::to_string(cycle_ms) + " ms at " + formatNumber(o.rtde_frequency) + " Hz) to " +
            std::to_string(ur::kMaxRealtimeReadTimeoutMs) + " ms");
  if (!(o.servoj_lookahead_time >= 0.03 && o.servoj_lookahead_time <= 0.2))
    bad("servoj_lookahead_time", formatNumber(o.servoj_lookahead_time), "expected 0.03 .. 0.2 s (servoj's range)");
  if (!(o.servoj_gain >= 100 && o.servoj_gain <= 2000))
    bad("servoj_gain", formatNumber(o.servoj_gain), "expected 100 .. 2000 (servoj's range)");
  if (!(o.state_timeout_s > 0 && std::isfinite(o.state_timeout_s)))
    bad("state_timeout_s", formatNumber(o.state_timeout_s), "expected a positive time [s]");
}

// "12" as an int, whole string, in range.
bool parseInt(const std::string& s, long lo, long hi, long& out) {
  if (s.empty() || s.size() > 9) return false;
  long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  if (v < lo || v > hi) return false;
  out = v;
  return true;
}

bool parseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

}  // namespace

UrRobotOptions parseUrAddress(const std::string& address) {
  const std::string scheme = "ur://";
  if (address.rfind(scheme, 0) != 0)
    throw InputError(address, 0, "address", address, "expected ur://HOST[:RTDE_PORT][?key=value&...]");
  UrRobotOptions o;
  std::string rest = address.substr(scheme.size());
  std::string query;
  if (const size_t q = rest.find('?'); q != std::string::npos) {
    query = rest.substr(q + 1);
    rest = rest.substr(0, q);
  }
  if (const size_t colon = rest.find(':'); colon != std::string::npos) {
    const std::string p = rest.substr(colon + 1);
    long v = 0;
    if (!parseInt(p, 1, 65535, v)) throw InputError(address, 0, "RTDE port", p, "expected a port 1 .. 65535");
    o.rtde_port = static_cast<int>(v);
    rest = rest.substr(0, colon);
  }
  if (rest.empty()) throw InputError(address, 0, "host", rest, "the robot's address is missing");
  o.host = rest;
  size_t start = 0;
  while (!query.empty() && start <= query.size()) {
    const size_t amp = query.find('&', start);
    const std::string item = query.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
    start = amp == std::string::npos ? query.size() + 1 : amp + 1;
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError(address, 0, "query", item, "expected key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    long n = 0;
    double d = 0;
    auto badValue = [&](const std::string& what) { throw InputError(address, 0, key, value, what); };
    if (key == "reverse_port") {
      if (!parseInt(value, 0, 65535, n)) badValue("expected a port 0 .. 65535 (0: any free port)");
      o.reverse_port = static_cast<int>(n);
    } else if (key == "script_port") {
      if (!parseInt(value, 1, 65535, n)) badValue("expected a port 1 .. 65535");
      o.script_port = static_cast<int>(n);
    } else if (key == "reverse_host") {
      if (value.empty()) badValue("expected this computer's address as the robot sees it");
      o.reverse_host = value;
    } else if (key == "frequency") {
      if (!parseDouble(value, d)) badValue("expected a number [Hz]");
      o.rtde_frequency = d;
    } else if (key == "read_timeout_ms") {
      if (!parseInt(value, 0, 100000, n)) badValue("expected a whole number of milliseconds");
      o.read_timeout_ms = static_cast<int>(n);
    } else if (key == "mode") {
      const auto m = enumFromName<PortCommandMode>(value);
      if (!m || *m == PortCommandMode::Stop) badValue("expected velocity or position");
      o.command_mode = *m;
    } else if (key == "state_timeout_s") {
      if (!parseDouble(value, d)) badValue("expected a number [s]");
      o.state_timeout_s = d;
    } else if (key == "lookahead_time") {
      if (!parseDouble(value, d)) badValue("expected a number [s]");
      o.servoj_lookahead_time = d;
    } else if (key == "gain") {
      if (!parseDouble(value, d)) badValue("expected a number");
      o.servoj_gain = d;
    } else {
      throw InputError(address, 0, key, value,
                       "unknown key (expected reverse_port, script_port, reverse_host, frequency, read_timeout_ms, mode, "
                       "state_timeout_s, lookahead_time or gain)");
    }
  }
  validate(o, address);
  return o;
}

// ---------------------------------------------------------------------------------------------------------

struct UrRobotPort::Impl {
  explicit Impl(UrRobotOptions options) : o(std::move(options)), state(prototypeState()), commands(RobotPortCommand{}) {}

  static RobotPortState prototypeState() {
    RobotPortState s;
    s.dof = 6;
    return s;
  }

  UrRobotOptions o;
  LatestValue<RobotPortState> state;
  LatestValue<RobotPortCommand> commands;

  std::atomic<PortHealth> health{PortHealth::Disconnected};
  std::atomic<double> last_state{0.0};
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> states{0}, sent{0}, invalid{0};
  std::uint64_t states_before = 0;  // states of earlier connections (sequence numbers go on increasing)
  std::atomic<int> bound_reverse_port{0};

  mutable std::mutex text_mutex;  // error, controller_message, version
  std::string error;
  std::string controller_message;
  ur::UrcontrolVersion version;

  Socket rtde, reverse;
  std::thread rtde_thread, command_thread;
  ur::RtdeRecipe recipe;
  std::string reverse_host_used;

  std::array<std::uint8_t, 2 * ur::kRtdeMaxPackageSize> rx{};
  std::size_t rx_len = 0;

  // Marks the port Lost (the first reason is kept).
  void lose(const std::string& why) {
    {
      std::lock_guard lock(text_mutex);
      if (error.empty()) error = why;
    }
    health.store(PortHealth::Lost, std::memory_order_release);
  }

  std::string rtdeAddress() const { return "RTDE " + hostPort(o.host, o.rtde_port); }

  // ---- set-up (connect's thread) ----

  void sendPackage(const std::uint8_t* data, std::size_t size, double deadline, const char* what) {
    int err = 0;
    const IoResult r = detail::sendAll(rtde.fd(), data, size, deadline, err);
    if (r == IoResult::Ok) return;
    throw ConnectionError(rtdeAddress() + ": cannot send " + what + ": " +
                          (r == IoResult::Timeout ? std::string("timed out") : r == IoResult::Closed ? "the controller closed the connection" : detail::errnoText(err)));
  }

  // The next package of `type` (text messages before it are kept as the controller's message; others skipped).
  std::span<const std::uint8_t> awaitPackage(ur::RtdePackageType type, double deadline, const char* what) {
    while (true) {
      // A package already buffered?
      while (true) {
        ur::RtdeHeader h;
        const ur::Framing f = ur::frameRtde({rx.data(), rx_len}, h);
        if (f == ur::Framing::Malformed)
          throw ConnectionError(rtdeAddress() + ": malformed RTDE package while waiting for " + what);
        if (f == ur::Framing::Incomplete) break;
        const auto payload = ur::rtdePayload({rx.data(), rx_len}, h);
        if (h.type == static_cast<std::uint8_t>(type)) {
          // The caller reads the payload before the next call; consume it then (see consume()).
          pending_consume = h.size;
          return payload;
        }
        if (h.type == static_cast<std::uint8_t>(ur::RtdePackageType::TextMessage)) noteText(payload);
        consume(h.size);
      }
      if (rx_len == rx.size()) throw ConnectionError(rtdeAddress() + ": RTDE package too large");
      std::size_t got = 0;
      int err = 0;
      const IoResult r = detail::recvSome(rtde.fd(), rx.data() + rx_len, rx.size() - rx_len, got, deadline, err);
      if (r == IoResult::Ok) {
        rx_len += got;
        continue;
      }
      throw ConnectionError(rtdeAddress() + ": no answer to " + what + ": " +
                            (r == IoResult::Timeout ? std::string("timed out")
                             : r == IoResult::Closed ? "the controller closed the connection"
                                                     : detail::errnoText(err)));
    }
  }
  std::size_t pending_consume = 0;
  void consumePending() {
    consume(pending_consume);
    pending_consume = 0;
  }
  void consume(std::size_t n) {
    std::memmove(rx.data(), rx.data() + n, rx_len - n);
    rx_len -= n;
  }

  void noteText(std::span<const std::uint8_t> payload) {
    ur::RtdeTextMessage m;
    if (!ur::decodeTextMessage(payload, m)) return;
    static constexpr const char* levels[] = {"exception", "error", "warning", "info"};
    std::string text = std::string(m.level < 4 ? levels[m.level] : "message") + " from " + std::string(m.source) + ": " +
                       std::string(m.message);
    std::lock_guard lock(text_mutex);
    controller_message = std::move(text);
  }

  void negotiate(double deadline) {
    std::array<std::uint8_t, 4096> tx{};
    rx_len = 0;
    // Protocol version 2.
    sendPackage(tx.data(), ur::encodeRequestProtocolVersion(tx, ur::kRtdeProtocolVersion), deadline, "the protocol version request");
    bool accepted = false;
    if (!ur::decodeAcceptAnswer(awaitPackage(ur::RtdePackageType::RequestProtocolVersion, deadline, "the protocol version request"), accepted))
      throw ConnectionError(rtdeAddress() + ": malformed answer to the protocol version request");
    consumePending();
    if (!accepted) throw ConnectionError(rtdeAddress() + ": the controller does not accept RTDE protocol version 2");
    // The controller's version: its highest RTDE rate.
    sendPackage(tx.data(), ur::encodeGetUrcontrolVersion(tx), deadline, "the version request");
    ur::UrcontrolVersion v;
    if (!ur::decodeUrcontrolVersionAnswer(awaitPackage(ur::RtdePackageType::GetUrcontrolVersion, deadline, "the version request"), v))
      throw ConnectionError(rtdeAddress() + ": malformed answer to the version request");
    consumePending();
    {
      std::lock_guard lock(text_mutex);
      version = v;
    }
    const double max_rate = v.major >= 5 ? ur::kEseriesFrequency : ur::kCb3Frequency;
    if (o.rtde_frequency > max_rate)
      throw ConnectionError(rtdeAddress() + ": the controller (software " + std::to_string(v.major) + "." + std::to_string(v.minor) +
                            "." + std::to_string(v.bugfix) + ") sends RTDE at " + formatNumber(max_rate) +
                            " Hz at most; rtde_frequency is " + formatNumber(o.rtde_frequency) + " Hz");
    // The state recipe.
    sendPackage(tx.data(), ur::encodeSetupOutputs(tx, o.rtde_frequency, ur::kStateRecipe), deadline, "the output setup");
    std::uint8_t id = 0;
    std::string_view types;
    if (!ur::decodeSetupAnswer(awaitPackage(ur::RtdePackageType::SetupOutputs, deadline, "the output setup"), id, types) ||
        !ur::parseRecipeTypes(types, id, recipe))
      throw ConnectionError(rtdeAddress() + ": malformed answer to the output setup");
    const std::string answered(types);
    consumePending();
    std::vector<std::string_view> names;
    for (std::size_t s = 0; s <= ur::kStateRecipe.size();) {
      const std::size_t c = ur::kStateRecipe.find(',', s);
      names.push_back(ur::kStateRecipe.substr(s, c == std::string_view::npos ? std::string_view::npos : c - s));
      s = c == std::string_view::npos ? ur::kStateRecipe.size() + 1 : c + 1;
    }
    if (recipe.count != static_cast<int>(names.size()))
      throw ConnectionError(rtdeAddress() + ": the output setup answered " + std::to_string(recipe.count) + " types for " +
                            std::to_string(names.size()) + " variables ('" + answered + "')");
    for (std::size_t i = 0; i < names.size(); ++i) {
      const ur::RtdeFieldType got = recipe.types[i];
      if (got == ur::kStateRecipeTypes[i]) continue;
      const std::string name(names[i]);
      if (got == ur::RtdeFieldType::NotFound)
        throw ConnectionError(rtdeAddress() + ": the controller has no RTDE output '" + name +
                              "' (NOT_FOUND; safety_status needs software 3.10 / 5.4 or later)");
      throw ConnectionError(rtdeAddress() + ": RTDE output '" + name + "' is " + rtdeFieldTypeName(got) + ", expected " +
                            rtdeFieldTypeName(ur::kStateRecipeTypes[i]) + " ('" + answered + "')");
    }
    if (recipe.payload_size != ur::kStatePayloadSize)
      throw ConnectionError(rtdeAddress() + ": unexpected state recipe size");
    // Start.
    sendPackage(tx.data(), ur::encodeStart(tx), deadline, "the start request");
    if (!ur::decodeAcceptAnswer(awaitPackage(ur::RtdePackageType::Start, deadline, "the start request"), accepted))
      throw ConnectionError(rtdeAddress() + ": malformed answer to the start request");
    consumePending();
    if (!accepted) throw ConnectionError(rtdeAddress() + ": the controller refused to start sending the state");
  }

  // ---- the RTDE reader thread ----

  void rtdeLoop() {
    setThreadRealtimePriority(o.thread_priority);
    const std::string address = rtdeAddress();
    while (!stop.load(std::memory_order_relaxed)) {
      // Every whole package buffered.
      while (true) {
        ur::RtdeHeader h;
        const ur::Framing f = ur::frameRtde({rx.data(), rx_len}, h);
        if (f == ur::Framing::Incomplete) break;
        if (f == ur::Framing::Malformed) {
          lose(address + ": malformed RTDE package (size field " + std::to_string(ur::loadU16(rx.data())) + ")");
          return;
        }
        const auto payload = ur::rtdePayload({rx.data(), rx_len}, h);
        if (h.type == static_cast<std::uint8_t>(ur::RtdePackageType::DataPackage)) {
          if (!publish(payload)) {
            lose(address + ": a data package that does not fit the state recipe (" + std::to_string(payload.size()) +
                 " bytes, recipe id " + std::to_string(payload.empty() ? -1 : payload[0]) + ", expected " +
                 std::to_string(ur::kStatePayloadSize) + " bytes, id " + std::to_string(recipe.id) + ")");
            return;
          }
        } else if (h.type == static_cast<std::uint8_t>(ur::RtdePackageType::TextMessage)) {
          noteText(payload);
        }
        consume(h.size);
      }
      if (rx_len == rx.size()) {
        lose(address + ": RTDE package too large");
        return;
      }
      std::size_t got = 0;
      int err = 0;
      const double now = monotonicSeconds();
      const IoResult r = detail::recvSome(rtde.fd(), rx.data() + rx_len, rx.size() - rx_len, got, now + 0.005, err);
      if (r == IoResult::Ok) {
        rx_len += got;
      } else if (r == IoResult::Closed) {
        lose(address + ": the robot closed the RTDE connection");
        return;
      } else if (r == IoResult::Error) {
        lose(address + ": " + detail::errnoText(err));
        return;
      }
      const double since = monotonicSeconds() - last_state.load(std::memory_order_relaxed);
      if (states.load(std::memory_order_relaxed) > states_before && since > o.state_timeout_s) {
        lose(address + ": no state from the robot for " + formatSignificant(since, 3) + " s (state_timeout_s " +
             formatNumber(o.state_timeout_s) + ")");
        return;
      }
    }
  }

  bool publish(std::span<const std::uint8_t> payload) noexcept {
    ur::UrStateData d;
    if (!ur::decodeStateData(payload, recipe.id, d)) return false;
    const double now = monotonicSeconds();
    RobotPortState& s = state.back();
    s.dof = 6;
    for (std::size_t i = 0; i < 6; ++i) {
      s.q[i] = d.q[i];
      s.qd[i] = d.qd[i];
    }
    s.robot_time = d.timestamp;
    s.received = now;
    s.sequence = states.load(std::memory_order_relaxed) + 1;
    s.safety_status = d.safety_status;
    s.safety_normal = d.safety_status == ur::kSafetyNormal || d.safety_status == ur::kSafetyReduced;
    state.publish();
    last_state.store(now, std::memory_order_relaxed);
    states.store(s.sequence, std::memory_order_release);
    return true;
  }

  // ---- the command thread ----

  // The message for a command: its motion mode, or a stop when the command cannot be sent as it is.
  void messageFor(const RobotPortCommand& c, ur::ReverseMessage& m) noexcept {
    m.read_timeout_ms = o.read_timeout_ms;
    m.values.fill(0.0);
    m.mode = static_cast<std::int32_t>(ur::ControlMode::Idle);
    if (c.mode == PortCommandMode::Stop) return;
    bool ok = c.mode == o.command_mode && c.dof == 6;
    for (std::size_t i = 0; ok && i < 6; ++i) ok = std::isfinite(c.value[i]) && std::abs(c.value[i]) < 2000.0;
    if (!ok) {
      invalid.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    for (std::size_t i = 0; i < 6; ++i) m.values[i] = c.value[i];
    m.mode = static_cast<std::int32_t>(c.mode == PortCommandMode::Velocity ? ur::ControlMode::Speedj : ur::ControlMode::Servoj);
  }

  // Each new command goes out as soon as it is handed over (the thread looks every kCommandPoll s), at most one
  // per robot cycle on average (a credit of one message per cycle, two at most), so that a loop faster than
  // the robot does not queue commands on it. A cycle without a new command sends nothing: the robot keeps the
  // last one for that cycle, and stops at its read timeout when none come.
  static constexpr double kCommandPoll = 200e-6;  // [s]

  void commandLoop() {
    setThreadRealtimePriority(o.thread_priority);
    const std::string address = "reverse interface " + hostPort(reverse_host_used, bound_reverse_port.load());
    const double period = 1.0 / o.rtde_frequency;
    const double poll = std::min(kCommandPoll, period / 4);
    std::array<std::uint8_t, ur::kReverseMessageSize> buf{};
    ur::ReverseMessage m;
    double next = monotonicSeconds(), last = next, next_check = next, credit = 1.0;
    bool alive = true;
    while (alive && !stop.load(std::memory_order_relaxed)) {
      next += poll;
      double now = monotonicSeconds();
      if (next < now - period) next = now + poll;  // fell behind (a paused process): start again from now
      detail::sleepUntil(next);
      now = monotonicSeconds();
      credit = std::min(2.0, credit + (now - last) / period);
      last = now;
      if (now >= next_check) {
        // The robot never writes on this connection: readable means it closed (its program ended).
        next_check = now + period;
        std::uint8_t scratch[64];
        const ssize_t n = ::recv(reverse.fd(), scratch, sizeof scratch, MSG_DONTWAIT);
        if (n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          lose(address + ": the robot closed the connection (its program ended: a read timeout, a stop, or stopped on the robot)");
          alive = false;
          break;
        }
      }
      if (credit < 1.0 || !commands.update()) continue;
      credit -= 1.0;
      messageFor(commands.front(), m);
      if (!ur::encodeReverseMessage(m, buf)) {
        invalid.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      int err = 0;
      const IoResult r = detail::sendAll(reverse.fd(), buf.data(), buf.size(), monotonicSeconds() + period, err);
      if (r == IoResult::Ok) {
        sent.fetch_add(1, std::memory_order_relaxed);
      } else {
        lose(address + ": " +
             (r == IoResult::Timeout ? std::string("the robot does not read its commands (send timed out)")
                                     : r == IoResult::Closed ? "the robot closed the connection" : detail::errnoText(err)));
        alive = false;
      }
    }
    if (alive) {
      // close(): the program stops the arm and ends.
      m.read_timeout_ms = ur::kStopReadTimeoutMs;
      m.values.fill(0.0);
      m.mode = static_cast<std::int32_t>(ur::ControlMode::Stopped);
      int err = 0;
      if (ur::encodeReverseMessage(m, buf) &&
          detail::sendAll(reverse.fd(), buf.data(), buf.size(), monotonicSeconds() + 0.05, err) == IoResult::Ok)
        sent.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void joinAll() noexcept {
    stop.store(true);
    if (rtde_thread.joinable()) rtde_thread.join();
    if (command_thread.joinable()) command_thread.join();
    if (reverse.valid()) ::shutdown(reverse.fd(), SHUT_RDWR);
    rtde.reset();
    reverse.reset();
  }
};

UrRobotPort::UrRobotPort(UrRobotOptions options) {
  validate(options, "UrRobotOptions");
  impl_ = std::make_unique<Impl>(std::move(options));
}

UrRobotPort::~UrRobotPort() { close(); }

void UrRobotPort::connect(double timeout_s) {
  Impl& p = *impl_;
  if (p.rtde_thread.joinable() || p.command_thread.joinable())
    throw ConnectionError(describe() + ": already connected (close() first)");
  p.stop.store(false);
  p.states_before = p.states.load();
  p.health.store(PortHealth::Disconnected);
  {
    std::lock_guard lock(p.text_mutex);
    p.error.clear();
    p.controller_message.clear();
  }
  const double start = monotonicSeconds();
  const double deadline = start + std::max(0.0, timeout_s);
  try {
    std::string err;
    p.rtde = detail::connectTcp(p.o.host, p.o.rtde_port, deadline, err);
    if (!p.rtde.valid()) throw ConnectionError(p.rtdeAddress() + ": " + err);
    p.negotiate(deadline);
    p.rtde_thread = std::thread([&p] { p.rtdeLoop(); });

    // The reverse interface: listen first, then send the program that connects to it.
    p.reverse_host_used = p.o.reverse_host.empty() ? detail::localAddress(p.rtde.fd()) : p.o.reverse_host;
    if (p.reverse_host_used.empty()) p.reverse_host_used = "127.0.0.1";
    int bound = 0;
    Socket listener = detail::listenTcp(p.reverse_host_used, p.o.reverse_port, bound, err);
    if (!listener.valid())
      throw ConnectionError("reverse interface: cannot listen on " + hostPort(p.reverse_host_used, p.o.reverse_port) + ": " + err);
    p.bound_reverse_port.store(bound);
    const std::string program =
        ur::externalControlScript({p.reverse_host_used, bound, p.o.servoj_lookahead_time, p.o.servoj_gain});
    {
      Socket script = detail::connectTcp(p.o.host, p.o.script_port, deadline, err);
      if (!script.valid()) throw ConnectionError("script interface " + hostPort(p.o.host, p.o.script_port) + ": " + err);
      int e = 0;
      const IoResult r = detail::sendAll(script.fd(), reinterpret_cast<const std::uint8_t*>(program.data()), program.size(), deadline, e);
      if (r != IoResult::Ok)
        throw ConnectionError("script interface " + hostPort(p.o.host, p.o.script_port) + ": cannot send the program: " +
                              (r == IoResult::Timeout ? std::string("timed out") : detail::errnoText(e)));
      ::shutdown(script.fd(), SHUT_WR);
    }
    p.reverse = detail::acceptTcp(listener.fd(), deadline, nullptr, err);
    if (!p.reverse.valid())
      throw ConnectionError("reverse interface " + hostPort(p.reverse_host_used, bound) +
                            ": the robot's program did not connect back (" + err + " after " +
                            formatSignificant(monotonicSeconds() - start, 3) + " s; is the robot in remote control, is " +
                            p.reverse_host_used + " its way to this computer?)");
    listener.reset();
    p.commands.update();  // a command handed over before this connection is not sent
    p.command_thread = std::thread([&p] { p.commandLoop(); });

    // The first state.
    while (p.states.load(std::memory_order_acquire) == p.states_before) {
      if (p.health.load() == PortHealth::Lost) throw ConnectionError(lastError());
      if (monotonicSeconds() >= deadline)
        throw ConnectionError(p.rtdeAddress() + ": no state within " + formatSignificant(monotonicSeconds() - start, 3) + " s");
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    PortHealth expected = PortHealth::Disconnected;
    if (!p.health.compare_exchange_strong(expected, PortHealth::Connected)) throw ConnectionError(lastError());
  } catch (const ConnectionError& e) {
    p.joinAll();
    p.health.store(PortHealth::Disconnected);
    throw ConnectionError(describe() + ": " + e.what());
  } catch (...) {
    p.joinAll();
    p.health.store(PortHealth::Disconnected);
    throw;
  }
}

bool UrRobotPort::readState(RobotPortState& out) noexcept {
  if (!impl_->state.update()) return false;
  out = impl_->state.front();
  return true;
}

void UrRobotPort::send(const RobotPortCommand& command) noexcept { impl_->commands.write(command); }

PortHealth UrRobotPort::health() const noexcept {
  const PortHealth h = impl_->health.load(std::memory_order_acquire);
  if (h == PortHealth::Connected &&
      monotonicSeconds() - impl_->last_state.load(std::memory_order_relaxed) > impl_->o.state_timeout_s)
    return PortHealth::Lost;
  return h;
}

std::string UrRobotPort::lastError() const {
  if (health() != PortHealth::Lost) return {};
  {
    std::lock_guard lock(impl_->text_mutex);
    if (!impl_->error.empty()) return impl_->error;
  }
  return impl_->rtdeAddress() + ": no state from the robot for more than " + formatNumber(impl_->o.state_timeout_s) +
         " s (state_timeout_s)";
}

void UrRobotPort::close() noexcept {
  if (!impl_) return;
  impl_->joinAll();
  impl_->health.store(PortHealth::Disconnected);
}

std::string UrRobotPort::describe() const {
  const UrRobotOptions& o = impl_->o;
  const int rp = impl_->bound_reverse_port.load() ? impl_->bound_reverse_port.load() : o.reverse_port;
  return "ur://" + o.host + " (RTDE " + std::to_string(o.rtde_port) + ", script " + std::to_string(o.script_port) +
         ", reverse interface " + std::to_string(rp) + ")";
}

const UrRobotOptions& UrRobotPort::options() const noexcept { return impl_->o; }
int UrRobotPort::reversePort() const noexcept {
  const int b = impl_->bound_reverse_port.load();
  return b ? b : impl_->o.reverse_port;
}
ur::UrcontrolVersion UrRobotPort::controllerVersion() const noexcept {
  std::lock_guard lock(impl_->text_mutex);
  return impl_->version;
}
std::uint64_t UrRobotPort::commandsSent() const noexcept { return impl_->sent.load(); }
std::uint64_t UrRobotPort::invalidCommands() const noexcept { return impl_->invalid.load(); }
std::string UrRobotPort::lastControllerMessage() const {
  std::lock_guard lock(impl_->text_mutex);
  return impl_->controller_message;
}

}  // namespace riskspace
