// Human recordings: the Kinect v2 joint CSV (a 100 ns timestamp, then 25 joints × x, y, z, tracking state a
// line) into the canonical skeleton. docs/human-formats.md describes the format and the joint mapping.
#include <string>
#include <string_view>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

namespace {

JointState stateFromCode(long long code) {
  return code == 2 ? JointState::Tracked : code == 1 ? JointState::Inferred : JointState::Missing;
}

constexpr const char* kKinectNames[kKinectJoints] = {
    "SpineBase",  "SpineMid",  "Neck",        "Head",      "ShoulderLeft",  "ElbowLeft",    "WristLeft",
    "HandLeft",   "ShoulderRight", "ElbowRight", "WristRight", "HandRight", "HipLeft",      "KneeLeft",
    "AnkleLeft",  "FootLeft",  "HipRight",    "KneeRight", "AnkleRight",    "FootRight",    "SpineShoulder",
    "HandTipLeft", "ThumbLeft", "HandTipRight", "ThumbRight"};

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

}  // namespace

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

}  // namespace riskspace::detail
