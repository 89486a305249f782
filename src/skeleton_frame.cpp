// The skeleton frame message (docs/skeleton-frame.schema.json): encoding, decoding with its checks, and the
// checks across frames (docs/skeleton-stream.md, "Faults").
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/skeleton_stream.hpp"

namespace riskspace {
namespace {

using nlohmann::json;

constexpr const char* kType = "riskspace.skeleton";
constexpr int kVersion = 1;
constexpr const char* kTopFields = "type, version, body_id, frame, sensor_time, sent_time, joints";

const char* stateName(JointState s) {
  switch (s) {
    case JointState::Tracked: return "tracked";
    case JointState::Inferred: return "inferred";
    case JointState::Missing: break;
  }
  return "missing";
}

bool stateFromName(const std::string& name, JointState& out) {
  if (name == "tracked") out = JointState::Tracked;
  else if (name == "inferred") out = JointState::Inferred;
  else if (name == "missing") out = JointState::Missing;
  else return false;
  return true;
}

// A value as the message had it, for details: its JSON text, shortened.
std::string shown(const json& v) {
  std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string detailText(const std::string& field, const std::string& problem, const std::string& value) {
  std::string d = field.empty() ? problem : field + ": " + problem;
  if (!value.empty()) d += " (value: '" + value + "')";
  return d;
}

// Where in a message a parse error happened: the path of keys and indices to the value being read.
class PathSax : public nlohmann::json_sax<json> {
 public:
  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    value();
    stack_.push_back({false, 0, {}});
    return true;
  }
  bool key(string_t& k) override {
    if (!stack_.empty()) stack_.back().key = k;
    return true;
  }
  bool end_object() override {
    if (!stack_.empty()) stack_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    value();
    stack_.push_back({true, 0, {}});
    return true;
  }
  bool end_array() override {
    if (!stack_.empty()) stack_.pop_back();
    return true;
  }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& e) override {
    failed = true;
    this->position = position;
    this->token = token;
    id = e.id;
    what = e.what();
    for (const Level& l : stack_) {
      if (l.array) {
        path += '[';
        path += std::to_string(l.next);
        path += ']';
      } else if (!l.key.empty()) {
        if (!path.empty()) path += '.';
        path += l.key;
      }
    }
    return false;
  }

  bool failed = false;
  std::size_t position = 0;
  std::string token, what, path;
  int id = 0;

 private:
  struct Level {
    bool array;
    long next;
    std::string key;
  };
  bool value() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().next;
    return true;
  }
  std::vector<Level> stack_;
};

// The fault of a message nlohmann cannot parse, with where it is.
FrameFault parseFault(std::string_view message, std::string* detail) {
  PathSax sax;
  json::sax_parse(message.begin(), message.end(), &sax);
  if (!detail) return sax.id == 406 ? FrameFault::NonFinite : FrameFault::Malformed;
  // The array index counts the values read before the bad one: the bad one is the next.
  const std::string where = sax.path.empty() ? "message" : sax.path;
  if (sax.id == 406) {
    *detail = detailText(where, "a number too large for a double", sax.token);
    return FrameFault::NonFinite;
  }
  std::string problem = "not JSON";
  const std::size_t from = sax.position > 12 ? sax.position - 12 : 0;
  const std::string_view near = message.substr(std::min(from, message.size()), 24);
  if (near.find("NaN") != std::string_view::npos || near.find("Infinity") != std::string_view::npos)
    problem += " (NaN and Infinity are not JSON numbers: send the joint with state \"missing\")";
  std::string what = sax.what;
  if (const auto colon = what.find("] "); colon != std::string::npos) what = what.substr(colon + 2);
  *detail = detailText(where, problem + ": " + what, "");
  return FrameFault::Malformed;
}

struct Reader {
  std::string* detail;
  FrameFault fail(FrameFault f, const std::string& field, const std::string& problem, const std::string& value) {
    if (detail) *detail = detailText(field, problem, value);
    return f;
  }
};

// A message nests 3 deep ({"joints": {"head": {"p": [...]}}}). nlohmann parses any depth, but prints a value
// (shown()) recursively: a 20 KB message of '[' overflowed the stack (fuzz_skeleton_frame). Where the nesting
// passes kMaxNesting (a byte offset), or npos; a linear scan, strings skipped.
constexpr int kMaxNesting = 32;
std::size_t tooDeep(std::string_view m) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const char c = m[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string_view::npos;
}

// An integer as JSON Schema has it (a number with no fraction), within long.
bool integerValue(const json& v, long& out) {
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<long>::max())) return false;
    out = static_cast<long>(u);
    return true;
  }
  if (v.is_number_integer()) {
    out = v.get<long>();
    return true;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::floor(d) != d || std::fabs(d) >= 9.2e18) return false;
    out = static_cast<long>(d);
    return true;
  }
  return false;
}

}  // namespace

std::string encodeSkeletonFrame(const SkeletonFrame& f) {
  const char* source = "skeleton frame";
  if (!std::isfinite(f.sensor_time))
    throw InputError(source, 0, "sensor_time", formatNumber(f.sensor_time), "must be finite");
  if (!std::isnan(f.sent_time) && !std::isfinite(f.sent_time))
    throw InputError(source, 0, "sent_time", formatNumber(f.sent_time), "must be finite (NaN: not sent)");
  if (f.frame < 0) throw InputError(source, 0, "frame", std::to_string(f.frame), "must be >= 0");
  nlohmann::ordered_json j;
  j["type"] = kType;
  j["version"] = kVersion;
  j["body_id"] = f.body_id;
  j["frame"] = f.frame;
  j["sensor_time"] = f.sensor_time;
  if (std::isfinite(f.sent_time)) j["sent_time"] = f.sent_time;
  nlohmann::ordered_json joints = nlohmann::ordered_json::object();
  for (int i = 0; i < kHumanJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (f.state[k] == JointState::Missing) continue;
    const Eigen::Vector3d& p = f.position[k];
    const char* name = humanJointName(static_cast<HumanJoint>(i));
    if (!p.allFinite())
      throw InputError(source, 0, std::string("joints.") + name + ".p", formatVector(p, 6),
                       "a joint that is not missing must have a finite position");
    joints[name] = {{"p", {p.x(), p.y(), p.z()}}, {"state", stateName(f.state[k])}};
  }
  j["joints"] = std::move(joints);
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

FrameFault decodeSkeletonFrame(std::string_view message, SkeletonFrame& out, std::string* detail) {
  Reader r{detail};
  if (const std::size_t at = tooDeep(message); at != std::string_view::npos)
    return r.fail(FrameFault::Malformed, "message",
                  "nested more than " + std::to_string(kMaxNesting) + " deep (at byte " + std::to_string(at) + ")", "");
  json j;
  try {
    j = json::parse(message.begin(), message.end());
  } catch (const json::exception&) {
    return parseFault(message, detail);
  }
  if (!j.is_object()) return r.fail(FrameFault::Malformed, "message", "not a JSON object", shown(j));

  const auto type = j.find("type");
  if (type == j.end()) return r.fail(FrameFault::WrongType, "type", "missing: not a riskspace.skeleton message", "");
  if (!type->is_string() || type->get<std::string>() != kType)
    return r.fail(FrameFault::WrongType, "type", std::string("expected \"") + kType + "\"", shown(*type));
  const auto version = j.find("version");
  if (version == j.end()) return r.fail(FrameFault::WrongType, "version", "missing (expected 1)", "");
  long v = 0;
  if (!integerValue(*version, v) || v != kVersion)
    return r.fail(FrameFault::WrongType, "version", "expected 1 (a version this program does not read)", shown(*version));

  for (const auto& [key, value] : j.items()) {
    if (key == "type" || key == "version" || key == "body_id" || key == "frame" || key == "sensor_time" ||
        key == "sent_time" || key == "joints")
      continue;
    return r.fail(FrameFault::Malformed, key, std::string("unknown field (expected ") + kTopFields + ")", shown(value));
  }

  auto requireInteger = [&](const char* field, long& dst, long minimum) -> FrameFault {
    const auto it = j.find(field);
    if (it == j.end()) return r.fail(FrameFault::Malformed, field, "missing", "");
    if (!integerValue(*it, dst)) return r.fail(FrameFault::Malformed, field, "not an integer (64-bit)", shown(*it));
    if (dst < minimum) return r.fail(FrameFault::Malformed, field, "must be >= " + std::to_string(minimum), shown(*it));
    return FrameFault::None;
  };
  auto number = [&](const json& value, const std::string& field, double& dst) -> FrameFault {
    if (!value.is_number()) return r.fail(FrameFault::Malformed, field, "not a number", shown(value));
    dst = value.get<double>();
    if (!std::isfinite(dst)) return r.fail(FrameFault::NonFinite, field, "not finite", shown(value));
    return FrameFault::None;
  };

  if (const FrameFault f = requireInteger("body_id", out.body_id, std::numeric_limits<long>::min()); f != FrameFault::None) return f;
  if (const FrameFault f = requireInteger("frame", out.frame, 0); f != FrameFault::None) return f;
  const auto st = j.find("sensor_time");
  if (st == j.end()) return r.fail(FrameFault::Malformed, "sensor_time", "missing", "");
  if (const FrameFault f = number(*st, "sensor_time", out.sensor_time); f != FrameFault::None) return f;
  out.sent_time = std::numeric_limits<double>::quiet_NaN();
  if (const auto sent = j.find("sent_time"); sent != j.end())
    if (const FrameFault f = number(*sent, "sent_time", out.sent_time); f != FrameFault::None) return f;

  const auto joints = j.find("joints");
  if (joints == j.end()) return r.fail(FrameFault::Malformed, "joints", "missing", "");
  if (!joints->is_object()) return r.fail(FrameFault::Malformed, "joints", "not an object (joint name: {p, state})", shown(*joints));
  out.position.fill(Eigen::Vector3d::Zero());
  out.state.fill(JointState::Missing);
  for (const auto& [name, joint] : joints->items()) {
    const std::string field = "joints." + name;
    const HumanJoint hj = humanJointFromName(name);
    if (hj == HumanJoint::Count)
      return r.fail(FrameFault::UnknownJoint, field,
                    "not a joint of the canonical skeleton (docs/human-formats.md: head, neck, ..., foot_right)", name);
    if (!joint.is_object()) return r.fail(FrameFault::Malformed, field, "not an object ({\"p\": [x, y, z], \"state\": ...})", shown(joint));
    for (const auto& [key, value] : joint.items())
      if (key != "p" && key != "state") return r.fail(FrameFault::Malformed, field + "." + key, "unknown field (expected p, state)", shown(value));
    const auto state = joint.find("state");
    if (state == joint.end()) return r.fail(FrameFault::Malformed, field + ".state", "missing (tracked, inferred or missing)", "");
    JointState s = JointState::Missing;
    if (!state->is_string() || !stateFromName(state->get<std::string>(), s))
      return r.fail(FrameFault::Malformed, field + ".state", "expected tracked, inferred or missing", shown(*state));
    const auto p = joint.find("p");
    if (p == joint.end()) {
      if (s != JointState::Missing) return r.fail(FrameFault::Malformed, field + ".p", "missing (required unless the state is missing)", "");
      continue;
    }
    if (!p->is_array() || p->size() != 3)
      return r.fail(FrameFault::Malformed, field + ".p", "expected an array of 3 numbers [x, y, z] in metres", shown(*p));
    Eigen::Vector3d pos;
    for (int c = 0; c < 3; ++c)
      if (const FrameFault f = number((*p)[static_cast<std::size_t>(c)], field + ".p[" + std::to_string(c) + "]", pos[c]); f != FrameFault::None)
        return f;
    const auto k = static_cast<std::size_t>(hj);
    out.state[k] = s;
    out.position[k] = s == JointState::Missing ? Eigen::Vector3d::Zero() : pos;
  }
  return FrameFault::None;
}

SkeletonFrameValidator::SkeletonFrameValidator(SkeletonStreamOptions options) : options_(options) {
  const char* source = "skeleton stream options";
  if (!(options_.max_joint_jump_m > 0))
    throw InputError(source, 0, "max_joint_jump_m", formatNumber(options_.max_joint_jump_m), "must be > 0 (infinity: no jump check)");
  if (options_.restart_after < 1)
    throw InputError(source, 0, "restart_after", std::to_string(options_.restart_after), "must be >= 1");
  if (!(options_.receive_poll_s > 0 && options_.receive_poll_s <= 1))
    throw InputError(source, 0, "receive_poll_s", formatNumber(options_.receive_poll_s), "must be in (0, 1] s");
  if (options_.max_message_bytes < 1)
    throw InputError(source, 0, "max_message_bytes", std::to_string(options_.max_message_bytes), "must be >= 1");
  if (!(options_.latency_window_s > 0))
    throw InputError(source, 0, "latency_window_s", formatNumber(options_.latency_window_s), "must be > 0");
  last_position_.fill(Eigen::Vector3d::Zero());
  last_state_.fill(JointState::Missing);
}

void SkeletonFrameValidator::reset() noexcept {
  have_last_ = false;
  out_of_order_run_ = 0;
  dropped_ = 0;
  restarted_ = false;
}

FrameFault SkeletonFrameValidator::check(SkeletonFrame& f) noexcept {
  dropped_ = 0;
  restarted_ = false;
  if (!std::isfinite(f.sensor_time) || (!std::isnan(f.sent_time) && !std::isfinite(f.sent_time))) return FrameFault::NonFinite;
  for (std::size_t k = 0; k < static_cast<std::size_t>(kHumanJoints); ++k)
    if (f.state[k] != JointState::Missing && !f.position[k].allFinite()) return FrameFault::NonFinite;
  if (have_last_ && (f.frame <= last_frame_ || !(f.sensor_time > last_time_))) {
    if (++out_of_order_run_ < options_.restart_after) return FrameFault::OutOfOrder;
    have_last_ = false;  // that many in a row: the publisher started again
    restarted_ = true;
    ++restarts_;
  }
  out_of_order_run_ = 0;
  if (have_last_ && f.body_id == last_body_ && std::isfinite(options_.max_joint_jump_m)) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(kHumanJoints); ++k) {
      if (f.state[k] == JointState::Missing || last_state_[k] == JointState::Missing) continue;
      if ((f.position[k] - last_position_[k]).norm() > options_.max_joint_jump_m) {
        f.state[k] = JointState::Missing;
        f.position[k].setZero();
        ++dropped_;
      }
    }
  }
  have_last_ = true;
  last_body_ = f.body_id;
  last_frame_ = f.frame;
  last_time_ = f.sensor_time;
  last_position_ = f.position;
  last_state_ = f.state;
  return dropped_ > 0 ? FrameFault::Jump : FrameFault::None;
}

}  // namespace riskspace
