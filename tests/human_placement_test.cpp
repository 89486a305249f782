// The placement checks of a recorded person (riskspace/human_placement.hpp): a synthetic standing person
// measures what its skeleton says; placed upside down, read in millimetres as metres, or put far from the
// robot, the check that fails names the cause; one bad frame does not decide. In a scenario a failed check is
// a warning naming the field; `riskspace run --strict` makes it an error (exit 2). Every shipped scenario is
// checked.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "riskspace/format.hpp"
#include "riskspace/human_placement.hpp"
#include "riskspace/human_recording.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

using Eigen::Vector3d;
using J = HumanJoint;

const std::string kSource = RISKSPACE_SOURCE_DIR;

// A standing person in the world (z up), every joint tracked: head 0.70 m above the pelvis, upper arms
// 0.30 m, forearms 0.25 m, thighs 0.42 m, shins 0.42 m.
HumanFrame standing(const Vector3d& at) {
  HumanFrame f;
  auto set = [&](J j, double y, double z) {
    f.position[static_cast<size_t>(j)] = at + Vector3d(0, y, z);
    f.state[static_cast<size_t>(j)] = JointState::Tracked;
  };
  set(J::Pelvis, 0, 0.95);
  set(J::SpineMid, 0, 1.20);
  set(J::SpineShoulder, 0, 1.45);
  set(J::Neck, 0, 1.52);
  set(J::Head, 0, 1.65);
  for (double s : {-1.0, 1.0}) {
    const bool left = s < 0;
    set(left ? J::ShoulderLeft : J::ShoulderRight, s * 0.18, 1.45);
    set(left ? J::ElbowLeft : J::ElbowRight, s * 0.18, 1.15);
    set(left ? J::WristLeft : J::WristRight, s * 0.18, 0.90);
    set(left ? J::HandLeft : J::HandRight, s * 0.18, 0.72);
    set(left ? J::HipLeft : J::HipRight, s * 0.10, 0.92);
    set(left ? J::KneeLeft : J::KneeRight, s * 0.10, 0.50);
    set(left ? J::AnkleLeft : J::AnkleRight, s * 0.10, 0.08);
    set(left ? J::FootLeft : J::FootRight, s * 0.10, 0.02);
  }
  return f;
}

HumanRecording recording(int frames, const Vector3d& at, double unit = 1.0) {
  HumanRecording r;
  r.source = "synthetic";
  r.format = "riskspace_csv";
  r.has.fill(true);
  r.nominal_rate_hz = 30;
  for (int k = 0; k < frames; ++k) {
    HumanFrame f = standing(at);
    for (auto& p : f.position) p *= unit;
    f.t = k / 30.0;
    r.frames.push_back(f);
  }
  return r;
}

const PlacementCheck* find(const std::vector<PlacementCheck>& v, const std::string& name) {
  for (const PlacementCheck& c : v)
    if (c.check == name) return &c;
  return nullptr;
}

TEST(HumanPlacement, StandingPersonMeasuresItsSkeleton) {
  const auto checks = checkPlacement(recording(5, Vector3d(1.5, 0.2, 0)), Eigen::Isometry3d::Identity(), Vector3d::Zero());
  ASSERT_EQ(checks.size(), 7u);
  for (const PlacementCheck& c : checks) {
    EXPECT_TRUE(c.ok) << c.check << ": " << c.message;
    EXPECT_EQ(c.frames, c.check == "upper_arm" || c.check == "forearm" || c.check == "thigh" || c.check == "shin" ? 10 : 5) << c.check;
  }
  EXPECT_NEAR(find(checks, "head_above_pelvis")->value, 0.70, 1e-12);
  EXPECT_NEAR(find(checks, "upper_arm")->value, 0.30, 1e-12);
  EXPECT_NEAR(find(checks, "forearm")->value, 0.25, 1e-12);
  EXPECT_NEAR(find(checks, "thigh")->value, std::hypot(0.0, 0.42), 1e-12);
  EXPECT_NEAR(find(checks, "shin")->value, 0.42, 1e-12);
  EXPECT_NEAR(find(checks, "height")->value, 0.42 + 0.42 + 0.70, 1e-12);
  EXPECT_NEAR(find(checks, "distance")->value, Vector3d(1.5, 0.2, 0.95).norm(), 1e-12);
}

TEST(HumanPlacement, UpsideDownNamesTheAxes) {
  // A sensor whose y is down (Azure Kinect) placed with Kinect v2's axes (y up): the person is upside down.
  Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
  flip.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();  // a rotation by pi about x
  flip.translation() = Vector3d(0, 0, 1.7);
  const auto checks = checkPlacement(recording(5, Vector3d(1.5, 0, 0)), flip, Vector3d::Zero());
  const PlacementCheck* up = find(checks, "head_above_pelvis");
  ASSERT_NE(up, nullptr);
  EXPECT_FALSE(up->ok);
  EXPECT_NEAR(up->value, -0.70, 1e-12);
  EXPECT_NE(up->message.find("upside down"), std::string::npos) << up->message;
  EXPECT_NE(up->message.find("sensor.axes"), std::string::npos) << up->message;
  EXPECT_NE(up->message.find("Azure Kinect"), std::string::npos) << up->message;
  // The lengths do not depend on the axes.
  EXPECT_TRUE(find(checks, "upper_arm")->ok);
}

TEST(HumanPlacement, MillimetresReadAsMetres) {
  const auto checks = checkPlacement(recording(3, Vector3d(1.5, 0, 0), 1000.0), Eigen::Isometry3d::Identity(), Vector3d::Zero());
  for (const char* name : {"height", "upper_arm", "forearm", "thigh", "shin"}) {
    const PlacementCheck* c = find(checks, name);
    ASSERT_NE(c, nullptr) << name;
    EXPECT_FALSE(c->ok) << name;
    EXPECT_NE(c->message.find("millimetres read as metres"), std::string::npos) << c->message;
  }
  EXPECT_NEAR(find(checks, "forearm")->value, 250.0, 1e-9);
}

TEST(HumanPlacement, FarFromTheRobot) {
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Vector3d(12, 0, 0);
  const auto checks = checkPlacement(recording(3, Vector3d(1, 0, 0)), far, Vector3d::Zero());
  const PlacementCheck* d = find(checks, "distance");
  ASSERT_NE(d, nullptr);
  EXPECT_FALSE(d->ok);
  EXPECT_NEAR(d->value, Vector3d(13, 0, 0.95).norm(), 1e-12);
  EXPECT_NE(d->message.find("sensor.xyz"), std::string::npos) << d->message;
  EXPECT_TRUE(find(checks, "head_above_pelvis")->ok);
}

TEST(HumanPlacement, OneBadFrameDoesNotDecide) {
  HumanRecording r = recording(9, Vector3d(1.5, 0, 0));
  // One frame with the head below the pelvis and a 2 m forearm; another with the head not tracked.
  r.frames[4].position[static_cast<size_t>(J::Head)].z() = 0.3;
  r.frames[4].position[static_cast<size_t>(J::WristLeft)].z() = -1.0;
  r.frames[6].state[static_cast<size_t>(J::Head)] = JointState::Inferred;
  r.frames[6].position[static_cast<size_t>(J::Head)].z() = -5.0;
  const auto checks = checkPlacement(r, Eigen::Isometry3d::Identity(), Vector3d::Zero());
  for (const PlacementCheck& c : checks) EXPECT_TRUE(c.ok) << c.check << ": " << c.message;
  EXPECT_EQ(find(checks, "head_above_pelvis")->frames, 9);  // where the head is inferred, the neck is the top
  EXPECT_NEAR(find(checks, "head_above_pelvis")->value, 0.70, 1e-12);
  // Over half the frames bad: the check fails.
  for (int k = 0; k < 5; ++k) r.frames[static_cast<size_t>(k)].position[static_cast<size_t>(J::Head)].z() = 0.3;
  EXPECT_FALSE(find(checkPlacement(r, Eigen::Isometry3d::Identity(), Vector3d::Zero()), "head_above_pelvis")->ok);
}

TEST(HumanPlacement, ArmsOnlyRecordingHasOnlyTheArmChecks) {
  HumanRecording r = recording(3, Vector3d(1, 0, 0));
  r.has.fill(false);
  for (J j : {J::ShoulderLeft, J::ElbowLeft, J::WristLeft, J::ShoulderRight, J::ElbowRight, J::WristRight}) r.has[static_cast<size_t>(j)] = true;
  const auto checks = checkPlacement(r, Eigen::Isometry3d::Identity(), Vector3d::Zero());
  std::vector<std::string> names;
  for (const auto& c : checks) names.push_back(c.check);
  EXPECT_EQ(names, (std::vector<std::string>{"upper_arm", "forearm", "distance"}));
}

// ---- in a scenario --------------------------------------------------------------------------------------

// A scenario with one person from `file`, placed by `sensor`; `file` is found whatever its format.
std::string scenario(const std::string& file, const std::string& sensor) {
  return "robot: ur5e\nduration: 0.01\nenvironment:\n  - name: person\n    human:\n      file: " + file + "\n      sensor: " + sensor + "\n";
}

// The synthetic person in Azure Kinect's depth-camera axes (+x right, +y down, +z forward), in the riskspace
// CSV (metres), 2 m in front of a sensor looking along world +x.
std::string writeOpticalPerson(const std::filesystem::path& dir) {
  HumanRecording r = recording(4, Vector3d(2.0, 0, -1.0));  // world, the sensor at the origin 1 m above the floor
  Eigen::Matrix3d axes;
  axes.col(0) = -Vector3d::UnitY();
  axes.col(1) = -Vector3d::UnitZ();
  axes.col(2) = Vector3d::UnitX();
  for (HumanFrame& f : r.frames)
    for (auto& p : f.position) p = axes.transpose() * p;
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "optical_person.csv").string();
  std::ofstream(path) << writeRiskspaceCsv(r);
  return path;
}

// The same person as an Azure Kinect body-tracking CSV (millimetres, the depth camera's axes).
std::string writeAzurePerson(const std::filesystem::path& dir) {
  const HumanRecording r = readRecording(writeOpticalPerson(dir));
  const std::vector<std::pair<const char*, J>> joints = {
      {"PELVIS", J::Pelvis},          {"SPINE_NAVEL", J::SpineMid},      {"SPINE_CHEST", J::SpineShoulder}, {"NECK", J::Neck},
      {"HEAD", J::Head},              {"SHOULDER_LEFT", J::ShoulderLeft}, {"ELBOW_LEFT", J::ElbowLeft},     {"WRIST_LEFT", J::WristLeft},
      {"HANDTIP_LEFT", J::HandLeft},  {"SHOULDER_RIGHT", J::ShoulderRight}, {"ELBOW_RIGHT", J::ElbowRight}, {"WRIST_RIGHT", J::WristRight},
      {"HANDTIP_RIGHT", J::HandRight}, {"HIP_LEFT", J::HipLeft},         {"KNEE_LEFT", J::KneeLeft},       {"ANKLE_LEFT", J::AnkleLeft},
      {"FOOT_LEFT", J::FootLeft},     {"HIP_RIGHT", J::HipRight},        {"KNEE_RIGHT", J::KneeRight},     {"ANKLE_RIGHT", J::AnkleRight},
      {"FOOT_RIGHT", J::FootRight}};
  std::string csv = "timestamp_usec,body_id";
  for (const auto& [name, j] : joints) csv += std::string(",") + name + "_x," + name + "_y," + name + "_z," + name + "_confidence";
  csv += "\n";
  for (size_t k = 0; k < r.frames.size(); ++k) {
    csv += std::to_string(33333 * k) + ",1";
    for (const auto& [name, j] : joints) {
      const Vector3d mm = 1000.0 * r.frames[k].position[static_cast<size_t>(j)];
      csv += std::string(",") + formatNumber(mm.x()) + std::string(",") + formatNumber(mm.y()) + std::string(",") + formatNumber(mm.z()) + ",3";
    }
    csv += "\n";
  }
  const std::string path = (dir / "azure_person.csv").string();
  std::ofstream(path) << csv;
  return path;
}

TEST(HumanPlacement, ScenarioWarnsNamingTheField) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "riskspace_placement_test";
  const std::string file = writeAzurePerson(dir);
  // The documented axes for a depth camera looking along +x: no warning.
  const SimulationConfig good = loadScenarioString(scenario(file, "{xyz: [0, 0, 1.0], axes: [-y, -z, +x]}"), "s.yaml", dir.string());
  EXPECT_TRUE(good.warnings.empty()) << (good.warnings.empty() ? "" : good.warnings[0].what());
  ASSERT_EQ(good.humans.size(), 1u);
  EXPECT_EQ(good.humans[0].track->recording().format, "azure_kinect_csv");
  // Kinect v2's axes for it: upside down, on sensor.axes at its line.
  const SimulationConfig bad = loadScenarioString(scenario(file, "{xyz: [0, 0, 1.0], axes: [+y, +z, +x]}"), "s.yaml", dir.string());
  ASSERT_FALSE(bad.warnings.empty());
  const InputError& w = bad.warnings[0];
  EXPECT_EQ(w.source(), "s.yaml");
  EXPECT_EQ(w.line(), 7);
  EXPECT_EQ(w.field(), "environment[0].human.sensor.axes");
  EXPECT_EQ(w.value().substr(0, 4), "-0.7");  // formatNumber of the median (-0.70 up to rounding)
  EXPECT_NE(w.problem().find("upside down"), std::string::npos) << w.what();
  // The same axes from an override: no line (the override's text is not the file's), the override named.
  const SimulationConfig set = loadScenarioString(scenario(file, "{xyz: [0, 0, 1.0], axes: [-y, -z, +x]}"), "s.yaml", dir.string(),
                                                  {{"environment.0.human.sensor.axes", "[+y, +z, +x]"}});
  ASSERT_EQ(set.warnings.size(), 1u);
  EXPECT_EQ(set.warnings[0].line(), 0);
  EXPECT_NE(set.warnings[0].problem().find("(from --set environment.0.human.sensor.axes=[+y, +z, +x])"), std::string::npos)
      << set.warnings[0].what();
  // Far away: on sensor.xyz.
  const SimulationConfig far = loadScenarioString(scenario(file, "{xyz: [9, 0, 1.0], axes: [-y, -z, +x]}"), "s.yaml", dir.string());
  ASSERT_EQ(far.warnings.size(), 1u);
  EXPECT_EQ(far.warnings[0].field(), "environment[0].human.sensor.xyz");
  // A riskspace CSV (metres) written in millimetres: on the file. (A vendor file in the wrong unit is the
  // reader's error: tracker_formats_test.)
  HumanRecording mm = readRecording(writeOpticalPerson(dir));
  for (HumanFrame& f : mm.frames)
    for (auto& p : f.position) p *= 1000.0;
  const std::string mm_file = (dir / "optical_person_mm.csv").string();
  std::ofstream(mm_file) << writeRiskspaceCsv(mm);
  const SimulationConfig big = loadScenarioString(scenario(mm_file, "{xyz: [0, 0, 1.0], axes: [-y, -z, +x]}"), "s.yaml", dir.string());
  bool on_file = false;
  for (const InputError& e : big.warnings)
    if (e.field() == "environment[0].human.file" && e.problem().find("millimetres read as metres") != std::string::npos) on_file = true;
  EXPECT_TRUE(on_file);
  std::filesystem::remove_all(dir);
}

#ifdef RISKSPACE_CLI
TEST(HumanPlacement, StrictMakesTheWarningAnError) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "riskspace_placement_cli_test";
  const std::string file = writeAzurePerson(dir);
  const std::string yaml = (dir / "upside_down.yaml").string();
  std::ofstream(yaml) << scenario(file, "{xyz: [0, 0, 1.0], axes: [+y, +z, +x]}");
  const std::string run = std::string(RISKSPACE_CLI) + " run " + yaml + " -q";
  const std::string err = (dir / "stderr.txt").string();
  // Without --strict: runs (exit 0), the warning on stderr.
  EXPECT_EQ(std::system((run + " -o " + (dir / "out").string() + " 2> " + err).c_str()), 0);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("warning: " + yaml + ":7: environment[0].human.sensor.axes"), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "run.json"));
  std::ifstream rj(dir / "out" / "run.json");
  const std::string run_json((std::istreambuf_iterator<char>(rj)), std::istreambuf_iterator<char>());
  EXPECT_NE(run_json.find("upside down"), std::string::npos);
  // With --strict: exit 2, nothing run.
  const int status = std::system((run + " --strict -o " + (dir / "strict").string() + " 2> /dev/null").c_str());
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "strict" / "run.json"));
  std::filesystem::remove_all(dir);
}
#endif

TEST(HumanPlacement, ShippedScenariosAreClean) {
  int people = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(kSource + "/scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const SimulationConfig c = loadScenario(e.path().string());
    people += static_cast<int>(c.humans.size());
    for (const InputError& w : c.warnings) ADD_FAILURE() << w.what();
  }
  EXPECT_GE(people, 3);  // demo, cmu_walk, openpose_table_panda
}

}  // namespace
}  // namespace riskspace
