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
#include "riskspace/trajectory.hpp"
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

// A chain of `links` links and revolute joints.
std::string chainUrdf(int links) {
  std::string xml = "<robot name=\"chain\">\n<link name=\"l0\"/>\n";
  for (int i = 1; i < links; ++i)
    xml += "<link name=\"l" + std::to_string(i) + "\"><collision><geometry><sphere radius=\"0.01\"/></geometry></collision></link>\n<joint name=\"j" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"l" +
           std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) +
           "\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  return xml + "</robot>\n";
}

TEST(Reliability, AUrdfWithMoreLinksThanTheBoundIsRefusedBeforeParsing) {
  // 100 000 links never finished loading (quadratic work); the bound is 1 024, checked on the text. The
  // 1 025th <link> is on line 2 + 2·1 024.
  const std::string e = inputError([&] { loadUrdfString(chainUrdf(100000), "many.urdf"); });
  EXPECT_NE(e.find("many.urdf:2049: link: more than the 1024 links a model may have"), std::string::npos) << e;
  // At the bound it loads.
  EXPECT_EQ(loadUrdfString(chainUrdf(static_cast<int>(kMaxLinks)), "ok.urdf").numLinks(), static_cast<int>(kMaxLinks));
}

TEST(Reliability, ALongTrajectoryIsSolvedAndPassesThroughItsWaypoints) {
  // 20 000 waypoints (a dense solve of the knot equations would need 3.2 GB); the spline still passes
  // through every waypoint at its time with a continuous velocity.
  const int n = 20000;
  std::vector<Eigen::VectorXd> points;
  std::vector<double> times;
  for (int i = 0; i < n; ++i) {
    points.push_back(Eigen::Vector2d(std::sin(0.01 * i), std::cos(0.013 * i)));
    times.push_back(0.01 * i);
  }
  for (const TrajectoryBlend blend : {TrajectoryBlend::Spline, TrajectoryBlend::PeriodicSpline}) {
    std::vector<double> tt = times;
    if (blend == TrajectoryBlend::PeriodicSpline) tt.push_back(0.01 * n);  // the loop's return
    const Trajectory t(points, tt, blend);
    Eigen::VectorXd p(2), v(2), a(2), p2(2), v2(2), a2(2);
    double worst = 0, jump = 0;
    for (int i = 1; i + 1 < n; i += 97) {
      t.sample(times[static_cast<size_t>(i)], p, v, a);
      worst = std::max(worst, (p - points[static_cast<size_t>(i)]).cwiseAbs().maxCoeff());
      t.sample(times[static_cast<size_t>(i)] - 1e-12, p2, v2, a2);
      jump = std::max(jump, (v - v2).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(worst, 1e-12);
    EXPECT_LT(jump, 1e-6);
  }
  // Waypoints closer than 1 ms in time are refused (10⁻³⁰⁰ apart made every command non-finite).
  const std::string e = inputError([&] { Trajectory({points[0], points[1]}, {0.0, 1e-300}, TrajectoryBlend::Spline); });
  EXPECT_NE(e.find("times[1]: less than 1 ms after the waypoint before"), std::string::npos) << e;
}

TEST(Reliability, InputFilesMustBeRegularFilesWithinTheirSizeBound) {
  std::string e = inputError([] { readInputFile("/dev/zero", "file", kMaxRecordingBytes); });
  EXPECT_NE(e.find("/dev/zero: file: is not a regular file"), std::string::npos) << e;
  const fs::path dir = fs::temp_directory_path();
  e = inputError([&] { readInputFile(dir.string(), "scenario", kMaxDescriptionBytes); });
  EXPECT_NE(e.find("is a folder, not a file"), std::string::npos) << e;
  const fs::path p = dir / ("riskspace_size_" + std::to_string(::getpid()) + ".txt");
  std::ofstream(p) << std::string(100, 'x');
  EXPECT_EQ(readInputFile(p.string(), "file", 100).size(), 100u);
  e = inputError([&] { readInputFile(p.string(), "file", 99); });
  EXPECT_NE(e.find("the file has 100 bytes, more than the 99 riskspace reads for it"), std::string::npos) << e;
  fs::remove(p);
}

TEST(Reliability, ErrorMessagesShowBytesThatAreNotPrintableUtf8Escaped) {
  EXPECT_TRUE(isValidUtf8("plain ascii, ä, 日本"));
  EXPECT_FALSE(isValidUtf8("\xff"));
  EXPECT_FALSE(isValidUtf8("\xc0\xaf"));          // overlong '/'
  EXPECT_FALSE(isValidUtf8("\xed\xa0\x80"));      // a surrogate
  EXPECT_FALSE(isValidUtf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_EQ(printable("a\xff" "b\nä"), "a\\xffb\\x0aä");
  EXPECT_EQ(printable(std::string(300, 'x'), 10), std::string(10, 'x') + "...");
  const std::string e = inputError([] { requireUtf8Text("line one\nname: \"d\xff\"\n", "bad.yaml"); });
  EXPECT_NE(e.find("bad.yaml:2: text: not valid UTF-8 (byte 17)"), std::string::npos) << e;
}

}  // namespace
}  // namespace riskspace
