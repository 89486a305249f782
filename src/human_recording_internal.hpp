// Private to the human recording readers and writer: lines and fields of text as the readers split and
// parse them, a frame as a reader fills it, the checks every format shares, the vendors' keypoint maps, and the
// readers.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "riskspace/human_recording.hpp"

namespace riskspace::detail {

inline const char* jointName(int j) { return humanJointName(static_cast<HumanJoint>(j)); }

constexpr int idx(HumanJoint j) { return static_cast<int>(j); }

// ---- text helpers (human_recording_common.cpp) -------------------------------------------------------

struct TextLine {
  int number;  // 1-based
  std::string_view text;
};

/// The text's lines ('\n' or "\r\n" ends them), numbered from 1.
std::vector<TextLine> splitLines(const std::string& text);
std::string_view trim(std::string_view s);
bool isBlank(std::string_view s);
/// The comma-separated fields, each trimmed ("a,,b" has an empty one).
std::vector<std::string_view> splitCommas(std::string_view s);
/// The words between runs of whitespace.
std::vector<std::string_view> splitWhitespace(std::string_view s);
std::string lower(std::string_view s);
/// A decimal number (also "nan", "inf"; a leading '+' is allowed). False when the text is not one number.
bool parseNumber(std::string_view s, double* value);
bool parseInteger(std::string_view s, long long* value);
/// An error's field: "column 22 (ElbowLeft x)" for the 0-based index 21.
std::string column(std::size_t index0, const std::string& what);
/// "1 frame", "2 frames".
std::string plural(long n, const char* one, const char* many);

// ---- frames as read, before the common checks (human_recording_common.cpp) -------------------------

struct RawFrame {
  double t = 0.0;
  int line = 0;
  HumanFrame frame;
  long nan = 0, untracked = 0, inferred = 0;

  // One joint sample as the file gives it: a NaN/inf coordinate makes it Missing (counted as NaN before
  // anything else), then the file's own state counts.
  void set(int joint, const Eigen::Vector3d& p, JointState s) {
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

/// The checks every format shares: frames out of time order are dropped, times start at 0, gaps against the
/// nominal rate, joints that never move (marked inferred when `demote_constant_joints`).
void finish(HumanRecording& rec, std::vector<RawFrame>& raw, bool demote_constant_joints);

// ---- what more than one file needs ------------------------------------------------------------------

/// Kinect v2 CSV: joints a line, and values a line (the reader and the format detection).
constexpr int kKinectJoints = 25;
constexpr int kKinectValues = 1 + 4 * kKinectJoints;  // 101, and a trailing comma

/// riskspace CSV: the `<joint>_state` texts, by JointState (the reader and the writer).
inline constexpr const char* kStateNames[3] = {"missing", "inferred", "tracked"};

// ---- the readers: `rec` comes with its source and format; each fills the rest and calls finish ------

/// Kinect v2 CSV (human_recording_kinect.cpp).
HumanRecording readKinect(const std::vector<TextLine>& lines, HumanRecording rec);
/// OpenPose 3D at `rate_hz`, which the file does not give (human_recording_openpose.cpp).
HumanRecording readOpenPose(const std::vector<TextLine>& lines, HumanRecording rec, double rate_hz);
/// riskspace CSV (human_recording_riskspace_csv.cpp).
HumanRecording readRiskspaceCsv(const std::vector<TextLine>& lines, HumanRecording rec);
/// BVH; `length_scale` 0: the default for the skeleton (human_recording_bvh.cpp).
HumanRecording readBvh(const std::vector<TextLine>& lines, HumanRecording rec, double length_scale);

// ---- the vendors' skeletons (human_recording_vendor.cpp, human_recording_json.cpp) -------------------

/// One way to get a canonical joint from a vendor's keypoints: the weighted sum of up to 4 of them (one
/// keypoint with weight 1, or a midpoint). Its state is the least sure of theirs; it is there only when all are.
struct VendorSource {
  int n = 0;
  int index[4] = {0, 0, 0, 0};
  double weight[4] = {0, 0, 0, 0};
};
/// For each canonical joint, the ways to get it, the first that is there winning (empty: not provided).
using VendorMap = std::array<std::vector<VendorSource>, kHumanJoints>;
/// A vendor keypoint in one frame, in metres; `s` Missing for one the file says is not there.
struct VendorSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  JointState s = JointState::Missing;
};
/// Which canonical joints `map` gives when the file has the keypoints `present`.
std::array<bool, kHumanJoints> vendorHas(const VendorMap& map, const std::vector<bool>& present);
/// Fills the canonical joints of `r` from one frame's keypoints; `fallbacks[j]` counts the frames where joint
/// j came from a later way than the first.
void mapVendorFrame(const std::vector<VendorSample>& samples, const VendorMap& map, const std::array<bool, kHumanJoints>& has,
                    RawFrame& r, std::array<long, kHumanJoints>& fallbacks);
/// The unit check of the vendors' formats: in each frame with at least 8 joints present, how far they spread
/// around their centre (a person: about 0.3 to 1.2 m). A median spread outside 0.05 to 5 m is an InputError on
/// `unit_field` (at `unit_line`): the file's unit is not the one read; a frame spreading 8 times more or less
/// than the median is an InputError at its line, field "units".
void checkUnits(const HumanRecording& rec, const std::vector<RawFrame>& raw, const std::string& unit_field, int unit_line,
                const std::string& unit_text, double scale);
/// 1 / the median interval of the frames' times (0 with fewer than 2 frames).
double medianRate(const std::vector<RawFrame>& raw);

/// Azure Kinect / Orbbec Femto body tracking CSV, ZED body tracking CSV (human_recording_vendor.cpp).
HumanRecording readAzureKinect(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options);
HumanRecording readZed(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options);
/// MediaPipe Pose world landmarks as JSON lines (human_recording_json.cpp).
HumanRecording readMediaPipe(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options);
/// OpenPose BODY_25 JSON: one document per entry of `docs` (a file's text and its source name), or when
/// `docs` has one entry that is not one JSON document, one per line (human_recording_json.cpp).
struct JsonDocument {
  std::string source;
  std::string text;
};
HumanRecording readOpenPoseJson(const std::vector<JsonDocument>& docs, HumanRecording rec, const RecordingOptions& options);

}  // namespace riskspace::detail
