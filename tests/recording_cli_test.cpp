// `riskspace recording`: the report of a real recording, text and JSON, the conversion, and its errors.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

#include "cli_support.hpp"
#include "riskspace/human_recording.hpp"

namespace riskspace {
namespace {

using test::CliRun;
using test::run;

const std::string kHumans = std::string(RISKSPACE_SOURCE_DIR) + "/data/humans/";

TEST(RecordingCli, JsonMatchesTheLibrary) {
  const std::string file = kHumans + "kinect2_reach_toward_sensor.csv";
  const CliRun r = run("recording " + file + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  const HumanRecording rec = readRecording(file);
  EXPECT_EQ(j["schema"], "riskspace.recording/1");
  EXPECT_EQ(j["format"], "kinect2_csv");
  EXPECT_EQ(j["frames"], rec.report.frames);
  EXPECT_DOUBLE_EQ(j["duration_s"].get<double>(), rec.duration());
  EXPECT_EQ(j["nominal_rate_hz"], 30.0);
  EXPECT_EQ(j["report"]["gaps"], rec.report.gaps);
  EXPECT_EQ(j["report"]["inferred_joints"], rec.report.inferred_joints);
  EXPECT_EQ(j["report"]["notes"].size(), rec.report.notes.size());
  ASSERT_EQ(j["joints"].size(), 21u);
  EXPECT_EQ(j["joints"][0]["name"], "head");
  long inferred = 0;
  for (const auto& joint : j["joints"]) inferred += joint["inferred"].get<long>();
  EXPECT_EQ(inferred, rec.report.inferred_joints);
}

TEST(RecordingCli, TextAndConversion) {
  const std::filesystem::path out = std::filesystem::path(::testing::TempDir()) / "recording_cli_openpose.csv";
  const CliRun r = run("recording " + kHumans + "openpose_table_assembly.txt --rate 30 -o " + out.string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("1544 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shoulder_left is the same point"), std::string::npos) << r.out;
  const HumanRecording back = readRecording(out.string());
  EXPECT_EQ(back.format, "riskspace_csv");
  EXPECT_EQ(back.frames.size(), 1544u);
  EXPECT_EQ(back.nominal_rate_hz, 30.0);
  const CliRun b = run("recording " + kHumans + "cmu_02_01_walk.bvh --format bvh");
  ASSERT_EQ(b.status, 0) << b.out;
  EXPECT_NE(b.out.find("343 frames"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("CMU skeleton"), std::string::npos) << b.out;
}

TEST(RecordingCli, Errors) {
  CliRun r = run("recording " + kHumans + "openpose_table_assembly.txt");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("frame_rate_hz"), std::string::npos) << r.out;
  r = run("recording " + kHumans + "kinect2_reach_toward_sensor.csv --format kinect");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("(value: 'kinect')"), std::string::npos) << r.out;
  r = run("recording " + kHumans + "no_such_file.bvh");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("cannot open"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace riskspace
