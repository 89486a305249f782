// Human recordings: the text helpers and the checks every format shares (human_recording_internal.hpp).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <utility>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

std::vector<TextLine> splitLines(const std::string& text) {
  std::vector<TextLine> lines;
  size_t start = 0;
  int number = 1;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back({number++, line});
    start = end + 1;
  }
  return lines;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool isBlank(std::string_view s) { return trim(s).empty(); }

std::vector<std::string_view> splitCommas(std::string_view s) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = s.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(trim(s.substr(start)));
      return out;
    }
    out.push_back(trim(s.substr(start, comma - start)));
    start = comma + 1;
  }
}

std::vector<std::string_view> splitWhitespace(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    const size_t start = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A decimal number (also "nan", "inf"; a leading '+' is allowed). False when the text is not one number.
bool parseNumber(std::string_view s, double* value) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+') return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *value);
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool parseInteger(std::string_view s, long long* value) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+') return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *value);
  return ec == std::errc() && ptr == s.data() + s.size();
}

std::string column(size_t index0, const std::string& what) {
  return "column " + std::to_string(index0 + 1) + (what.empty() ? "" : " (" + what + ")");
}

std::string plural(long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// The checks every format shares: frames out of time order are dropped, times start at 0, gaps against the
// nominal rate, joints that never move.
void finish(HumanRecording& rec, std::vector<RawFrame>& raw, bool demote_constant_joints) {
  RecordingReport& rep = rec.report;
  rep.lines = static_cast<long>(raw.size());
  int first_out_of_order = 0;
  std::vector<RawFrame> kept;
  kept.reserve(raw.size());
  for (RawFrame& r : raw) {
    if (!kept.empty() && !(r.t > kept.back().t)) {
      ++rep.out_of_order_frames;
      if (first_out_of_order == 0) first_out_of_order = r.line;
      continue;
    }
    kept.push_back(std::move(r));
  }
  if (kept.empty()) throw InputError(rec.source, 0, "frames", "", "the file has no frames");
  if (rep.out_of_order_frames > 0)
    rep.notes.push_back(plural(rep.out_of_order_frames, "frame was", "frames were") +
                        " dropped because their time is not after the previous kept frame's (the first at line " +
                        std::to_string(first_out_of_order) + ")");
  const double t0 = kept.front().t;
  rec.frames.reserve(kept.size());
  for (RawFrame& r : kept) {
    r.frame.t = r.t - t0;
    rep.nan_joints += r.nan;
    rep.untracked_joints += r.untracked;
    rep.inferred_joints += r.inferred;
    rec.frames.push_back(r.frame);
  }
  rep.frames = static_cast<long>(rec.frames.size());
  if (rec.nominal_rate_hz > 0.0) {
    const double limit = 1.5 / rec.nominal_rate_hz;
    for (size_t i = 1; i < rec.frames.size(); ++i) {
      const double dt = rec.frames[i].t - rec.frames[i - 1].t;
      if (dt > limit) {
        ++rep.gaps;
        rep.longest_gap_s = std::max(rep.longest_gap_s, dt);
      }
    }
    if (rep.gaps > 0)
      rep.notes.push_back(plural(rep.gaps, "gap", "gaps") + " longer than 1.5 nominal frame periods (" +
                          formatFixed(1000.0 * limit, 1) + " ms); the longest " +
                          formatFixed(1000.0 * rep.longest_gap_s, 1) + " ms");
  }
  // A joint that is the same point in every frame is not being tracked (a tracker's placeholder).
  if (rec.frames.size() >= 2) {
    for (int j = 0; j < kHumanJoints; ++j) {
      if (!rec.has[static_cast<size_t>(j)]) continue;
      const Vector3d* first = nullptr;
      long samples = 0;
      bool constant = true;
      for (const HumanFrame& f : rec.frames) {
        if (f.state[static_cast<size_t>(j)] == JointState::Missing) continue;
        const Vector3d& p = f.position[static_cast<size_t>(j)];
        if (!first) first = &p;
        else if (p != *first) {
          constant = false;
          break;
        }
        ++samples;
      }
      if (!constant || samples < 2) continue;
      std::string note = std::string(jointName(j)) + " is the same point " + formatVector(*first, 4) +
                         " in all " + std::to_string(samples) +
                         " frames where it is present: the tracker does not track it";
      if (demote_constant_joints) {
        long demoted = 0;
        for (HumanFrame& f : rec.frames)
          if (f.state[static_cast<size_t>(j)] == JointState::Tracked) {
            f.state[static_cast<size_t>(j)] = JointState::Inferred;
            ++demoted;
          }
        rep.inferred_joints += demoted;
        note += "; marked inferred";
      }
      rep.notes.push_back(note);
    }
  }
}

}  // namespace riskspace::detail
