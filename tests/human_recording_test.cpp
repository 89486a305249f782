// Human recordings: each reader on its real file (figures recomputed here from the raw text, independently
// of the reader), the plain format's round trip, and the bad-input errors with their line and column.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/human_recording.hpp"
#include "recording_errors.hpp"

namespace riskspace {
namespace {

using Eigen::Vector3d;

const std::string kDir = std::string(RISKSPACE_SOURCE_DIR) + "/data/humans/";
const std::string kKinect = kDir + "kinect2_reach_toward_sensor.csv";
const std::string kBvh = kDir + "cmu_02_01_walk.bvh";
const std::string kOpenPose = kDir + "openpose_table_assembly.txt";

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::string line;
  std::istringstream in(text);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.push_back(line);
  }
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(s);
  while (std::getline(in, cell, sep)) out.push_back(cell);
  if (!s.empty() && s.back() == sep) out.push_back("");
  return out;
}

std::vector<double> numbers(const std::string& s) {
  std::vector<double> out;
  std::istringstream in(s);
  double v;
  while (in >> v) out.push_back(v);
  return out;
}

std::string join(const std::vector<std::string>& cells, char sep) {
  std::string out;
  for (size_t i = 0; i < cells.size(); ++i) out += (i ? std::string(1, sep) : "") + cells[i];
  return out;
}

Vector3d at(const HumanFrame& f, HumanJoint j) { return f.position[static_cast<size_t>(j)]; }
JointState stateOf(const HumanFrame& f, HumanJoint j) { return f.state[static_cast<size_t>(j)]; }

InputError errorOf(const std::string& text, const std::string& source, const RecordingOptions& o = {}) {
  return test::recordingErrorOf(text, source, o);
}

// ---- Kinect v2 ----------------------------------------------------------------------------------------

// Kinect SDK joint index of each canonical joint (hands: the hand tips), as in docs/human-formats.md.
constexpr int kKinectIndex[kHumanJoints] = {3, 2, 20, 1, 0, 4, 5, 6, 21, 8, 9, 10, 23, 12, 13, 14, 15, 16, 17, 18, 19};

TEST(HumanRecording, KinectRealFile) {
  const HumanRecording r = readRecording(kKinect);
  const std::vector<std::string> raw = lines(slurp(kKinect));
  ASSERT_EQ(raw.size(), 371u);
  EXPECT_EQ(r.format, "kinect2_csv");
  EXPECT_EQ(r.report.lines, 371);
  ASSERT_EQ(r.report.frames, 371);
  ASSERT_EQ(r.frames.size(), 371u);
  EXPECT_EQ(r.nominal_rate_hz, 30.0);
  for (bool h : r.has) EXPECT_TRUE(h);

  // Times, gaps: from the raw timestamps (100 ns ticks).
  std::vector<long long> ticks;
  for (const auto& l : raw) ticks.push_back(std::stoll(split(l, ',')[0]));
  EXPECT_NEAR(r.duration(), (ticks.back() - ticks.front()) * 1e-7, 1e-9);
  EXPECT_NEAR(r.duration(), 12.4, 0.01);
  long gaps = 0;
  double longest = 0;
  for (size_t i = 1; i < ticks.size(); ++i) {
    const double dt = (ticks[i] - ticks[i - 1]) * 1e-7;
    ASSERT_GT(dt, 0.0);
    if (dt > 1.5 / 30.0) {
      ++gaps;
      longest = std::max(longest, dt);
    }
  }
  EXPECT_EQ(r.report.gaps, gaps);
  EXPECT_EQ(gaps, 2);
  EXPECT_NEAR(r.report.longest_gap_s, longest, 1e-12);
  EXPECT_EQ(r.report.out_of_order_frames, 0);
  EXPECT_EQ(r.report.nan_joints, 0);

  // Line 100: its raw fields, joint by joint.
  const std::vector<std::string> f = split(raw[99], ',');
  ASSERT_EQ(f.size(), 102u);
  const HumanFrame& fr = r.frames[99];
  EXPECT_NEAR(fr.t, (ticks[99] - ticks[0]) * 1e-7, 1e-12);
  for (int j = 0; j < kHumanJoints; ++j) {
    const int k = kKinectIndex[j];
    const Vector3d p(std::stod(f[1 + 4 * k]), std::stod(f[2 + 4 * k]), std::stod(f[3 + 4 * k]));
    EXPECT_EQ(fr.position[static_cast<size_t>(j)], p) << humanJointName(static_cast<HumanJoint>(j));
    EXPECT_EQ(static_cast<int>(fr.state[static_cast<size_t>(j)]), std::stoi(f[4 + 4 * k]));
  }
  // ElbowLeft is Kinect joint 5: columns 22-24 (1-based), in metres.
  EXPECT_EQ(at(fr, HumanJoint::ElbowLeft).x(), std::stod(f[21]));

  // Tracking states, counted from the file over the joints used (no tip is untracked here, so no hand fallback).
  long inferred = 0, untracked = 0;
  for (const auto& l : raw) {
    const std::vector<std::string> c = split(l, ',');
    for (int k : kKinectIndex) {
      inferred += c[4 + 4 * k] == "1";
      untracked += c[4 + 4 * k] == "0";
    }
  }
  EXPECT_EQ(r.report.inferred_joints, inferred);
  EXPECT_EQ(r.report.untracked_joints, untracked);
  EXPECT_EQ(inferred, 2684);
  long inferred_seen = 0;
  for (const HumanFrame& h : r.frames)
    for (JointState s : h.state) inferred_seen += s == JointState::Inferred;
  EXPECT_EQ(inferred_seen, inferred);
  // Camera space: the person stands 0.5-2 m in front of the sensor.
  for (const HumanFrame& h : r.frames) {
    EXPECT_GT(at(h, HumanJoint::SpineMid).z(), 0.5);
    EXPECT_LT(at(h, HumanJoint::SpineMid).z(), 2.0);
  }
}

std::string kinectHead(int n) {  // the real file's first n lines
  const std::vector<std::string> raw = lines(slurp(kKinect));
  std::string out;
  for (int i = 0; i < n; ++i) out += raw[static_cast<size_t>(i)] + "\n";
  return out;
}

TEST(HumanRecording, KinectErrorsNameLineAndColumn) {
  std::vector<std::string> l = lines(kinectHead(3));
  // Truncated line: 60 values.
  {
    std::vector<std::string> c = split(l[1], ',');
    c.resize(60);
    const InputError e = errorOf(l[0] + "\n" + join(c, ',') + "\n" + l[2] + "\n", "k.csv");
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "column 61 (AnkleLeft tracking state)");
    EXPECT_NE(e.problem().find("60 of 101"), std::string::npos) << e.what();
  }
  // Not a number: column 22 is ElbowLeft x.
  {
    std::vector<std::string> c = split(l[2], ',');
    c[21] = "0.3x";
    const InputError e = errorOf(l[0] + "\n" + l[1] + "\n" + join(c, ',') + "\n", "k.csv");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.field(), "column 22 (ElbowLeft x)");
    EXPECT_EQ(e.value(), "0.3x");
    EXPECT_NE(std::string(e.what()).find("k.csv:3: column 22 (ElbowLeft x): not a number (value: '0.3x')"),
              std::string::npos) << e.what();
  }
  // A tracking state that is not 0, 1, 2.
  {
    std::vector<std::string> c = split(l[0], ',');
    c[4] = "3";
    const InputError e = errorOf(join(c, ',') + "\n", "k.csv", {RecordingFormat::Kinect2Csv});
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.field(), "column 5 (SpineBase tracking state)");
  }
  // A bad timestamp.
  {
    std::vector<std::string> c = split(l[1], ',');
    c[0] = "12.5e";
    const InputError e = errorOf(l[0] + "\n" + join(c, ',') + "\n", "k.csv", {RecordingFormat::Kinect2Csv});
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "column 1 (timestamp)");
  }
}

TEST(HumanRecording, KinectNanOutOfOrderAndHandFallback) {
  std::vector<std::string> l = lines(kinectHead(5));
  std::vector<std::vector<std::string>> c;
  for (const auto& s : l) c.push_back(split(s, ','));
  c[1][1 + 4 * 5] = "nan";  // line 2: ElbowLeft x
  c[3][0] = c[2][0];        // line 4: the same time as line 3 (dropped)
  c[4][4 + 4 * 21] = "0";   // line 5: HandTipLeft not tracked
  std::string text;
  for (const auto& row : c) text += join(row, ',') + "\n";
  const HumanRecording r = readRecordingText(text, "k.csv");
  EXPECT_EQ(r.report.lines, 5);
  ASSERT_EQ(r.report.frames, 4);
  EXPECT_EQ(r.report.out_of_order_frames, 1);
  bool noted = false;
  for (const auto& n : r.report.notes) noted |= n.find("line 4") != std::string::npos;
  EXPECT_TRUE(noted);
  EXPECT_EQ(r.report.nan_joints, 1);
  EXPECT_EQ(stateOf(r.frames[1], HumanJoint::ElbowLeft), JointState::Missing);
  EXPECT_TRUE(std::isnan(at(r.frames[1], HumanJoint::ElbowLeft).x()));
  // The hand falls back to the Kinect Hand (joint 7) with its state.
  const HumanFrame& f = r.frames[3];
  EXPECT_EQ(at(f, HumanJoint::HandLeft), Vector3d(std::stod(c[4][29]), std::stod(c[4][30]), std::stod(c[4][31])));
  EXPECT_EQ(static_cast<int>(stateOf(f, HumanJoint::HandLeft)), std::stoi(c[4][32]));
  bool fallback = false;
  for (const auto& n : r.report.notes) fallback |= n.find("HandTipLeft not tracked in 1 frame") != std::string::npos;
  EXPECT_TRUE(fallback);
  // Times strictly increase and start at 0.
  EXPECT_EQ(r.frames[0].t, 0.0);
  for (size_t i = 1; i < r.frames.size(); ++i) EXPECT_GT(r.frames[i].t, r.frames[i - 1].t);
}

TEST(HumanRecording, KinectUntrackedBothHandJointsStaysMissing) {
  std::vector<std::string> c = split(lines(kinectHead(1))[0], ',');
  c[4 + 4 * 21] = "0";  // HandTipLeft
  c[4 + 4 * 7] = "0";   // HandLeft
  const HumanRecording r = readRecordingText(join(c, ',') + "\n", "k.csv");
  EXPECT_EQ(stateOf(r.frames[0], HumanJoint::HandLeft), JointState::Missing);
  EXPECT_EQ(r.report.untracked_joints, 1);
  EXPECT_EQ(at(r.frames[0], HumanJoint::HandLeft).x(), std::stod(c[1 + 4 * 21]));  // the tip's numbers, kept
}

// ---- BVH ------------------------------------------------------------------------------------------------

Eigen::Matrix3d rot(char axis, double degrees) {
  const double a = degrees * std::numbers::pi / 180.0;
  return Eigen::AngleAxisd(a, axis == 'X' ? Vector3d::UnitX() : axis == 'Y' ? Vector3d::UnitY() : Vector3d::UnitZ())
      .toRotationMatrix();
}

Vector3d offsetOf(const std::vector<std::string>& raw, const std::string& joint) {
  for (size_t i = 0; i < raw.size(); ++i)
    if (raw[i].find("JOINT " + joint) != std::string::npos) {
      const std::string& o = raw[i + 2];  // "{", then "OFFSET x y z"
      EXPECT_NE(o.find("OFFSET"), std::string::npos);
      const std::vector<double> v = numbers(o.substr(o.find("OFFSET") + 6));
      return Vector3d(v[0], v[1], v[2]);
    }
  ADD_FAILURE() << joint;
  return Vector3d::Zero();
}

TEST(HumanRecording, BvhCmuWalk) {
  const HumanRecording r = readRecording(kBvh);
  const std::vector<std::string> raw = lines(slurp(kBvh));
  EXPECT_EQ(r.format, "bvh");
  ASSERT_EQ(r.report.frames, 343);
  EXPECT_EQ(r.report.lines, 343);
  EXPECT_NEAR(r.nominal_rate_hz, 1.0 / 0.008333, 1e-9);
  EXPECT_NEAR(r.duration(), 342 * 0.008333, 1e-9);
  for (bool h : r.has) EXPECT_TRUE(h);
  EXPECT_EQ(r.report.gaps, 0);
  EXPECT_EQ(r.report.nan_joints + r.report.untracked_joints + r.report.inferred_joints, 0);

  // Frame 0 by hand: the root's channels are X Y Z position, Z Y X rotation; LHipJoint (offset 0) and
  // LeftUpLeg follow with Z Y X each.
  size_t m = 0;
  while (raw[m] != "MOTION") ++m;
  const std::vector<double> c = numbers(raw[m + 3]);
  ASSERT_EQ(c.size(), 96u);
  const double s = 0.056444;
  const HumanFrame& f0 = r.frames[0];
  const Vector3d root(c[0], c[1], c[2]);
  EXPECT_LT((at(f0, HumanJoint::Pelvis) - s * root).norm(), 1e-12);
  const Eigen::Matrix3d r_root = rot('Z', c[3]) * rot('Y', c[4]) * rot('X', c[5]);
  const Eigen::Matrix3d r_lhip = rot('Z', c[6]) * rot('Y', c[7]) * rot('X', c[8]);
  const Eigen::Matrix3d r_upleg = rot('Z', c[9]) * rot('Y', c[10]) * rot('X', c[11]);
  const Vector3d hip = s * (root + r_root * r_lhip * offsetOf(raw, "LeftUpLeg"));
  const Vector3d knee = hip + s * (r_root * r_lhip * r_upleg * offsetOf(raw, "LeftLeg"));
  EXPECT_LT((at(f0, HumanJoint::HipLeft) - hip).norm(), 1e-12);
  EXPECT_LT((at(f0, HumanJoint::KneeLeft) - knee).norm(), 1e-12);
  EXPECT_NEAR((knee - hip).norm(), s * offsetOf(raw, "LeftLeg").norm(), 1e-12);  // a rigid bone, in metres

  // The walk: ~3.57 m along +Z at ~1.25 m/s, Y up.
  const Vector3d d = at(r.frames.back(), HumanJoint::Pelvis) - at(r.frames.front(), HumanJoint::Pelvis);
  const double horizontal = std::hypot(d.x(), d.z());
  EXPECT_NEAR(d.z(), 3.57, 0.05);
  EXPECT_NEAR(horizontal / r.duration(), 1.25, 0.125);
  // Body: the pelvis ~1 m up; CMU's head point is the base of the skull (its End Site has no offset), so head
  // over ankle is ~1.33 m (a ~1.65-1.7 m person).
  for (const HumanFrame& f : r.frames) {
    const double ankle = std::min(at(f, HumanJoint::AnkleLeft).y(), at(f, HumanJoint::AnkleRight).y());
    EXPECT_GT(at(f, HumanJoint::Head).y() - ankle, 1.25);
    EXPECT_LT(at(f, HumanJoint::Head).y() - ankle, 1.45);
    EXPECT_NEAR(at(f, HumanJoint::Pelvis).y(), 1.0, 0.1);
    EXPECT_GT(at(f, HumanJoint::Neck).y(), at(f, HumanJoint::SpineShoulder).y());
    EXPECT_GT(at(f, HumanJoint::SpineShoulder).y(), at(f, HumanJoint::SpineMid).y());
    EXPECT_GT(at(f, HumanJoint::SpineMid).y(), at(f, HumanJoint::Pelvis).y());
    const double span = (at(f, HumanJoint::ShoulderLeft) - at(f, HumanJoint::ShoulderRight)).norm();
    EXPECT_GT(span, 0.3);
    EXPECT_LT(span, 0.45);
  }
  // Units: an explicit scale replaces CMU's.
  RecordingOptions o;
  o.length_scale = 1.0;
  const HumanRecording units = readRecording(kBvh, o);
  EXPECT_LT((at(units.frames[0], HumanJoint::Pelvis) - root).norm(), 1e-12);
}

// A two-joint BVH with known answers.
std::string tinyBvh(const std::string& root_channels, const std::string& child_channels, const std::string& frame,
                    const std::string& names = "Hips LeftUpLeg") {
  const std::vector<std::string> n = split(names, ' ');
  return "HIERARCHY\nROOT " + n[0] + "\n{\n  OFFSET 0 0 0\n  CHANNELS " + root_channels + "\n  JOINT " + n[1] +
         "\n  {\n    OFFSET 0.1 0 0\n    CHANNELS " + child_channels +
         "\n    End Site\n    {\n      OFFSET 0 -0.4 0\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n" + frame +
         "\n";
}

TEST(HumanRecording, BvhForwardKinematicsChannelOrder) {
  // Root at (1, 2, 3), turned 90° about Z: the child 0.1 along x lands 0.1 along y.
  HumanRecording r = readRecordingText(tinyBvh("6 Xposition Yposition Zposition Zrotation Yrotation Xrotation",
                                               "3 Zrotation Yrotation Xrotation", "1 2 3 90 0 0 0 0 0"),
                                       "tiny.bvh");
  EXPECT_LT((at(r.frames[0], HumanJoint::Pelvis) - Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((at(r.frames[0], HumanJoint::HipLeft) - Vector3d(1, 2.1, 3)).norm(), 1e-12);
  EXPECT_TRUE(r.has[static_cast<size_t>(HumanJoint::HipLeft)]);
  EXPECT_FALSE(r.has[static_cast<size_t>(HumanJoint::Head)]);
  EXPECT_EQ(r.nominal_rate_hz, 100.0);
  // Channel order as listed: X then Y then Z means R = Rx Ry Rz (intrinsic). The child's rotation moves its
  // End Site, which is not mapped; the root's rotation moves the child.
  const std::string order = "3 Xrotation Yrotation Zrotation";
  r = readRecordingText(tinyBvh("6 Xposition Yposition Zposition " + order.substr(2), "3 Zrotation Yrotation Xrotation",
                                "0 0 0 30 40 50 0 0 0"),
                        "tiny.bvh");
  const Vector3d expect = rot('X', 30) * rot('Y', 40) * rot('Z', 50) * Vector3d(0.1, 0, 0);
  EXPECT_LT((at(r.frames[0], HumanJoint::HipLeft) - expect).norm(), 1e-12);
  const Vector3d wrong = rot('Z', 50) * rot('Y', 40) * rot('X', 30) * Vector3d(0.1, 0, 0);
  EXPECT_GT((expect - wrong).norm(), 1e-3);  // the order matters
  // Not CMU: lengths are metres unless length_scale says otherwise.
  RecordingOptions o;
  o.length_scale = 0.01;
  r = readRecordingText(tinyBvh("3 Xposition Yposition Zposition", "0", "100 200 300"), "tiny.bvh", o);
  EXPECT_LT((at(r.frames[0], HumanJoint::HipLeft) - Vector3d(1.001, 2, 3)).norm(), 1e-12);
}

TEST(HumanRecording, BvhCommonNamesAndEndSites) {
  // Mixamo-style names with a namespace; the foot is the toe's End Site.
  const std::string text = tinyBvh("3 Xposition Yposition Zposition", "3 Zrotation Yrotation Xrotation",
                                   "0 1 0 0 0 0", "mixamorig:Hips mixamorig:LeftToeBase");
  const HumanRecording r = readRecordingText(text, "m.bvh");
  EXPECT_TRUE(r.has[static_cast<size_t>(HumanJoint::Pelvis)]);
  EXPECT_TRUE(r.has[static_cast<size_t>(HumanJoint::FootLeft)]);
  int n = 0;
  for (bool h : r.has) n += h;
  EXPECT_EQ(n, 2);
  EXPECT_LT((at(r.frames[0], HumanJoint::FootLeft) - Vector3d(0.1, 0.6, 0)).norm(), 1e-12);  // the End Site
}

TEST(HumanRecording, BvhErrors) {
  // CHANNELS 3 with two names: the error is at the next token's line.
  std::string bad = tinyBvh("6 Xposition Yposition Zposition Zrotation Yrotation Xrotation", "3 Zrotation Yrotation",
                            "0 0 0 0 0 0 0 0");
  InputError e = errorOf(bad, "b.bvh");
  EXPECT_EQ(e.line(), 10);  // "End Site"
  EXPECT_EQ(e.field(), "joint LeftUpLeg CHANNELS");
  EXPECT_EQ(e.value(), "End");
  EXPECT_NE(e.problem().find("CHANNELS 3 but only 2"), std::string::npos) << e.what();
  // A count out of range, more names than the count.
  e = errorOf(tinyBvh("7 Xposition", "0", "0"), "b.bvh");
  EXPECT_EQ(e.line(), 5);
  EXPECT_EQ(e.value(), "7");
  e = errorOf(tinyBvh("1 Xposition Yposition", "0", "0"), "b.bvh");
  EXPECT_NE(e.problem().find("more channel names"), std::string::npos) << e.what();
  // No MOTION.
  std::string text = tinyBvh("3 Xposition Yposition Zposition", "0", "0 0 0");
  e = errorOf(text.substr(0, text.find("MOTION")), "b.bvh");
  EXPECT_EQ(e.field(), "MOTION");
  EXPECT_NE(e.problem().find("without a MOTION section"), std::string::npos);
  // A frame with too few values; a non-number.
  e = errorOf(tinyBvh("3 Xposition Yposition Zposition", "3 Zrotation Yrotation Xrotation", "0 0 0 5"), "b.bvh");
  EXPECT_EQ(e.line(), 19);
  EXPECT_EQ(e.field(), "column 5 (LeftUpLeg Yrotation)");
  e = errorOf(tinyBvh("3 Xposition Yposition Zposition", "0", "0 zero 0"), "b.bvh");
  EXPECT_EQ(e.line(), 19);
  EXPECT_EQ(e.field(), "column 2 (Hips Yposition)");
  EXPECT_EQ(e.value(), "zero");
  // Fewer frames than Frames: says.
  text = tinyBvh("3 Xposition Yposition Zposition", "0", "0 0 0");
  e = errorOf(std::string(text).replace(text.find("Frames: 1"), 9, "Frames: 3"), "b.bvh");
  EXPECT_NE(e.problem().find("'Frames: 3' but the file has 1 frame lines"), std::string::npos) << e.what();
  // A bad frame time; a missing '}'.
  e = errorOf(std::string(text).replace(text.find("0.01"), 4, "-1"), "b.bvh");
  EXPECT_EQ(e.line(), 18);
  EXPECT_EQ(e.field(), "Frame Time:");
  const size_t last_brace = text.rfind('}');
  e = errorOf(std::string(text).erase(last_brace, 1), "b.bvh");
  EXPECT_NE(e.problem().find("hierarchy ends"), std::string::npos) << e.what();
}

// ---- OpenPose 3D ----------------------------------------------------------------------------------------

TEST(HumanRecording, OpenPoseRealFile) {
  InputError e = errorOf(slurp(kOpenPose), kOpenPose);
  EXPECT_EQ(e.field(), "frame_rate_hz");
  EXPECT_NE(e.problem().find("no timestamps"), std::string::npos);

  RecordingOptions o;
  o.frame_rate_hz = 30.0;
  const HumanRecording r = readRecording(kOpenPose, o);
  const std::vector<std::string> raw = lines(slurp(kOpenPose));
  EXPECT_EQ(r.format, "openpose3d");
  ASSERT_EQ(r.report.frames, 1544);
  EXPECT_EQ(r.nominal_rate_hz, 30.0);
  EXPECT_NEAR(r.duration(), 1543 / 30.0, 1e-9);
  EXPECT_EQ(r.report.gaps, 0);
  // Only the arms.
  for (int j = 0; j < kHumanJoints; ++j) {
    const auto joint = static_cast<HumanJoint>(j);
    const bool arm = joint == HumanJoint::WristLeft || joint == HumanJoint::WristRight || joint == HumanJoint::ElbowLeft ||
                     joint == HumanJoint::ElbowRight || joint == HumanJoint::ShoulderLeft ||
                     joint == HumanJoint::ShoulderRight;
    EXPECT_EQ(r.has[static_cast<size_t>(j)], arm) << humanJointName(joint);
  }
  // Line 100, column by column.
  const std::vector<double> v = numbers(raw[99]);
  ASSERT_EQ(v.size(), 18u);
  const HumanFrame& f = r.frames[99];
  EXPECT_NEAR(f.t, 99 / 30.0, 1e-12);
  EXPECT_EQ(at(f, HumanJoint::WristLeft), Vector3d(v[0], v[1], v[2]));
  EXPECT_EQ(at(f, HumanJoint::WristRight), Vector3d(v[3], v[4], v[5]));
  EXPECT_EQ(at(f, HumanJoint::ElbowLeft), Vector3d(v[6], v[7], v[8]));
  EXPECT_EQ(at(f, HumanJoint::ElbowRight), Vector3d(v[9], v[10], v[11]));
  EXPECT_EQ(at(f, HumanJoint::ShoulderLeft), Vector3d(v[12], v[13], v[14]));
  EXPECT_EQ(at(f, HumanJoint::ShoulderRight), Vector3d(v[15], v[16], v[17]));
  // The shoulders never move in this file: kept, marked inferred, noted and counted.
  for (const HumanFrame& h : r.frames) {
    EXPECT_EQ(stateOf(h, HumanJoint::ShoulderLeft), JointState::Inferred);
    EXPECT_EQ(stateOf(h, HumanJoint::ShoulderRight), JointState::Inferred);
    EXPECT_EQ(stateOf(h, HumanJoint::WristLeft), JointState::Tracked);
  }
  EXPECT_EQ(r.report.inferred_joints, 2 * 1544);
  int notes = 0;
  for (const auto& n : r.report.notes)
    notes += (n.find("shoulder_left is the same point") != std::string::npos) +
             (n.find("shoulder_right is the same point") != std::string::npos);
  EXPECT_EQ(notes, 2);
  // Metres, in front of the camera (optical frame: +Z depth).
  for (const HumanFrame& h : r.frames) {
    EXPECT_GT(at(h, HumanJoint::ElbowLeft).z(), 0.3);
    EXPECT_LT(at(h, HumanJoint::ElbowLeft).z(), 1.5);
  }
}

TEST(HumanRecording, OpenPoseErrors) {
  const std::vector<std::string> raw = lines(slurp(kOpenPose));
  RecordingOptions o;
  o.frame_rate_hz = 30.0;
  std::vector<std::string> c = split(raw[1], ' ');
  c.resize(17);
  InputError e = errorOf(raw[0] + "\n" + join(c, ' ') + "\n", "o.txt", o);
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "column 18 (RightShoulder z)");
  c = split(raw[1], ' ');
  c[7] = "--";
  e = errorOf(raw[0] + "\n" + join(c, ' ') + "\n", "o.txt", o);
  EXPECT_EQ(e.field(), "column 8 (LeftElbow y)");
  EXPECT_EQ(e.value(), "--");
}

// ---- riskspace CSV ----------------------------------------------------------------------------------------

void expectSame(const HumanRecording& a, const HumanRecording& b) {
  ASSERT_EQ(a.frames.size(), b.frames.size());
  EXPECT_EQ(a.has, b.has);
  EXPECT_NEAR(a.nominal_rate_hz, b.nominal_rate_hz, 1e-12);
  for (size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_NEAR(a.frames[i].t, b.frames[i].t, 1e-9);
    for (int j = 0; j < kHumanJoints; ++j) {
      if (!a.has[static_cast<size_t>(j)]) continue;
      EXPECT_EQ(a.frames[i].state[static_cast<size_t>(j)], b.frames[i].state[static_cast<size_t>(j)]);
      const Vector3d& p = a.frames[i].position[static_cast<size_t>(j)];
      const Vector3d& q = b.frames[i].position[static_cast<size_t>(j)];
      if (p.allFinite()) EXPECT_LT((p - q).norm(), 1e-9);
      else EXPECT_FALSE(q.allFinite());
    }
  }
  EXPECT_EQ(a.report.gaps, b.report.gaps);
  EXPECT_EQ(a.report.nan_joints, b.report.nan_joints);
  EXPECT_EQ(a.report.untracked_joints, b.report.untracked_joints);
  EXPECT_EQ(a.report.inferred_joints, b.report.inferred_joints);
}

TEST(HumanRecording, PlainFormatRoundTrip) {
  const HumanRecording kinect = readRecording(kKinect);
  const std::string csv = writeRiskspaceCsv(kinect);
  EXPECT_EQ(csv.find("/"), csv.find("docs/human-formats.md") + 4);  // no directories of this machine
  const HumanRecording back = readRecordingText(csv, "k.riskspace.csv");
  EXPECT_EQ(back.format, "riskspace_csv");
  expectSame(kinect, back);
  const std::string again = writeRiskspaceCsv(back);
  EXPECT_TRUE(again.substr(again.find("\nt,")) == csv.substr(csv.find("\nt,")));  // stable
  RecordingOptions o;
  o.frame_rate_hz = 30.0;
  const HumanRecording openpose = readRecording(kOpenPose, o);
  expectSame(openpose, readRecordingText(writeRiskspaceCsv(openpose), "o.csv"));
  const HumanRecording bvh = readRecording(kBvh);
  expectSame(bvh, readRecordingText(writeRiskspaceCsv(bvh), "b.csv"));
  // With NaN and untracked joints.
  std::vector<std::string> l = lines(kinectHead(2));
  std::vector<std::string> c = split(l[1], ',');
  c[1 + 4 * 5] = "nan";
  c[4 + 4 * 9] = "0";
  const HumanRecording odd = readRecordingText(l[0] + "\n" + join(c, ',') + "\n", "k.csv");
  EXPECT_EQ(odd.report.nan_joints, 1);
  EXPECT_EQ(odd.report.untracked_joints, 1);
  expectSame(odd, readRecordingText(writeRiskspaceCsv(odd), "odd.csv"));
}

TEST(HumanRecording, PlainFormatFeatures) {
  const std::string text =
      "# a comment\n"
      "t,wrist_right_x,wrist_right_y,wrist_right_z,head_z,head_y,head_x,head_state\n"
      "  # another comment\n"
      "1.0,0.1,0.2,0.3,1,2,3,tracked\n"
      "1.1,0.1,0.2,0.3,1,2,3,1\n"
      "1.2,,,,1,2,3,missing\n"
      "1.2,0.1,0.2,0.3,1,2,3,2\n"  // the same time: dropped
      "1.3,nan,0.2,0.3,1,2,3,0\n"
      "1.6,0.1,0.2,0.3,1,2,3,Inferred\n";
  const HumanRecording r = readRecordingText(text, "p.csv");
  EXPECT_EQ(r.format, "riskspace_csv");
  EXPECT_EQ(r.report.lines, 6);
  ASSERT_EQ(r.report.frames, 5);
  EXPECT_EQ(r.report.out_of_order_frames, 1);
  EXPECT_NEAR(r.nominal_rate_hz, 10.0, 1e-9);  // the median interval, no nominal_rate_hz line
  EXPECT_EQ(r.report.gaps, 1);                  // 1.3 → 1.6
  EXPECT_NEAR(r.report.longest_gap_s, 0.3, 1e-12);
  EXPECT_NEAR(r.frames[0].t, 0.0, 0.0);
  EXPECT_NEAR(r.frames[4].t, 0.6, 1e-12);
  EXPECT_EQ(at(r.frames[0], HumanJoint::Head), Vector3d(3, 2, 1));  // columns in any order
  EXPECT_EQ(stateOf(r.frames[1], HumanJoint::Head), JointState::Inferred);
  EXPECT_EQ(stateOf(r.frames[2], HumanJoint::WristRight), JointState::Missing);  // empty cells
  EXPECT_EQ(stateOf(r.frames[2], HumanJoint::Head), JointState::Missing);
  EXPECT_EQ(stateOf(r.frames[3], HumanJoint::WristRight), JointState::Missing);  // nan
  EXPECT_EQ(stateOf(r.frames[4], HumanJoint::Head), JointState::Inferred);
  EXPECT_EQ(r.report.nan_joints, 1);
  EXPECT_EQ(r.report.untracked_joints, 3);  // wrist (empty) and head (missing) at 1.2, head (0) at 1.3
  EXPECT_EQ(r.report.inferred_joints, 2);
  int n = 0;
  for (bool h : r.has) n += h;
  EXPECT_EQ(n, 2);
  // A stated nominal rate wins over the median.
  const HumanRecording s = readRecordingText("# nominal_rate_hz: 4\n" + text.substr(text.find('\n') + 1), "p.csv");
  EXPECT_EQ(s.nominal_rate_hz, 4.0);
  EXPECT_EQ(s.report.gaps, 0);
}

TEST(HumanRecording, PlainFormatErrors) {
  InputError e = errorOf("t,elbow_left_x,elbow_lft_y,elbow_left_z\n0,1,2,3\n", "p.csv");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.field(), "column 3");
  EXPECT_EQ(e.value(), "elbow_lft_y");
  EXPECT_NE(e.problem().find("did you mean 'elbow_left_y'?"), std::string::npos) << e.what();
  e = errorOf("# x\nt,ElbowLeft_x\n", "p.csv");
  EXPECT_EQ(e.line(), 2);
  EXPECT_NE(e.problem().find("did you mean 'elbow_left_x'?"), std::string::npos) << e.what();
  e = errorOf("t,head_x,head_y\n0,1,2\n", "p.csv");
  EXPECT_NE(e.problem().find("lacks the column(s) head_z"), std::string::npos) << e.what();
  e = errorOf("t,head_x,head_y,head_z,head_x\n", "p.csv");
  EXPECT_NE(e.problem().find("duplicate column"), std::string::npos) << e.what();
  e = errorOf("head_x,head_y,head_z\n1,2,3\n", "p.csv");
  EXPECT_NE(e.problem().find("no time column"), std::string::npos) << e.what();
  e = errorOf("t,head_x,head_y,head_z\n0,1,2,3\n0.1,1,2\n", "p.csv");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "column 4 (head_z)");
  e = errorOf("t,head_x,head_y,head_z\n0,1,2,3\n0.1,1,two,3\n", "p.csv");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "column 3 (head_y)");
  EXPECT_EQ(e.value(), "two");
  e = errorOf("t,head_x,head_y,head_z,head_state\n0,1,2,3,sure\n", "p.csv");
  EXPECT_EQ(e.field(), "column 5 (head_state)");
  e = errorOf("t,head_x,head_y,head_z\nnan,1,2,3\n", "p.csv");
  EXPECT_EQ(e.field(), "column 1 (t)");
  e = errorOf("t,head_x,head_y,head_z\n", "p.csv");
  EXPECT_NE(e.problem().find("no frames"), std::string::npos) << e.what();
}

// ---- common ---------------------------------------------------------------------------------------------------

TEST(HumanRecording, EmptyUnknownAndMissingFiles) {
  for (const std::string& text : {std::string(), std::string("\n  \n"), std::string("\r\n")}) {
    const InputError e = errorOf(text, "empty.csv");
    EXPECT_NE(e.problem().find("empty"), std::string::npos) << e.what();
  }
  InputError e = errorOf("", "empty.bvh", {RecordingFormat::Bvh});
  EXPECT_NE(e.problem().find("empty"), std::string::npos);
  e = errorOf("1 2 3\n", "what.txt");
  EXPECT_EQ(e.field(), "format");
  EXPECT_EQ(e.line(), 1);
  EXPECT_THROW(readRecording(kDir + "no_such_file.csv"), InputError);
  RecordingOptions o;
  o.length_scale = -1;
  EXPECT_THROW(readRecording(kBvh, o), InputError);
}

TEST(HumanRecording, JointNames) {
  for (int j = 0; j < kHumanJoints; ++j) {
    const auto joint = static_cast<HumanJoint>(j);
    EXPECT_EQ(humanJointFromName(humanJointName(joint)), joint);
  }
  EXPECT_STREQ(humanJointName(HumanJoint::ElbowLeft), "elbow_left");
  EXPECT_STREQ(humanJointName(HumanJoint::SpineShoulder), "spine_shoulder");
  EXPECT_EQ(humanJointFromName("ElbowLeft"), HumanJoint::Count);
}

TEST(HumanRecording, AutoDetection) {
  RecordingOptions o;
  o.frame_rate_hz = 25.0;
  EXPECT_EQ(readRecording(kKinect, o).format, "kinect2_csv");  // the rate changes nothing with timestamps
  EXPECT_EQ(readRecording(kKinect, o).nominal_rate_hz, 30.0);
  EXPECT_EQ(readRecordingText(slurp(kBvh), "walk.txt").format, "bvh");  // by content
  EXPECT_EQ(readRecording(kOpenPose, o).format, "openpose3d");
  EXPECT_EQ(readRecording(kOpenPose, o).nominal_rate_hz, 25.0);
  o.format = RecordingFormat::RiskspaceCsv;  // a forced format reads the file as that format
  EXPECT_THROW(readRecording(kKinect, o), InputError);
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

// The plain-format example in docs/human-formats.md reads as the document says.
TEST(HumanRecording, DocumentedExampleReads) {
  const std::string doc = slurp(std::string(RISKSPACE_SOURCE_DIR) + "/docs/human-formats.md");
  const std::string start = "```\n# riskspace human recording";
  const size_t a = doc.find(start);
  ASSERT_NE(a, std::string::npos);
  const size_t b = doc.find("```", a + 4);
  const std::string text = doc.substr(a + 4, b - a - 4);
  const HumanRecording r = readRecordingText(text, "docs/human-formats.md");
  EXPECT_EQ(r.format, "riskspace_csv");
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_EQ(r.nominal_rate_hz, 30.0);
  EXPECT_EQ(stateOf(r.frames[1], HumanJoint::WristRight), JointState::Inferred);
  EXPECT_EQ(stateOf(r.frames[2], HumanJoint::WristRight), JointState::Missing);
  EXPECT_EQ(stateOf(r.frames[3], HumanJoint::WristRight), JointState::Missing);
  EXPECT_EQ(stateOf(r.frames[3], HumanJoint::Head), JointState::Tracked);
  EXPECT_EQ(r.report.untracked_joints, 1);
  EXPECT_EQ(r.report.nan_joints, 1);
  EXPECT_EQ(r.report.inferred_joints, 1);
}

}  // namespace
}  // namespace riskspace
