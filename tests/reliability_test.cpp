// Hostile input the readers must refuse with an InputError instead of crashing (issue: deep nesting
// overflowed the stack inside the XML parser and in the BVH reader's recursion). Each case would end this
// test program with SIGSEGV without the limits; with them it is an error naming the file and the line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "riskspace/errors.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/urdf.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;

// The InputError's text for `f()`, "" when it throws none (a failure).
template <class F>
std::string inputError(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

std::string nested(const std::string& open, const std::string& close, int depth) {
  std::string s;
  s.reserve((open.size() + close.size()) * static_cast<size_t>(depth));
  for (int i = 0; i < depth; ++i) s += open;
  for (int i = 0; i < depth; ++i) s += close;
  return s;
}

TEST(Reliability, ADeeplyNestedUrdfIsRefusedBeforeParsing) {
  const std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"r\">\n" + nested("<a>", "</a>", 200000) + "</robot>\n";
  const std::string e = inputError([&] { loadUrdfString(xml, "deep.urdf"); });
  EXPECT_NE(e.find("deep.urdf:3: XML: elements nested more than 100 deep"), std::string::npos) << e;
}

TEST(Reliability, NestingWithinTheLimitReachesTheUsualChecks) {
  // 60 levels, inside a comment-free but meaningless structure: the URDF loader's own error, not the
  // nesting limit's; comments, CDATA and quoted '>' do not count as elements.
  const std::string xml = "<robot name=\"r\"><!-- <a><a><a> --><![CDATA[<b><b>]]>" + nested("<x k=\"a>b\">", "</x>", 60) +
                          "</robot>";
  const std::string e = inputError([&] { loadUrdfString(xml, "shallow.urdf"); });
  EXPECT_EQ(e.find("nested more than"), std::string::npos) << e;
  // And a real robot loads (its file nests 5 deep).
  EXPECT_NO_THROW(loadUrdfString(builtinRobotFile("panda.urdf"), "panda.urdf", builtinRobotFile("panda.riskspace.yaml"), "panda.riskspace.yaml",
                                 UrdfOptions{}));
}

TEST(Reliability, ADeeplyNestedSrdfIsRefused) {
  const fs::path p = fs::temp_directory_path() / ("riskspace_deep_" + std::to_string(::getpid()) + ".srdf");
  std::ofstream(p) << "<robot name=\"r\">" << nested("<group>", "</group>", 100000) << "</robot>";
  const std::string e = inputError([&] { loadSrdfDisabledPairs(p.string(), {"a", "b"}); });
  EXPECT_NE(e.find("elements nested more than 100 deep"), std::string::npos) << e;
  fs::remove(p);
}

TEST(Reliability, ADeeplyNestedBvhIsRefused) {
  std::string bvh = "HIERARCHY\nROOT hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  for (int i = 0; i < 100000; ++i) bvh += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0.1 0\n";
  for (int i = 0; i < 100001; ++i) bvh += "}\n";
  bvh += "MOTION\nFrames: 1\nFrame Time: 0.033\n0 0 0\n";
  const std::string e = inputError([&] { readRecordingText(bvh, "deep.bvh"); });
  EXPECT_NE(e.find("deep.bvh:"), std::string::npos) << e;
  EXPECT_NE(e.find("joints nested more than 256 deep"), std::string::npos) << e;
}

TEST(Reliability, ABvhWithTooManyJointsIsRefused) {
  std::string bvh = "HIERARCHY\nROOT hips\n{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n";
  for (int i = 0; i < 5000; ++i) bvh += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 0.1 0\n}\n";
  bvh += "}\nMOTION\nFrames: 1\nFrame Time: 0.033\n0 0 0\n";
  const std::string e = inputError([&] { readRecordingText(bvh, "wide.bvh"); });
  EXPECT_NE(e.find("more than 4096 joints"), std::string::npos) << e;
}

}  // namespace
}  // namespace riskspace

#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

TEST(Reliability, AYamlKeyGivenTwiceIsAnErrorNamingBothLines) {
  // yaml-cpp keeps both; the first used to win silently.
  const std::string yaml = "name: twice\nrobot: ur5e\nduration: 1.0\nduration: 2.0\n";
  const std::string e = inputError([&] { loadScenarioString(yaml, "twice.yaml", "."); });
  EXPECT_NE(e.find("twice.yaml:4: duration: key given twice (first at line 3)"), std::string::npos) << e;
}

TEST(Reliability, AYamlKeyThatIsNotAPlainNameIsAnInputError) {
  // It ended in exit 3 with yaml-cpp's own bad-conversion message.
  const std::string yaml = "name: odd\nrobot: ur5e\n[1, 2]: 3\n";
  const std::string e = inputError([&] { loadScenarioString(yaml, "odd.yaml", "."); });
  EXPECT_NE(e.find("odd.yaml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("a key must be a plain name"), std::string::npos) << e;
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

TEST(Reliability, AJsonNumberBeyondADoubleIsAnInputError) {
  // nlohmann's out_of_range (error 406) escaped the JSON recording readers: found by fuzz_recording_auto
  // (tests/fuzz_regressions/).
  const std::string mediapipe = "{\"timestamp_ms\": 1000, \"world_landmarks\": []}\n{\"timestamp_ms\": 1e400, \"world_landmarks\": []}\n";
  std::string e = inputError([&] { readRecordingText(mediapipe, "pose.jsonl"); });
  EXPECT_NE(e.find("pose.jsonl:2: json: a number too large for a double (value: '1e400')"), std::string::npos) << e;
  RecordingOptions o;
  o.format = RecordingFormat::OpenPoseJson;
  o.frame_rate_hz = 30;
  const std::string openpose = "{\"version\":1.3,\"people\":[]}\n{\"version\":1.3,\"people\":[{\"person_id\":[0],\"pose_keypoints_3d\":[-0.01e3088]}]}\n";
  e = inputError([&] { readRecordingText(openpose, "op.json", o); });
  EXPECT_NE(e.find("op.json:2: json: a number too large for a double (value: '-0.01e3088')"), std::string::npos) << e;
}

}  // namespace
}  // namespace riskspace

#include "riskspace/skeleton_stream.hpp"

namespace riskspace {
namespace {

TEST(Reliability, ADeeplyNestedSkeletonFrameIsMalformed) {
  // A 20 KB message of '[' overflowed the stack (SIGSEGV) when the decoder printed the value for its detail:
  // fuzz_skeleton_frame (tests/fuzz_regressions/). Nested inside a field, the same.
  for (const std::string& message :
       {nested("[", "]", 100000), "{\"type\": \"riskspace.skeleton\", \"version\": 1, \"x\": " + nested("{\"a\":", "}", 50000) + "}"}) {
    SkeletonFrame f;
    std::string detail;
    EXPECT_EQ(decodeSkeletonFrame(message, f, &detail), FrameFault::Malformed);
    EXPECT_NE(detail.find("message: nested more than 32 deep (at byte "), std::string::npos) << detail;
  }
  // Brackets inside strings do not count: a frame with a 40-'[' string still reaches the usual checks.
  SkeletonFrame f;
  std::string detail;
  EXPECT_EQ(decodeSkeletonFrame("{\"type\": \"" + std::string(40, '[') + "\", \"version\": 1}", f, &detail), FrameFault::WrongType);
}

}  // namespace
}  // namespace riskspace
