// Human recordings: the JSON formats of the image-based trackers: MediaPipe Pose world landmarks (JSON lines,
// 33 landmarks, metres around the hips' centre) and OpenPose BODY_25 3D keypoints (`pose_keypoints_3d`, one
// document per frame; in the unit of the camera matrices' translations, metres for OpenPose's own calibration). docs/human-formats.md has the layouts, the joint tables, the axes, units and
// confidence rules.
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;
using nlohmann::json;

namespace {

VendorSource weighted(std::initializer_list<std::pair<int, double>> parts) {
  VendorSource s;
  for (const auto& [i, w] : parts) {
    s.index[s.n] = i;
    s.weight[s.n] = w;
    ++s.n;
  }
  return s;
}
VendorSource one(int i) { return weighted({{i, 1.0}}); }
VendorSource mid(int a, int b) { return weighted({{a, 0.5}, {b, 0.5}}); }

// The line of a byte offset in `text` (1-based).
int lineOf(const std::string& text, size_t offset) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(std::min(offset, text.size())), '\n'));
}

// One JSON document; InputError with the line of the parse error.
json parseJson(const std::string& text, const std::string& source, int line_base) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    const int line = line_base > 0 ? line_base : lineOf(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    const size_t colon = what.find("syntax error");
    throw InputError(source, line, "json", text.substr(0, std::min<size_t>(text.size(), 40)),
                     "not valid JSON: " + (colon == std::string::npos ? what : what.substr(colon)));
  } catch (const json::out_of_range& e) {
    // A number beyond a double's range (1e400): nlohmann's error 406 names it in quotes.
    const std::string what = e.what();
    const size_t q0 = what.find('\''), q1 = what.rfind('\'');
    const std::string number = q0 < q1 && q1 != std::string::npos ? what.substr(q0 + 1, q1 - q0 - 1) : "";
    const size_t at = number.empty() ? std::string::npos : text.find(number);
    const int line = line_base > 0 ? line_base : (at == std::string::npos ? 0 : lineOf(text, at));
    throw InputError(source, line, "json", number, "a number too large for a double");
  }
}

double jsonNumber(const json& v, const std::string& source, int line, const std::string& field) {
  if (!v.is_number()) throw InputError(source, line, field, v.dump(), "expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(source, line, field, v.dump(), "not a finite number");
  return d;
}

// ---- MediaPipe Pose: PoseLandmark ---------------------------------------------------------------------

constexpr int kMediaPipeLandmarks = 33;
constexpr const char* kMediaPipeNames[kMediaPipeLandmarks] = {
    "NOSE",           "LEFT_EYE_INNER", "LEFT_EYE",        "LEFT_EYE_OUTER",  "RIGHT_EYE_INNER", "RIGHT_EYE",      "RIGHT_EYE_OUTER",
    "LEFT_EAR",       "RIGHT_EAR",      "MOUTH_LEFT",      "MOUTH_RIGHT",     "LEFT_SHOULDER",   "RIGHT_SHOULDER", "LEFT_ELBOW",
    "RIGHT_ELBOW",    "LEFT_WRIST",     "RIGHT_WRIST",     "LEFT_PINKY",      "RIGHT_PINKY",     "LEFT_INDEX",     "RIGHT_INDEX",
    "LEFT_THUMB",     "RIGHT_THUMB",    "LEFT_HIP",        "RIGHT_HIP",       "LEFT_KNEE",       "RIGHT_KNEE",     "LEFT_ANKLE",
    "RIGHT_ANKLE",    "LEFT_HEEL",      "RIGHT_HEEL",      "LEFT_FOOT_INDEX", "RIGHT_FOOT_INDEX"};

const VendorMap& mediaPipeMap() {
  static const VendorMap m = [] {
    VendorMap v;
    auto set = [&v](HumanJoint j, std::vector<VendorSource> w) { v[static_cast<size_t>(idx(j))] = std::move(w); };
    set(HumanJoint::Head, {mid(7, 8), one(0)});
    set(HumanJoint::Neck, {weighted({{7, 0.25}, {8, 0.25}, {11, 0.25}, {12, 0.25}})});
    set(HumanJoint::SpineShoulder, {mid(11, 12)});
    set(HumanJoint::SpineMid, {weighted({{11, 0.25}, {12, 0.25}, {23, 0.25}, {24, 0.25}})});
    set(HumanJoint::Pelvis, {mid(23, 24)});
    set(HumanJoint::ShoulderLeft, {one(11)});
    set(HumanJoint::ElbowLeft, {one(13)});
    set(HumanJoint::WristLeft, {one(15)});
    set(HumanJoint::HandLeft, {one(19), one(17)});
    set(HumanJoint::ShoulderRight, {one(12)});
    set(HumanJoint::ElbowRight, {one(14)});
    set(HumanJoint::WristRight, {one(16)});
    set(HumanJoint::HandRight, {one(20), one(18)});
    set(HumanJoint::HipLeft, {one(23)});
    set(HumanJoint::KneeLeft, {one(25)});
    set(HumanJoint::AnkleLeft, {one(27)});
    set(HumanJoint::FootLeft, {one(31)});
    set(HumanJoint::HipRight, {one(24)});
    set(HumanJoint::KneeRight, {one(26)});
    set(HumanJoint::AnkleRight, {one(28)});
    set(HumanJoint::FootRight, {one(32)});
    return v;
  }();
  return m;
}

// ---- OpenPose BODY_25 ---------------------------------------------------------------------------------

constexpr int kBody25 = 25;
constexpr const char* kBody25Names[kBody25] = {"Nose",   "Neck",   "RShoulder", "RElbow",    "RWrist", "LShoulder", "LElbow",
                                               "LWrist", "MidHip", "RHip",      "RKnee",     "RAnkle", "LHip",      "LKnee",
                                               "LAnkle", "REye",   "LEye",      "REar",      "LEar",   "LBigToe",   "LSmallToe",
                                               "LHeel",  "RBigToe", "RSmallToe", "RHeel"};

const VendorMap& body25Map() {
  static const VendorMap m = [] {
    VendorMap v;
    auto set = [&v](HumanJoint j, std::vector<VendorSource> w) { v[static_cast<size_t>(idx(j))] = std::move(w); };
    set(HumanJoint::Head, {mid(17, 18), one(0)});
    set(HumanJoint::Neck, {weighted({{1, 0.5}, {17, 0.25}, {18, 0.25}}), mid(1, 0)});
    set(HumanJoint::SpineShoulder, {one(1)});
    set(HumanJoint::SpineMid, {mid(1, 8)});
    set(HumanJoint::Pelvis, {one(8)});
    set(HumanJoint::ShoulderLeft, {one(5)});
    set(HumanJoint::ElbowLeft, {one(6)});
    set(HumanJoint::WristLeft, {one(7)});
    set(HumanJoint::ShoulderRight, {one(2)});
    set(HumanJoint::ElbowRight, {one(3)});
    set(HumanJoint::WristRight, {one(4)});
    set(HumanJoint::HipLeft, {one(12)});
    set(HumanJoint::KneeLeft, {one(13)});
    set(HumanJoint::AnkleLeft, {one(14)});
    set(HumanJoint::FootLeft, {one(19)});
    set(HumanJoint::HipRight, {one(9)});
    set(HumanJoint::KneeRight, {one(10)});
    set(HumanJoint::AnkleRight, {one(11)});
    set(HumanJoint::FootRight, {one(22)});
    return v;
  }();
  return m;
}

void fallbackNotes(HumanRecording& rec, const std::array<long, kHumanJoints>& fallbacks) {
  for (int j = 0; j < kHumanJoints; ++j)
    if (fallbacks[static_cast<size_t>(j)] > 0)
      rec.report.notes.push_back(std::string(jointName(j)) + ": its first source was not there in " +
                                 plural(fallbacks[static_cast<size_t>(j)], "frame", "frames") +
                                 ", the next in its row of docs/human-formats.md used");
}

}  // namespace

HumanRecording readMediaPipe(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options) {
  const double scale = options.length_scale > 0.0 ? options.length_scale : 1.0;
  rec.has = vendorHas(mediaPipeMap(), std::vector<bool>(kMediaPipeLandmarks, true));
  std::vector<RawFrame> raw;
  std::array<long, kHumanJoints> fallbacks{};
  long empty = 0;
  double first_ms = 0.0;
  int empty_line = 0;
  for (const TextLine& line : lines) {
    if (isBlank(line.text)) continue;
    const json doc = parseJson(std::string(line.text), rec.source, line.number);
    if (!doc.is_object()) throw InputError(rec.source, line.number, "json", std::string(trim(line.text)).substr(0, 40), "expected one JSON object a line");
    for (const auto& [key, value] : doc.items())
      if (key != "timestamp_ms" && key != "world_landmarks" && key != "landmarks")
        throw InputError(rec.source, line.number, key, value.dump().substr(0, 40),
                         "unknown key: a line has timestamp_ms and world_landmarks (and, ignored, landmarks)");
    if (!doc.contains("timestamp_ms")) throw InputError(rec.source, line.number, "timestamp_ms", "", "the line has no timestamp_ms");
    if (!doc.contains("world_landmarks"))
      throw InputError(rec.source, line.number, "world_landmarks", "",
                       "the line has no world_landmarks (the pose world landmarks, metres; image landmarks are not read)");
    const double ms = jsonNumber(doc["timestamp_ms"], rec.source, line.number, "timestamp_ms");
    const json& lm = doc["world_landmarks"];
    if (!lm.is_array()) throw InputError(rec.source, line.number, "world_landmarks", lm.dump().substr(0, 40), "expected a list of landmarks");
    if (lm.empty()) {  // no person in this frame
      if (empty++ == 0) empty_line = line.number;
      continue;
    }
    if (lm.size() != kMediaPipeLandmarks)
      throw InputError(rec.source, line.number, "world_landmarks", std::to_string(lm.size()),
                       "expected 33 landmarks (MediaPipe Pose, NOSE to RIGHT_FOOT_INDEX) or none: truncated?");
    std::vector<VendorSample> samples(kMediaPipeLandmarks);
    for (size_t i = 0; i < kMediaPipeLandmarks; ++i) {
      const std::string field = "world_landmarks[" + std::to_string(i) + "] (" + kMediaPipeNames[i] + ")";
      const json& p = lm[i];
      if (!p.is_object()) throw InputError(rec.source, line.number, field, p.dump().substr(0, 40), "expected {x, y, z, visibility, presence}");
      for (const auto& [key, value] : p.items())
        if (key != "x" && key != "y" && key != "z" && key != "visibility" && key != "presence")
          throw InputError(rec.source, line.number, field + "." + key, value.dump().substr(0, 40),
                           "unknown key: a landmark has x, y, z, visibility, presence");
      VendorSample& s = samples[i];
      for (int c = 0; c < 3; ++c) {
        const std::string k(1, "xyz"[c]);
        if (!p.contains(k)) throw InputError(rec.source, line.number, field + "." + k, "", "missing coordinate");
        s.p[c] = scale * jsonNumber(p[k], rec.source, line.number, field + "." + k);
      }
      double score[2] = {1.0, 1.0};
      const char* names[2] = {"visibility", "presence"};
      for (int q = 0; q < 2; ++q)
        if (p.contains(names[q])) {
          score[q] = jsonNumber(p[names[q]], rec.source, line.number, field + "." + names[q]);
          if (score[q] < 0.0 || score[q] > 1.0)
            throw InputError(rec.source, line.number, field + "." + names[q], formatNumber(score[q]), "expected a probability from 0 to 1");
        }
      s.s = score[1] < 0.5 ? JointState::Missing : score[0] < 0.5 ? JointState::Inferred : JointState::Tracked;
    }
    RawFrame r;
    if (raw.empty()) first_ms = ms;
    r.t = (ms - first_ms) / 1000.0;
    r.line = line.number;
    mapVendorFrame(samples, mediaPipeMap(), rec.has, r, fallbacks);
    raw.push_back(std::move(r));
  }
  if (raw.empty()) throw InputError(rec.source, 0, "file", "", "the file has no frame with a person (world_landmarks)");
  checkUnits(rec, raw, "length_scale", 0, options.length_scale > 0.0 ? "length_scale" : "metres", scale);
  rec.nominal_rate_hz = medianRate(raw);
  if (rec.nominal_rate_hz <= 0.0) rec.nominal_rate_hz = 30.0;
  rec.report.notes.push_back("MediaPipe Pose world landmarks: metres around the hips' centre (the person's place in the "
                             "camera's view is not in them); nominal rate " + formatFixed(rec.nominal_rate_hz, 3) +
                             " Hz (1 / the median frame interval)");
  if (empty > 0)
    rec.report.notes.push_back(plural(empty, "line has", "lines have") + " no person (empty world_landmarks; the first at line " +
                               std::to_string(empty_line) + "): no frame");
  fallbackNotes(rec, fallbacks);
  finish(rec, raw, false);
  return rec;
}

HumanRecording readOpenPoseJson(const std::vector<JsonDocument>& docs, HumanRecording rec, const RecordingOptions& options) {
  const double rate = options.frame_rate_hz;
  if (!(rate > 0.0) || !std::isfinite(rate))
    throw InputError(rec.source, 0, "frame_rate_hz", formatNumber(rate),
                     "OpenPose JSON has no timestamps: give the frame rate (RecordingOptions::frame_rate_hz, `--rate HZ`, "
                     "a scenario's human.frame_rate)");
  // OpenPose triangulates with the camera matrices of its calibration files, whose translations are in metres
  // (its calibration converts the chessboard's millimetres: doc/advanced/calibration_module.md).
  const double scale = options.length_scale > 0.0 ? options.length_scale : 1.0;
  rec.nominal_rate_hz = rate;
  rec.has = vendorHas(body25Map(), std::vector<bool>(kBody25, true));
  // The frames: one per document; one text that is not one document is JSON lines.
  struct Frame {
    std::string source;
    int line;
    json doc;
  };
  std::vector<Frame> frames;
  for (const JsonDocument& d : docs) {
    if (isBlank(d.text)) throw InputError(d.source, 0, "file", "", "the file is empty");
    if (json::accept(d.text)) {
      frames.push_back({d.source, 0, parseJson(d.text, d.source, 0)});
      continue;
    }
    for (const TextLine& l : splitLines(d.text)) {
      if (isBlank(l.text)) continue;
      frames.push_back({d.source, l.number, parseJson(std::string(l.text), d.source, l.number)});
    }
  }
  std::vector<RawFrame> raw;
  std::array<long, kHumanJoints> fallbacks{};
  long no_person = 0;
  for (size_t k = 0; k < frames.size(); ++k) {
    const Frame& fr = frames[k];
    const json& doc = fr.doc;
    if (!doc.is_object() || !doc.contains("people") || !doc["people"].is_array())
      throw InputError(fr.source, fr.line, "people", doc.dump().substr(0, 40), "expected an OpenPose JSON document: {\"people\": [...]}");
    // The people with 3D keypoints (OpenPose writes [] without --3d).
    std::vector<size_t> with3d;
    const json& people = doc["people"];
    for (size_t p = 0; p < people.size(); ++p) {
      const std::string field = "people[" + std::to_string(p) + "].pose_keypoints_3d";
      if (!people[p].is_object()) throw InputError(fr.source, fr.line, "people[" + std::to_string(p) + "]", people[p].dump().substr(0, 40), "expected a person object");
      if (!people[p].contains("pose_keypoints_3d") || people[p]["pose_keypoints_3d"].empty()) continue;
      const json& kp = people[p]["pose_keypoints_3d"];
      if (!kp.is_array() || kp.size() != 4 * kBody25)
        throw InputError(fr.source, fr.line, field, std::to_string(kp.is_array() ? kp.size() : 0),
                         "expected BODY_25: 100 values (25 keypoints × x, y, z, score); another model, or truncated?");
      if (options.body_id >= 0) {
        const json& id = people[p].contains("person_id") ? people[p]["person_id"] : json();
        const json& first = id.is_array() && !id.empty() ? id[0] : id;
        if (!first.is_number_integer() || first.get<long long>() != options.body_id) continue;
      }
      with3d.push_back(p);
    }
    if (with3d.empty()) {
      ++no_person;
      continue;
    }
    if (with3d.size() > 1)
      throw InputError(fr.source, fr.line, "people", std::to_string(with3d.size()),
                       "this frame has " + std::to_string(with3d.size()) +
                           " people with 3D keypoints; riskspace follows one: choose it by person_id (RecordingOptions::body_id, "
                           "--body, a scenario's human.body_id)");
    const size_t p = with3d[0];
    const json& kp = people[p]["pose_keypoints_3d"];
    std::vector<VendorSample> samples(kBody25);
    for (size_t i = 0; i < kBody25; ++i) {
      VendorSample& s = samples[i];
      auto field = [&](size_t c) {
        return "people[" + std::to_string(p) + "].pose_keypoints_3d[" + std::to_string(4 * i + c) + "] (" + kBody25Names[i] + " " +
               std::string(c < 3 ? std::string(1, "xyz"[c]) : std::string("score")) + ")";
      };
      for (size_t c = 0; c < 3; ++c) s.p[static_cast<Eigen::Index>(c)] = scale * jsonNumber(kp[4 * i + c], fr.source, fr.line, field(c));
      const double score = jsonNumber(kp[4 * i + 3], fr.source, fr.line, field(3));
      if (score < 0.0 || score > 1.0) throw InputError(fr.source, fr.line, field(3), formatNumber(score), "expected a score from 0 to 1");
      // OpenPose writes 1 (reconstructed) or 0 (not: x = y = z = 0); other scores are a converter's.
      s.s = score == 0.0 ? JointState::Missing : score < 0.5 ? JointState::Inferred : JointState::Tracked;
    }
    RawFrame r;
    r.t = static_cast<double>(k) / rate;
    r.line = fr.line;
    mapVendorFrame(samples, body25Map(), rec.has, r, fallbacks);
    raw.push_back(std::move(r));
  }
  if (raw.empty())
    throw InputError(rec.source, 0, "people", "", "no frame has a person with 3D keypoints (pose_keypoints_3d; OpenPose's --3d)");
  checkUnits(rec, raw, "length_scale", 0, options.length_scale > 0.0 ? "length_scale" : "metres", scale);
  rec.report.notes.push_back("OpenPose BODY_25: " + std::string(docs.size() > 1 ? plural(static_cast<long>(docs.size()), "file", "files") + ", one frame each" : "one source") +
                             ", frames at the given " + formatFixed(rate, 3) + " Hz; × " + formatNumber(scale) +
                             " m per unit; no hand points (hand_left, hand_right are not provided)");
  if (no_person > 0)
    rec.report.notes.push_back(plural(no_person, "frame has", "frames have") + " no person with 3D keypoints: no frame there (a gap)");
  fallbackNotes(rec, fallbacks);
  finish(rec, raw, false);
  return rec;
}

}  // namespace riskspace::detail
