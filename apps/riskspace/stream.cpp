// `riskspace stream`: plays a human recording as live skeleton frames over ZeroMQ (docs/skeleton-stream.md),
// at the recording's own timing, for a controller (or any subscriber) to receive.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/skeleton_stream.hpp"

namespace riskspace::cli {
namespace {

struct StreamCliOptions {
  std::string file;
  std::string to;
  double speed = 1.0;
  bool loop = false;
  std::string format = "auto";
  double rate = 0.0;
  long body_id = 0;
  double duration = std::numeric_limits<double>::infinity();
  double from = 0.0;         ///< [s] start this far into the recording
  double start_delay = 0.5;  ///< [s] before the first frame
  int priority = 0;          ///< SCHED_FIFO priority of the sending threads when permitted (0: plain)
  bool quiet = false;
};

std::atomic<bool> g_stop{false};
extern "C" void onStreamSignal(int) { g_stop.store(true); }

// SIGINT and SIGTERM set g_stop while the object lives; the previous handlers come back after.
class StopOnSignals {
 public:
  StopOnSignals() {
    g_stop.store(false);
    struct sigaction sa {};
    sa.sa_handler = onStreamSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopOnSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignals(const StopOnSignals&) = delete;
  StopOnSignals& operator=(const StopOnSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

RecordingFormat parseFormat(const std::string& name) {
  if (const auto f = enumFromName<RecordingFormat>(name)) return *f;
  throw InputError("command line", 0, "--format", name, "expected " + enumNameList<RecordingFormat>());
}

void runStream(const StreamCliOptions& o) {
  if (!(o.speed > 0) || !std::isfinite(o.speed)) throw InputError("command line", 0, "--speed", formatNumber(o.speed), "must be > 0");
  if (!(o.duration > 0)) throw InputError("command line", 0, "--duration", formatNumber(o.duration), "must be > 0 [s]");
  RecordingOptions options;
  options.format = parseFormat(o.format);
  options.frame_rate_hz = o.rate;
  if (!(o.from >= 0) || !std::isfinite(o.from)) throw InputError("command line", 0, "--from", formatNumber(o.from), "must be >= 0 [s]");
  if (!(o.start_delay >= 0) || !std::isfinite(o.start_delay))
    throw InputError("command line", 0, "--start-delay", formatNumber(o.start_delay), "must be >= 0 [s]");
  const HumanRecording rec = readRecording(o.file, options);
  if (rec.frames.empty()) throw InputError(rec.source, 0, "frames", "0", "the recording has no frames to stream");
  if (o.from > rec.duration()) throw InputError("command line", 0, "--from", formatNumber(o.from), "is past the recording's end");
  std::unique_ptr<SkeletonPublisher> pub;
  try {
    pub = std::make_unique<SkeletonPublisher>(o.to, o.priority);
  } catch (const InputError& e) {
    throw InputError("command line", 0, "--to", o.to, e.problem());
  }
  std::printf("publishing on %s\n", pub->endpoint().c_str());
  std::printf("%s (%s): %zu frames, %s s, nominal %s Hz; speed %s%s%s\n", rec.source.c_str(), rec.format.c_str(),
              rec.frames.size(), formatFixed(rec.duration(), 3).c_str(), formatFixed(rec.nominal_rate_hz, 3).c_str(),
              formatNumber(o.speed).c_str(), o.loop ? ", looping" : "",
              std::isfinite(o.duration) ? (", for at most " + formatNumber(o.duration) + " s").c_str() : "");
  std::fflush(stdout);

  StreamOptions so;
  so.speed = o.speed;
  so.loop = o.loop;
  so.body_id = o.body_id;
  so.max_duration_s = o.duration;
  so.start_delay_s = o.start_delay;
  so.from_s = o.from;
  so.thread_priority = o.priority;
  double first = 0.0, last = 0.0, last_report = 0.0;
  long sent = 0, sent_at_report = 0;
  so.on_sent = [&](const SkeletonFrame& f) {
    ++sent;
    last = f.sent_time;
    if (sent == 1) {
      first = last_report = last;
      sent_at_report = 1;
    }
    if (o.quiet || last - last_report < 1.0) return;
    const double rate = static_cast<double>(sent - sent_at_report) / (last - last_report);
    std::printf("  %s s: %ld frames sent (frame %ld), %s Hz\n", formatFixed(last - first, 1).c_str(), sent, f.frame,
                formatFixed(rate, 1).c_str());
    std::fflush(stdout);
    last_report = last;
    sent_at_report = sent;
  };
  long n = 0;
  {
    StopOnSignals signals;
    n = streamRecording(rec, *pub, so, &g_stop);
  }
  const double span = last - first;
  std::printf("sent %ld frames in %s s (%s Hz) to %s%s\n", n, formatFixed(span, 3).c_str(),
              n > 1 && span > 0 ? formatFixed(static_cast<double>(n - 1) / span, 1).c_str() : "-", pub->endpoint().c_str(),
              g_stop.load() ? ", stopped by a signal" : "");
  std::fflush(stdout);
}

}  // namespace

void addStreamCommand(CLI::App& app) {
  auto opt = std::make_shared<StreamCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "stream", "Play a human recording as live skeleton frames over ZeroMQ at its own timing (docs/skeleton-stream.md)");
  cmd->add_option("file", opt->file, "the recording (any format of riskspace recording; a file with one body)")->required();
  cmd->add_option("--to", opt->to, "where to publish: tcp://HOST:PORT (a PUB socket binds there; PORT * picks a free one)")
      ->required();
  cmd->add_option("--speed", opt->speed, "playback speed (default 1; 2 plays twice as fast)");
  cmd->add_flag("--loop", opt->loop, "play again from the start until stopped (SIGINT, SIGTERM) or --duration");
  cmd->add_option("--format", opt->format, enumNameList<RecordingFormat>() + " (default auto)");
  cmd->add_option("--rate", opt->rate, "frame rate [Hz], for formats without timestamps (OpenPose 3D, OpenPose JSON)");
  cmd->add_option("--body-id", opt->body_id, "body_id of the frames (default 0)");
  cmd->add_option("--duration", opt->duration, "stop after this many seconds [s]");
  cmd->add_option("--from", opt->from,
                  "start this many seconds into the recording [s]: the frame shown then goes first (a scenario's time_offset of minus this, live)");
  cmd->add_option("--start-delay", opt->start_delay, "wait this long before the first frame, for subscribers to connect [s] (default 0.5)");
  cmd->add_option("--priority", opt->priority,
                  "SCHED_FIFO priority of the sending threads when permitted, as a tracker's driver sends on time (0: "
                  "plain scheduling)")
      ->check(CLI::Range(0, 99));
  cmd->add_flag("-q,--quiet", opt->quiet, "no progress lines, only the first lines and the summary");
  cmd->callback([opt] { runStream(*opt); });
}

}  // namespace riskspace::cli
