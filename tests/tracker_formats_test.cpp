// The vendors' tracker formats (Azure Kinect, ZED BODY_34 and BODY_38, MediaPipe Pose, OpenPose BODY_25): a
// synthetic standing person, given here as named anatomical points in the world, is written in each vendor's
// documented layout, axes and units (docs/human-formats.md), read back, and must give the canonical joints the
// documented tables say, in metres in the sensor frame; placed with the documented sensor axes the person
// stands upright where it was. Then the bad inputs: unknown joint names, units that do not fit, truncated
// rows, NaN, several bodies.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/human_recording.hpp"
#include "recording_errors.hpp"

namespace riskspace {
namespace {

using Eigen::Vector3d;
using J = HumanJoint;

// ---- the synthetic person --------------------------------------------------------------------------------

// A person standing at world x = 2.5 m, facing the sensor (world -x), z up: the person's left is world -y.
// Points by anatomical name; "L" / "R" variants at -y / +y.
Vector3d body(const std::string& name) {
  static const std::map<std::string, Vector3d> centre = {
      {"pelvis", {0, 0, 0.95}},   {"navel", {0, 0, 1.15}},    {"chest", {0, 0, 1.35}},       {"neck", {0, 0, 1.50}},
      {"head", {0, 0, 1.65}},     {"nose", {-0.10, 0, 1.64}}, {"midshoulder", {0, 0, 1.45}}, {"midhip", {0, 0, 0.92}},
      {"spine1", {0, 0, 1.10}},   {"spine2", {0, 0, 1.25}},   {"spine3", {0, 0, 1.40}},      {"mouth", {-0.09, 0, 1.58}}};
  static const std::map<std::string, Vector3d> side = {  // left side (y < 0)
      {"clavicle", {0, -0.05, 1.45}}, {"shoulder", {0, -0.18, 1.45}}, {"elbow", {0, -0.20, 1.15}},
      {"wrist", {0, -0.21, 0.90}},    {"hand", {0, -0.21, 0.82}},     {"handtip", {0, -0.21, 0.73}},
      {"thumb", {-0.04, -0.19, 0.80}}, {"index", {-0.01, -0.20, 0.74}}, {"pinky", {0.01, -0.23, 0.76}},
      {"hip", {0, -0.10, 0.92}},      {"knee", {0, -0.11, 0.50}},     {"ankle", {0, -0.11, 0.08}},
      {"toe", {-0.16, -0.11, 0.02}},  {"smalltoe", {-0.13, -0.15, 0.02}}, {"heel", {0.05, -0.11, 0.03}},
      {"eye", {-0.08, -0.03, 1.70}},  {"eyeinner", {-0.08, -0.015, 1.70}}, {"eyeouter", {-0.07, -0.045, 1.70}},
      {"ear", {0, -0.08, 1.66}},      {"mouthside", {-0.085, -0.025, 1.58}}};
  Vector3d p;
  if (centre.count(name)) p = centre.at(name);
  else {
    const char s = name.back();
    const std::string base = name.substr(0, name.size() - 1);
    p = side.at(base);
    if (s == 'R') p.y() = -p.y();
    else EXPECT_EQ(s, 'L') << name;
  }
  return p + Vector3d(2.5, 0, 0);
}

// Where each canonical joint is (docs/human-formats.md's tables, in anatomical names); "a+b" is a midpoint.
Vector3d point(const std::string& what) {
  const size_t plus = what.find('+');
  if (plus == std::string::npos) return body(what);
  return 0.5 * (point(what.substr(0, plus)) + point(what.substr(plus + 1)));
}

// The sensor: at world (0, 0, 1.2), looking along world +x; optical axes (+x right, +y down, +z forward) are
// sensor.axes [-y, -z, +x].
const Vector3d kSensorAt(0, 0, 1.2);
Eigen::Matrix3d opticalAxes() {
  Eigen::Matrix3d r;
  r.col(0) = -Vector3d::UnitY();
  r.col(1) = -Vector3d::UnitZ();
  r.col(2) = Vector3d::UnitX();
  return r;
}
Vector3d toOptical(const Vector3d& world, const Vector3d& origin = kSensorAt) { return opticalAxes().transpose() * (world - origin); }

Vector3d at(const HumanFrame& f, J j) { return f.position[static_cast<size_t>(j)]; }
JointState stateOf(const HumanFrame& f, J j) { return f.state[static_cast<size_t>(j)]; }

// Every canonical joint of `r` in every frame is `expected[j]` (sensor frame, metres), within 1e-9 m.
void expectJoints(const HumanRecording& r, const std::map<J, std::string>& expected, const Vector3d& origin = kSensorAt) {
  ASSERT_FALSE(r.frames.empty());
  for (int j = 0; j < kHumanJoints; ++j) {
    const J joint = static_cast<J>(j);
    const auto it = expected.find(joint);
    EXPECT_EQ(r.has[static_cast<size_t>(j)], it != expected.end()) << humanJointName(joint);
    if (it == expected.end()) continue;
    const Vector3d want = toOptical(point(it->second), origin);
    for (const HumanFrame& f : r.frames) {
      EXPECT_LT((at(f, joint) - want).norm(), 1e-9) << humanJointName(joint) << " = " << it->second << ": got "
                                                   << formatVector(at(f, joint)) << ", want " << formatVector(want);
    }
  }
  // Placed by the documented axes, the person stands where it was: the head above the pelvis.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = opticalAxes();
  pose.translation() = origin;
  const HumanFrame& f = r.frames.front();
  if (r.has[static_cast<size_t>(J::Head)] && r.has[static_cast<size_t>(J::Pelvis)]) {
    const Vector3d head = pose * at(f, J::Head), pelvis = pose * at(f, J::Pelvis);
    EXPECT_GT(head.z() - pelvis.z(), 0.5);
    EXPECT_LT((pelvis - point(expected.at(J::Pelvis))).norm(), 1e-9);
  }
}

std::string num(double v) { return formatNumber(v); }

InputError errorOf(const std::string& text, const std::string& source, const RecordingOptions& o = {}) {
  return test::recordingErrorOf(text, source, o);
}

// ---- Azure Kinect --------------------------------------------------------------------------------------

// k4abt_joint_id_t, in the SDK's order, with the anatomical point of each.
const std::vector<std::pair<std::string, std::string>> kAzure = {
    {"PELVIS", "pelvis"},          {"SPINE_NAVEL", "navel"},       {"SPINE_CHEST", "chest"},     {"NECK", "neck"},
    {"CLAVICLE_LEFT", "clavicleL"}, {"SHOULDER_LEFT", "shoulderL"}, {"ELBOW_LEFT", "elbowL"},     {"WRIST_LEFT", "wristL"},
    {"HAND_LEFT", "handL"},        {"HANDTIP_LEFT", "handtipL"},   {"THUMB_LEFT", "thumbL"},     {"CLAVICLE_RIGHT", "clavicleR"},
    {"SHOULDER_RIGHT", "shoulderR"}, {"ELBOW_RIGHT", "elbowR"},    {"WRIST_RIGHT", "wristR"},    {"HAND_RIGHT", "handR"},
    {"HANDTIP_RIGHT", "handtipR"}, {"THUMB_RIGHT", "thumbR"},      {"HIP_LEFT", "hipL"},         {"KNEE_LEFT", "kneeL"},
    {"ANKLE_LEFT", "ankleL"},      {"FOOT_LEFT", "toeL"},          {"HIP_RIGHT", "hipR"},        {"KNEE_RIGHT", "kneeR"},
    {"ANKLE_RIGHT", "ankleR"},     {"FOOT_RIGHT", "toeR"},         {"HEAD", "head"},             {"NOSE", "nose"},
    {"EYE_LEFT", "eyeL"},          {"EAR_LEFT", "earL"},           {"EYE_RIGHT", "eyeR"},        {"EAR_RIGHT", "earR"}};

// The documented map, canonical ← anatomical point.
const std::map<J, std::string> kDepthCameraMap = {
    {J::Head, "head"},         {J::Neck, "neck"},          {J::SpineShoulder, "chest"}, {J::SpineMid, "navel"},
    {J::Pelvis, "pelvis"},     {J::ShoulderLeft, "shoulderL"}, {J::ElbowLeft, "elbowL"}, {J::WristLeft, "wristL"},
    {J::HandLeft, "handtipL"}, {J::ShoulderRight, "shoulderR"}, {J::ElbowRight, "elbowR"}, {J::WristRight, "wristR"},
    {J::HandRight, "handtipR"}, {J::HipLeft, "hipL"},       {J::KneeLeft, "kneeL"},      {J::AnkleLeft, "ankleL"},
    {J::FootLeft, "toeL"},     {J::HipRight, "hipR"},      {J::KneeRight, "kneeR"},     {J::AnkleRight, "ankleR"},
    {J::FootRight, "toeR"}};

// A recorder's CSV: the header, then `frames` rows 33 ms apart of body `body`, joints in millimetres.
std::string azureCsv(int frames, int body_id = 1, int confidence = 2) {
  std::string s = "timestamp_usec,body_id";
  for (const auto& [name, p] : kAzure) s += "," + name + "_x," + name + "_y," + name + "_z," + name + "_confidence";
  s += "\n";
  for (int k = 0; k < frames; ++k) {
    s += std::to_string(1000000 + 33333 * k) + "," + std::to_string(body_id);
    for (const auto& [name, p] : kAzure) {
      const Vector3d mm = 1000.0 * toOptical(body(p));
      s += std::string(",") + num(mm.x()) + std::string(",") + num(mm.y()) + std::string(",") + num(mm.z()) + "," + std::to_string(confidence);
    }
    s += "\n";
  }
  return s;
}

TEST(TrackerFormats, AzureKinectStandingPerson) {
  const HumanRecording r = readRecordingText(azureCsv(5), "azure.csv");
  EXPECT_EQ(r.format, "azure_kinect_csv");  // detected by the header
  ASSERT_EQ(r.frames.size(), 5u);
  EXPECT_NEAR(r.frames[4].t, 4 * 0.033333, 1e-12);
  EXPECT_NEAR(r.nominal_rate_hz, 1.0 / 0.033333, 1e-6);
  expectJoints(r, kDepthCameraMap);
  EXPECT_EQ(stateOf(r.frames[0], J::Head), JointState::Tracked);  // MEDIUM
  EXPECT_EQ(r.report.inferred_joints, 0);
}

TEST(TrackerFormats, AzureKinectConfidenceLevels) {
  // LOW → inferred, NONE → missing (counted), HIGH → tracked; a HANDTIP of NONE falls back to HAND.
  std::string csv = azureCsv(3, 1, 3);
  std::vector<std::string> l;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) l.push_back(line);
  auto setConfidence = [&](std::string& line, int joint, const char* value) {
    std::vector<std::string> c;
    std::istringstream cs(line);
    for (std::string cell; std::getline(cs, cell, ',');) c.push_back(cell);
    c[static_cast<size_t>(2 + 4 * joint + 3)] = value;
    line.clear();
    for (size_t i = 0; i < c.size(); ++i) line += (i ? "," : "") + c[i];
  };
  setConfidence(l[1], 26, "1");  // HEAD LOW
  setConfidence(l[2], 6, "0");   // ELBOW_LEFT NONE
  setConfidence(l[3], 9, "0");   // HANDTIP_LEFT NONE
  std::string text;
  for (const auto& s : l) text += s + "\n";
  const HumanRecording r = readRecordingText(text, "azure.csv");
  EXPECT_EQ(stateOf(r.frames[0], J::Head), JointState::Inferred);
  EXPECT_EQ(stateOf(r.frames[0], J::Neck), JointState::Tracked);
  EXPECT_EQ(stateOf(r.frames[1], J::ElbowLeft), JointState::Missing);
  EXPECT_EQ(stateOf(r.frames[2], J::HandLeft), JointState::Tracked);
  EXPECT_LT((at(r.frames[2], J::HandLeft) - toOptical(body("handL"))).norm(), 1e-9);
  EXPECT_EQ(r.report.inferred_joints, 1);
  EXPECT_EQ(r.report.untracked_joints, 1);
}

TEST(TrackerFormats, AzureKinectSeveralBodies) {
  // Two bodies interleaved: an error naming body_id without a choice; body 7 by the option.
  std::istringstream a(azureCsv(4, 1)), b(azureCsv(4, 7));
  std::string header, text;
  std::getline(a, header);
  std::getline(b, header);
  text = header + "\n";
  for (std::string la, lb; std::getline(a, la) && std::getline(b, lb);) text += la + "\n" + lb + "\n";
  const InputError e = errorOf(text, "two.csv");
  EXPECT_EQ(e.field(), "body_id");
  EXPECT_EQ(e.value(), "7");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(e.problem().find("2 bodies"), std::string::npos) << e.what();
  RecordingOptions o;
  o.body_id = 7;
  const HumanRecording r = readRecordingText(text, "two.csv", o);
  EXPECT_EQ(r.frames.size(), 4u);
  o.body_id = 3;
  EXPECT_EQ(errorOf(text, "two.csv", o).field(), "body_id");
}

// ---- ZED ---------------------------------------------------------------------------------------------

const std::vector<std::pair<std::string, std::string>> kZed34 = {
    {"PELVIS", "pelvis"},         {"NAVAL_SPINE", "navel"},       {"CHEST_SPINE", "chest"},     {"NECK", "neck"},
    {"LEFT_CLAVICLE", "clavicleL"}, {"LEFT_SHOULDER", "shoulderL"}, {"LEFT_ELBOW", "elbowL"},   {"LEFT_WRIST", "wristL"},
    {"LEFT_HAND", "handL"},       {"LEFT_HANDTIP", "handtipL"},   {"LEFT_THUMB", "thumbL"},     {"RIGHT_CLAVICLE", "clavicleR"},
    {"RIGHT_SHOULDER", "shoulderR"}, {"RIGHT_ELBOW", "elbowR"},   {"RIGHT_WRIST", "wristR"},    {"RIGHT_HAND", "handR"},
    {"RIGHT_HANDTIP", "handtipR"}, {"RIGHT_THUMB", "thumbR"},     {"LEFT_HIP", "hipL"},         {"LEFT_KNEE", "kneeL"},
    {"LEFT_ANKLE", "ankleL"},     {"LEFT_FOOT", "toeL"},          {"RIGHT_HIP", "hipR"},        {"RIGHT_KNEE", "kneeR"},
    {"RIGHT_ANKLE", "ankleR"},    {"RIGHT_FOOT", "toeR"},         {"HEAD", "head"},             {"NOSE", "nose"},
    {"LEFT_EYE", "eyeL"},         {"LEFT_EAR", "earL"},           {"RIGHT_EYE", "eyeR"},        {"RIGHT_EAR", "earR"},
    {"LEFT_HEEL", "heelL"},       {"RIGHT_HEEL", "heelR"}};
const std::vector<std::pair<std::string, std::string>> kZed38 = {
    {"PELVIS", "pelvis"},          {"SPINE_1", "spine1"},         {"SPINE_2", "spine2"},          {"SPINE_3", "spine3"},
    {"NECK", "neck"},              {"NOSE", "nose"},              {"LEFT_EYE", "eyeL"},           {"RIGHT_EYE", "eyeR"},
    {"LEFT_EAR", "earL"},          {"RIGHT_EAR", "earR"},         {"LEFT_CLAVICLE", "clavicleL"}, {"RIGHT_CLAVICLE", "clavicleR"},
    {"LEFT_SHOULDER", "shoulderL"}, {"RIGHT_SHOULDER", "shoulderR"}, {"LEFT_ELBOW", "elbowL"},    {"RIGHT_ELBOW", "elbowR"},
    {"LEFT_WRIST", "wristL"},      {"RIGHT_WRIST", "wristR"},     {"LEFT_HIP", "hipL"},           {"RIGHT_HIP", "hipR"},
    {"LEFT_KNEE", "kneeL"},        {"RIGHT_KNEE", "kneeR"},       {"LEFT_ANKLE", "ankleL"},       {"RIGHT_ANKLE", "ankleR"},
    {"LEFT_BIG_TOE", "toeL"},      {"RIGHT_BIG_TOE", "toeR"},     {"LEFT_SMALL_TOE", "smalltoeL"}, {"RIGHT_SMALL_TOE", "smalltoeR"},
    {"LEFT_HEEL", "heelL"},        {"RIGHT_HEEL", "heelR"},       {"LEFT_HAND_THUMB_4", "thumbL"}, {"RIGHT_HAND_THUMB_4", "thumbR"},
    {"LEFT_HAND_INDEX_1", "handL"}, {"RIGHT_HAND_INDEX_1", "handR"}, {"LEFT_HAND_MIDDLE_4", "handtipL"},
    {"RIGHT_HAND_MIDDLE_4", "handtipR"}, {"LEFT_HAND_PINKY_1", "pinkyL"}, {"RIGHT_HAND_PINKY_1", "pinkyR"}};

std::string zedCsv(const std::vector<std::pair<std::string, std::string>>& kp, const std::string& comments, double per_metre,
                   int frames) {
  std::string s = comments + "timestamp_ns,body_id";
  for (const auto& [name, p] : kp) s += "," + name + "_x," + name + "_y," + name + "_z," + name + "_confidence";
  s += "\n";
  for (int k = 0; k < frames; ++k) {
    s += std::to_string(5000000000LL + 16666667LL * k) + ",0";
    for (const auto& [name, p] : kp) {
      const Vector3d v = per_metre * toOptical(body(p));
      s += std::string(",") + num(v.x()) + std::string(",") + num(v.y()) + std::string(",") + num(v.z()) + ",87.5";
    }
    s += "\n";
  }
  return s;
}

TEST(TrackerFormats, ZedBody34Millimetres) {
  const HumanRecording r =
      readRecordingText(zedCsv(kZed34, "# coordinate_units: MILLIMETER\n# coordinate_system: IMAGE\n", 1000.0, 4), "zed34.csv");
  EXPECT_EQ(r.format, "zed_csv");
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_NEAR(r.frames[3].t, 3 * 0.016666667, 1e-12);
  expectJoints(r, kDepthCameraMap);
  EXPECT_EQ(stateOf(r.frames[0], J::Pelvis), JointState::Tracked);  // 87.5 ≥ 50
  // No unit comment: the SDK's default InitParameters::coordinate_units, MILLIMETER.
  expectJoints(readRecordingText(zedCsv(kZed34, "", 1000.0, 4), "zed34.csv"), kDepthCameraMap);
}

TEST(TrackerFormats, ZedBody38Metres) {
  std::map<J, std::string> m = kDepthCameraMap;
  m[J::Head] = "earL+earR";
  m[J::Neck] = "neck";
  m[J::SpineShoulder] = "spine3";
  m[J::SpineMid] = "spine2";
  m[J::HandLeft] = "handtipL";   // LEFT_HAND_MIDDLE_4
  m[J::HandRight] = "handtipR";
  const HumanRecording r = readRecordingText(zedCsv(kZed38, "# coordinate_units: METER\n", 1.0, 3), "zed38.csv");
  expectJoints(r, m);
}

TEST(TrackerFormats, ZedConfidenceAndNan) {
  // Confidence 30 → inferred; nan position with nan confidence (the SDK's "not detected") → missing, counted.
  std::string csv = zedCsv(kZed38, "# coordinate_units: METER\n", 1.0, 2);
  const size_t row = csv.find('\n', csv.find('\n', csv.find('\n') + 1) + 1) + 1;  // the second data row
  std::string second = csv.substr(row);
  // PELVIS is columns 3-6: replace its x,y,z,confidence in the second row.
  std::vector<std::string> c;
  std::istringstream cs(second.substr(0, second.find('\n')));
  for (std::string cell; std::getline(cs, cell, ',');) c.push_back(cell);
  c[2] = c[3] = c[4] = "nan";
  c[5] = "nan";
  c[2 + 4 * 4 + 3] = "30";  // NECK (BODY_38 index 4): its confidence
  std::string line;
  for (size_t i = 0; i < c.size(); ++i) line += (i ? "," : "") + c[i];
  const HumanRecording r = readRecordingText(csv.substr(0, row) + line + "\n", "zed.csv");
  EXPECT_EQ(stateOf(r.frames[1], J::Pelvis), JointState::Missing);
  EXPECT_EQ(stateOf(r.frames[1], J::Neck), JointState::Inferred);
  EXPECT_EQ(r.report.nan_joints, 1);
  EXPECT_EQ(r.report.inferred_joints, 1);
}

// ---- MediaPipe ----------------------------------------------------------------------------------------

const std::vector<std::string> kMediaPipe = {"nose",      "eyeinnerL", "eyeL",   "eyeouterL", "eyeinnerR", "eyeR",   "eyeouterR",
                                             "earL",      "earR",      "mouthsideL", "mouthsideR", "shoulderL", "shoulderR", "elbowL",
                                             "elbowR",    "wristL",    "wristR", "pinkyL",    "pinkyR",    "indexL", "indexR",
                                             "thumbL",    "thumbR",    "hipL",   "hipR",      "kneeL",     "kneeR",  "ankleL",
                                             "ankleR",    "heelL",     "heelR",  "toeL",      "toeR"};

// One JSON line per frame; positions in MediaPipe's world-landmark frame: metres, the hips' centre at the
// origin, the camera's axes (+x right, +y down, +z away).
std::string mediaPipeJsonl(int frames, double visibility = 0.9) {
  const Vector3d hips = point("hipL+hipR");
  std::string s;
  for (int k = 0; k < frames; ++k) {
    s += std::string("{\"timestamp_ms\": ") + std::to_string(1000 + 40 * k) + ", \"world_landmarks\": [";
    for (size_t i = 0; i < kMediaPipe.size(); ++i) {
      const Vector3d v = toOptical(body(kMediaPipe[i]), hips);
      s += std::string(i ? ", " : "") + "{\"x\": " + num(v.x()) + ", \"y\": " + num(v.y()) + ", \"z\": " + num(v.z()) +
           ", \"visibility\": " + num(visibility) + ", \"presence\": 0.99}";
    }
    s += "]}\n";
  }
  return s;
}

TEST(TrackerFormats, MediaPipeWorldLandmarks) {
  const HumanRecording r = readRecordingText(mediaPipeJsonl(3), "pose.jsonl");
  EXPECT_EQ(r.format, "mediapipe_jsonl");
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_NEAR(r.nominal_rate_hz, 25.0, 1e-9);
  // Neck and spine_mid are derived (midpoints, below); the others are landmarks or midpoints of two.
  const std::map<J, std::string> direct = {
      {J::Head, "earL+earR"}, {J::SpineShoulder, "shoulderL+shoulderR"}, {J::Pelvis, "hipL+hipR"},
      {J::ShoulderLeft, "shoulderL"}, {J::ElbowLeft, "elbowL"}, {J::WristLeft, "wristL"}, {J::HandLeft, "indexL"},
      {J::ShoulderRight, "shoulderR"}, {J::ElbowRight, "elbowR"}, {J::WristRight, "wristR"}, {J::HandRight, "indexR"},
      {J::HipLeft, "hipL"}, {J::KneeLeft, "kneeL"}, {J::AnkleLeft, "ankleL"}, {J::FootLeft, "toeL"},
      {J::HipRight, "hipR"}, {J::KneeRight, "kneeR"}, {J::AnkleRight, "ankleR"}, {J::FootRight, "toeR"}};
  const Vector3d hips = point("hipL+hipR");
  const Vector3d neck = 0.5 * (toOptical(point("earL+earR"), hips) + toOptical(point("shoulderL+shoulderR"), hips));
  const Vector3d spine = 0.5 * (toOptical(point("hipL+hipR"), hips) + toOptical(point("shoulderL+shoulderR"), hips));
  EXPECT_LT((at(r.frames[0], J::Neck) - neck).norm(), 1e-9);
  EXPECT_LT((at(r.frames[0], J::SpineMid) - spine).norm(), 1e-9);
  HumanRecording rest = r;
  rest.has[static_cast<size_t>(J::Neck)] = rest.has[static_cast<size_t>(J::SpineMid)] = false;
  expectJoints(rest, direct, hips);
  EXPECT_LT(at(r.frames[0], J::Pelvis).norm(), 1e-12);  // the origin is the hips' centre
}

TEST(TrackerFormats, MediaPipeVisibilityPresenceAndEmptyFrames) {
  std::string text = mediaPipeJsonl(1, 0.3);                                  // visibility 0.3 < 0.5: inferred
  text += "{\"timestamp_ms\": 1040, \"world_landmarks\": []}\n";              // no person
  const std::string third = mediaPipeJsonl(1, 0.9);
  text += "{\"timestamp_ms\": 1080" + third.substr(third.find(','));
  const HumanRecording r = readRecordingText(text, "pose.jsonl");
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(stateOf(r.frames[0], J::ElbowLeft), JointState::Inferred);
  EXPECT_EQ(stateOf(r.frames[1], J::ElbowLeft), JointState::Tracked);
  EXPECT_NEAR(r.frames[1].t, 0.08, 1e-12);
  // presence < 0.5: missing. LEFT_ELBOW (13) in the first frame: elbow_left missing, counted; NOSE (0): the
  // head is the ears' midpoint, still tracked.
  std::string low = mediaPipeJsonl(2);
  for (int landmark : {13, 0}) {
    size_t p = 0;
    for (int i = 0; i <= landmark; ++i) p = low.find("\"presence\": 0.99", i ? p + 1 : 0);
    low.replace(p, 16, "\"presence\": 0.2");
  }
  const HumanRecording q = readRecordingText(low, "pose.jsonl");
  EXPECT_EQ(stateOf(q.frames[0], J::ElbowLeft), JointState::Missing);
  EXPECT_EQ(stateOf(q.frames[1], J::ElbowLeft), JointState::Tracked);
  EXPECT_EQ(stateOf(q.frames[0], J::Head), JointState::Tracked);
  EXPECT_EQ(q.report.untracked_joints, 1);
}

// ---- OpenPose BODY_25 ------------------------------------------------------------------------------------

const std::vector<std::string> kBody25 = {"nose",  "midshoulder", "shoulderR", "elbowR", "wristR", "shoulderL", "elbowL",
                                          "wristL", "midhip",     "hipR",      "kneeR",  "ankleR", "hipL",      "kneeL",
                                          "ankleL", "eyeR",       "eyeL",      "earR",   "earL",   "toeL",      "smalltoeL",
                                          "heelL",  "toeR",       "smalltoeR", "heelR"};

std::string openPoseDoc(double score = 0.8, int people = 1) {
  std::string s = "{\"version\":1.3,\"people\":[";
  for (int p = 0; p < people; ++p) {
    s += std::string(p ? "," : "") + "{\"person_id\":[" + std::to_string(p) + "],\"pose_keypoints_2d\":[],\"pose_keypoints_3d\":[";
    for (size_t i = 0; i < kBody25.size(); ++i) {
      const Vector3d m = toOptical(body(kBody25[i]));  // metres: OpenPose's calibration files are in metres
      s += std::string(i ? "," : "") + num(m.x()) + std::string(",") + num(m.y()) + std::string(",") + num(m.z()) + std::string(",") + num(score);
    }
    s += "]}";
  }
  return s + "]}";
}

TEST(TrackerFormats, OpenPoseBody25JsonLinesAndFolder) {
  RecordingOptions o;
  o.frame_rate_hz = 15;
  const std::string text = openPoseDoc() + "\n" + openPoseDoc() + "\n" + openPoseDoc() + "\n";
  const HumanRecording r = readRecordingText(text, "op.jsonl", o);
  EXPECT_EQ(r.format, "openpose_json");
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_NEAR(r.frames[2].t, 2.0 / 15, 1e-12);
  const std::map<J, std::string> m = {
      {J::Head, "earL+earR"}, {J::SpineShoulder, "midshoulder"}, {J::SpineMid, "midshoulder+midhip"}, {J::Pelvis, "midhip"},
      {J::ShoulderLeft, "shoulderL"}, {J::ElbowLeft, "elbowL"}, {J::WristLeft, "wristL"},
      {J::ShoulderRight, "shoulderR"}, {J::ElbowRight, "elbowR"}, {J::WristRight, "wristR"},
      {J::HipLeft, "hipL"}, {J::KneeLeft, "kneeL"}, {J::AnkleLeft, "ankleL"}, {J::FootLeft, "toeL"},
      {J::HipRight, "hipR"}, {J::KneeRight, "kneeR"}, {J::AnkleRight, "ankleR"}, {J::FootRight, "toeR"}};
  const Vector3d neck = 0.5 * (toOptical(point("midshoulder")) + toOptical(point("earL+earR")));
  EXPECT_LT((at(r.frames[0], J::Neck) - neck).norm(), 1e-9);
  HumanRecording rest = r;
  rest.has[static_cast<size_t>(J::Neck)] = false;
  expectJoints(rest, m);
  // One file per frame in a folder (OpenPose's --write_json), in name order, and an empty frame (no person).
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "riskspace_openpose_json_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int k = 0; k < 4; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "video_%012d_keypoints.json", k);
    std::ofstream(dir / name) << (k == 2 ? std::string("{\"version\":1.3,\"people\":[]}") : openPoseDoc());
    // A second camera's view of the same frame (--3d with 2 cameras): the same 3D keypoints, not a frame.
    std::snprintf(name, sizeof name, "video_%012d_keypoints_1.json", k);
    std::ofstream(dir / name) << (k == 2 ? std::string("{\"version\":1.3,\"people\":[]}") : openPoseDoc());
  }
  const HumanRecording f = readRecording(dir.string(), o);
  EXPECT_EQ(f.format, "openpose_json");
  ASSERT_EQ(f.frames.size(), 3u);
  bool views_noted = false;
  for (const std::string& n : f.report.notes) views_noted = views_noted || n.find("4 files *_keypoints_<view>.json skipped") == 0;
  EXPECT_TRUE(views_noted);
  EXPECT_NEAR(f.frames[2].t, 3.0 / 15, 1e-12);  // the empty frame keeps its time slot: a gap
  EXPECT_EQ(f.report.gaps, 1);
  std::filesystem::remove_all(dir);
}

TEST(TrackerFormats, OpenPoseScoresPeopleAndRate) {
  RecordingOptions o;
  o.frame_rate_hz = 30;
  const HumanRecording r = readRecordingText(openPoseDoc(0.3), "op.json", o);  // one document
  ASSERT_EQ(r.frames.size(), 1u);
  EXPECT_EQ(stateOf(r.frames[0], J::ElbowLeft), JointState::Inferred);  // 0.3 < 0.5
  // What OpenPose writes: 1 for a reconstructed keypoint, 0 (and x = y = z = 0) for one that is not.
  std::string op = openPoseDoc(1.0);
  size_t at6 = op.find("\"pose_keypoints_3d\":[") + 21;  // LElbow (6): values 24 to 27
  for (int i = 0; i < 4 * 6; ++i) at6 = op.find(',', at6) + 1;
  size_t end6 = at6;
  for (int i = 0; i < 4; ++i) end6 = op.find(',', end6) + 1;
  op.replace(at6, end6 - at6, "0,0,0,0,");
  const HumanRecording z = readRecordingText(op, "op.json", o);
  EXPECT_EQ(stateOf(z.frames[0], J::ElbowLeft), JointState::Missing);
  EXPECT_EQ(stateOf(z.frames[0], J::WristLeft), JointState::Tracked);
  EXPECT_EQ(z.report.untracked_joints, 1);
  // Two people: an error naming `people`; person_id 1 by the option.
  EXPECT_EQ(errorOf(openPoseDoc(0.8, 2), "op.json", o).field(), "people");
  o.body_id = 1;
  EXPECT_EQ(readRecordingText(openPoseDoc(0.8, 2), "op.json", o).frames.size(), 1u);
  // No frame rate.
  EXPECT_EQ(errorOf(openPoseDoc(), "op.json").field(), "frame_rate_hz");
}

// ---- bad input ------------------------------------------------------------------------------------------

TEST(TrackerFormats, UnknownJointNames) {
  std::string csv = azureCsv(2);
  csv.replace(csv.find("ELBOW_LEFT_y"), 12, "ELBOW_LFET_y");
  const InputError e = errorOf(csv, "azure.csv");
  EXPECT_EQ(e.line(), 1);
  EXPECT_EQ(e.value(), "ELBOW_LFET_y");
  EXPECT_EQ(e.field(), std::string("column ") + std::to_string(2 + 4 * 6 + 2));
  EXPECT_NE(e.problem().find("did you mean 'ELBOW_LEFT_y'"), std::string::npos) << e.what();
  // A BODY_34 name in a BODY_38 file: said so.
  std::string zed = zedCsv(kZed38, "# body_format: BODY_38\n", 1.0, 2);
  zed.replace(zed.find("SPINE_1_x"), 9, "LEFT_HANDTIP_x");
  const InputError z = errorOf(zed, "zed.csv");
  EXPECT_EQ(z.value(), "LEFT_HANDTIP_x");
  EXPECT_NE(z.problem().find("other ZED body format"), std::string::npos) << z.what();
  // MediaPipe: a key that is not a landmark's.
  std::string mp = mediaPipeJsonl(1);
  mp.replace(mp.find("\"visibility\""), 12, "\"visibilty\"");
  const InputError m = errorOf(mp, "pose.jsonl");
  EXPECT_EQ(m.field(), "world_landmarks[0] (NOSE).visibilty");
}

TEST(TrackerFormats, UnitsThatDoNotFit) {
  // A header declaring millimetres over values in metres: the person would be 1000 times too small.
  const InputError a = errorOf(zedCsv(kZed34, "# coordinate_units: MILLIMETER\n", 1.0, 3), "zed.csv");
  EXPECT_EQ(a.field(), "coordinate_units");
  EXPECT_EQ(a.line(), 1);
  EXPECT_EQ(a.value(), "MILLIMETER");
  EXPECT_NE(a.problem().find("metres read as millimetres"), std::string::npos) << a.what();
  // Metres with no unit comment (read as the SDK's default, millimetres): 1000 times too small.
  const InputError b = errorOf(zedCsv(kZed34, "", 1.0, 3), "zed.csv");
  EXPECT_EQ(b.field(), "length_scale");
  EXPECT_NE(b.problem().find("metres read as millimetres"), std::string::npos) << b.what();
  // One row in metres among millimetre rows: that row's line.
  std::string csv = azureCsv(6);
  std::vector<std::string> l;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) l.push_back(line);
  std::string metres = "1099999,1";
  for (const auto& [name, p] : kAzure) {
    const Vector3d v = toOptical(body(p));
    metres += std::string(",") + num(v.x()) + std::string(",") + num(v.y()) + std::string(",") + num(v.z()) + ",2";
  }
  l[4] = metres;  // line 5, the 4th data row, time in order
  std::string text;
  for (const auto& s : l) text += s + "\n";
  const InputError c = errorOf(text, "azure.csv");
  EXPECT_EQ(c.line(), 5);
  EXPECT_EQ(c.field(), "units");
  // OpenPose JSON (metres) read as millimetres.
  RecordingOptions o;
  o.frame_rate_hz = 30;
  o.length_scale = 0.001;
  const InputError d = errorOf(openPoseDoc(), "op.json", o);
  EXPECT_EQ(d.field(), "length_scale");
  EXPECT_NE(d.problem().find("metres read as millimetres"), std::string::npos) << d.what();
}

TEST(TrackerFormats, TruncatedRows) {
  std::string csv = azureCsv(3);
  const size_t last = csv.rfind('\n', csv.size() - 2);
  const std::string cut = csv.substr(0, last + 1) + csv.substr(last + 1, 200) + "\n";  // the last row cut short
  const InputError e = errorOf(cut, "azure.csv");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(e.field().find("column "), std::string::npos);
  EXPECT_NE(e.problem().find("truncated"), std::string::npos) << e.what();
  // MediaPipe with 20 landmarks; OpenPose with 24 keypoints.
  std::string mp = mediaPipeJsonl(1);
  const size_t cut20 = [&] {
    size_t at = 0;
    for (int i = 0; i < 20; ++i) at = mp.find('}', at) + 1;
    return at;
  }();
  const InputError m = errorOf(mp.substr(0, cut20) + "]}\n", "pose.jsonl");
  EXPECT_EQ(m.field(), "world_landmarks");
  EXPECT_EQ(m.value(), "20");
  RecordingOptions o;
  o.frame_rate_hz = 30;
  std::string op = openPoseDoc();
  const size_t end = op.rfind("]}]}");
  size_t cut4 = end;
  for (int i = 0; i < 4; ++i) cut4 = op.rfind(',', cut4 - 1);
  const InputError p = errorOf(op.substr(0, cut4) + "]}]}", "op.json", o);
  EXPECT_EQ(p.field(), "people[0].pose_keypoints_3d");
  EXPECT_EQ(p.value(), "96");
}

TEST(TrackerFormats, NanWhereTheTrackerSaysTracked) {
  // Azure Kinect marks what it did not see by confidence NONE: a NaN with a confidence above it is an error.
  std::string csv = azureCsv(2);
  const size_t row = csv.find('\n') + 1;
  std::string line = csv.substr(row, csv.find('\n', row) - row);
  std::vector<std::string> c;
  std::istringstream cs(line);
  for (std::string cell; std::getline(cs, cell, ',');) c.push_back(cell);
  c[2 + 4 * 13 + 1] = "nan";  // ELBOW_RIGHT_y
  std::string bad;
  for (size_t i = 0; i < c.size(); ++i) bad += (i ? "," : "") + c[i];
  const InputError e = errorOf(csv.substr(0, row) + bad + "\n", "azure.csv");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), std::string("column ") + std::to_string(2 + 4 * 13 + 2) + " (ELBOW_RIGHT_y)");
  EXPECT_EQ(e.value(), "nan");
  // The same NaN with confidence NONE is a missing sample, counted.
  c[2 + 4 * 13 + 3] = "0";
  bad.clear();
  for (size_t i = 0; i < c.size(); ++i) bad += (i ? "," : "") + c[i];
  const HumanRecording r = readRecordingText(csv.substr(0, row) + bad + "\n", "azure.csv");
  EXPECT_EQ(r.report.nan_joints, 1);
  EXPECT_EQ(stateOf(r.frames[0], J::ElbowRight), JointState::Missing);
  // JSON has no NaN: MediaPipe's line is not valid JSON, named by its line.
  std::string mp = mediaPipeJsonl(2);
  const size_t second = mp.find('\n') + 1;
  mp.replace(mp.find("\"x\": ", second) + 5, 1, "NaN, \"_\": ");
  const InputError m = errorOf(mp, "pose.jsonl");
  EXPECT_EQ(m.line(), 2);
  EXPECT_EQ(m.field(), "json");
}

TEST(TrackerFormats, FormatNamesAndForcedFormat) {
  EXPECT_EQ(enumFromName<RecordingFormat>("azure_kinect_csv"), RecordingFormat::AzureKinectCsv);
  EXPECT_EQ(enumFromName<RecordingFormat>("zed_csv"), RecordingFormat::ZedCsv);
  EXPECT_EQ(enumFromName<RecordingFormat>("mediapipe_jsonl"), RecordingFormat::MediaPipeJsonl);
  EXPECT_EQ(enumFromName<RecordingFormat>("openpose_json"), RecordingFormat::OpenPoseJson);
  // An Azure Kinect file read as ZED: its names are not ZED's.
  RecordingOptions o;
  o.format = RecordingFormat::ZedCsv;
  EXPECT_EQ(errorOf(azureCsv(2), "azure.csv", o).line(), 1);
}

}  // namespace
}  // namespace riskspace
