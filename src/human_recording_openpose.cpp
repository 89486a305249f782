// Human recordings: OpenPose 3D keypoint text (18 columns a line: wrists, elbows, shoulders, left and right,
// x y z each; no timestamps) into the canonical skeleton. docs/human-formats.md describes the format.
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

namespace {

constexpr HumanJoint kOpenPoseJoints[6] = {HumanJoint::WristLeft,    HumanJoint::WristRight,
                                           HumanJoint::ElbowLeft,    HumanJoint::ElbowRight,
                                           HumanJoint::ShoulderLeft, HumanJoint::ShoulderRight};
constexpr const char* kOpenPoseNames[6] = {"LeftWrist", "RightWrist", "LeftElbow",
                                           "RightElbow", "LeftShoulder", "RightShoulder"};

}  // namespace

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
  rec.report.notes.push_back("OpenPose 3D: no timestamps, frames at the given " + formatFixed(rate_hz, 3) +
                             " Hz; only wrists, elbows and shoulders");
  finish(rec, raw, true);
  return rec;
}

}  // namespace riskspace::detail
