// Human recordings: BVH motion capture (a joint hierarchy with offsets and channels, then one line of channel
// values a frame) into the canonical skeleton by forward kinematics. docs/human-formats.md describes the
// joint mapping (CMU and the common Mixamo-like skeletons) and the length units.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "human_recording_internal.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace::detail {

using Eigen::Vector3d;

namespace {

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

// A real skeleton nests 5 to 30 joints deep and has at most a few hundred: these bound the recursion and
// the work for hostile files (docs/human-formats.md).
constexpr int kMaxBvhDepth = 256;
constexpr size_t kMaxBvhJoints = 4096;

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
      joint(-1, false, 1);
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

  void joint(int parent, bool end_site, int depth) {
    if (depth > kMaxBvhDepth)
      fail(t_[k_ - 1].line, "HIERARCHY", "", "joints nested more than " + std::to_string(kMaxBvhDepth) + " deep");
    if (joints_.size() >= kMaxBvhJoints)
      fail(t_[k_ - 1].line, "HIERARCHY", "", "more than " + std::to_string(kMaxBvhJoints) + " joints");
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
        joint(self, false, depth + 1);
      } else if (tok.text == "End") {
        if (end_site) fail(tok.line, field, "End", "an End Site has no children");
        joint(self, true, depth + 1);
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

}  // namespace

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
    std::string note =
        "BVH lengths taken as metres (length_scale 1; the rest pose is " + formatFixed(hi - lo, 3) + " units tall";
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

}  // namespace riskspace::detail
