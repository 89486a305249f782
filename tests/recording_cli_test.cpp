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

// The vendors' formats by --from: an Azure Kinect CSV of two bodies (millimetres), one picked by --body.
TEST(RecordingCli, FromVendorFormatAndBody) {
  const std::filesystem::path file = std::filesystem::path(::testing::TempDir()) / "recording_cli_azure.csv";
  {
    std::FILE* f = std::fopen(file.string().c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("timestamp_usec,body_id,PELVIS_x,PELVIS_y,PELVIS_z,PELVIS_confidence,HEAD_x,HEAD_y,HEAD_z,HEAD_confidence\n"
               "100000,3,10,250,2000,3,12,-450,2010,2\n"
               "100000,5,-800,240,3000,3,-790,-460,3010,1\n"
               "133333,3,11,251,2001,3,13,-449,2011,0\n",
               f);
    std::fclose(f);
  }
  CliRun r = run("recording " + file.string() + " --from azure_kinect_csv --body 3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "azure_kinect_csv");
  EXPECT_EQ(j["frames"], 2);
  ASSERT_EQ(j["joints"].size(), 2u);  // the file's joints only: pelvis, head
  EXPECT_EQ(j["joints"][0]["name"], "head");
  EXPECT_EQ(j["joints"][0]["tracked"], 1);  // MEDIUM, then NONE
  EXPECT_EQ(j["joints"][0]["missing"], 1);
  EXPECT_NEAR(j["joints"][1]["min"][2].get<double>(), 2.0, 1e-12);  // pelvis z: 2000 mm
  EXPECT_NEAR(j["joints"][1]["max"][2].get<double>(), 2.001, 1e-12);
  // Without --body: the two bodies are an error naming body_id; a wrong --from is an error too.
  r = run("recording " + file.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("body_id"), std::string::npos) << r.out;
  r = run("recording " + file.string() + " --from zed_csv --body 3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("unknown column"), std::string::npos) << r.out;
  r = run("recording " + file.string() + " --from kinect3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("openpose_json"), std::string::npos) << r.out;  // the list of formats
}

}  // namespace
}  // namespace riskspace
