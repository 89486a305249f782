// Human recordings: the vendors' skeletons mapped to the canonical one (the ways to get each joint, the unit
// check), and the two CSV layouts of the depth-camera trackers: Azure Kinect / Orbbec Femto body tracking
// (k4abt's 32 joints, millimetres) and ZED body tracking (BODY_34 or BODY_38). docs/human-formats.md has the
// layouts, the joint tables, the axes, units and confidence rules.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "yaml_util.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

// ---- the shared mapping ------------------------------------------------------------------------------

std::array<bool, kHumanJoints> vendorHas(const VendorMap& map, const std::vector<bool>& present) {
  std::array<bool, kHumanJoints> has{};
  for (int j = 0; j < kHumanJoints; ++j)
    for (const VendorSource& s : map[static_cast<size_t>(j)]) {
      bool all = true;
      for (int i = 0; i < s.n; ++i) all = all && present[static_cast<size_t>(s.index[i])];
      if (all) has[static_cast<size_t>(j)] = true;
    }
  return has;
}

void mapVendorFrame(const std::vector<VendorSample>& samples, const VendorMap& map, const std::array<bool, kHumanJoints>& has,
                    RawFrame& r, std::array<long, kHumanJoints>& fallbacks) {
  for (int j = 0; j < kHumanJoints; ++j) {
    if (!has[static_cast<size_t>(j)]) continue;
    const std::vector<VendorSource>& ways = map[static_cast<size_t>(j)];
    auto combine = [&](const VendorSource& s, JointState* state) {
      Vector3d p = Vector3d::Zero();
      JointState least = JointState::Tracked;
      for (int i = 0; i < s.n; ++i) {
        const VendorSample& v = samples[static_cast<size_t>(s.index[i])];
        p += s.weight[i] * v.p;
        least = std::min(least, v.s);
      }
      *state = least;
      return p;
    };
    bool done = false;
    const VendorSource* first_usable = nullptr;
    for (size_t w = 0; w < ways.size() && !done; ++w) {
      const VendorSource& s = ways[w];
      bool in_file = true;
      for (int i = 0; i < s.n; ++i) in_file = in_file && static_cast<size_t>(s.index[i]) < samples.size();
      if (!in_file) continue;
      JointState st;
      const Vector3d p = combine(s, &st);
      if (!first_usable) first_usable = &s;
      if (st != JointState::Missing && p.allFinite()) {
        r.set(j, p, st);
        if (&s != first_usable) ++fallbacks[static_cast<size_t>(j)];
        done = true;
      }
    }
    if (!done && first_usable) {
      JointState st;
      const Vector3d p = combine(*first_usable, &st);
      r.set(j, p, p.allFinite() ? JointState::Missing : st);  // NaN: counted as NaN; else as not tracked
    }
  }
}

namespace {

// How far a frame's present joints spread around their centre [m]; NaN with fewer than 8.
double spread(const HumanFrame& f) {
  Vector3d centre = Vector3d::Zero();
  int n = 0;
  for (int j = 0; j < kHumanJoints; ++j)
    if (f.state[static_cast<size_t>(j)] != JointState::Missing) {
      centre += f.position[static_cast<size_t>(j)];
      ++n;
    }
  if (n < 8) return NAN;
  centre /= n;
  double s = 0.0;
  for (int j = 0; j < kHumanJoints; ++j)
    if (f.state[static_cast<size_t>(j)] != JointState::Missing)
      s = std::max(s, (f.position[static_cast<size_t>(j)] - centre).norm());
  return s;
}

}  // namespace

void checkUnits(const HumanRecording& rec, const std::vector<RawFrame>& raw, const std::string& unit_field, int unit_line,
                const std::string& unit_text, double scale) {
  std::vector<double> s;
  std::vector<std::pair<double, int>> per_frame;
  for (const RawFrame& r : raw) {
    const double v = spread(r.frame);
    if (std::isfinite(v)) {
      s.push_back(v);
      per_frame.emplace_back(v, r.line);
    }
  }
  if (s.empty()) return;
  std::nth_element(s.begin(), s.begin() + static_cast<long>(s.size() / 2), s.end());
  const double median = s[s.size() / 2];
  const std::string read_as = unit_text + " (" + formatNumber(scale) + " m per file unit)";
  if (median > 5.0)
    throw InputError(rec.source, unit_line, unit_field, unit_text,
                     "read as " + read_as + ", the joints spread a median " + formatNumber(median) +
                         " m around their centre (a person: 0.3 to 1.2 m): the file is in a smaller unit (millimetres "
                         "read as metres?); give the unit (length_scale, --scale)");
  if (median < 0.05)
    throw InputError(rec.source, unit_line, unit_field, unit_text,
                     "read as " + read_as + ", the joints spread a median " + formatNumber(median) +
                         " m around their centre (a person: 0.3 to 1.2 m): the file is in a larger unit (metres read "
                         "as millimetres?); give the unit (length_scale, --scale)");
  for (const auto& [v, line] : per_frame)
    if (v > 8.0 * median || v < median / 8.0)
      throw InputError(rec.source, line, "units", formatNumber(v),
                       "this frame's joints spread " + formatNumber(v) + " m around their centre, the file's median " +
                           formatNumber(median) + " m: a frame in another unit (each frame must be in " + unit_text + ")");
}

double medianRate(const std::vector<RawFrame>& raw) {
  std::vector<double> d;
  for (size_t i = 1; i < raw.size(); ++i)
    if (raw[i].t > raw[i - 1].t) d.push_back(raw[i].t - raw[i - 1].t);
  if (d.empty()) return 0.0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return 1.0 / d[d.size() / 2];
}

namespace {

VendorSource one(int i) {
  VendorSource s;
  s.n = 1;
  s.index[0] = i;
  s.weight[0] = 1.0;
  return s;
}
VendorSource mid(int a, int b) {
  VendorSource s;
  s.n = 2;
  s.index[0] = a;
  s.index[1] = b;
  s.weight[0] = s.weight[1] = 0.5;
  return s;
}

// ---- Azure Kinect / Orbbec Femto: k4abt_joint_id_t ---------------------------------------------------

constexpr int kAzureJoints = 32;
const std::vector<std::string>& azureNames() {
  static const std::vector<std::string> n = {
      "PELVIS",       "SPINE_NAVEL",    "SPINE_CHEST",    "NECK",         "CLAVICLE_LEFT", "SHOULDER_LEFT", "ELBOW_LEFT",
      "WRIST_LEFT",   "HAND_LEFT",      "HANDTIP_LEFT",   "THUMB_LEFT",   "CLAVICLE_RIGHT", "SHOULDER_RIGHT", "ELBOW_RIGHT",
      "WRIST_RIGHT",  "HAND_RIGHT",     "HANDTIP_RIGHT",  "THUMB_RIGHT",  "HIP_LEFT",      "KNEE_LEFT",     "ANKLE_LEFT",
      "FOOT_LEFT",    "HIP_RIGHT",      "KNEE_RIGHT",     "ANKLE_RIGHT",  "FOOT_RIGHT",    "HEAD",          "NOSE",
      "EYE_LEFT",     "EAR_LEFT",       "EYE_RIGHT",      "EAR_RIGHT"};
  return n;
}
const VendorMap& azureMap() {
  static const VendorMap m = [] {
    VendorMap v;
    auto set = [&v](HumanJoint j, std::vector<VendorSource> w) { v[static_cast<size_t>(idx(j))] = std::move(w); };
    set(HumanJoint::Head, {one(26)});
    set(HumanJoint::Neck, {one(3)});
    set(HumanJoint::SpineShoulder, {one(2)});
    set(HumanJoint::SpineMid, {one(1)});
    set(HumanJoint::Pelvis, {one(0)});
    set(HumanJoint::ShoulderLeft, {one(5)});
    set(HumanJoint::ElbowLeft, {one(6)});
    set(HumanJoint::WristLeft, {one(7)});
    set(HumanJoint::HandLeft, {one(9), one(8)});
    set(HumanJoint::ShoulderRight, {one(12)});
    set(HumanJoint::ElbowRight, {one(13)});
    set(HumanJoint::WristRight, {one(14)});
    set(HumanJoint::HandRight, {one(16), one(15)});
    set(HumanJoint::HipLeft, {one(18)});
    set(HumanJoint::KneeLeft, {one(19)});
    set(HumanJoint::AnkleLeft, {one(20)});
    set(HumanJoint::FootLeft, {one(21)});
    set(HumanJoint::HipRight, {one(22)});
    set(HumanJoint::KneeRight, {one(23)});
    set(HumanJoint::AnkleRight, {one(24)});
    set(HumanJoint::FootRight, {one(25)});
    return v;
  }();
  return m;
}

// ---- ZED: sl::BODY_34_PARTS, sl::BODY_38_PARTS -------------------------------------------------------

const std::vector<std::string>& zed34Names() {
  static const std::vector<std::string> n = {
      "PELVIS",        "NAVAL_SPINE",    "CHEST_SPINE",   "NECK",          "LEFT_CLAVICLE", "LEFT_SHOULDER", "LEFT_ELBOW",
      "LEFT_WRIST",    "LEFT_HAND",      "LEFT_HANDTIP",  "LEFT_THUMB",    "RIGHT_CLAVICLE", "RIGHT_SHOULDER", "RIGHT_ELBOW",
      "RIGHT_WRIST",   "RIGHT_HAND",     "RIGHT_HANDTIP", "RIGHT_THUMB",   "LEFT_HIP",      "LEFT_KNEE",     "LEFT_ANKLE",
      "LEFT_FOOT",     "RIGHT_HIP",      "RIGHT_KNEE",    "RIGHT_ANKLE",   "RIGHT_FOOT",    "HEAD",          "NOSE",
      "LEFT_EYE",      "LEFT_EAR",       "RIGHT_EYE",     "RIGHT_EAR",     "LEFT_HEEL",     "RIGHT_HEEL"};
  return n;
}
const std::vector<std::string>& zed38Names() {
  static const std::vector<std::string> n = {
      "PELVIS",            "SPINE_1",            "SPINE_2",             "SPINE_3",             "NECK",
      "NOSE",              "LEFT_EYE",           "RIGHT_EYE",           "LEFT_EAR",            "RIGHT_EAR",
      "LEFT_CLAVICLE",     "RIGHT_CLAVICLE",     "LEFT_SHOULDER",       "RIGHT_SHOULDER",      "LEFT_ELBOW",
      "RIGHT_ELBOW",       "LEFT_WRIST",         "RIGHT_WRIST",         "LEFT_HIP",            "RIGHT_HIP",
      "LEFT_KNEE",         "RIGHT_KNEE",         "LEFT_ANKLE",          "RIGHT_ANKLE",         "LEFT_BIG_TOE",
      "RIGHT_BIG_TOE",     "LEFT_SMALL_TOE",     "RIGHT_SMALL_TOE",     "LEFT_HEEL",           "RIGHT_HEEL",
      "LEFT_HAND_THUMB_4", "RIGHT_HAND_THUMB_4", "LEFT_HAND_INDEX_1",   "RIGHT_HAND_INDEX_1",  "LEFT_HAND_MIDDLE_4",
      "RIGHT_HAND_MIDDLE_4", "LEFT_HAND_PINKY_1", "RIGHT_HAND_PINKY_1"};
  return n;
}
// BODY_34 is the Azure Kinect's 32 joints in the same order, plus the two heels.
const VendorMap& zed34Map() {
  static const VendorMap m = [] {
    VendorMap v = azureMap();
    v[static_cast<size_t>(idx(HumanJoint::Head))] = {one(26), mid(29, 31)};
    return v;
  }();
  return m;
}
const VendorMap& zed38Map() {
  static const VendorMap m = [] {
    VendorMap v;
    auto set = [&v](HumanJoint j, std::vector<VendorSource> w) { v[static_cast<size_t>(idx(j))] = std::move(w); };
    set(HumanJoint::Head, {mid(8, 9), one(5)});
    set(HumanJoint::Neck, {one(4)});
    set(HumanJoint::SpineShoulder, {one(3)});
    set(HumanJoint::SpineMid, {one(2)});
    set(HumanJoint::Pelvis, {one(0)});
    set(HumanJoint::ShoulderLeft, {one(12)});
    set(HumanJoint::ElbowLeft, {one(14)});
    set(HumanJoint::WristLeft, {one(16)});
    set(HumanJoint::HandLeft, {one(34), one(32)});
    set(HumanJoint::ShoulderRight, {one(13)});
    set(HumanJoint::ElbowRight, {one(15)});
    set(HumanJoint::WristRight, {one(17)});
    set(HumanJoint::HandRight, {one(35), one(33)});
    set(HumanJoint::HipLeft, {one(18)});
    set(HumanJoint::KneeLeft, {one(20)});
    set(HumanJoint::AnkleLeft, {one(22)});
    set(HumanJoint::FootLeft, {one(24)});
    set(HumanJoint::HipRight, {one(19)});
    set(HumanJoint::KneeRight, {one(21)});
    set(HumanJoint::AnkleRight, {one(23)});
    set(HumanJoint::FootRight, {one(25)});
    return v;
  }();
  return m;
}

// ---- the keypoint CSV both use -----------------------------------------------------------------------

struct KeypointCsv {
  const char* vendor;                    // "Azure Kinect", "ZED"
  const char* time_column;               // "timestamp_usec", "timestamp_ns"
  double ticks_per_second;               // 1e6, 1e9
  const std::vector<std::string>* names; // the keypoints, in the vendor's order
  const VendorMap* map;
  const char* prefix;                    // also accepted before a name ("K4ABT_JOINT_"), or ""
};

// One row as read, before the body is chosen.
struct Row {
  int line;
  long long ticks, body;
  std::vector<VendorSample> samples;
};

struct Header {
  int line = 0;
  size_t columns = 0;
  size_t time = 0, body = 0;
  std::vector<std::array<long, 4>> at;  // per keypoint: the column of x, y, z, confidence (-1: absent)
  std::vector<bool> present;
  std::vector<std::string> column_name;
};

Header readHeader(const HumanRecording& rec, const TextLine& line, const KeypointCsv& spec,
                  const std::vector<std::string>& also_valid) {
  Header h;
  h.line = line.number;
  const std::vector<std::string_view> f = splitCommas(line.text);
  h.columns = f.size();
  h.at.assign(spec.names->size(), {-1, -1, -1, -1});
  h.present.assign(spec.names->size(), false);
  bool have_time = false, have_body = false;
  static const char* kSuffix[4] = {"_x", "_y", "_z", "_confidence"};
  std::vector<std::string> valid = {spec.time_column, "body_id"};
  for (const std::string& n : *spec.names)
    for (const char* s : kSuffix) valid.push_back(n + s);
  for (size_t k = 0; k < f.size(); ++k) {
    std::string name(f[k]);
    h.column_name.push_back(name);
    auto dup = [&](bool seen) {
      if (seen) throw InputError(rec.source, line.number, column(k, name), name, "this column is in the header twice");
    };
    if (name == spec.time_column) {
      dup(have_time);
      have_time = true;
      h.time = k;
      continue;
    }
    if (name == "body_id") {
      dup(have_body);
      have_body = true;
      h.body = k;
      continue;
    }
    std::string bare = name;
    if (*spec.prefix && bare.rfind(spec.prefix, 0) == 0) bare = bare.substr(std::string(spec.prefix).size());
    bool found = false;
    for (int c = 0; c < 4 && !found; ++c) {
      const std::string suffix = kSuffix[c];
      if (bare.size() <= suffix.size() || bare.compare(bare.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
      const std::string joint = bare.substr(0, bare.size() - suffix.size());
      const auto it = std::find(spec.names->begin(), spec.names->end(), joint);
      if (it == spec.names->end()) continue;
      const size_t i = static_cast<size_t>(it - spec.names->begin());
      dup(h.at[i][static_cast<size_t>(c)] >= 0);
      h.at[i][static_cast<size_t>(c)] = static_cast<long>(k);
      found = true;
    }
    if (!found) {
      bool other = false;
      for (const char* suffix : kSuffix) {
        const std::string sfx = suffix;
        if (bare.size() > sfx.size() && bare.compare(bare.size() - sfx.size(), sfx.size(), sfx) == 0)
          other = other || std::find(also_valid.begin(), also_valid.end(), bare.substr(0, bare.size() - sfx.size())) != also_valid.end();
      }
      std::string problem = std::string("unknown column: not ") + spec.time_column + ", body_id or <" + spec.vendor +
                            " joint>_x/_y/_z/_confidence";
      if (other) problem += " (" + bare + " is a joint of the other ZED body format: one file has one format)";
      const std::string close = closestMatch(name, valid);
      if (!close.empty()) problem += "; did you mean '" + close + "'?";
      throw InputError(rec.source, line.number, column(k, ""), name, problem);
    }
  }
  if (!have_time)
    throw InputError(rec.source, line.number, spec.time_column, "", std::string("the header has no ") + spec.time_column + " column");
  if (!have_body) throw InputError(rec.source, line.number, "body_id", "", "the header has no body_id column");
  for (size_t i = 0; i < spec.names->size(); ++i) {
    int n = 0;
    for (long a : h.at[i]) n += a >= 0 ? 1 : 0;
    if (n == 0) continue;
    if (n < 4) {
      for (int c = 0; c < 4; ++c)
        if (h.at[i][static_cast<size_t>(c)] < 0)
          throw InputError(rec.source, line.number, (*spec.names)[i] + kSuffix[c], "",
                           "the header has some of " + (*spec.names)[i] + "'s columns but not this one (x, y, z and confidence are all needed)");
    }
    h.present[i] = true;
  }
  return h;
}

// The confidence → state rule of each vendor; InputError for a value outside its range.
using ConfidenceRule = JointState (*)(const HumanRecording&, const TextLine&, size_t, const std::string&, std::string_view);

JointState azureConfidence(const HumanRecording& rec, const TextLine& line, size_t k, const std::string& name, std::string_view v) {
  long long c = -1;
  if (!parseInteger(v, &c) || c < 0 || c > 3)
    throw InputError(rec.source, line.number, column(k, name), std::string(v),
                     "expected a k4abt joint confidence level: 0 (NONE), 1 (LOW), 2 (MEDIUM) or 3 (HIGH)");
  return c == 0 ? JointState::Missing : c == 1 ? JointState::Inferred : JointState::Tracked;
}

JointState zedConfidence(const HumanRecording& rec, const TextLine& line, size_t k, const std::string& name, std::string_view v) {
  double c = 0.0;
  if (!parseNumber(v, &c) || std::isinf(c) || (std::isfinite(c) && (c < 0.0 || c > 100.0)))
    throw InputError(rec.source, line.number, column(k, name), std::string(v),
                     "expected a keypoint confidence from 0 to 100 (nan: not detected)");
  if (!std::isfinite(c) || c == 0.0) return JointState::Missing;
  return c >= 50.0 ? JointState::Tracked : JointState::Inferred;
}

struct CsvSettings {
  double scale = 1.0;
  std::string unit_field = "length_scale", unit_text;
  int unit_line = 0;
};

HumanRecording readKeypointCsv(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options,
                               const KeypointCsv& spec, ConfidenceRule confidence, const CsvSettings& settings,
                               size_t header_index, const std::vector<std::string>& also_valid) {
  const Header h = readHeader(rec, lines[header_index], spec, also_valid);
  rec.has = vendorHas(*spec.map, h.present);
  std::vector<Row> rows;
  for (size_t li = header_index + 1; li < lines.size(); ++li) {
    const TextLine& line = lines[li];
    if (isBlank(line.text) || trim(line.text).front() == '#') continue;
    const std::vector<std::string_view> f = splitCommas(line.text);
    if (f.size() < h.columns)
      throw InputError(rec.source, line.number, column(f.size(), h.column_name[f.size()]), "",
                       "the line ends after " + std::to_string(f.size()) + " of the header's " + std::to_string(h.columns) +
                           " values: truncated?");
    if (f.size() > h.columns)
      throw InputError(rec.source, line.number, column(h.columns, ""), std::string(f[h.columns]),
                       "the line has " + std::to_string(f.size()) + " values, the header " + std::to_string(h.columns));
    Row r;
    r.line = line.number;
    if (!parseInteger(f[h.time], &r.ticks))
      throw InputError(rec.source, line.number, column(h.time, spec.time_column), std::string(f[h.time]),
                       std::string("expected an integer timestamp (") + spec.time_column + ")");
    if (!parseInteger(f[h.body], &r.body))
      throw InputError(rec.source, line.number, column(h.body, "body_id"), std::string(f[h.body]), "expected an integer body id");
    r.samples.resize(spec.names->size());
    for (size_t i = 0; i < spec.names->size(); ++i) {
      if (!h.present[i]) continue;
      VendorSample& s = r.samples[i];
      for (int c = 0; c < 3; ++c) {
        const size_t k = static_cast<size_t>(h.at[i][static_cast<size_t>(c)]);
        if (!parseNumber(f[k], &s.p[c]))
          throw InputError(rec.source, line.number, column(k, h.column_name[k]), std::string(f[k]), "not a number");
      }
      const size_t kc = static_cast<size_t>(h.at[i][3]);
      s.s = confidence(rec, line, kc, h.column_name[kc], f[kc]);
      if (!s.p.allFinite() && s.s != JointState::Missing) {
        size_t k = 0;
        for (int c = 0; c < 3; ++c)
          if (!std::isfinite(s.p[c])) {
            k = static_cast<size_t>(h.at[i][static_cast<size_t>(c)]);
            break;
          }
        throw InputError(rec.source, line.number, column(k, h.column_name[k]), std::string(f[k]),
                         "not a finite number, yet the joint's confidence (" + std::string(f[kc]) +
                             ") says it is there: only a joint the tracker did not detect may be nan");
      }
      s.p *= settings.scale;
    }
    rows.push_back(std::move(r));
  }
  if (rows.empty()) throw InputError(rec.source, 0, "file", "", "the file has no data lines");
  // The body: the one asked for, or the file's only one.
  std::map<long long, long> count;
  std::map<long long, int> first_line;
  for (const Row& r : rows) {
    if (!count.count(r.body)) first_line[r.body] = r.line;
    ++count[r.body];
  }
  auto listing = [&] {
    std::string s;
    for (const auto& [id, n] : count) s += (s.empty() ? "" : ", ") + std::to_string(id) + " (" + plural(n, "row", "rows") + ")";
    return s;
  };
  long long body = options.body_id;
  if (body >= 0 && !count.count(body))
    throw InputError(rec.source, 0, "body_id", std::to_string(body), "no body with this id in the file; it has " + listing());
  if (body < 0) {
    if (count.size() > 1) {
      const long long second = std::next(count.begin())->first;
      throw InputError(rec.source, first_line[second], "body_id", std::to_string(second),
                       "the file has " + std::to_string(count.size()) + " bodies: " + listing() +
                           "; choose one (RecordingOptions::body_id, riskspace recording --body, a scenario's human.body_id)");
    }
    body = count.begin()->first;
  }
  std::vector<RawFrame> raw;
  std::array<long, kHumanJoints> fallbacks{};
  long long first_tick = 0;
  bool have_first = false;
  for (const Row& r : rows) {
    if (r.body != body) continue;
    if (!have_first) {
      first_tick = r.ticks;
      have_first = true;
    }
    RawFrame f;
    f.t = static_cast<double>(r.ticks - first_tick) / spec.ticks_per_second;
    f.line = r.line;
    mapVendorFrame(r.samples, *spec.map, rec.has, f, fallbacks);
    raw.push_back(std::move(f));
  }
  checkUnits(rec, raw, settings.unit_field, settings.unit_line, settings.unit_text, settings.scale);
  rec.nominal_rate_hz = medianRate(raw);
  if (rec.nominal_rate_hz <= 0.0) rec.nominal_rate_hz = 30.0;
  rec.report.notes.push_back(std::string(spec.vendor) + ": body " + std::to_string(body) + " (" +
                             plural(count[body], "row", "rows") + (count.size() > 1 ? " of " + std::to_string(rows.size()) : "") +
                             "), " + settings.unit_text + " × " + formatNumber(settings.scale) +
                             " m; nominal rate " + formatFixed(rec.nominal_rate_hz, 3) + " Hz (1 / the median frame interval)");
  for (int j = 0; j < kHumanJoints; ++j)
    if (fallbacks[static_cast<size_t>(j)] > 0)
      rec.report.notes.push_back(std::string(jointName(j)) + ": its first keypoint was not tracked in " +
                                 plural(fallbacks[static_cast<size_t>(j)], "frame", "frames") +
                                 ", the next in its row of docs/human-formats.md used");
  std::string missing;
  for (int j = 0; j < kHumanJoints; ++j)
    if (!rec.has[static_cast<size_t>(j)]) missing += (missing.empty() ? "" : ", ") + std::string(jointName(j));
  if (!missing.empty()) rec.report.notes.push_back("not in the file's columns: " + missing);
  finish(rec, raw, false);
  return rec;
}

// The header line: the first that is not blank and not a comment.
size_t headerIndex(const std::vector<TextLine>& lines, const std::string& source) {
  for (size_t i = 0; i < lines.size(); ++i)
    if (!isBlank(lines[i].text) && trim(lines[i].text).front() != '#') return i;
  throw InputError(source, 0, "file", "", "the file has no header line");
}

// "# key: value" comments before the header.
std::map<std::string, std::pair<std::string, int>> headerComments(const std::vector<TextLine>& lines, size_t header) {
  std::map<std::string, std::pair<std::string, int>> out;
  for (size_t i = 0; i < header; ++i) {
    std::string_view t = trim(lines[i].text);
    if (t.empty() || t.front() != '#') continue;
    t.remove_prefix(1);
    const size_t colon = t.find(':');
    if (colon == std::string_view::npos) continue;
    out[lower(trim(t.substr(0, colon)))] = {std::string(trim(t.substr(colon + 1))), lines[i].number};
  }
  return out;
}

}  // namespace

HumanRecording readAzureKinect(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options) {
  static const KeypointCsv spec{"Azure Kinect", "timestamp_usec", 1e6, &azureNames(), &azureMap(), "K4ABT_JOINT_"};
  const size_t header = headerIndex(lines, rec.source);
  CsvSettings s;
  s.scale = options.length_scale > 0.0 ? options.length_scale : 0.001;
  s.unit_text = options.length_scale > 0.0 ? "length_scale" : "millimetres";
  return readKeypointCsv(lines, std::move(rec), options, spec, azureConfidence, s, header, {});
}

HumanRecording readZed(const std::vector<TextLine>& lines, HumanRecording rec, const RecordingOptions& options) {
  const size_t header = headerIndex(lines, rec.source);
  const auto comments = headerComments(lines, header);
  // BODY_34 or BODY_38: the `# body_format:` comment, else the header's names.
  int format = 0;
  if (comments.count("body_format")) {
    const auto& [v, l] = comments.at("body_format");
    if (v == "BODY_34") format = 34;
    else if (v == "BODY_38") format = 38;
    else throw InputError(rec.source, l, "body_format", v, "expected BODY_34 or BODY_38 (sl::BODY_FORMAT)");
  } else {
    bool any34 = false, any38 = false;
    const auto& n34 = zed34Names();
    const auto& n38 = zed38Names();
    for (std::string_view field : splitCommas(lines[header].text)) {
      const size_t us = field.rfind('_');
      if (us == std::string_view::npos) continue;
      const std::string joint(field.substr(0, us));
      const bool in34 = std::find(n34.begin(), n34.end(), joint) != n34.end();
      const bool in38 = std::find(n38.begin(), n38.end(), joint) != n38.end();
      any34 = any34 || (in34 && !in38);
      any38 = any38 || (in38 && !in34);
    }
    if (any34 && any38)
      throw InputError(rec.source, lines[header].number, "body_format", "",
                       "the header mixes BODY_34 and BODY_38 keypoint names; one file has one format (say which in a "
                       "`# body_format:` comment)");
    format = any34 ? 34 : 38;  // only names both have: they map the same way
  }
  // Without a `# coordinate_units:` comment, the SDK's default (InitParameters::coordinate_units: MILLIMETER).
  CsvSettings s;
  s.scale = 0.001;
  s.unit_text = "millimetres (no # coordinate_units comment: the ZED SDK's default)";
  if (comments.count("coordinate_units")) {
    const auto& [v, l] = comments.at("coordinate_units");
    static const std::pair<const char*, double> units[] = {
        {"MILLIMETER", 0.001}, {"CENTIMETER", 0.01}, {"METER", 1.0}, {"INCH", 0.0254}, {"FOOT", 0.3048}};
    bool ok = false;
    for (const auto& [name, m] : units)
      if (v == name) {
        s.scale = m;
        ok = true;
      }
    if (!ok) throw InputError(rec.source, l, "coordinate_units", v, "expected MILLIMETER, CENTIMETER, METER, INCH or FOOT (sl::UNIT)");
    s.unit_field = "coordinate_units";
    s.unit_line = l;
    s.unit_text = v;
  }
  if (comments.count("coordinate_system")) {
    const auto& [v, l] = comments.at("coordinate_system");
    if (v == "LEFT_HANDED_Y_UP" || v == "LEFT_HANDED_Z_UP")
      throw InputError(rec.source, l, "coordinate_system", v,
                       "a left-handed frame: riskspace places right-handed sensor frames; record with IMAGE, "
                       "RIGHT_HANDED_Y_UP, RIGHT_HANDED_Z_UP or RIGHT_HANDED_Z_UP_X_FWD");
    if (v != "IMAGE" && v != "RIGHT_HANDED_Y_UP" && v != "RIGHT_HANDED_Z_UP" && v != "RIGHT_HANDED_Z_UP_X_FWD")
      throw InputError(rec.source, l, "coordinate_system", v,
                       "expected IMAGE, RIGHT_HANDED_Y_UP, RIGHT_HANDED_Z_UP or RIGHT_HANDED_Z_UP_X_FWD (sl::COORDINATE_SYSTEM)");
  }
  if (options.length_scale > 0.0) {
    s.scale = options.length_scale;
    s.unit_text = "length_scale";
    s.unit_field = "length_scale";
    s.unit_line = 0;
  }
  static const KeypointCsv spec34{"ZED BODY_34", "timestamp_ns", 1e9, &zed34Names(), &zed34Map(), ""};
  static const KeypointCsv spec38{"ZED BODY_38", "timestamp_ns", 1e9, &zed38Names(), &zed38Map(), ""};
  return readKeypointCsv(lines, std::move(rec), options, format == 34 ? spec34 : spec38, zedConfidence, s, header,
                         format == 34 ? zed38Names() : zed34Names());
}

}  // namespace riskspace::detail
