// Live skeleton frames (include/riskspace/skeleton_stream.hpp, docs/skeleton-stream.md): the message and its
// schema, each fault from a hostile message, a fuzz of mutated messages, the checks across frames, and the
// ZeroMQ loopback (a recording streamed and received as it is, conflation, hostile bytes on the wire, latest()
// consistent under concurrency and allocation-free), and a tracker written from the documented Python recipe.
// Network: 127.0.0.1 only, ports chosen by the system; every wait has a deadline.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "cli_support.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/skeleton_stream.hpp"
#include "test_options.hpp"

namespace riskspace {
namespace {

using Eigen::Vector3d;
using nlohmann::json;

const std::string kSource = RISKSPACE_SOURCE_DIR;
const std::string kRecording = kSource + "/data/humans/kinect2_reach_toward_sensor.csv";
constexpr std::size_t kJ = static_cast<std::size_t>(kHumanJoints);
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The first fenced block of `lang` in a Markdown file.
std::string fencedBlock(const std::string& doc, const std::string& lang) {
  const std::string open = "```" + lang + "\n";
  const std::size_t a = doc.find(open);
  if (a == std::string::npos) return {};
  const std::size_t b = doc.find("\n```", a + open.size());
  return doc.substr(a + open.size(), b - a - open.size() + 1);
}

std::size_t idx(HumanJoint j) { return static_cast<std::size_t>(j); }

// Waits up to `timeout_s` for pred(); true if it held.
template <class Pred>
bool waitFor(Pred pred, double timeout_s) {
  const double end = monotonicSeconds() + timeout_s;
  while (!pred()) {
    if (monotonicSeconds() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

SkeletonFrame randomFrame(std::mt19937_64& rng, long frame, double time) {
  std::uniform_real_distribution<double> pos(-3.0, 3.0);
  std::uniform_int_distribution<int> st(0, 2);
  SkeletonFrame f;
  f.body_id = static_cast<long>(rng() >> 1) * (rng() % 2 ? 1 : -1);
  f.frame = frame;
  f.sensor_time = time;
  f.sent_time = rng() % 2 ? time + 1e-3 * pos(rng) : std::numeric_limits<double>::quiet_NaN();
  for (std::size_t j = 0; j < kJ; ++j) {
    f.state[j] = static_cast<JointState>(st(rng));
    f.position[j] = f.state[j] == JointState::Missing ? Vector3d::Zero() : Vector3d(pos(rng), pos(rng), pos(rng));
  }
  return f;
}

void expectSameFrame(const SkeletonFrame& a, const SkeletonFrame& b) {
  EXPECT_EQ(a.body_id, b.body_id);
  EXPECT_EQ(a.frame, b.frame);
  EXPECT_EQ(a.sensor_time, b.sensor_time);
  EXPECT_TRUE(a.sent_time == b.sent_time || (std::isnan(a.sent_time) && std::isnan(b.sent_time)));
  for (std::size_t j = 0; j < kJ; ++j) {
    EXPECT_EQ(a.state[j], b.state[j]) << humanJointName(static_cast<HumanJoint>(j));
    EXPECT_EQ(a.position[j], b.position[j]) << humanJointName(static_cast<HumanJoint>(j));
  }
}

// Every accepted frame: finite where it matters, zero where missing.
void expectSaneAccepted(const SkeletonFrame& f) {
  EXPECT_TRUE(std::isfinite(f.sensor_time));
  EXPECT_GE(f.frame, 0);
  for (std::size_t j = 0; j < kJ; ++j) {
    if (f.state[j] == JointState::Missing) {
      EXPECT_EQ(f.position[j], Vector3d::Zero());
    } else {
      EXPECT_TRUE(f.position[j].allFinite()) << humanJointName(static_cast<HumanJoint>(j));
    }
  }
}

// A valid message with an elbow whose p, state or the whole joint can be replaced by text.
std::string messageWith(const std::string& elbow_left, const std::string& top = "") {
  return R"({"type":"riskspace.skeleton","version":1,"body_id":3,"frame":7,"sensor_time":1.5,)" + top +
         R"("joints":{"pelvis":{"p":[0,0,2],"state":"tracked"},"elbow_left":)" + elbow_left + "}}";
}

// ---- the message ----

TEST(SkeletonFrame, EncodeDecodeRoundTripIsExact) {
  std::mt19937_64 rng(test::seed());
  const int n = test::samples(300);
  for (int i = 0; i < n; ++i) {
    const SkeletonFrame f = randomFrame(rng, i, 1e3 * std::generate_canonical<double, 53>(rng));
    const std::string text = encodeSkeletonFrame(f);
    SkeletonFrame g;
    g.arrival_time = 42.0;
    g.sequence = 9;
    std::string detail;
    ASSERT_EQ(decodeSkeletonFrame(text, g, &detail), FrameFault::None) << detail << "\n" << text;
    expectSameFrame(f, g);
    EXPECT_EQ(g.arrival_time, 42.0);  // the subscriber's fields are left alone
    EXPECT_EQ(g.sequence, 9u);
    EXPECT_EQ(encodeSkeletonFrame(g), text);
    // Missing joints are left out, the others all there.
    const json j = json::parse(text);
    for (std::size_t k = 0; k < kJ; ++k)
      EXPECT_EQ(j["joints"].contains(humanJointName(static_cast<HumanJoint>(k))), f.state[k] != JointState::Missing);
    EXPECT_EQ(j.contains("sent_time"), !std::isnan(f.sent_time));
  }
}

TEST(SkeletonFrame, TheDocumentedExampleDecodesAsShown) {
  const std::string doc = slurp(kSource + "/docs/skeleton-stream.md");
  const std::string example = fencedBlock(doc, "json");
  ASSERT_FALSE(example.empty()) << "no json block in docs/skeleton-stream.md";
  SkeletonFrame f;
  std::string detail;
  ASSERT_EQ(decodeSkeletonFrame(example, f, &detail), FrameFault::None) << detail;
  EXPECT_EQ(f.body_id, 0);
  EXPECT_EQ(f.frame, 123);
  EXPECT_EQ(f.sensor_time, 12.345);
  EXPECT_EQ(f.sent_time, 12.351);
  EXPECT_EQ(f.position[idx(HumanJoint::Pelvis)], Vector3d(0.02, -0.31, 2.10));
  EXPECT_EQ(f.state[idx(HumanJoint::Pelvis)], JointState::Tracked);
  EXPECT_EQ(f.position[idx(HumanJoint::ElbowLeft)], Vector3d(-0.25, -0.05, 1.95));
  EXPECT_EQ(f.state[idx(HumanJoint::WristLeft)], JointState::Inferred);
  EXPECT_EQ(f.position[idx(HumanJoint::WristLeft)], Vector3d(-0.31, -0.22, 1.80));
  EXPECT_EQ(f.state[idx(HumanJoint::HandLeft)], JointState::Missing);
  int listed = 0;
  for (std::size_t j = 0; j < kJ; ++j) listed += f.state[j] != JointState::Missing;
  EXPECT_EQ(listed, 3);  // every joint not listed is missing
}

TEST(SkeletonFrame, HandWrittenMessages) {
  SkeletonFrame f;
  std::string detail;
  // The fewest fields: no sent_time, no joints at all.
  ASSERT_EQ(decodeSkeletonFrame(R"({"type":"riskspace.skeleton","version":1,"body_id":-5,"frame":0,"sensor_time":0,"joints":{}})", f, &detail),
            FrameFault::None)
      << detail;
  EXPECT_EQ(f.body_id, -5);
  EXPECT_EQ(f.frame, 0);
  EXPECT_TRUE(std::isnan(f.sent_time));
  for (std::size_t j = 0; j < kJ; ++j) EXPECT_EQ(f.state[j], JointState::Missing);
  // A missing joint with a p: checked, then ignored (zero); integers with a zero fraction; whitespace.
  ASSERT_EQ(decodeSkeletonFrame(" {\"joints\": {\"head\": {\"state\": \"missing\", \"p\": [1, 2, 3]},\n"
                                "  \"neck\": {\"p\": [1e-3, -2.5E+1, 0], \"state\": \"inferred\"}},\n"
                                " \"frame\": 7.0, \"version\": 1.0, \"sensor_time\": 3, \"body_id\": 9223372036854775807,"
                                " \"type\": \"riskspace.skeleton\", \"sent_time\": -1.25} ",
                                f, &detail),
            FrameFault::None)
      << detail;
  EXPECT_EQ(f.frame, 7);
  EXPECT_EQ(f.body_id, std::numeric_limits<long>::max());
  EXPECT_EQ(f.sent_time, -1.25);
  EXPECT_EQ(f.state[idx(HumanJoint::Head)], JointState::Missing);
  EXPECT_EQ(f.position[idx(HumanJoint::Head)], Vector3d::Zero());
  EXPECT_EQ(f.state[idx(HumanJoint::Neck)], JointState::Inferred);
  EXPECT_EQ(f.position[idx(HumanJoint::Neck)], Vector3d(1e-3, -25.0, 0.0));
  // A field written twice counts with its last value; joints are looked at in the order of their names.
  ASSERT_EQ(decodeSkeletonFrame(R"({"type":"riskspace.skeleton","version":1,"body_id":1,"frame":1,"frame":2,"sensor_time":0,"joints":{}})", f, &detail),
            FrameFault::None);
  EXPECT_EQ(f.frame, 2);
  EXPECT_EQ(decodeSkeletonFrame(R"({"type":"riskspace.skeleton","version":1,"body_id":1,"frame":1,"sensor_time":0,)"
                                R"("joints":{"zzz":{"state":"missing"},"ankle_left":{"p":[1,2],"state":"tracked"}}})",
                                f, &detail),
            FrameFault::Malformed);
  EXPECT_EQ(detail.rfind("joints.ankle_left.p: ", 0), 0u) << detail;
  // A decode fills every joint afresh: what the last frame had is gone.
  ASSERT_EQ(decodeSkeletonFrame(messageWith(R"({"p":[0.1,0.2,0.3],"state":"tracked"})"), f, &detail), FrameFault::None);
  EXPECT_EQ(f.state[idx(HumanJoint::Neck)], JointState::Missing);
  EXPECT_EQ(f.position[idx(HumanJoint::ElbowLeft)], Vector3d(0.1, 0.2, 0.3));
}

struct Hostile {
  std::string message;
  FrameFault fault;
  std::string detail;  // a part of the detail (the field, the value)
};

std::vector<Hostile> hostileMessages() {
  const std::string ok_top = R"({"type":"riskspace.skeleton","version":1,"body_id":3,"frame":7,"sensor_time":1.5,"joints":{}})";
  auto without = [&](const std::string& field) {
    json j = json::parse(ok_top);
    j.erase(field);
    return j.dump();
  };
  auto with = [&](const std::string& field, const std::string& value) {
    json j = json::parse(ok_top);
    j[field] = json::parse(value);
    return j.dump();
  };
  return {
      {"", FrameFault::Malformed, "not JSON"},
      {"{", FrameFault::Malformed, "not JSON"},
      {"hello", FrameFault::Malformed, "not JSON"},
      {std::string("\xff\xfe\x00\x01", 4), FrameFault::Malformed, "not JSON"},
      {ok_top + "x", FrameFault::Malformed, "not JSON"},
      {"[1,2,3]", FrameFault::Malformed, "not a JSON object"},
      {"42", FrameFault::Malformed, "not a JSON object"},
      {"\"riskspace.skeleton\"", FrameFault::Malformed, "not a JSON object"},
      {messageWith(R"({"p":[0.1,NaN,0.3],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p[1]: not JSON (NaN"},
      {messageWith(R"({"p":[0.1,0.2,Infinity],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p[2]"},
      {messageWith(R"({"p":[1e400,0.2,0.3],"state":"tracked"})"), FrameFault::NonFinite, "joints.elbow_left.p[0]: a number too large for a double (value: '1e400')"},
      {messageWith(R"({"p":[0.1,-1e400,0.3],"state":"tracked"})"), FrameFault::NonFinite, "joints.elbow_left.p[1]"},
      {R"({"type":"riskspace.skeleton","version":1,"body_id":3,"frame":7,"sensor_time":-2e999,"joints":{}})", FrameFault::NonFinite, "sensor_time"},
      {messageWith(R"({"p":[0.1,0.2,"0.3"],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p[2]: not a number (value: '\"0.3\"')"},
      {messageWith(R"({"p":[0.1,null,0.3],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p[1]: not a number"},
      {messageWith(R"({"p":[0.1,0.2],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p: expected an array of 3 numbers"},
      {messageWith(R"({"p":[0.1,0.2,0.3,0.4],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p"},
      {messageWith(R"({"p":{"x":0.1},"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p"},
      {messageWith(R"({"p":[0.1,[0.2],0.3],"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p[1]"},
      {messageWith(R"({"state":"tracked"})"), FrameFault::Malformed, "joints.elbow_left.p: missing"},
      {messageWith(R"({"p":[0.1,0.2,0.3]})"), FrameFault::Malformed, "joints.elbow_left.state: missing"},
      {messageWith(R"({"p":[0.1,0.2,0.3],"state":"TRACKED"})"), FrameFault::Malformed, "joints.elbow_left.state"},
      {messageWith(R"({"p":[0.1,0.2,0.3],"state":2})"), FrameFault::Malformed, "joints.elbow_left.state"},
      {messageWith(R"({"p":[0.1,0.2,0.3],"state":"tracked","confidence":0.9})"), FrameFault::Malformed, "joints.elbow_left.confidence: unknown field"},
      {messageWith(R"({"p":[0.1,0.2,"x"],"state":"missing"})"), FrameFault::Malformed, "joints.elbow_left.p[2]"},
      {messageWith("[0.1,0.2,0.3]"), FrameFault::Malformed, "joints.elbow_left: not an object"},
      {R"({"type":"riskspace.skeleton","version":1,"body_id":3,"frame":7,"sensor_time":1.5,"joints":{"SpineBase":{"p":[0,0,2],"state":"tracked"}}})",
       FrameFault::UnknownJoint, "joints.SpineBase: not a joint of the canonical skeleton"},
      {R"({"type":"riskspace.skeleton","version":1,"body_id":3,"frame":7,"sensor_time":1.5,"joints":{"Elbow_Left":{"p":[0,0,2],"state":"tracked"}}})",
       FrameFault::UnknownJoint, "'Elbow_Left'"},
      {with("joints", "[]"), FrameFault::Malformed, "joints: not an object"},
      {with("joints", "null"), FrameFault::Malformed, "joints: not an object"},
      {with("type", "\"riskspace.robot\""), FrameFault::WrongType, "type: expected \"riskspace.skeleton\""},
      {with("type", "7"), FrameFault::WrongType, "type"},
      {without("type"), FrameFault::WrongType, "type: missing"},
      {R"({"hello":"world"})", FrameFault::WrongType, "type: missing"},
      {with("version", "2"), FrameFault::WrongType, "version: expected 1"},
      {with("version", "\"1\""), FrameFault::WrongType, "version"},
      {without("version"), FrameFault::WrongType, "version: missing"},
      {with("sensor_tme", "1.5"), FrameFault::Malformed, "sensor_tme: unknown field"},
      {without("sensor_time"), FrameFault::Malformed, "sensor_time: missing"},
      {without("frame"), FrameFault::Malformed, "frame: missing"},
      {without("body_id"), FrameFault::Malformed, "body_id: missing"},
      {without("joints"), FrameFault::Malformed, "joints: missing"},
      {with("sensor_time", "\"12.3\""), FrameFault::Malformed, "sensor_time: not a number"},
      {with("sensor_time", "null"), FrameFault::Malformed, "sensor_time: not a number"},
      {with("sent_time", "true"), FrameFault::Malformed, "sent_time: not a number"},
      {with("frame", "-1"), FrameFault::Malformed, "frame: must be >= 0"},
      {with("frame", "1.5"), FrameFault::Malformed, "frame: not an integer"},
      {with("frame", "\"3\""), FrameFault::Malformed, "frame: not an integer"},
      {with("body_id", "18446744073709551615"), FrameFault::Malformed, "body_id: not an integer"},
      {with("body_id", "1e19"), FrameFault::Malformed, "body_id: not an integer"},
  };
}

TEST(SkeletonFrame, EachFaultFromAHostileMessageIsNamed) {
  for (const Hostile& h : hostileMessages()) {
    SkeletonFrame f;
    std::string detail;
    FrameFault got = FrameFault::None;
    EXPECT_NO_THROW(got = decodeSkeletonFrame(h.message, f, &detail)) << h.message;
    EXPECT_EQ(frameFaultName(got), std::string(frameFaultName(h.fault))) << h.message << "\n" << detail;
    EXPECT_NE(detail.find(h.detail), std::string::npos) << h.message << "\n  detail: " << detail << "\n  expected: " << h.detail;
    EXPECT_EQ(decodeSkeletonFrame(h.message, f), got);  // the same without a detail
  }
}

TEST(SkeletonFrame, EncodeRefusesWhatCannotBeSent) {
  SkeletonFrame f;
  f.frame = 1;
  f.state[idx(HumanJoint::HandLeft)] = JointState::Tracked;
  f.position[idx(HumanJoint::HandLeft)] = Vector3d(0.1, std::nan(""), 0.2);
  try {
    encodeSkeletonFrame(f);
    ADD_FAILURE() << "a NaN position was encoded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "joints.hand_left.p");
  }
  f.state[idx(HumanJoint::HandLeft)] = JointState::Missing;  // a missing joint's position is not sent
  SkeletonFrame g;
  ASSERT_EQ(decodeSkeletonFrame(encodeSkeletonFrame(f), g), FrameFault::None);
  EXPECT_EQ(g.state[idx(HumanJoint::HandLeft)], JointState::Missing);
  f.sensor_time = kInf;
  EXPECT_THROW(encodeSkeletonFrame(f), InputError);
  f.sensor_time = 0.0;
  f.frame = -1;
  EXPECT_THROW(encodeSkeletonFrame(f), InputError);
}

// ---- the checks across frames ----

SkeletonFrame frameAt(long frame, double time, const Vector3d& hand, long body = 0) {
  SkeletonFrame f;
  f.body_id = body;
  f.frame = frame;
  f.sensor_time = time;
  f.state[idx(HumanJoint::Pelvis)] = JointState::Tracked;
  f.position[idx(HumanJoint::Pelvis)] = Vector3d(0, 0, 2);
  f.state[idx(HumanJoint::HandRight)] = JointState::Tracked;
  f.position[idx(HumanJoint::HandRight)] = hand;
  return f;
}

TEST(SkeletonFrameValidator, OutOfOrderFramesAreDropped) {
  SkeletonFrameValidator v;
  const Vector3d h(0.3, 0, 1.5);
  SkeletonFrame f = frameAt(10, 1.0, h);
  EXPECT_EQ(v.check(f), FrameFault::None);
  f = frameAt(10, 1.1, h);  // the same frame number
  EXPECT_EQ(v.check(f), FrameFault::OutOfOrder);
  f = frameAt(9, 1.2, h);  // an older one
  EXPECT_EQ(v.check(f), FrameFault::OutOfOrder);
  f = frameAt(11, 1.0, h);  // the same sensor time
  EXPECT_EQ(v.check(f), FrameFault::OutOfOrder);
  f = frameAt(12, 0.9, h);  // an earlier one
  EXPECT_EQ(v.check(f), FrameFault::OutOfOrder);
  f = frameAt(11, 1.01, h);  // rejected frames moved nothing: 11 is after 10
  EXPECT_EQ(v.check(f), FrameFault::None);
  EXPECT_EQ(v.restarts(), 0);
  v.reset();
  f = frameAt(1, 0.5, h);  // after reset(), anything goes
  EXPECT_EQ(v.check(f), FrameFault::None);
}

TEST(SkeletonFrameValidator, APublisherThatStartedAgainIsTakenAfterARun) {
  SkeletonStreamOptions o;
  o.restart_after = 3;
  SkeletonFrameValidator v(o);
  const Vector3d h(0.3, 0, 1.5);
  SkeletonFrame f = frameAt(500, 100.0, h);
  EXPECT_EQ(v.check(f), FrameFault::None);
  f = frameAt(0, 1.0, h);
  EXPECT_EQ(v.check(f), FrameFault::OutOfOrder);
  f = frameAt(501, 100.1, h);  // an in-order frame ends the run
  EXPECT_EQ(v.check(f), FrameFault::None);
  for (long k = 0; k < 2; ++k) {
    f = frameAt(k, 1.0 + 0.1 * static_cast<double>(k), h);
    EXPECT_EQ(v.check(f), FrameFault::OutOfOrder) << k;
    EXPECT_FALSE(v.restarted());
  }
  f = frameAt(2, 1.2, Vector3d(0.3, 0, 3.5));  // the third in a row: a restart, with no jump check across it
  EXPECT_EQ(v.check(f), FrameFault::None);
  EXPECT_TRUE(v.restarted());
  EXPECT_EQ(v.restarts(), 1);
  EXPECT_EQ(f.state[idx(HumanJoint::HandRight)], JointState::Tracked);
  f = frameAt(3, 1.3, Vector3d(0.3, 0, 3.5));
  EXPECT_EQ(v.check(f), FrameFault::None);
  EXPECT_FALSE(v.restarted());
  f = frameAt(500, 1.2, h);  // now frame 500 is the past's: later than 3, but not in time
  EXPECT_EQ(v.check(f), FrameFault::OutOfOrder);
}

TEST(SkeletonFrameValidator, AJointThatJumpsIsMadeMissingForOneFrame) {
  SkeletonFrameValidator v;  // 1 m
  const std::size_t hand = idx(HumanJoint::HandRight), pelvis = idx(HumanJoint::Pelvis);
  SkeletonFrame f = frameAt(0, 0.0, Vector3d(0.3, 0, 1.5));
  EXPECT_EQ(v.check(f), FrameFault::None);
  f = frameAt(1, 0.033, Vector3d(0.3, 0, 1.5 - 1.2));  // 1.2 m in one frame: a spike
  f.position[pelvis] = Vector3d(0, 0, 2.6);            // 0.6 m: kept
  EXPECT_EQ(v.check(f), FrameFault::Jump);
  EXPECT_EQ(v.droppedJoints(), 1);
  EXPECT_EQ(f.state[hand], JointState::Missing);
  EXPECT_EQ(f.position[hand], Vector3d::Zero());
  EXPECT_EQ(f.state[pelvis], JointState::Tracked);
  EXPECT_EQ(f.position[pelvis], Vector3d(0, 0, 2.6));
  f = frameAt(2, 0.066, Vector3d(0.3, 0, 1.5 - 1.2));  // the hand is missing in the reference: taken
  EXPECT_EQ(v.check(f), FrameFault::None);
  EXPECT_EQ(f.state[hand], JointState::Tracked);
  f = frameAt(3, 0.1, Vector3d(0.3, 0, 0.3 + 1.0));  // exactly 1 m: not more than 1 m
  EXPECT_EQ(v.check(f), FrameFault::None);
  f = frameAt(4, 0.133, Vector3d(0.3, 0, 1.3 + 1.001));
  f.state[hand] = JointState::Inferred;  // inferred joints are checked too
  EXPECT_EQ(v.check(f), FrameFault::Jump);
  f = frameAt(5, 0.166, Vector3d(0.3, 0, 1.3 - 1.5), 7);  // another body: another person, no jump check
  EXPECT_EQ(v.check(f), FrameFault::None);
  EXPECT_EQ(f.state[hand], JointState::Tracked);
  f = frameAt(6, 0.2, Vector3d(0.3, 0, 1.3 + 5), 7);
  f.state[hand] = JointState::Missing;  // a missing joint is not checked
  f.position[hand].setZero();
  EXPECT_EQ(v.check(f), FrameFault::None);

  SkeletonStreamOptions off;
  off.max_joint_jump_m = kInf;
  SkeletonFrameValidator no_jumps(off);
  f = frameAt(0, 0.0, Vector3d(0.3, 0, 1.5));
  EXPECT_EQ(no_jumps.check(f), FrameFault::None);
  f = frameAt(1, 0.1, Vector3d(0.3, 0, 100));
  EXPECT_EQ(no_jumps.check(f), FrameFault::None);
}

TEST(SkeletonFrameValidator, NonFiniteFramesAreDropped) {
  SkeletonFrameValidator v;
  SkeletonFrame f = frameAt(0, 0.0, Vector3d(0.3, std::nan(""), 1.5));
  EXPECT_EQ(v.check(f), FrameFault::NonFinite);
  f = frameAt(0, 0.0, Vector3d(0.3, 0, 1.5));
  f.position[idx(HumanJoint::Head)] = Vector3d::Constant(kInf);  // a missing joint: its position is meaningless
  EXPECT_EQ(v.check(f), FrameFault::None);
  f = frameAt(1, kInf, Vector3d(0.3, 0, 1.5));
  EXPECT_EQ(v.check(f), FrameFault::NonFinite);
  f = frameAt(1, 0.1, Vector3d(0.3, 0, 1.5));
  f.sent_time = -kInf;
  EXPECT_EQ(v.check(f), FrameFault::NonFinite);
}

TEST(SkeletonFrameValidator, OptionsOutOfRangeAreNamed) {
  auto field = [](SkeletonStreamOptions o) -> std::string {
    try {
      SkeletonFrameValidator v(o);
    } catch (const InputError& e) {
      return e.field() + " " + e.value();
    }
    return "accepted";
  };
  SkeletonStreamOptions o;
  o.max_joint_jump_m = 0;
  EXPECT_EQ(field(o), "max_joint_jump_m 0");
  o = {};
  o.max_joint_jump_m = std::nan("");
  EXPECT_EQ(field(o), "max_joint_jump_m nan");
  o = {};
  o.restart_after = 0;
  EXPECT_EQ(field(o), "restart_after 0");
  o = {};
  o.receive_poll_s = 5;
  EXPECT_EQ(field(o), "receive_poll_s 5");
  o = {};
  o.latency_window_s = -1;
  EXPECT_EQ(field(o), "latency_window_s -1");
  EXPECT_EQ(field(SkeletonStreamOptions{}), "accepted");
}

// Mutated and random messages through the decoder and the checks: nothing throws, every accepted frame is
// sane and in order, jumps are gone, and every fault the fuzzer is built to provoke occurs.
TEST(SkeletonFrame, FuzzedMessagesKeepTheInvariants) {
  std::mt19937_64 rng(test::seed() + 1);
  const int n = test::samples(4000);
  const std::vector<std::string> junk = {"NaN", "1e400", "-1e400", "\"x\"", "null", "[]", "{}", "true", "-0", "1e308",
                                         "[1,2]", "\"tracked\"", "99999999999999999999", ",", "}", "\"\\u0000\""};
  SkeletonStreamOptions o;
  o.restart_after = 5;
  SkeletonFrameValidator v(o);
  SkeletonFrameCounts counts;
  bool have_prev = false;
  SkeletonFrame prev;
  long frame = 0;
  double time = 0.0;
  for (int i = 0; i < n; ++i) {
    // A plausible frame: the person drifts, sometimes jumps, sometimes comes back in time.
    frame += 1 + static_cast<long>(rng() % 2);
    time += 0.03;
    if (rng() % 200 == 0) {  // the publisher starts again
      frame = static_cast<long>(rng() % 10);
      time = 0.03 * static_cast<double>(rng() % 10);
    }
    SkeletonFrame base = randomFrame(rng, frame, time);
    base.body_id = rng() % 8 == 0 ? 1 : 0;
    if (rng() % 10 == 0) {
      base.frame -= static_cast<long>(rng() % 5);
      base.sensor_time -= 0.1 * static_cast<double>(rng() % 3);
    }
    if (base.frame < 0) base.frame = 0;
    std::string m = encodeSkeletonFrame(base);
    switch (rng() % 8) {
      case 0: break;  // as it is
      case 1:         // bytes flipped
        for (int k = 0; k < 3; ++k) m[rng() % m.size()] = static_cast<char>(rng() % 256);
        break;
      case 2:  // a number replaced by junk
      {
        std::size_t at = m.find_first_of("0123456789", rng() % m.size());
        if (at == std::string::npos) break;
        std::size_t end = m.find_first_of(",]}", at);
        m.replace(at, end - at, junk[rng() % junk.size()]);
        break;
      }
      case 3: m.resize(rng() % m.size()); break;  // cut
      case 4: {  // a joint renamed
        const std::size_t at = m.find("\"p\"");
        if (at == std::string::npos) break;
        const std::size_t open = m.rfind('"', m.rfind('"', at - 3) - 1);
        m.replace(open + 1, 3, rng() % 2 ? "Spi" : "xyz");
        break;
      }
      case 5: m.replace(m.find("riskspace.skeleton"), 18, "riskspace.skeletoN"); break;
      case 6:  // a field inserted
        m.insert(1, rng() % 2 ? "\"extra\":1," : "\"joints\":{},");
        break;
      case 7: {  // random bytes
        m.assign(rng() % 64, '\0');
        for (char& c : m) c = static_cast<char>(rng() % 256);
        break;
      }
    }
    SkeletonFrame f;
    std::string detail;
    FrameFault fault = FrameFault::None;
    ASSERT_NO_THROW(fault = decodeSkeletonFrame(m, f, &detail)) << m;
    ++counts.received;
    if (fault == FrameFault::None) fault = v.check(f);
    if (fault != FrameFault::None) {
      ++counts.faults[static_cast<std::size_t>(fault)];
      EXPECT_FALSE(detail.empty() && fault != FrameFault::OutOfOrder && fault != FrameFault::Jump) << m;
    }
    if (fault != FrameFault::None && fault != FrameFault::Jump) continue;
    ++counts.accepted;
    expectSaneAccepted(f);
    if (have_prev && !v.restarted()) {
      EXPECT_GT(f.frame, prev.frame);
      EXPECT_GT(f.sensor_time, prev.sensor_time);
      if (f.body_id == prev.body_id)
        for (std::size_t j = 0; j < kJ; ++j)
          if (f.state[j] != JointState::Missing && prev.state[j] != JointState::Missing) {
            EXPECT_LE((f.position[j] - prev.position[j]).norm(), o.max_joint_jump_m);
          }
    }
    prev = f;
    have_prev = true;
  }
  long rejected = 0;
  for (std::size_t k = 1; k < counts.faults.size(); ++k)
    if (static_cast<FrameFault>(k) != FrameFault::Jump) rejected += counts.faults[k];
  EXPECT_EQ(counts.accepted + rejected, counts.received);
  for (FrameFault f : {FrameFault::Malformed, FrameFault::WrongType, FrameFault::UnknownJoint, FrameFault::NonFinite,
                       FrameFault::OutOfOrder, FrameFault::Jump})
    EXPECT_GT(counts.fault(f), 0) << frameFaultName(f) << " never occurred: the fuzzer does not reach it";
  EXPECT_GT(counts.accepted, n / 10);
  EXPECT_GT(v.restarts(), 0);
}

// ---- the schema and the documentation ----

TEST(SkeletonSchema, MatchesTheDecoderAndTheSkeleton) {
  const json s = json::parse(slurp(kSource + "/docs/skeleton-frame.schema.json"));
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(s["type"], "object");
  EXPECT_EQ(s["additionalProperties"], false);
  EXPECT_EQ(s["properties"]["type"]["const"], "riskspace.skeleton");
  EXPECT_EQ(s["properties"]["version"]["const"], 1);
  // Joint names: humanJointName's, in its order.
  const json& names = s["properties"]["joints"]["propertyNames"]["enum"];
  ASSERT_EQ(names.size(), kJ);
  for (std::size_t j = 0; j < kJ; ++j) EXPECT_EQ(names[j], humanJointName(static_cast<HumanJoint>(j)));
  // States: each decodes as the state of that name.
  const json& joint = s["$defs"]["joint"];
  EXPECT_EQ(joint["additionalProperties"], false);
  EXPECT_EQ(joint["required"], json::array({"state"}));
  EXPECT_EQ(joint["then"]["required"], json::array({"p"}));
  const json& states = joint["properties"]["state"]["enum"];
  ASSERT_EQ(states.size(), 3u);
  const JointState expected[] = {JointState::Tracked, JointState::Inferred, JointState::Missing};
  for (std::size_t k = 0; k < 3; ++k) {
    SkeletonFrame f;
    const std::string m = messageWith(R"({"p":[0.1,0.2,0.3],"state":")" + states[k].get<std::string>() + "\"}");
    ASSERT_EQ(decodeSkeletonFrame(m, f), FrameFault::None) << m;
    EXPECT_EQ(f.state[idx(HumanJoint::ElbowLeft)], expected[k]);
  }
  EXPECT_EQ(s["$defs"]["position"]["minItems"], 3);
  EXPECT_EQ(s["$defs"]["position"]["maxItems"], 3);
  // Top-level fields: exactly the decoder's; a required one left out fails naming it, an optional one not.
  const std::set<std::string> required = s["required"].get<std::set<std::string>>();
  EXPECT_EQ(required, (std::set<std::string>{"type", "version", "body_id", "frame", "sensor_time", "joints"}));
  const json full = json::parse(messageWith(R"({"p":[0.1,0.2,0.3],"state":"tracked"})", R"("sent_time":1.6,)"));
  std::set<std::string> properties;
  for (const auto& [key, value] : s["properties"].items()) {
    properties.insert(key);
    ASSERT_TRUE(full.contains(key)) << key;
    json m = full;
    m.erase(key);
    SkeletonFrame f;
    std::string detail;
    const FrameFault fault = decodeSkeletonFrame(m.dump(), f, &detail);
    if (required.count(key)) {
      EXPECT_NE(fault, FrameFault::None) << key << " is required by the schema, not by the decoder";
      EXPECT_EQ(detail.rfind(key + ": missing", 0), 0u) << detail;
    } else {
      EXPECT_EQ(fault, FrameFault::None) << key << " is optional in the schema: " << detail;
    }
  }
  std::set<std::string> in_message;
  for (const auto& [key, value] : full.items()) in_message.insert(key);
  EXPECT_EQ(properties, in_message);
}

TEST(SkeletonSchema, FaultNamesAreDocumented) {
  const std::string doc = slurp(kSource + "/docs/skeleton-stream.md");
  ASSERT_EQ(EnumNames<FrameFault>::table.size(), static_cast<std::size_t>(FrameFault::Count));
  for (std::size_t k = 0; k < EnumNames<FrameFault>::table.size(); ++k) {
    const auto& e = EnumNames<FrameFault>::table[k];
    EXPECT_EQ(static_cast<std::size_t>(e.value), k);
    if (e.value == FrameFault::None) continue;
    EXPECT_NE(doc.find(std::string("`") + e.name + "`"), std::string::npos) << e.name << " is not in docs/skeleton-stream.md";
  }
  for (const char* field : {"max_joint_jump_m", "restart_after", "receive_poll_s", "max_message_bytes", "latency_window_s",
                            "joints_dropped_by_jump", "restarts", "latency_skipped"})
    EXPECT_NE(doc.find(std::string("`") + field + "`"), std::string::npos) << field;
}

// ---- endpoints ----

TEST(SkeletonStream, EndpointsOfAnotherFormAreInputErrors) {
  for (const std::string bad : {"udp://127.0.0.1:5555", "tcp://127.0.0.1", "tcp://:5555", "tcp://*:5555",
                                "tcp://127.0.0.1:0", "tcp://127.0.0.1:70000", "tcp://127.0.0.1:55a", "127.0.0.1:5555",
                                "tcp://127.0.0.1:*", "ipc://socket"}) {
    try {
      SkeletonSubscriber s(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "endpoint");
      EXPECT_EQ(e.value(), bad);
    }
  }
  for (const std::string bad : {"udp://127.0.0.1:5555", "tcp://127.0.0.1", "tcp://127.0.0.1:99999", "tcp://a b:1"})
    EXPECT_THROW(SkeletonPublisher p(bad), InputError) << bad;
  SkeletonPublisher pub("tcp://127.0.0.1:*");
  EXPECT_EQ(pub.endpoint().rfind("tcp://127.0.0.1:", 0), 0u) << pub.endpoint();
  EXPECT_NE(pub.endpoint().back(), '*');
  try {
    SkeletonPublisher twice(pub.endpoint());
    ADD_FAILURE() << "bound twice";
  } catch (const ConnectionError& e) {
    EXPECT_NE(std::string(e.what()).find(pub.endpoint()), std::string::npos) << e.what();
  }
}

// ---- loopback ----

// A subscriber connected to a fresh publisher, both on 127.0.0.1.
struct Loopback {
  explicit Loopback(SkeletonStreamOptions o = {}) : pub("tcp://127.0.0.1:*"), sub(pub.endpoint(), o) {}
  SkeletonPublisher pub;
  SkeletonSubscriber sub;
  long next_frame = 0;
  double next_time = 1.0;
  SkeletonFrame probe() {
    SkeletonFrame f = frameAt(next_frame++, next_time, Vector3d(0.3, 0, 1.5));
    next_time += 0.01;
    return f;
  }
  // Sends probe frames until one is received (the connection is up): false after 5 s.
  bool connect() {
    const long before = sub.counts().received;
    for (int i = 0; i < 500; ++i) {
      pub.publish(probe());
      if (waitFor([&] { return sub.counts().received > before; }, 0.01)) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // a probe still on its way arrives
        return true;
      }
    }
    return false;
  }
  // The checks across frames start afresh (a stream numbered from 0 follows the probes), nothing unread.
  void restartChecks() {
    sub.stop();
    sub.start();
    SkeletonFrame f;
    while (sub.latest(f)) {
    }
  }
};

TEST(SkeletonStream, ARecordingStreamedArrivesAsRecorded) {
  RecordingOptions ro;
  const HumanRecording rec = readRecording(kRecording, ro);
  ASSERT_GT(rec.frames.size(), 100u);
  SkeletonStreamOptions o;
  o.max_joint_jump_m = kInf;  // the frames as recorded
  Loopback l(o);
  l.sub.start();
  StreamOptions so;
  so.speed = 4.0;
  so.body_id = 12;
  std::atomic<bool> stop{false};
  auto streamed = std::async(std::launch::async, [&] { return streamRecording(rec, l.pub, so, &stop); });
  std::vector<SkeletonFrame> got;
  const double deadline = monotonicSeconds() + 30.0;
  SkeletonFrame f;
  bool done = false;
  while (monotonicSeconds() < deadline) {
    if (l.sub.latest(f)) got.push_back(f);
    if (!got.empty() && got.back().frame == static_cast<long>(rec.frames.size()) - 1) break;
    if (!done && streamed.wait_for(std::chrono::milliseconds(0)) == std::future_status::ready) done = true;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  stop = true;
  ASSERT_EQ(streamed.get(), static_cast<long>(rec.frames.size()));
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().frame, static_cast<long>(rec.frames.size()) - 1) << "the last frame never arrived";
  for (std::size_t i = 0; i < got.size(); ++i) {
    const SkeletonFrame& g = got[i];
    ASSERT_GE(g.frame, 0);
    ASSERT_LT(g.frame, static_cast<long>(rec.frames.size()));
    const HumanFrame& r = rec.frames[static_cast<std::size_t>(g.frame)];
    EXPECT_EQ(g.body_id, 12);
    for (std::size_t j = 0; j < kJ; ++j) {
      ASSERT_EQ(g.state[j], r.state[j]) << "frame " << g.frame << " " << humanJointName(static_cast<HumanJoint>(j));
      if (r.state[j] != JointState::Missing) {
        ASSERT_EQ(g.position[j], r.position[j]) << "frame " << g.frame;
      }
    }
    // Stamps on one clock: due <= sent <= arrived; the schedule is the recording's at 4x.
    EXPECT_LE(g.sensor_time, g.sent_time);
    EXPECT_LE(g.sent_time, g.arrival_time);
    if (i > 0) {
      EXPECT_GT(g.sequence, got[i - 1].sequence);
      EXPECT_GT(g.frame, got[i - 1].frame);
      EXPECT_GE(g.arrival_time, got[i - 1].arrival_time);
      const double scheduled = (r.t - rec.frames[static_cast<std::size_t>(got[i - 1].frame)].t) / so.speed;
      EXPECT_NEAR(g.sensor_time - got[i - 1].sensor_time, scheduled, 1e-9);
    }
  }
  const SkeletonFrameCounts c = l.sub.counts();
  EXPECT_EQ(c.received, c.accepted);
  EXPECT_EQ(static_cast<std::uint64_t>(c.accepted), got.back().sequence);
  for (long n : c.faults) EXPECT_EQ(n, 0);
  const SkeletonArrivalStats st = l.sub.arrivalStats();
  EXPECT_EQ(st.interarrival_us.count(), c.accepted - 1);
  EXPECT_EQ(st.latency_us.count(), c.accepted);  // sent_time is on this machine's monotonic clock
  EXPECT_EQ(st.latency_skipped, 0);
  EXPECT_LE(st.first_arrival, st.last_arrival);
  EXPECT_EQ(st.last_arrival, got.back().arrival_time);
}

TEST(SkeletonStream, ConflationKeepsOnlyTheNewest) {
  Loopback l;  // connected, not started: the socket holds what arrives
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the connection is made meanwhile
  for (int k = 0; k < 300; ++k) {
    l.pub.publish(l.probe());
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // everything sent is in the socket
  l.sub.start();
  SkeletonFrame f;
  ASSERT_TRUE(waitFor([&] { return l.sub.latest(f); }, 5.0));
  EXPECT_EQ(f.frame, 299);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(l.sub.counts().received, 1) << "ZMQ_CONFLATE keeps only the newest message";
  EXPECT_FALSE(l.sub.latest(f));

  // Running: a burst; whatever the receive thread got, latest() gives the last frame, once.
  const long before = l.sub.counts().received;
  for (int k = 0; k < 200; ++k) l.pub.publish(l.probe());
  ASSERT_TRUE(waitFor([&] { return l.sub.latest(f) && f.frame == l.next_frame - 1; }, 5.0)) << f.frame;
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(l.sub.latest(f));
  const SkeletonFrameCounts c = l.sub.counts();
  EXPECT_LE(c.received - before, 200);
  EXPECT_EQ(c.received, c.accepted);
  EXPECT_EQ(f.sequence, static_cast<std::uint64_t>(c.accepted));
}

TEST(SkeletonStream, HostileBytesOnTheWireAreCountedAndNothingBreaks) {
  Loopback l;
  l.sub.start();
  ASSERT_TRUE(l.connect()) << "no connection in 5 s";
  const SkeletonFrameCounts start = l.sub.counts();
  std::array<long, static_cast<std::size_t>(FrameFault::Count)> expected{};
  long valid = 0;
  auto send = [&](const std::string& m) {
    const long before = l.sub.counts().received;
    l.pub.publishRaw(m);
    return waitFor([&] { return l.sub.counts().received > before; }, 2.0);  // one at a time: none conflated away
  };
  for (const Hostile& h : hostileMessages()) {
    ASSERT_TRUE(send(h.message)) << h.message;
    ++expected[static_cast<std::size_t>(h.fault)];
    ASSERT_TRUE(send(encodeSkeletonFrame(l.probe())));
    ++valid;
  }
  // Across frames: older, a repeat, a jump (accepted), and a message 100 kB long.
  SkeletonFrame old = frameAt(0, 0.0, Vector3d(0.3, 0, 1.5));
  ASSERT_TRUE(send(encodeSkeletonFrame(old)));
  ++expected[static_cast<std::size_t>(FrameFault::OutOfOrder)];
  SkeletonFrame jump = l.probe();
  jump.position[idx(HumanJoint::HandRight)] += Vector3d(0, 0, 1.5);
  ASSERT_TRUE(send(encodeSkeletonFrame(jump)));
  ++expected[static_cast<std::size_t>(FrameFault::Jump)];
  ++valid;
  ASSERT_TRUE(send(std::string(100000, '{')));
  ++expected[static_cast<std::size_t>(FrameFault::Malformed)];
  ASSERT_TRUE(send(encodeSkeletonFrame(l.probe())));
  ++valid;

  const SkeletonFrameCounts c = l.sub.counts();
  for (std::size_t k = 1; k < expected.size(); ++k)
    EXPECT_EQ(c.faults[k] - start.faults[k], expected[k]) << frameFaultName(static_cast<FrameFault>(k));
  EXPECT_EQ(c.accepted - start.accepted, valid);
  EXPECT_EQ(c.joints_dropped_by_jump, 1);
  EXPECT_TRUE(l.sub.running());
  EXPECT_EQ(l.sub.lastFault().rfind("malformed: message: nested more than 32 deep", 0), 0u) << l.sub.lastFault();  // the 100 kB one
  SkeletonFrame f;
  ASSERT_TRUE(l.sub.latest(f));
  expectSaneAccepted(f);
  EXPECT_EQ(f.frame, l.next_frame - 1);
}

TEST(SkeletonStream, LatestIsConsistentWhileFramesArrive) {
  SkeletonStreamOptions o;
  o.max_joint_jump_m = kInf;
  Loopback l(o);
  l.sub.start();
  ASSERT_TRUE(l.connect());
  const long first = l.next_frame, n = 3000;
  auto sender = std::async(std::launch::async, [&] {
    for (long k = first; k < first + n; ++k) {
      SkeletonFrame f;
      f.frame = k;
      f.sensor_time = 10.0 + 1e-3 * static_cast<double>(k);
      for (std::size_t j = 0; j < kJ; ++j) {
        f.state[j] = JointState::Tracked;
        f.position[j] = Vector3d(1e-3 * static_cast<double>(k), static_cast<double>(j), -1e-3 * static_cast<double>(k));
      }
      l.pub.publish(f);
      if (k % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  SkeletonFrame f;
  long last = -1, seen = 0;
  std::uint64_t last_seq = 0;
  const double deadline = monotonicSeconds() + 20.0;
  while (last != first + n - 1 && monotonicSeconds() < deadline) {
    if (!l.sub.latest(f)) {
      std::this_thread::yield();
      continue;
    }
    if (f.frame < first) continue;  // a probe
    ++seen;
    ASSERT_GT(f.frame, last);
    ASSERT_GT(f.sequence, last_seq);
    for (std::size_t j = 0; j < kJ; ++j)  // one frame, never parts of two
      ASSERT_EQ(f.position[j], Vector3d(1e-3 * static_cast<double>(f.frame), static_cast<double>(j), -1e-3 * static_cast<double>(f.frame)));
    last = f.frame;
    last_seq = f.sequence;
  }
  sender.get();
  EXPECT_EQ(last, first + n - 1);
  EXPECT_GT(seen, 1);
}

TEST(SkeletonStream, LatestAllocatesNothing) {
  Loopback l;
  l.sub.start();
  ASSERT_TRUE(l.connect());
  SkeletonFrame f;
  while (l.sub.latest(f)) {
  }
  const long before = l.sub.counts().accepted;
  l.pub.publish(l.probe());
  ASSERT_TRUE(waitFor([&] { return l.sub.counts().accepted > before; }, 5.0));
  l.sub.stop();  // nothing else runs in this process's threads but ZeroMQ's idle I/O thread
  std::size_t allocations = 0;
  bool first = false, second = true;
  {
    test::AllocationCounter counter;
    first = l.sub.latest(f);
    second = l.sub.latest(f);
    allocations = counter.count();
  }
  EXPECT_TRUE(first);
  EXPECT_FALSE(second);
  EXPECT_EQ(f.frame, l.next_frame - 1);
  EXPECT_EQ(allocations, 0u);
  // The counter counts: a string's allocation is seen (the test would catch one).
  {
    test::AllocationCounter counter;
    std::string s(1000, 'x');
    EXPECT_GT(counter.count(), 0u) << s.size();
  }
}

TEST(SkeletonStream, StopAndStartResume) {
  Loopback l;
  l.sub.start();
  ASSERT_TRUE(l.connect());
  l.sub.stop();
  EXPECT_FALSE(l.sub.running());
  l.sub.stop();  // twice: nothing
  l.sub.start();
  EXPECT_TRUE(l.sub.running());
  SkeletonFrame f;
  while (l.sub.latest(f)) {
  }
  const long frame = l.next_frame;
  ASSERT_TRUE(waitFor([&] {
    l.pub.publish(l.probe());
    return l.sub.latest(f);
  }, 5.0));
  EXPECT_GE(f.frame, frame);
}

// A short recording looped: frame numbers go on across passes, the schedule is the recording's, and
// max_duration_s decides how many frames go out (no wall-time in it).
TEST(SkeletonStream, ALoopedRecordingKeepsNumbering) {
  HumanRecording rec;
  rec.source = "three frames";
  rec.nominal_rate_hz = 100.0;
  for (int k = 0; k < 3; ++k) {
    HumanFrame hf;
    hf.t = 0.01 * k;
    hf.state[idx(HumanJoint::HandLeft)] = JointState::Tracked;
    hf.position[idx(HumanJoint::HandLeft)] = Vector3d(0.1 * k, 0.2, 1.0);
    hf.position[idx(HumanJoint::Head)] = Vector3d::Constant(std::nan(""));  // missing, as readers leave NaNs
    rec.frames.push_back(hf);
  }
  SkeletonStreamOptions o;
  o.max_joint_jump_m = kInf;
  Loopback l(o);
  l.sub.start();
  ASSERT_TRUE(l.connect());
  l.restartChecks();
  SkeletonFrame f;
  StreamOptions so;
  so.loop = true;
  so.max_duration_s = 0.205;  // offsets 0, 0.01, ..., 0.2 (a pass is 0.03 s)
  so.start_delay_s = 0.0;
  so.body_id = 4;
  std::vector<long> sent;
  so.on_sent = [&](const SkeletonFrame& s) { sent.push_back(s.frame); };
  const long n = streamRecording(rec, l.pub, so);
  EXPECT_EQ(n, 21);
  ASSERT_EQ(sent.size(), 21u);
  for (long k = 0; k < 21; ++k) EXPECT_EQ(sent[static_cast<std::size_t>(k)], k);
  ASSERT_TRUE(waitFor([&] { return l.sub.latest(f) && f.frame == 20; }, 5.0));
  EXPECT_EQ(f.body_id, 4);
  EXPECT_EQ(f.position[idx(HumanJoint::HandLeft)], Vector3d(0.1 * (20 % 3), 0.2, 1.0));
  EXPECT_EQ(f.state[idx(HumanJoint::Head)], JointState::Missing);

  // A stop flag ends a looping stream without end.
  so.max_duration_s = kInf;
  so.on_sent = nullptr;
  std::atomic<bool> stop{false};
  l.restartChecks();
  auto streamed = std::async(std::launch::async, [&] { return streamRecording(rec, l.pub, so, &stop); });
  ASSERT_TRUE(waitFor([&] { return l.sub.latest(f) && f.frame > 10; }, 5.0));
  stop = true;
  ASSERT_EQ(streamed.wait_for(std::chrono::seconds(5)), std::future_status::ready);
  EXPECT_GT(streamed.get(), 10);

  HumanRecording empty;
  empty.source = "nothing";
  EXPECT_THROW(streamRecording(empty, l.pub, StreamOptions{}), InputError);
  so.speed = 0;
  EXPECT_THROW(streamRecording(rec, l.pub, so), InputError);
}

// The Python recipe of docs/skeleton-stream.md, run as it is written (on a free port), received here.
TEST(SkeletonStream, TheDocumentedPythonTrackerIsReceived) {
  if (test::shell("/usr/bin/python3 -c 'import zmq'").status != 0) GTEST_SKIP() << "no python3-zmq";
  std::string script = fencedBlock(slurp(kSource + "/docs/skeleton-stream.md"), "python");
  ASSERT_FALSE(script.empty());
  const std::string documented = "tcp://127.0.0.1:5555";
  const std::size_t at = script.find(documented);
  ASSERT_NE(at, std::string::npos);
  std::string endpoint;
  {
    SkeletonPublisher free_port("tcp://127.0.0.1:*");  // a port the system says is free, given back
    endpoint = free_port.endpoint();
  }
  script.replace(at, documented.size(), endpoint);
  test::TempDir tmp;
  {
    std::ofstream(tmp.str("tracker.py")) << script;
  }
  SkeletonSubscriber sub(endpoint);
  sub.start();
  auto tracker = std::async(std::launch::async, [&] { return test::shell("timeout 30 /usr/bin/python3 " + tmp.str("tracker.py")); });
  std::vector<SkeletonFrame> got;
  SkeletonFrame f;
  while (tracker.wait_for(std::chrono::milliseconds(1)) != std::future_status::ready)
    if (sub.latest(f)) got.push_back(f);
  const test::CliRun r = tracker.get();
  ASSERT_EQ(r.status, 0) << r.out;
  if (sub.latest(f)) got.push_back(f);
  ASSERT_FALSE(got.empty()) << sub.lastFault();
  EXPECT_EQ(got.back().frame, 59);
  const SkeletonFrameCounts c = sub.counts();
  EXPECT_EQ(c.received, c.accepted) << sub.lastFault();
  for (const SkeletonFrame& g : got) {
    EXPECT_EQ(g.state[idx(HumanJoint::Pelvis)], JointState::Tracked);
    EXPECT_EQ(g.position[idx(HumanJoint::Pelvis)], Vector3d(0.0, -0.3, 2.0));
    EXPECT_NEAR(g.position[idx(HumanJoint::HandRight)].z(), 1.6 - 0.002 * static_cast<double>(g.frame), 1e-12);
    EXPECT_EQ(g.state[idx(HumanJoint::Head)], JointState::Missing);
  }
  // Python's time.monotonic() is this machine's CLOCK_MONOTONIC: every latency is one.
  const SkeletonArrivalStats st = sub.arrivalStats();
  EXPECT_EQ(st.latency_us.count(), c.accepted);
  EXPECT_EQ(st.latency_skipped, 0);
}

// An independent reader of what the library sends: Python's json and pyzmq, checking each message against
// the schema file's rules (required and allowed fields, constants, joint names, states, p of 3 numbers).
TEST(SkeletonStream, APythonSubscriberReadsWhatTheSchemaSays) {
  if (test::shell("/usr/bin/python3 -c 'import zmq'").status != 0) GTEST_SKIP() << "no python3-zmq";
  const std::string checker = R"(import json, sys
import zmq
schema = json.load(open(sys.argv[2]))
names = set(schema["properties"]["joints"]["propertyNames"]["enum"])
states = set(schema["$defs"]["joint"]["properties"]["state"]["enum"])
sock = zmq.Context().socket(zmq.SUB)
sock.setsockopt(zmq.SUBSCRIBE, b"")
sock.setsockopt(zmq.RCVTIMEO, 10000)
sock.setsockopt(zmq.LINGER, 0)
sock.connect(sys.argv[1])
frames = []
for _ in range(40):
    raw = sock.recv()
    m = json.loads(raw.decode("utf-8"))
    assert set(schema["required"]) <= set(m) <= set(schema["properties"]), sorted(m)
    assert m["type"] == schema["properties"]["type"]["const"] and m["version"] == schema["properties"]["version"]["const"]
    assert isinstance(m["frame"], int) and m["frame"] >= 0 and isinstance(m["body_id"], int)
    assert isinstance(m["sensor_time"], float) and isinstance(m["sent_time"], float)
    for name, j in m["joints"].items():
        assert name in names, name
        assert set(j) <= {"p", "state"} and j["state"] in states, j
        assert j["state"] != "missing", "missing joints are left out"
        assert len(j["p"]) == 3 and all(isinstance(c, float) for c in j["p"]), j
    frames.append(m["frame"])
assert frames == sorted(frames) and len(set(frames)) == len(frames), frames
print("ok", len(frames), frames[-1])
)";
  test::TempDir tmp;
  {
    std::ofstream(tmp.str("check.py")) << checker;
  }
  const HumanRecording rec = readRecording(kRecording);
  SkeletonPublisher pub("tcp://127.0.0.1:*");
  auto python = std::async(std::launch::async, [&] {
    return test::shell("timeout 30 /usr/bin/python3 " + tmp.str("check.py") + " " + pub.endpoint() + " " + kSource +
                       "/docs/skeleton-frame.schema.json");
  });
  StreamOptions so;
  so.speed = 4.0;
  so.loop = true;
  so.max_duration_s = 40.0;
  std::atomic<bool> stop{false};
  auto streamed = std::async(std::launch::async, [&] { return streamRecording(rec, pub, so, &stop); });
  const test::CliRun r = python.get();
  stop = true;
  streamed.get();
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.rfind("ok 40 ", 0), 0u) << r.out;
}

}  // namespace
}  // namespace riskspace
