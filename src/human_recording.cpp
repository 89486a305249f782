// Human skeleton recordings: the readers (Kinect v2 CSV, BVH, OpenPose 3D, riskspace CSV) and the writer of
// the plain format. docs/human-formats.md describes the formats, the joint mappings and the report.
#include "riskspace/human_recording.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string_view>

#include "riskspace/errors.hpp"
#include "yaml_util.hpp"

namespace riskspace {
namespace {

using Eigen::Vector3d;

const char* jointName(int j) { return humanJointName(static_cast<HumanJoint>(j)); }

constexpr int idx(HumanJoint j) { return static_cast<int>(j); }

// ---- text helpers ---------------------------------------------------------------------------------

struct TextLine {
  int number;  // 1-based
  std::string_view text;
};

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

std::string formatNumber(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

std::string fixed(double v, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

std::string vecText(const Vector3d& p) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", p.x(), p.y(), p.z());
  return buf;
}

std::string column(size_t index0, const std::string& what) {
  return "column " + std::to_string(index0 + 1) + (what.empty() ? "" : " (" + what + ")");
}

// ---- frames as read, before the common checks -----------------------------------------------------

struct RawFrame {
  double t = 0.0;
  int line = 0;
  HumanFrame frame;
  long nan = 0, untracked = 0, inferred = 0;

  // One joint sample as the file gives it: a NaN/inf coordinate makes it Missing (counted as NaN before
  // anything else), then the file's own state counts.
  void set(int joint, const Vector3d& p, JointState s) {
    frame.position[static_cast<size_t>(joint)] = p;
    if (!p.allFinite()) {
      frame.state[static_cast<size_t>(joint)] = JointState::Missing;
      ++nan;
      return;
    }
    frame.state[static_cast<size_t>(joint)] = s;
    if (s == JointState::Missing) ++untracked;
    if (s == JointState::Inferred) ++inferred;
  }
};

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
                          fixed(1000.0 * limit, 1) + " ms); the longest " + fixed(1000.0 * rep.longest_gap_s, 1) +
                          " ms");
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
      std::string note = std::string(jointName(j)) + " is the same point " + vecText(*first) + " in all " +
                         std::to_string(samples) + " frames where it is present: the tracker does not track it";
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

JointState stateFromCode(long long code) {
  return code == 2 ? JointState::Tracked : code == 1 ? JointState::Inferred : JointState::Missing;
}

// ---- Kinect v2 CSV --------------------------------------------------------------------------------

constexpr int kKinectJoints = 25;
constexpr const char* kKinectNames[kKinectJoints] = {
    "SpineBase",  "SpineMid",  "Neck",        "Head",      "ShoulderLeft",  "ElbowLeft",    "WristLeft",
    "HandLeft",   "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft",      "KneeLeft",
    "AnkleLeft",  "FootLeft",  "HipRight",    "KneeRight", "AnkleRight",    "FootRight",    "SpineShoulder",
    "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight"};
constexpr int kKinectValues = 1 + 4 * kKinectJoints;  // 101, and a trailing comma

// Canonical joint ← Kinect joint index (the hands: HandTip, falling back to Hand, see below).
constexpr int kKinectOfCanonical[kHumanJoints] = {
    3,  2,  20, 1,  0,         // head, neck, spine_shoulder, spine_mid, pelvis
    4,  5,  6,  21,            // left arm: shoulder, elbow, wrist, hand tip
    8,  9,  10, 23,            // right arm
    12, 13, 14, 15,            // left leg: hip, knee, ankle, foot
    16, 17, 18, 19};           // right leg
constexpr int kKinectHandLeft = 7, kKinectHandRight = 11;

std::string kinectColumnName(size_t index0) {
  if (index0 == 0) return "timestamp";
  const size_t j = (index0 - 1) / 4, c = (index0 - 1) % 4;
  if (j >= static_cast<size_t>(kKinectJoints)) return "";
  static const char* what[4] = {"x", "y", "z", "tracking state"};
  return std::string(kKinectNames[j]) + " " + what[c];
}

HumanRecording readKinect(const std::vector<TextLine>& lines, HumanRecording rec) {
  rec.nominal_rate_hz = 30.0;
  for (int j = 0; j < kHumanJoints; ++j) rec.has[static_cast<size_t>(j)] = true;
  std::vector<RawFrame> raw;
  long long first_tick = 0;
  bool have_first = false;
  long hand_fallbacks[2] = {0, 0};
  for (const TextLine& line : lines) {
    if (isBlank(line.text)) continue;
    std::vector<std::string_view> f = splitCommas(line.text);
    if (f.size() == static_cast<size_t>(kKinectValues) + 1 && f.back().empty()) f.pop_back();  // trailing comma
    if (f.size() < static_cast<size_t>(kKinectValues))
      throw InputError(rec.source, line.number, column(f.size(), kinectColumnName(f.size())), "",
                       "the line ends after " + std::to_string(f.size()) + " of " + std::to_string(kKinectValues) +
                           " values (timestamp, then 25 joints × x, y, z, tracking state): truncated?");
    if (f.size() > static_cast<size_t>(kKinectValues))
      throw InputError(rec.source, line.number, column(kKinectValues, ""), std::string(f[kKinectValues]),
                       "the line has " + std::to_string(f.size()) + " values, expected " +
                           std::to_string(kKinectValues) + " (timestamp, then 25 joints × x, y, z, tracking state)");
    long long tick = 0;
    if (!parseInteger(f[0], &tick))
      throw InputError(rec.source, line.number, column(0, "timestamp"), std::string(f[0]),
                       "expected an integer timestamp in 100 ns ticks");
    if (!have_first) {
      first_tick = tick;
      have_first = true;
    }
    Vector3d p[kKinectJoints];
    JointState s[kKinectJoints];
    for (int j = 0; j < kKinectJoints; ++j) {
      for (int c = 0; c < 3; ++c) {
        const size_t k = 1 + 4 * static_cast<size_t>(j) + static_cast<size_t>(c);
        if (!parseNumber(f[k], &p[j][c]))
          throw InputError(rec.source, line.number, column(k, kinectColumnName(k)), std::string(f[k]),
                           "not a number");
      }
      const size_t k = 4 + 4 * static_cast<size_t>(j);
      long long code = -1;
      if (!parseInteger(f[k], &code) || code < 0 || code > 2)
        throw InputError(rec.source, line.number, column(k, kinectColumnName(k)), std::string(f[k]),
                         "expected a tracking state 0 (not tracked), 1 (inferred) or 2 (tracked)");
      s[j] = stateFromCode(code);
    }
    RawFrame r;
    r.t = static_cast<double>(tick - first_tick) / 1e7;  // the integer difference first: exact
    r.line = line.number;
    for (int j = 0; j < kHumanJoints; ++j) {
      int k = kKinectOfCanonical[j];
      const bool hand = j == idx(HumanJoint::HandLeft) || j == idx(HumanJoint::HandRight);
      if (hand && (s[k] == JointState::Missing || !p[k].allFinite())) {
        const int fallback = j == idx(HumanJoint::HandLeft) ? kKinectHandLeft : kKinectHandRight;
        if (s[fallback] != JointState::Missing && p[fallback].allFinite()) {
          k = fallback;
          ++hand_fallbacks[j == idx(HumanJoint::HandLeft) ? 0 : 1];
        }
      }
      r.set(j, p[k], s[k]);
    }
    raw.push_back(std::move(r));
  }
  if (raw.empty()) throw InputError(rec.source, 0, "file", "", "the file has no data lines");
  rec.report.notes.push_back("Kinect v2: times from the first timestamp (" + std::to_string(first_tick) +
                             " ticks of 100 ns); hand = HandTip, the Kinect Hand where the tip is not tracked; "
                             "the thumbs are not used");
  for (int side = 0; side < 2; ++side)
    if (hand_fallbacks[side] > 0)
      rec.report.notes.push_back(std::string(side == 0 ? "HandTipLeft" : "HandTipRight") + " not tracked in " +
                                 plural(hand_fallbacks[side], "frame", "frames") + ": " +
                                 (side == 0 ? "HandLeft" : "HandRight") + " used for " +
                                 (side == 0 ? "hand_left" : "hand_right"));
  finish(rec, raw, false);
  return rec;
}

// ---- OpenPose 3D (18 columns) ---------------------------------------------------------------------

constexpr HumanJoint kOpenPoseJoints[6] = {HumanJoint::WristLeft,    HumanJoint::WristRight,
                                           HumanJoint::ElbowLeft,    HumanJoint::ElbowRight,
                                           HumanJoint::ShoulderLeft, HumanJoint::ShoulderRight};
constexpr const char* kOpenPoseNames[6] = {"LeftWrist", "RightWrist", "LeftElbow",
                                           "RightElbow", "LeftShoulder", "RightShoulder"};

HumanRecording readOpenPose(const std::vector<TextLine>& lines, HumanRecording rec, double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw InputError(rec.source, 0, "frame_rate_hz", formatNumber(rate_hz),
                     "OpenPose 3D files have no timestamps: give the frame rate (RecordingOptions::frame_rate_hz, "
                     "`--rate HZ`)");
  rec.nominal_rate_hz = rate_hz;
  for (HumanJoint j : kOpenPoseJoints) rec.has[static_cast<size_t>(idx(j))] = true;
  std::vector<RawFrame> raw;
  for (const TextLine& line : lines) {
    if (isBlank(line.text)) continue;
    const std::vector<std::string_view> f = splitWhitespace(line.text);
    auto name = [](size_t k) { return std::string(kOpenPoseNames[k / 3]) + " " + "xyz"[k % 3]; };
    if (f.size() < 18)
      throw InputError(rec.source, line.number, column(f.size(), name(f.size())), "",
                       "the line ends after " + std::to_string(f.size()) +
                           " of 18 values (left wrist, right wrist, left elbow, right elbow, left shoulder, right "
                           "shoulder; x y z each): truncated?");
    if (f.size() > 18)
      throw InputError(rec.source, line.number, column(18, ""), std::string(f[18]),
                       "the line has " + std::to_string(f.size()) + " values, expected 18");
    RawFrame r;
    r.t = static_cast<double>(raw.size()) / rate_hz;
    r.line = line.number;
    for (int j = 0; j < 6; ++j) {
      Vector3d p;
      for (int c = 0; c < 3; ++c) {
        const size_t k = 3 * static_cast<size_t>(j) + static_cast<size_t>(c);
        if (!parseNumber(f[k], &p[c]))
          throw InputError(rec.source, line.number, column(k, name(k)), std::string(f[k]), "not a number");
      }
      r.set(idx(kOpenPoseJoints[j]), p, JointState::Tracked);
    }
    raw.push_back(std::move(r));
  }
  if (raw.empty()) throw InputError(rec.source, 0, "file", "", "the file has no data lines");
  rec.report.notes.push_back("OpenPose 3D: no timestamps, frames at the given " + fixed(rate_hz, 3) +
                             " Hz; only wrists, elbows and shoulders");
  finish(rec, raw, true);
  return rec;
}

// ---- riskspace CSV ----------------------------------------------------------------------------------

const char* kStateNames[3] = {"missing", "inferred", "tracked"};

std::vector<std::string> riskspaceColumnNames() {
  std::vector<std::string> names{"t"};
  for (int j = 0; j < kHumanJoints; ++j)
    for (const char* suffix : {"_x", "_y", "_z", "_state"}) names.push_back(std::string(jointName(j)) + suffix);
  return names;
}

bool isComment(std::string_view line) {
  const std::string_view t = trim(line);
  return !t.empty() && t.front() == '#';
}

HumanRecording readRiskspaceCsv(const std::vector<TextLine>& lines, HumanRecording rec) {
  size_t i = 0;
  double stated_rate = 0.0;
  auto comment = [&](const TextLine& line) {  // "# nominal_rate_hz: 30"
    std::string_view t = trim(trim(line.text).substr(1));
    constexpr std::string_view key = "nominal_rate_hz";
    if (t.substr(0, key.size()) != key) return;
    t = trim(t.substr(key.size()));
    if (t.empty() || (t.front() != ':' && t.front() != '=')) return;
    t = trim(t.substr(1));
    if (!parseNumber(t, &stated_rate) || !(stated_rate > 0.0) || !std::isfinite(stated_rate))
      throw InputError(rec.source, line.number, "nominal_rate_hz", std::string(t), "expected a positive number (Hz)");
  };
  while (i < lines.size() && (isBlank(lines[i].text) || isComment(lines[i].text))) {
    if (isComment(lines[i].text)) comment(lines[i]);
    ++i;
  }
  if (i == lines.size()) throw InputError(rec.source, 0, "header", "", "the file has no header line");
  const TextLine& header = lines[i++];
  const std::vector<std::string_view> names = splitCommas(header.text);
  const std::vector<std::string> valid = riskspaceColumnNames();
  // Per column: -1 the time, else 4 * joint + (0, 1, 2 coordinate; 3 state).
  std::vector<int> role(names.size(), -2);
  std::array<std::array<int, 4>, kHumanJoints> col{};  // column of each joint's x, y, z, state; -1 none
  for (auto& c : col) c.fill(-1);
  int t_col = -1;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string name(names[k]);
    const auto it = std::find(valid.begin(), valid.end(), name);
    if (it == valid.end()) {
      const std::string l = lower(name);
      const std::string suggestion = l == "time" || l == "timestamp" || l == "time_s" || l == "t_s"
                                         ? std::string("t")
                                         : detail::closestMatch(name, valid);
      std::string problem = "unknown column";
      if (!suggestion.empty()) problem += "; did you mean '" + suggestion + "'?";
      else
        problem += "; the columns are t and <joint>_x, <joint>_y, <joint>_z, <joint>_state for the joints head, "
                   "neck, spine_shoulder, spine_mid, pelvis, shoulder|elbow|wrist|hand_left|right, "
                   "hip|knee|ankle|foot_left|right";
      throw InputError(rec.source, header.number, column(k, ""), name, problem);
    }
    const int v = static_cast<int>(it - valid.begin());
    const int prev = v == 0 ? t_col : col[static_cast<size_t>((v - 1) / 4)][static_cast<size_t>((v - 1) % 4)];
    if (prev >= 0)
      throw InputError(rec.source, header.number, column(k, ""), name,
                       "duplicate column (also column " + std::to_string(prev + 1) + ")");
    if (v == 0) t_col = static_cast<int>(k);
    else col[static_cast<size_t>((v - 1) / 4)][static_cast<size_t>((v - 1) % 4)] = static_cast<int>(k);
    role[k] = v - 1;
  }
  if (t_col < 0) throw InputError(rec.source, header.number, "header", std::string(trim(header.text)),
                                  "no time column 't'");
  for (int j = 0; j < kHumanJoints; ++j) {
    const auto& c = col[static_cast<size_t>(j)];
    const int n = (c[0] >= 0) + (c[1] >= 0) + (c[2] >= 0);
    if (n == 0 && c[3] < 0) continue;
    if (n < 3) {
      std::string missing;
      for (int a = 0; a < 3; ++a)
        if (c[static_cast<size_t>(a)] < 0) missing += (missing.empty() ? "" : ", ") + std::string(jointName(j)) + "_" + "xyz"[a];
      throw InputError(rec.source, header.number, "header", jointName(j),
                       "joint " + std::string(jointName(j)) + " lacks the column(s) " + missing);
    }
    rec.has[static_cast<size_t>(j)] = true;
  }
  std::vector<RawFrame> raw;
  for (; i < lines.size(); ++i) {
    const TextLine& line = lines[i];
    if (isBlank(line.text)) continue;
    if (isComment(line.text)) {
      comment(line);
      continue;
    }
    const std::vector<std::string_view> f = splitCommas(line.text);
    if (f.size() < names.size())
      throw InputError(rec.source, line.number, column(f.size(), std::string(names[f.size()])), "",
                       "the line ends after " + std::to_string(f.size()) + " of " + std::to_string(names.size()) +
                           " values (the header's columns): truncated?");
    if (f.size() > names.size())
      throw InputError(rec.source, line.number, column(names.size(), ""), std::string(f[names.size()]),
                       "the line has " + std::to_string(f.size()) + " values, the header " +
                           std::to_string(names.size()) + " columns");
    RawFrame r;
    r.line = line.number;
    const size_t tc = static_cast<size_t>(t_col);
    if (!parseNumber(f[tc], &r.t) || !std::isfinite(r.t))
      throw InputError(rec.source, line.number, column(tc, "t"), std::string(f[tc]),
                       "expected the frame time in seconds (a finite number)");
    for (int j = 0; j < kHumanJoints; ++j) {
      if (!rec.has[static_cast<size_t>(j)]) continue;
      const auto& c = col[static_cast<size_t>(j)];
      Vector3d p;
      bool empty = false;
      for (int a = 0; a < 3; ++a) {
        const size_t k = static_cast<size_t>(c[static_cast<size_t>(a)]);
        if (f[k].empty()) {
          empty = true;
          p[a] = std::numeric_limits<double>::quiet_NaN();
        } else if (!parseNumber(f[k], &p[a])) {
          throw InputError(rec.source, line.number, column(k, std::string(names[k])), std::string(f[k]),
                           "not a number (positions in metres; empty or nan for a missing joint)");
        }
      }
      JointState s = JointState::Tracked;
      if (c[3] >= 0) {
        const size_t k = static_cast<size_t>(c[3]);
        const std::string v = lower(f[k]);
        if (v == "tracked" || v == "2" || v.empty()) s = JointState::Tracked;
        else if (v == "inferred" || v == "1") s = JointState::Inferred;
        else if (v == "missing" || v == "0") s = JointState::Missing;
        else
          throw InputError(rec.source, line.number, column(k, std::string(names[k])), std::string(f[k]),
                           "expected tracked, inferred or missing (or 2, 1, 0)");
      }
      if (empty) {  // an empty cell: the file says the joint is not there
        bool any_nan = false;
        for (int a = 0; a < 3; ++a) any_nan |= !f[static_cast<size_t>(c[static_cast<size_t>(a)])].empty() && !std::isfinite(p[a]);
        if (any_nan) r.set(j, p, s);  // counted as NaN
        else {
          r.frame.position[static_cast<size_t>(j)] = p;
          r.frame.state[static_cast<size_t>(j)] = JointState::Missing;
          ++r.untracked;
        }
      } else {
        r.set(j, p, s);
      }
    }
    raw.push_back(std::move(r));
  }
  if (raw.empty()) throw InputError(rec.source, header.number, "file", "", "the file has a header but no frames");
  if (stated_rate > 0.0) {
    rec.nominal_rate_hz = stated_rate;
  } else if (raw.size() >= 2) {  // the median frame interval of the frames in order
    std::vector<double> dts;
    for (size_t k = 1; k < raw.size(); ++k)
      if (raw[k].t > raw[k - 1].t) dts.push_back(raw[k].t - raw[k - 1].t);
    if (!dts.empty()) {
      std::nth_element(dts.begin(), dts.begin() + static_cast<long>(dts.size() / 2), dts.end());
      rec.nominal_rate_hz = 1.0 / dts[dts.size() / 2];
      rec.report.notes.push_back("no '# nominal_rate_hz:' line: nominal rate " + fixed(rec.nominal_rate_hz, 3) +
                                 " Hz from the median frame interval");
    }
  }
  const double t0 = raw.front().t;
  if (t0 != 0.0) rec.report.notes.push_back("times shifted by " + formatNumber(-t0) + " s so that the first frame is at 0");
  finish(rec, raw, false);
  return rec;
}

// ---- BVH --------------------------------------------------------------------------------------------

enum class Channel { Xpos, Ypos, Zpos, Xrot, Yrot, Zrot };
constexpr const char* kChannelNames[6] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};

struct BvhJoint {
  std::string name;  // End Sites: "<parent>.end"
  int parent = -1;
  bool end_site = false;
  Vector3d offset = Vector3d::Zero();
  std::vector<Channel> channels;
  size_t first_channel = 0;
  int line = 0;
};

struct Token {
  std::string_view text;
  int line;
};

class BvhHierarchy {
 public:
  BvhHierarchy(std::string source, std::vector<Token> tokens) : source_(std::move(source)), t_(std::move(tokens)) {}

  std::vector<BvhJoint> parse() {
    if (t_.empty() || t_[0].text != "HIERARCHY")
      fail(t_.empty() ? 0 : t_[0].line, "HIERARCHY", t_.empty() ? "" : std::string(t_[0].text),
           "a BVH file starts with HIERARCHY");
    k_ = 1;
    if (k_ >= t_.size()) fail(t_[0].line, "ROOT", "", "no ROOT joint after HIERARCHY");
    while (k_ < t_.size()) {
      if (t_[k_].text != "ROOT")
        fail(t_[k_].line, "HIERARCHY", std::string(t_[k_].text), "expected ROOT (or MOTION after the hierarchy)");
      ++k_;
      joint(-1, false);
    }
    return std::move(joints_);
  }

  size_t channelCount() const { return channels_; }

 private:
  [[noreturn]] void fail(int line, const std::string& field, const std::string& value, const std::string& problem) const {
    throw InputError(source_, line, field, value, problem);
  }
  const Token& next(const std::string& field, const std::string& expected) {
    if (k_ >= t_.size())
      fail(t_.back().line, field, "", "the hierarchy ends (MOTION) where " + expected + " was expected");
    return t_[k_++];
  }

  void joint(int parent, bool end_site) {
    BvhJoint j;
    j.parent = parent;
    j.end_site = end_site;
    if (end_site) {
      const Token& site = next("End Site", "'Site'");
      if (site.text != "Site") fail(site.line, "End Site", std::string(site.text), "expected 'End Site'");
      j.name = joints_[static_cast<size_t>(parent)].name + ".end";
      j.line = site.line;
    } else {
      const Token& name = next(parent < 0 ? "ROOT" : "JOINT", "a joint name");
      j.name = std::string(name.text);
      j.line = name.line;
    }
    const std::string field = end_site ? "End Site of " + joints_[static_cast<size_t>(parent)].name : "joint " + j.name;
    const Token& open = next(field, "'{'");
    if (open.text != "{") fail(open.line, field, std::string(open.text), "expected '{'");
    const int self = static_cast<int>(joints_.size());
    joints_.push_back(j);
    bool have_offset = false;
    while (true) {
      const Token& tok = next(field, "'}'");
      if (tok.text == "}") break;
      if (tok.text == "OFFSET") {
        Vector3d o;
        for (int c = 0; c < 3; ++c) {
          const Token& v = next(field + " OFFSET", "a number");
          if (!parseNumber(v.text, &o[c]) || !std::isfinite(o[c]))
            fail(v.line, field + " OFFSET", std::string(v.text), "expected 3 numbers");
        }
        joints_[static_cast<size_t>(self)].offset = o;
        have_offset = true;
      } else if (tok.text == "CHANNELS") {
        if (end_site) fail(tok.line, field, "CHANNELS", "an End Site has no channels");
        const Token& count = next(field + " CHANNELS", "a channel count");
        long long n = -1;
        if (!parseInteger(count.text, &n) || n < 0 || n > 6)
          fail(count.line, field + " CHANNELS", std::string(count.text), "expected a channel count from 0 to 6");
        std::vector<Channel> ch;
        for (long long c = 0; c < n; ++c) {
          if (k_ >= t_.size() || !isChannel(t_[k_].text))
            fail(k_ < t_.size() ? t_[k_].line : t_.back().line, field + " CHANNELS",
                 k_ < t_.size() ? std::string(t_[k_].text) : "",
                 "CHANNELS " + std::to_string(n) + " but only " + std::to_string(c) +
                     " channel names follow (Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation)");
          ch.push_back(channel(t_[k_++].text));
        }
        joints_[static_cast<size_t>(self)].channels = ch;
        joints_[static_cast<size_t>(self)].first_channel = channels_;
        channels_ += ch.size();
      } else if (tok.text == "JOINT") {
        if (end_site) fail(tok.line, field, "JOINT", "an End Site has no children");
        joint(self, false);
      } else if (tok.text == "End") {
        if (end_site) fail(tok.line, field, "End", "an End Site has no children");
        joint(self, true);
      } else if (isChannel(tok.text)) {
        fail(tok.line, field + " CHANNELS", std::string(tok.text),
             "more channel names than the CHANNELS count says");
      } else {
        fail(tok.line, field, std::string(tok.text), end_site ? "expected OFFSET or '}'"
                                                             : "expected OFFSET, CHANNELS, JOINT, End Site or '}'");
      }
    }
    if (!have_offset) fail(joints_[static_cast<size_t>(self)].line, field, "", "no OFFSET");
  }

  static bool isChannel(std::string_view s) {
    const std::string l = lower(s);
    for (const char* c : kChannelNames)
      if (l == lower(c)) return true;
    return false;
  }
  static Channel channel(std::string_view s) {
    const std::string l = lower(s);
    for (int c = 0; c < 6; ++c)
      if (l == lower(kChannelNames[c])) return static_cast<Channel>(c);
    return Channel::Xpos;
  }

  std::string source_;
  std::vector<Token> t_;
  size_t k_ = 0;
  std::vector<BvhJoint> joints_;
  size_t channels_ = 0;
};

// BVH joint names → canonical joints: the first candidate the file has wins (names compared without case
// and without a "namespace:" prefix; "X.end" is joint X's End Site). The torso differs between the CMU
// skeleton and the common (Mixamo-like) one; the limbs share their names.
struct BvhCandidates {
  HumanJoint joint;
  std::vector<const char*> names;
};

const std::vector<BvhCandidates>& bvhTorsoCmu() {
  static const std::vector<BvhCandidates> t = {
      {HumanJoint::Pelvis, {"hips"}},
      {HumanJoint::SpineMid, {"spine"}},
      {HumanJoint::SpineShoulder, {"spine1"}},  // where the clavicles (LeftShoulder/RightShoulder) start
      {HumanJoint::Neck, {"neck1", "neck"}},
      {HumanJoint::Head, {"head.end", "head"}},
  };
  return t;
}

const std::vector<BvhCandidates>& bvhTorsoCommon() {
  static const std::vector<BvhCandidates> t = {
      {HumanJoint::Pelvis, {"hips", "pelvis", "hip", "root"}},
      {HumanJoint::SpineMid, {"spine1", "spine", "chest"}},
      {HumanJoint::SpineShoulder, {"spine3", "spine2", "upperchest", "chest", "spine1"}},
      {HumanJoint::Neck, {"neck", "neck1"}},
      {HumanJoint::Head, {"headtop_end", "head_end", "headend", "head.end", "head"}},
  };
  return t;
}

const std::vector<BvhCandidates>& bvhLimbs() {
  static const std::vector<BvhCandidates> t = {
      {HumanJoint::ShoulderLeft, {"leftarm", "leftupperarm", "l_upperarm"}},
      {HumanJoint::ElbowLeft, {"leftforearm", "leftlowerarm", "l_forearm"}},
      {HumanJoint::WristLeft, {"lefthand", "l_hand"}},
      {HumanJoint::HandLeft,
       {"lefthandmiddle4", "lefthandmiddle3", "lefthandindex4", "lefthandindex3", "lefthandindex1.end",
        "lefthandindex1", "leftfingerbase", "lefthandmiddle1", "lefthand.end"}},
      {HumanJoint::ShoulderRight, {"rightarm", "rightupperarm", "r_upperarm"}},
      {HumanJoint::ElbowRight, {"rightforearm", "rightlowerarm", "r_forearm"}},
      {HumanJoint::WristRight, {"righthand", "r_hand"}},
      {HumanJoint::HandRight,
       {"righthandmiddle4", "righthandmiddle3", "righthandindex4", "righthandindex3", "righthandindex1.end",
        "righthandindex1", "rightfingerbase", "righthandmiddle1", "righthand.end"}},
      {HumanJoint::HipLeft, {"leftupleg", "leftupperleg", "lefthip", "l_thigh"}},
      {HumanJoint::KneeLeft, {"leftleg", "leftlowerleg", "leftknee", "l_calf"}},
      {HumanJoint::AnkleLeft, {"leftfoot", "leftankle", "l_foot"}},
      {HumanJoint::FootLeft, {"lefttoe_end", "lefttoebase.end", "lefttoebase", "lefttoe", "lefttoes", "leftfoot.end"}},
      {HumanJoint::HipRight, {"rightupleg", "rightupperleg", "righthip", "r_thigh"}},
      {HumanJoint::KneeRight, {"rightleg", "rightlowerleg", "rightknee", "r_calf"}},
      {HumanJoint::AnkleRight, {"rightfoot", "rightankle", "r_foot"}},
      {HumanJoint::FootRight,
       {"righttoe_end", "righttoebase.end", "righttoebase", "righttoe", "righttoes", "rightfoot.end"}},
  };
  return t;
}

std::string normalizeBvhName(const std::string& name) {
  std::string n = name;
  const size_t colon = n.rfind(':');
  if (colon != std::string::npos) n = n.substr(colon + 1);
  n = lower(n);
  // Mixamo without a namespace separator: "mixamorig_Hips", "mixamorig1Hips".
  if (n.rfind("mixamorig", 0) == 0) {
    size_t k = 9;
    while (k < n.size() && (std::isdigit(static_cast<unsigned char>(n[k])) || n[k] == '_')) ++k;
    n = n.substr(k);
  }
  return n;
}

bool looksLikeCmu(const std::vector<BvhJoint>& joints, std::string* evidence) {
  for (const BvhJoint& j : joints)
    for (const char* name : {"LHipJoint", "RHipJoint", "LowerBack", "LeftFingerBase", "LThumb"})
      if (j.name == name) {
        *evidence = name;
        return true;
      }
  return false;
}

Eigen::Matrix3d axisRotation(Channel c, double degrees) {
  const double a = degrees * std::numbers::pi / 180.0;
  const Vector3d axis = c == Channel::Xrot ? Vector3d::UnitX() : c == Channel::Yrot ? Vector3d::UnitY() : Vector3d::UnitZ();
  return Eigen::AngleAxisd(a, axis).toRotationMatrix();
}

HumanRecording readBvh(const std::vector<TextLine>& lines, HumanRecording rec, double length_scale) {
  // The hierarchy: every token up to the MOTION line.
  std::vector<Token> tokens;
  size_t motion = lines.size();
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::vector<std::string_view> w = splitWhitespace(lines[i].text);
    if (!w.empty() && w[0] == "MOTION") {
      motion = i;
      break;
    }
    for (std::string_view s : w) {
      // "{" and "}" may touch other words ("End Site{"): split them off.
      size_t start = 0;
      for (size_t k = 0; k <= s.size(); ++k) {
        if (k == s.size() || s[k] == '{' || s[k] == '}') {
          if (k > start) tokens.push_back({s.substr(start, k - start), lines[i].number});
          if (k < s.size()) tokens.push_back({s.substr(k, 1), lines[i].number});
          start = k + 1;
        }
      }
    }
  }
  if (tokens.empty()) throw InputError(rec.source, 0, "file", "", "the file is empty");
  if (motion == lines.size())
    throw InputError(rec.source, lines.empty() ? 0 : lines.back().number, "MOTION", "",
                     "the file ends without a MOTION section (Frames:, Frame Time:, one line of channel values per frame)");
  BvhHierarchy parser(rec.source, std::move(tokens));
  const std::vector<BvhJoint> joints = parser.parse();
  const size_t nchan = parser.channelCount();

  // MOTION: "Frames: N", "Frame Time: dt", then the frames.
  size_t i = motion + 1;
  auto nextLine = [&](const char* what) -> const TextLine& {
    while (i < lines.size() && isBlank(lines[i].text)) ++i;
    if (i >= lines.size())
      throw InputError(rec.source, lines.back().number, what, "", std::string("the file ends before ") + what);
    return lines[i++];
  };
  const TextLine& frames_line = nextLine("Frames:");
  std::string_view ft = trim(frames_line.text);
  long long nframes = -1;
  if (ft.substr(0, 6) != "Frames")
    throw InputError(rec.source, frames_line.number, "Frames:", std::string(ft), "expected 'Frames: N' after MOTION");
  ft = trim(ft.substr(6));
  if (!ft.empty() && ft.front() == ':') ft = trim(ft.substr(1));
  if (!parseInteger(ft, &nframes) || nframes < 0)
    throw InputError(rec.source, frames_line.number, "Frames:", std::string(ft), "expected a frame count");
  const TextLine& time_line = nextLine("Frame Time:");
  std::string_view tt = trim(time_line.text);
  double dt = 0.0;
  if (tt.substr(0, 5) != "Frame")
    throw InputError(rec.source, time_line.number, "Frame Time:", std::string(tt), "expected 'Frame Time: seconds'");
  tt = trim(tt.substr(5));
  if (tt.substr(0, 4) != "Time")
    throw InputError(rec.source, time_line.number, "Frame Time:", std::string(tt), "expected 'Frame Time: seconds'");
  tt = trim(tt.substr(4));
  if (!tt.empty() && tt.front() == ':') tt = trim(tt.substr(1));
  if (!parseNumber(tt, &dt) || !(dt > 0.0) || !std::isfinite(dt))
    throw InputError(rec.source, time_line.number, "Frame Time:", std::string(tt),
                     "expected the frame period in seconds (a positive number)");
  rec.nominal_rate_hz = 1.0 / dt;

  // Units.
  std::string evidence;
  const bool cmu = looksLikeCmu(joints, &evidence);
  double scale = length_scale;
  if (scale > 0.0) {
    rec.report.notes.push_back("BVH lengths × " + formatNumber(scale) + " m per unit (length_scale)");
  } else if (cmu) {
    scale = 0.056444;
    rec.report.notes.push_back("CMU skeleton (joint " + evidence +
                               "): lengths × 0.056444 m per unit (CMU's (1/0.45) inch); set length_scale to override");
  } else {
    scale = 1.0;
    // The rest pose's height in file units, to tell the user when the file is probably not in metres.
    std::vector<Vector3d> rest(joints.size());
    double lo = 0, hi = 0;
    for (size_t k = 0; k < joints.size(); ++k) {
      rest[k] = (joints[k].parent < 0 ? Vector3d::Zero() : rest[static_cast<size_t>(joints[k].parent)]) + joints[k].offset;
      lo = std::min(lo, rest[k].y());
      hi = std::max(hi, rest[k].y());
    }
    std::string note = "BVH lengths taken as metres (length_scale 1; the rest pose is " + fixed(hi - lo, 3) + " units tall";
    if (hi - lo > 20.0) note += ": centimetres? set length_scale 0.01";
    rec.report.notes.push_back(note + ")");
  }

  // The mapping.
  std::map<std::string, int> by_name;
  for (size_t k = 0; k < joints.size(); ++k) by_name.emplace(normalizeBvhName(joints[k].name), static_cast<int>(k));
  std::array<int, kHumanJoints> source{};
  source.fill(-1);
  std::vector<bool> used(joints.size(), false);
  std::string mapping;
  for (const auto* table : {cmu ? &bvhTorsoCmu() : &bvhTorsoCommon(), &bvhLimbs()})
    for (const BvhCandidates& c : *table)
      for (const char* name : c.names) {
        const auto it = by_name.find(name);
        if (it == by_name.end() || used[static_cast<size_t>(it->second)]) continue;
        source[static_cast<size_t>(idx(c.joint))] = it->second;
        used[static_cast<size_t>(it->second)] = true;
        rec.has[static_cast<size_t>(idx(c.joint))] = true;
        break;
      }
  std::string missing;
  for (int j = 0; j < kHumanJoints; ++j) {
    if (source[static_cast<size_t>(j)] >= 0) {
      const BvhJoint& b = joints[static_cast<size_t>(source[static_cast<size_t>(j)])];
      mapping += (mapping.empty() ? "" : ", ") + std::string(jointName(j)) + "=" +
                 (b.end_site ? joints[static_cast<size_t>(b.parent)].name + " End Site" : b.name);
    } else {
      missing += (missing.empty() ? "" : ", ") + std::string(jointName(j));
    }
  }
  rec.report.notes.push_back("BVH joints used: " + (mapping.empty() ? std::string("none") : mapping));
  if (!missing.empty()) rec.report.notes.push_back("not in this skeleton: " + missing);

  // The frames: forward kinematics. Each joint: translation OFFSET (+ position channels), then the rotation
  // channels multiplied in the order listed (R = R1 R2 R3, intrinsic); world = parent world × local.
  std::vector<RawFrame> raw;
  std::vector<double> values(nchan);
  std::vector<Eigen::Isometry3d> world(joints.size());
  auto columnName = [&](size_t k) {
    for (const BvhJoint& b : joints)
      if (k >= b.first_channel && k < b.first_channel + b.channels.size())
        return b.name + " " + kChannelNames[static_cast<int>(b.channels[k - b.first_channel])];
    return std::string();
  };
  for (; i < lines.size(); ++i) {
    const TextLine& line = lines[i];
    if (isBlank(line.text)) continue;
    if (static_cast<long long>(raw.size()) == nframes)
      throw InputError(rec.source, line.number, "MOTION", std::string(trim(line.text)).substr(0, 40),
                       "more frame lines than 'Frames: " + std::to_string(nframes) + "'");
    const std::vector<std::string_view> f = splitWhitespace(line.text);
    if (f.size() < nchan)
      throw InputError(rec.source, line.number, column(f.size(), columnName(f.size())), "",
                       "the frame ends after " + std::to_string(f.size()) + " of " + std::to_string(nchan) +
                           " channel values (the hierarchy's CHANNELS): truncated?");
    if (f.size() > nchan)
      throw InputError(rec.source, line.number, column(nchan, ""), std::string(f[nchan]),
                       "the frame has " + std::to_string(f.size()) + " values, the hierarchy " +
                           std::to_string(nchan) + " channels");
    for (size_t k = 0; k < nchan; ++k)
      if (!parseNumber(f[k], &values[k]))
        throw InputError(rec.source, line.number, column(k, columnName(k)), std::string(f[k]), "not a number");
    for (size_t k = 0; k < joints.size(); ++k) {
      const BvhJoint& b = joints[k];
      Vector3d translation = b.offset;
      Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
      for (size_t c = 0; c < b.channels.size(); ++c) {
        const double v = values[b.first_channel + c];
        switch (b.channels[c]) {
          case Channel::Xpos: translation.x() += v; break;
          case Channel::Ypos: translation.y() += v; break;
          case Channel::Zpos: translation.z() += v; break;
          default: rotation = rotation * axisRotation(b.channels[c], v);
        }
      }
      Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
      local.linear() = rotation;
      local.translation() = translation * scale;
      world[k] = b.parent < 0 ? local : world[static_cast<size_t>(b.parent)] * local;
    }
    RawFrame r;
    r.t = static_cast<double>(raw.size()) * dt;
    r.line = line.number;
    for (int j = 0; j < kHumanJoints; ++j)
      if (source[static_cast<size_t>(j)] >= 0)
        r.set(j, world[static_cast<size_t>(source[static_cast<size_t>(j)])].translation(), JointState::Tracked);
    raw.push_back(std::move(r));
  }
  if (static_cast<long long>(raw.size()) < nframes)
    throw InputError(rec.source, lines.back().number, "MOTION", std::to_string(raw.size()),
                     "'Frames: " + std::to_string(nframes) + "' but the file has " + std::to_string(raw.size()) +
                         " frame lines: truncated?");
  if (raw.empty()) throw InputError(rec.source, frames_line.number, "Frames:", "0", "the file has no frames");
  finish(rec, raw, false);
  return rec;
}

// ---- format detection -------------------------------------------------------------------------------

const char* formatName(RecordingFormat f) {
  switch (f) {
    case RecordingFormat::Kinect2Csv: return "kinect2_csv";
    case RecordingFormat::Bvh: return "bvh";
    case RecordingFormat::OpenPose3d: return "openpose3d";
    case RecordingFormat::RiskspaceCsv: return "riskspace_csv";
    default: return "auto";
  }
}

RecordingFormat detectFormat(const std::vector<TextLine>& lines, const std::string& source) {
  const std::string ext = lower(std::filesystem::path(source).extension().string());
  if (ext == ".bvh") return RecordingFormat::Bvh;
  for (const TextLine& line : lines) {
    if (isBlank(line.text)) continue;
    const std::string_view t = trim(line.text);
    if (t.front() == '#') return RecordingFormat::RiskspaceCsv;  // only the plain format has comments
    if (splitWhitespace(t)[0] == "HIERARCHY") return RecordingFormat::Bvh;
    if (t.find(',') != std::string_view::npos) {
      const std::vector<std::string_view> f = splitCommas(t);
      if (f[0] == "t" || std::isalpha(static_cast<unsigned char>(f[0].empty() ? '0' : f[0].front())))
        return RecordingFormat::RiskspaceCsv;
      if (f.size() == static_cast<size_t>(kKinectValues) ||
          (f.size() == static_cast<size_t>(kKinectValues) + 1 && f.back().empty()))
        return RecordingFormat::Kinect2Csv;
    } else if (splitWhitespace(t).size() == 18) {
      return RecordingFormat::OpenPose3d;
    }
    throw InputError(source, line.number, "format", std::string(t.substr(0, 40)),
                     "cannot tell the recording format: expected a BVH file (HIERARCHY), a Kinect v2 CSV (101 "
                     "comma-separated values a line), an OpenPose 3D text file (18 columns) or a riskspace CSV "
                     "(a header 't,<joint>_x,...'); name the format");
  }
  throw InputError(source, 0, "file", "", "the file is empty");
}

}  // namespace

HumanRecording readRecordingText(const std::string& text, const std::string& source, const RecordingOptions& options) {
  const std::vector<TextLine> lines = splitLines(text);
  bool blank = true;
  for (const TextLine& l : lines) blank = blank && isBlank(l.text);
  if (blank) throw InputError(source, 0, "file", "", "the file is empty");
  if (options.length_scale < 0.0 || !std::isfinite(options.length_scale))
    throw InputError(source, 0, "length_scale", formatNumber(options.length_scale),
                     "expected metres per file unit (> 0), or 0 for the format's default");
  if (options.frame_rate_hz < 0.0 || !std::isfinite(options.frame_rate_hz))
    throw InputError(source, 0, "frame_rate_hz", formatNumber(options.frame_rate_hz),
                     "expected a frame rate in Hz (> 0), or 0 when the file has timestamps");
  const RecordingFormat format =
      options.format == RecordingFormat::Auto ? detectFormat(lines, source) : options.format;
  HumanRecording rec;
  rec.source = source;
  rec.format = formatName(format);
  switch (format) {
    case RecordingFormat::Kinect2Csv: return readKinect(lines, std::move(rec));
    case RecordingFormat::Bvh: return readBvh(lines, std::move(rec), options.length_scale);
    case RecordingFormat::OpenPose3d: return readOpenPose(lines, std::move(rec), options.frame_rate_hz);
    case RecordingFormat::RiskspaceCsv: return readRiskspaceCsv(lines, std::move(rec));
    default: break;
  }
  throw InputError(source, 0, "format", "", "unknown recording format");
}

HumanRecording readRecording(const std::string& path, const RecordingOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "file", "", "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return readRecordingText(ss.str(), path, options);
}

std::string writeRiskspaceCsv(const HumanRecording& recording) {
  std::string out;
  out += "# riskspace human recording (docs/human-formats.md): t [s], positions [m] in the sensor frame\n";
  if (!recording.source.empty() || !recording.format.empty())
    out += "# converted from " + std::filesystem::path(recording.source).filename().string() + " (" +
           recording.format + ")\n";
  if (recording.nominal_rate_hz > 0.0) out += "# nominal_rate_hz: " + formatNumber(recording.nominal_rate_hz) + "\n";
  out += "t";
  for (int j = 0; j < kHumanJoints; ++j) {
    if (!recording.has[static_cast<size_t>(j)]) continue;
    for (const char* suffix : {"_x", "_y", "_z", "_state"}) {
      out += ',';
      out += jointName(j);
      out += suffix;
    }
  }
  out += "\n";
  for (const HumanFrame& f : recording.frames) {
    out += formatNumber(f.t);
    for (int j = 0; j < kHumanJoints; ++j) {
      if (!recording.has[static_cast<size_t>(j)]) continue;
      const Vector3d& p = f.position[static_cast<size_t>(j)];
      for (int a = 0; a < 3; ++a) {
        out += ',';
        out += formatNumber(p[a]);
      }
      out += ",";
      out += kStateNames[static_cast<int>(f.state[static_cast<size_t>(j)])];
    }
    out += "\n";
  }
  return out;
}

}  // namespace riskspace
