// The scenario loader: every error names the file, the 1-based line, the field path, the value and the
// problem; values land where the simulator reads them; overrides; every shipped scenario loads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <unistd.h>
#include <vector>

#include "riskspace/errors.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector3d;
using Eigen::VectorXd;

const char* const kSource = "inline.yaml";

// Lines joined by '\n': the i-th string (0-based) is line i + 1 of the document.
std::string doc(std::initializer_list<const char*> lines) {
  std::string s;
  for (const char* l : lines) s += std::string(l) + "\n";
  return s;
}

SimulationConfig load(const std::string& yaml, const ScenarioOverrides& ov = {}) {
  return loadScenarioString(yaml, kSource, RISKSPACE_SOURCE_DIR "/scenarios", ov);
}

struct Expected {
  int line;
  std::string field, value, problem;  // problem: a substring of problem()
  std::string source = kSource;
};

// Loads `yaml`, expects an InputError and compares every part of it.
void expectError(const std::string& yaml, const Expected& e, const ScenarioOverrides& ov = {}) {
  try {
    load(yaml, ov);
  } catch (const InputError& err) {
    EXPECT_EQ(err.source(), e.source) << err.what();
    EXPECT_EQ(err.line(), e.line) << err.what();
    EXPECT_EQ(err.field(), e.field) << err.what();
    EXPECT_EQ(err.value(), e.value) << err.what();
    EXPECT_NE(err.problem().find(e.problem), std::string::npos) << "problem: " << err.problem() << "\nexpected: " << e.problem;
    // what() reads "<source>:<line>: <field>: <problem> (value: '<value>')".
    std::string what = e.source + (e.line > 0 ? ":" + std::to_string(e.line) : "") + ": " + e.field + ": " + err.problem();
    if (!e.value.empty()) what += " (value: '" + e.value + "')";
    EXPECT_EQ(std::string(err.what()), what);
    return;
  } catch (const std::exception& other) {
    ADD_FAILURE() << "expected an InputError, got: " << other.what();
    return;
  }
  ADD_FAILURE() << "expected an InputError for field " << e.field << ", the scenario loaded";
}

// A temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("riskspace_scenario_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
};

// ---- unknown keys -------------------------------------------------------------------------------------

TEST(ScenarioErrors, UnknownTopLevelKeySuggestsTheClosest) {
  expectError(doc({"robot: ur5e",           // 1
                   "duration: 1.0",         // 2
                   "descripton: a typo"}),  // 3
              {3, "descripton", "descripton", "unknown key; did you mean 'description'?"});
}

TEST(ScenarioErrors, UnknownNestedKeySuggestsTheClosest) {
  expectError(doc({"robot: ur5e",                // 1
                   "duration: 1.0",              // 2
                   "controller:",                // 3
                   "  type: vic",                // 4
                   "  sigma_treshold: 0.01"}),   // 5
              {5, "controller.sigma_treshold", "sigma_treshold", "unknown key; did you mean 'sigma_threshold'?"});
  // In a flow map on one line, and deeper: a list element's map.
  expectError(doc({"robot: ur5e",                                            // 1
                   "duration: 1.0",                                          // 2
                   "environment:",                                           // 3
                   "  - name: ball",                                         // 4
                   "    shape: {type: sphere, radius: 0.1}",                 // 5
                   "    apear_at: 1.0"}),                                    // 6
              {6, "environment[0].apear_at", "apear_at", "did you mean 'appear_at'?"});
}

TEST(ScenarioErrors, UnknownKeyFarFromAnyListsTheValidKeys) {
  expectError(doc({"robot: ur5e", "duration: 1.0", "rates:", "  control: 1000", "  zzzzzzzz: 5"}),
              {5, "rates.zzzzzzzz", "zzzzzzzz", "unknown key; valid keys: control command sensing log"});
}

// ---- wrong types --------------------------------------------------------------------------------------

TEST(ScenarioErrors, StringWhereANumberIsExpected) {
  expectError(doc({"robot: ur5e", "duration: fast"}), {2, "duration", "fast", "not a number"});
  expectError(doc({"robot: ur5e",          // 1
                   "duration: 1.0",        // 2
                   "controller:",          // 3
                   "  k_r: 100",           // 4
                   "  b_r: twenty"}),      // 5
              {5, "controller.b_r", "twenty", "not a number"});
}

TEST(ScenarioErrors, ListOrMapWhereAScalarIsExpected) {
  expectError(doc({"robot: ur5e", "duration: 1.0", "rates: {control: [1000, 2000]}"}),
              {3, "rates.control", "[sequence]", "expected a number"});
  expectError(doc({"robot: ur5e", "duration: 1.0", "controller: {type: {name: vic}}"}),
              {3, "controller.type", "{map}", "expected a string"});
}

TEST(ScenarioErrors, MapWhereAListIsExpected) {
  expectError(doc({"robot: ur5e",              // 1
                   "duration: 1.0",            // 2
                   "environment:",             // 3
                   "  name: ball",             // 4
                   "  shape: {type: sphere, radius: 0.1}"}),
              {4, "environment", "{map}", "expected a list"});
}

TEST(ScenarioErrors, WrongVectorLength) {
  expectError(doc({"robot: ur5e", "duration: 1.0", "base: {xyz: [0, 0]}"}),
              {3, "base.xyz", "[sequence]", "expected a list of 3 numbers"});
  // Joint vectors are sized by the robot (the UR5e has 6 dofs).
  expectError(doc({"robot: ur5e",                     // 1
                   "duration: 1.0",                   // 2
                   "initial:",                        // 3
                   "  q: [0, -1.57, 1.57, 0, 0]"}),   // 4
              {4, "initial.q", "5 values", "expected 6 (one per dof)"});
}

// ---- out of range ------------------------------------------------------------------------------------

TEST(ScenarioErrors, NegativeRadius) {
  expectError(doc({"robot: ur5e",                               // 1
                   "duration: 1.0",                             // 2
                   "environment:",                              // 3
                   "  - name: ball",                            // 4
                   "    shape:",                                // 5
                   "      type: sphere",                        // 6
                   "      radius: -0.05"}),                     // 7
              {7, "environment[0].shape.radius", "-0.05", "must be positive"});
}

TEST(ScenarioErrors, ZeroDuration) {
  expectError(doc({"robot: ur5e", "duration: 0"}), {2, "duration", "0", "must be positive"});
  // A missing required key: the line of the map that lacks it.
  expectError(doc({"name: x", "robot: ur5e"}), {1, "duration", "", "required field is missing"});
}

TEST(ScenarioErrors, CommandRateAboveControlRate) {
  expectError(doc({"robot: ur5e",           // 1
                   "duration: 1.0",         // 2
                   "rates:",                // 3
                   "  control: 1000",       // 4
                   "  command: 2000"}),     // 5
              {5, "rates.command", "2000", "the command rate cannot exceed the control rate"});
}

TEST(ScenarioErrors, InitialConfigurationOutsideTheJointLimits) {
  // The UR5e's elbow is limited to [-pi, pi].
  expectError(doc({"robot: ur5e",                    // 1
                   "duration: 1.0",                  // 2
                   "initial:",                       // 3
                   "  q: [0, -1.5, 4, 0, 0, 0]"}),   // 4
              {4, "initial.q", "4", "joint elbow_joint starts outside its limits"});
}

TEST(ScenarioErrors, DisappearBeforeAppear) {
  expectError(doc({"robot: ur5e",                               // 1
                   "duration: 1.0",                             // 2
                   "environment:",                              // 3
                   "  - name: ball",                            // 4
                   "    shape: {type: sphere, radius: 0.1}",    // 5
                   "    appear_at: 2.0",                        // 6
                   "    disappear_at: 1.0"}),                   // 7
              {7, "environment[0].disappear_at", "1.0", "disappear_at must come after appear_at"});
}

TEST(ScenarioErrors, ErrorsInsideAMotionPathKeepTheirLines) {
  expectError(doc({"robot: ur5e",                                    // 1
                   "duration: 1.0",                                  // 2
                   "environment:",                                   // 3
                   "  - name: ball",                                 // 4
                   "    shape: {type: sphere, radius: 0.1}",         // 5
                   "    motion:",                                    // 6
                   "      type: path",                               // 7
                   "      waypoints: [[0, 0, 1], [1, 0, 1]]",        // 8
                   "      max_velocity: -1",                         // 9
                   "      max_acceleration: 1"}),                    // 10
              {9, "environment[0].motion.max_velocity", "-1", "must be positive"});
  expectError(doc({"robot: ur5e",                                    // 1
                   "duration: 1.0",                                  // 2
                   "environment:",                                   // 3
                   "  - name: ball",                                 // 4
                   "    shape: {type: sphere, radius: 0.1}",         // 5
                   "    motion:",                                    // 6
                   "      type: path",                               // 7
                   "      waypoints: [[0, 0, 1], [1, 0, 1]]",        // 8
                   "      tims: [0, 1]"}),                           // 9
              {9, "environment[0].motion.tims", "tims", "did you mean 'times'?"});
}

// ---- choices ------------------------------------------------------------------------------------------

TEST(ScenarioErrors, UnknownChoiceSuggestsTheClosest) {
  expectError(doc({"robot: ur5e",      // 1
                   "duration: 1.0",    // 2
                   "controller:",      // 3
                   "  type: vik"}),    // 4
              {4, "controller.type", "vik",
               "unknown choice (expected one of: vic, transpose_jacobian, velocity_level, none, ssm); did you mean 'vic'?"});
}

// ---- files --------------------------------------------------------------------------------------------

TEST(ScenarioErrors, MissingScenarioFile) {
  const std::string path = "/nonexistent-riskspace-dir/missing.yaml";
  try {
    loadScenario(path);
    ADD_FAILURE() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), path);
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(e.field(), "scenario");
    EXPECT_EQ(e.value(), path);
    EXPECT_EQ(e.problem(), "cannot open the file: no such file");
  }
}

TEST(ScenarioErrors, MissingRobotFile) {
  const TempDir dir;
  const fs::path scenario = dir.write("s.yaml", doc({"name: s", "robot: robots/missing.urdf", "duration: 1.0"}));
  try {
    loadScenario(scenario.string());
    ADD_FAILURE() << "loaded a scenario with a missing robot";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), scenario.string());
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.field(), "robot");
    EXPECT_EQ(e.value(), "robots/missing.urdf");
    // The path it looked for is relative to the scenario's directory.
    EXPECT_NE(e.problem().find((dir.path / "robots/missing.urdf").string()), std::string::npos) << e.problem();
  }
}

TEST(ScenarioLoad, RelativeRobotPathsAreRelativeToTheScenarioFile) {
  const TempDir dir;
  dir.write("robots/arm_dh.yaml", builtinRobotFile("ur5e_dh.yaml"));
  const fs::path scenario = dir.write("s.yaml", doc({"robot: robots/arm_dh.yaml", "duration: 1.0"}));
  const SimulationConfig c = loadScenario(scenario.string());
  EXPECT_EQ(c.model.name(), "ur5e_dh");
  EXPECT_EQ(c.model.dof(), 6);
  EXPECT_EQ(c.name, "s");  // no name: the file's stem
  EXPECT_EQ(c.source, scenario.string());
  EXPECT_TRUE(c.urdf_text.empty());
}

// ---- names --------------------------------------------------------------------------------------------

TEST(ScenarioErrors, DuplicateEnvironmentBodyNames) {
  expectError(doc({"robot: ur5e",                               // 1
                   "duration: 1.0",                             // 2
                   "environment:",                              // 3
                   "  - name: ball",                            // 4
                   "    shape: {type: sphere, radius: 0.1}",    // 5
                   "  - name: ball",                            // 6
                   "    shape: {type: sphere, radius: 0.2}"}),  // 7
              {6, "environment[1].name", "ball", "two environment bodies have this name"});
}

TEST(ScenarioErrors, ExcludedPairNamingANonexistentBody) {
  expectError(doc({"robot: ur5e",                                  // 1
                   "duration: 1.0",                                // 2
                   "risk:",                                        // 3
                   "  excluded:",                                  // 4
                   "    - [forearm_link, table]",                  // 5
                   "    - [forearm_link, ghost]",                  // 6
                   "environment:",                                 // 7
                   "  - name: table",                              // 8
                   "    shape: {type: box, size: [1, 1, 0.1]}"}),  // 9
              {6, "risk.excluded[1][1]", "ghost", "neither a link of the robot nor an environment body"});
}

TEST(ScenarioErrors, ExcludedPairOfTwoEnvironmentBodies) {
  expectError(doc({"robot: ur5e",                                  // 1
                   "duration: 1.0",                                // 2
                   "risk:",                                        // 3
                   "  excluded:",                                  // 4
                   "    - [table, wall]",                          // 5
                   "environment:",                                 // 6
                   "  - name: table",                              // 7
                   "    shape: {type: box, size: [1, 1, 0.1]}",    // 8
                   "  - name: wall",                               // 9
                   "    shape: {type: box, size: [0.1, 1, 1]}"}),  // 10
              {5, "risk.excluded[0]", "[table, wall]", "a pair needs a link of the robot"});
}

TEST(ScenarioErrors, JointGainsAreNumbersNotConfigurations) {
  // 'home' is a configuration, not a gain; negative gains are refused; one number means every dof.
  const std::string head = "robot: ur5e\nduration: 1.0\nnominal:\n  type: joint_impedance\n";
  expectError(head + "  stiffness: home\n", {5, "nominal.stiffness", "home", "not a number"});
  expectError(head + "  damping: [1, 1, -2, 1, 1, 1]\n", {5, "nominal.damping", "-2", "dampings must be finite and not negative"});
  const SimulationConfig c = load(head + "  stiffness: 25\n  damping: [1, 2, 3, 4, 5, 6]\n");
  EXPECT_EQ(c.nominal.joint.stiffness, Eigen::VectorXd::Constant(6, 25.0));
  EXPECT_DOUBLE_EQ(c.nominal.joint.damping[2], 3.0);
  expectError("robot: ur5e\nduration: 1.0\ninitial: {qd: home}\n", {3, "initial.qd", "home", "expected 'zero' or a list of 6 joint velocities"});
}

TEST(ScenarioErrors, SelfBufferIsRead) {
  EXPECT_DOUBLE_EQ(load("robot: ur5e\nduration: 1.0\nrisk: {self_buffer: 0.02}\n").risk.self_buffer, 0.02);
  expectError("robot: ur5e\nduration: 1.0\nrisk: {self_buffer: 0}\n", {3, "risk.self_buffer", "0", "must be positive"});
}

TEST(ScenarioErrors, MujocoPlantNeedsAUrdfRobot) {
  expectError(doc({"robot: ur5e_dh",      // 1
                   "duration: 1.0",       // 2
                   "plant:",              // 3
                   "  type: mujoco"}),    // 4
              {4, "plant.type", "mujoco", "the MuJoCo plant needs a robot described by a URDF"});
}

// ---- YAML syntax --------------------------------------------------------------------------------------

TEST(ScenarioErrors, MalformedYamlNamesTheLine) {
  expectError(doc({"robot: ur5e",                  // 1
                   "duration: 1.0",                // 2
                   "controller: type: vic",        // 3
                   "plant: {type: kinematic}"}),   // 4
              {3, "YAML", "", "malformed YAML: illegal map value"});
  expectError(doc({"robot: ur5e", "duration: 1.0", "- a list item"}), {3, "YAML", "", "malformed YAML"});
  expectError(doc({"- robot: ur5e"}), {1, "(document)", "", "a scenario is a map of keys"});
}

// ---- overrides ----------------------------------------------------------------------------------------

const std::string kWithBall = doc({"robot: ur5e",                              // 1
                                   "duration: 1.0",                            // 2
                                   "controller: {type: vic, sigma_threshold: 0.01}",  // 3
                                   "environment:",                             // 4
                                   "  - name: ball",                           // 5
                                   "    shape: {type: sphere, radius: 0.1}",   // 6
                                   "    appear_at: 0.25"});                    // 7

TEST(ScenarioOverrides, NestedKeysAndListIndicesAreApplied) {
  const SimulationConfig base = load(kWithBall);
  EXPECT_EQ(base.vic.sigma_threshold, 0.01);
  EXPECT_EQ(base.scripts[0].appear_at, 0.25);
  const SimulationConfig c = load(kWithBall, {{"controller.sigma_threshold", "0.02"},
                                              {"environment.0.appear_at", "0.5"},
                                              {"environment.0.shape.radius", "0.3"},
                                              {"rates.sensing", "60"},  // creates the rates section
                                              {"controller.type", "none"}});
  EXPECT_EQ(c.vic.sigma_threshold, 0.02);
  EXPECT_EQ(c.scripts[0].appear_at, 0.5);
  EXPECT_EQ(std::get<Sphere>(c.scene.bodies[0].shape).radius, 0.3);
  EXPECT_EQ(c.rates.sensing, 60.0);
  EXPECT_EQ(c.rates.control, Rates{}.control);  // the rest of the created section keeps its defaults
  EXPECT_EQ(c.avoidance, AvoidanceKind::None);
  // A YAML list as a value.
  const SimulationConfig q = load(kWithBall, {{"initial.q", "[0, -1, 1, 0, 0.5, 0]"}});
  EXPECT_EQ(q.q0, (VectorXd(6) << 0, -1, 1, 0, 0.5, 0).finished());
  // The resolved text carries the override.
  const std::string resolved = resolvedScenarioText(kWithBall, kSource, {{"environment.0.appear_at", "0.5"}});
  EXPECT_EQ(load(resolved).scripts[0].appear_at, 0.5);
}

TEST(ScenarioOverrides, BadListIndex) {
  for (const char* index : {"1", "-1", "x"}) {
    const std::string key = std::string("environment.") + index + ".appear_at";
    try {
      load(kWithBall, {{key, "0.5"}});
      ADD_FAILURE() << key;
    } catch (const InputError& e) {
      EXPECT_EQ(e.source(), kSource);
      EXPECT_EQ(e.line(), 0);  // not in the file
      EXPECT_EQ(e.field(), "--set " + key);
      EXPECT_EQ(e.value(), index);
      EXPECT_EQ(e.problem(), "not an index of the list");
    }
  }
  // The index as the last part of the key.
  try {
    load(kWithBall, {{"environment.4", "{name: b, shape: {type: point}}"}});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--set environment.4");
    EXPECT_EQ(e.value(), "4");
  }
}

TEST(ScenarioOverrides, AnOverrideThroughASingleValue) {
  // duration is a number: it has no keys to set, in the middle of a key or at its end.
  expectError(kWithBall, {0, "--set duration.x", "x", "'duration' is a single value, not a map or a list"}, {{"duration.x", "1"}});
  expectError(kWithBall, {0, "--set duration.x.y", "x", "'duration' is a single value, not a map or a list"}, {{"duration.x.y", "1"}});
}

TEST(ScenarioOverrides, AnOverrideCreatingAnUnknownKeyIsReported) {
  // Not in the file: no line, and the problem names the override.
  expectError(kWithBall,
              {0, "controller.sigma_treshold", "sigma_treshold",
               "unknown key; did you mean 'sigma_threshold'? (from --set controller.sigma_treshold=0.02)"},
              {{"controller.sigma_treshold", "0.02"}});
  expectError(kWithBall, {0, "duraton", "duraton", "did you mean 'duration'? (from --set duraton=2)"}, {{"duraton", "2"}});
  // A key created inside a section the override also created.
  expectError(kWithBall, {0, "plant.type", "", "required field is missing"}, {{"plant.saturate", "false"}});
}

TEST(ScenarioOverrides, BadValuesFromAnOverrideNameTheOverride) {
  expectError(kWithBall, {0, "controller.sigma_threshold", "-5", "must be positive (from --set controller.sigma_threshold=-5)"},
              {{"controller.sigma_threshold", "-5"}});
  expectError(kWithBall, {0, "environment[0].shape.radius", "-1", "must be positive (from --set environment.0.shape="},
              {{"environment.0.shape", "{type: sphere, radius: -1}"}});
  // An override that makes a value in the file wrong: the error is at that value's line in the file.
  const std::string timed = doc({"robot: ur5e",                              // 1
                                 "duration: 1.0",                            // 2
                                 "environment:",                             // 3
                                 "  - name: ball",                           // 4
                                 "    shape: {type: sphere, radius: 0.1}",   // 5
                                 "    appear_at: 0.25",                      // 6
                                 "    disappear_at: 0.75"});                 // 7
  expectError(timed, {7, "environment[0].disappear_at", "0.75", "disappear_at must come after appear_at"},
              {{"environment.0.appear_at", "0.8"}});
  // A malformed value.
  try {
    load(kWithBall, {{"duration", "[1, 2"}});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--set duration");
    EXPECT_EQ(e.value(), "[1, 2");
    EXPECT_NE(e.problem().find("not a YAML value"), std::string::npos) << e.problem();
  }
}

// ---- values land in the configuration -----------------------------------------------------------------

TEST(ScenarioLoad, ValuesLandInTheConfiguration) {
  const SimulationConfig c = load(doc({
      "name: full",
      "robot: ur5e",
      "base: {xyz: [0.1, -0.2, 0.3], rpy: [0, 0, pi/2]}",
      "initial: {q: [0.1, -1.2, 1.3, -1.4, -1.5, 0.6], qd: [0.01, 0, 0, 0, 0, -0.02]}",
      "duration: 2.5",
      "rates: {control: 10000, command: 250, sensing: 50, log: 100}",
      "plant: {type: kinematic, saturate: false}",
      "risk: {cartesian_buffer: 0.3, joint_buffer_deg: 5, shaping: quartic, self_collision: false}",
      "controller: {type: transpose_jacobian, bandwidth: 8, damping_ratio: 0.7, sigma_threshold: 0.02, k_x: 12}",
      "nominal:",
      "  type: joint_impedance",
      "  omega: 3",
      "  trajectory:",
      "    waypoints: [home, [0.2, -1.0, 1.0, -1.5, -1.5, 0.0]]",
      "    times: [0.5, 2.0]",
      "    blend: rest_to_rest",
      "environment:",
      "  - name: ball",
      "    shape: {type: sphere, radius: 0.05}",
      "    pose: {xyz: [0.5, 0, 0.4]}",
      "    appear_at: 0.75",
      "    disappear_at: 2.0",
      "  - name: table",
      "    fixed: true",
      "    shape: {type: box, size: [1, 1, 0.1], xyz: [0, 0, -0.05]}",
      "output: {pairs: false}",
  }));
  EXPECT_EQ(c.name, "full");
  EXPECT_EQ(c.source, kSource);
  EXPECT_EQ(c.duration, 2.5);
  EXPECT_EQ(c.rates.control, 10000.0);
  EXPECT_EQ(c.rates.command, 250.0);
  EXPECT_EQ(c.rates.sensing, 50.0);
  EXPECT_EQ(c.rates.log, 100.0);
  EXPECT_EQ(c.plant, PlantKind::Kinematic);
  EXPECT_FALSE(c.saturate);
  EXPECT_FALSE(c.record_pairs);
  EXPECT_EQ(c.q0, (VectorXd(6) << 0.1, -1.2, 1.3, -1.4, -1.5, 0.6).finished());
  EXPECT_EQ(c.qd0, (VectorXd(6) << 0.01, 0, 0, 0, 0, -0.02).finished());
  // Gains from the bandwidth: k_r = ω², b_r = 2 ζ ω, for the VIC and the transpose Jacobian alike.
  EXPECT_EQ(c.avoidance, AvoidanceKind::TransposeJacobian);
  EXPECT_NEAR(c.vic.gains.k_r, 64.0, 1e-12);
  EXPECT_NEAR(c.vic.gains.b_r, 2 * 0.7 * 8, 1e-12);
  EXPECT_NEAR(c.transpose_jacobian.k_r, 64.0, 1e-12);
  EXPECT_NEAR(c.transpose_jacobian.b_r, 11.2, 1e-12);
  EXPECT_EQ(c.transpose_jacobian.k_x, 12.0);
  EXPECT_EQ(c.velocity_level.k_x, 12.0);
  EXPECT_EQ(c.vic.sigma_threshold, 0.02);
  // Risk options; degrees become radians.
  EXPECT_EQ(c.risk.cartesian_buffer, 0.3);
  EXPECT_NEAR(c.risk.joint_buffer, 5 * std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(c.risk.shaping, RiskShaping::Quartic);
  EXPECT_FALSE(c.risk.self_collision);
  EXPECT_TRUE(c.risk.joint_limits);
  // The base pose is applied to the model (on top of the robot's own base): the root frame moves by it.
  const Model plain = loadBuiltinRobot("ur5e");
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = Vector3d(0.1, -0.2, 0.3);
  shift.linear() = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT(((shift * plain.base()).matrix() - c.model.base().matrix()).cwiseAbs().maxCoeff(), 1e-12);
  KinematicsWorkspace k_plain(plain), k_moved(c.model);
  forwardKinematics(plain, k_plain, c.q0);
  forwardKinematics(c.model, k_moved, c.q0);
  const int flange = c.model.flange();
  const Vector3d p_plain = k_plain.links[static_cast<size_t>(flange)].pose.translation();
  const Vector3d p_moved = k_moved.links[static_cast<size_t>(flange)].pose.translation();
  EXPECT_LT((shift * p_plain - p_moved).norm(), 1e-12);
  EXPECT_GT((p_plain - p_moved).norm(), 0.1);
  // The nominal task and its trajectory ("home" is the model's home), times as written.
  EXPECT_EQ(c.nominal.kind, NominalTask::Kind::JointImpedance);
  EXPECT_EQ(c.nominal.joint.stiffness, VectorXd::Constant(6, 9.0));
  EXPECT_EQ(c.nominal.joint.damping, VectorXd::Constant(6, 6.0));
  EXPECT_EQ(c.nominal.joint_setpoint, c.q0);
  ASSERT_TRUE(c.nominal.joint_path.has_value());
  EXPECT_EQ(c.nominal.joint_path->times(), (std::vector<double>{0.5, 2.0}));
  EXPECT_EQ(c.nominal.joint_path->blend(), TrajectoryBlend::RestToRest);
  VectorXd p(6), v(6), a(6);
  c.nominal.joint_path->sample(0.0, p, v, a);
  EXPECT_EQ(p, c.model.home());
  c.nominal.joint_path->sample(2.0, p, v, a);
  EXPECT_LT((p - (VectorXd(6) << 0.2, -1.0, 1.0, -1.5, -1.5, 0.0).finished()).norm(), 1e-12);
  // The environment: bodies, poses, scripts.
  ASSERT_EQ(c.scene.bodies.size(), 2u);
  ASSERT_EQ(c.scripts.size(), 2u);
  EXPECT_EQ(c.scene.bodies[0].name, "ball");
  EXPECT_EQ(std::get<Sphere>(c.scene.bodies[0].shape).radius, 0.05);
  EXPECT_EQ(c.scene.bodies[0].pose.translation(), Vector3d(0.5, 0, 0.4));
  EXPECT_FALSE(c.scene.bodies[0].fixed);
  EXPECT_EQ(c.scripts[0].appear_at, 0.75);
  EXPECT_EQ(c.scripts[0].disappear_at, 2.0);
  EXPECT_FALSE(c.scripts[0].path.has_value());
  EXPECT_TRUE(c.scene.bodies[1].fixed);
  EXPECT_EQ(std::get<Box>(c.scene.bodies[1].shape).half_extents, Vector3d(0.5, 0.5, 0.05));
  EXPECT_TRUE(std::isinf(c.scripts[1].appear_at) && c.scripts[1].appear_at < 0);
  EXPECT_TRUE(std::isinf(c.scripts[1].disappear_at) && c.scripts[1].disappear_at > 0);
}

TEST(ScenarioLoad, DefaultsAndAMovingBody) {
  const SimulationConfig c = load(doc({
      "robot: ur5e",
      "duration: 1.0",
      "controller: {bandwidth_hz: 2}",
      "environment:",
      "  - name: hand",
      "    shape: {type: capsule, a: [0, 0, 0], b: [0.2, 0, 0], radius: 0.04}",
      "    motion: {type: path, waypoints: [[0.6, 0.4, 0.4], [0.6, -0.4, 0.4]], times: [0.2, 1.0], blend: spline}",
  }));
  EXPECT_EQ(c.name, "inline");
  EXPECT_EQ(c.avoidance, AvoidanceKind::VirtualImpedance);
  EXPECT_EQ(c.q0, c.model.home());
  EXPECT_TRUE(c.qd0.isZero());
  EXPECT_TRUE(c.saturate);
  EXPECT_TRUE(c.record_pairs);
  const double omega = 2 * std::numbers::pi * 2;
  EXPECT_NEAR(c.vic.gains.k_r, omega * omega, 1e-9);
  EXPECT_NEAR(c.vic.gains.b_r, 2 * omega, 1e-12);
  // Default nominal: joint impedance holding the initial configuration at 4 rad/s.
  EXPECT_EQ(c.nominal.kind, NominalTask::Kind::JointImpedance);
  EXPECT_EQ(c.nominal.joint.stiffness, VectorXd::Constant(6, 16.0));
  EXPECT_EQ(c.nominal.joint_setpoint, c.q0);
  ASSERT_TRUE(c.scripts[0].path.has_value());
  EXPECT_EQ(c.scripts[0].path->dimension(), 3);
  EXPECT_EQ(c.scripts[0].path->times(), (std::vector<double>{0.2, 1.0}));
  VectorXd p(3), v(3), a(3);
  c.scripts[0].path->sample(1.0, p, v, a);
  EXPECT_LT((p - Vector3d(0.6, -0.4, 0.4)).norm(), 1e-12);
}

// ---- shipped scenarios --------------------------------------------------------------------------------

TEST(ScenarioLoad, EveryShippedScenarioLoads) {
  int loaded = 0;
  for (const auto& entry : fs::recursive_directory_iterator(RISKSPACE_SOURCE_DIR "/scenarios")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    try {
      const SimulationConfig c = loadScenario(entry.path().string());
      EXPECT_GT(c.model.dof(), 0);
      EXPECT_GT(c.duration, 0);
      EXPECT_EQ(c.scripts.size(), c.scene.bodies.size());
      EXPECT_EQ(c.q0.size(), c.model.dof());
      ++loaded;
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
    }
  }
  std::printf("[ scenarios] %d files loaded\n", loaded);
  EXPECT_GE(loaded, 7);  // scenarios/paper/ alone has seven
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

// `robot` as a map: the limits of named joints replaced, another sidecar, and the errors.
TEST(ScenarioRobot, LimitsAndSidecarCanBeOverriddenWithoutCopyingTheRobot) {
  const SimulationConfig plain = load(doc({"robot: ur5e", "duration: 1"}));
  const SimulationConfig c = load(doc({"robot:", "  model: ur5e", "  acceleration_limits: {shoulder_lift_joint: 5, wrist_3_joint: 40}",
                                       "  velocity_limits: {elbow_joint: 1.5}", "  effort_limits: {shoulder_pan_joint: 100}",
                                       "duration: 1"}));
  const int lift = 1, elbow = 2, w3 = 5, pan = 0;
  EXPECT_EQ(c.model.accelerationLimits()[lift], 5.0);
  EXPECT_EQ(c.model.accelerationLimits()[w3], 40.0);
  EXPECT_EQ(c.model.velocityLimits()[elbow], 1.5);
  EXPECT_EQ(c.model.effortLimits()[pan], 100.0);
  EXPECT_EQ(c.model.link(c.model.dofLink(lift)).joint.limits.acceleration, 5.0);  // the joint's own limits too
  // Everything else as the built-in has it, and the MuJoCo plant still has the URDF.
  EXPECT_EQ(c.model.accelerationLimits()[elbow], plain.model.accelerationLimits()[elbow]);
  EXPECT_EQ(c.model.velocityLimits()[lift], plain.model.velocityLimits()[lift]);
  EXPECT_EQ(c.urdf_text, plain.urdf_text);
  EXPECT_EQ(c.model.numBodies(), plain.model.numBodies());

  expectError(doc({"robot:", "  model: ur5e", "  acceleration_limits: {elbow: 5}", "duration: 1"}),
              {3, "robot.acceleration_limits", "elbow", "not a joint of the robot; did you mean 'elbow_joint'?"});
  expectError(doc({"robot:", "  model: ur5e", "  velocity_limits: {elbow_joint: 0}", "duration: 1"}),
              {3, "robot.velocity_limits.elbow_joint", "0", "must be positive"});
  expectError(doc({"robot:", "  model: ur5e", "  sidecar: nowhere.yaml", "duration: 1"}),
              {3, "robot.sidecar", "nowhere.yaml", "no such sidecar file"});
  expectError(doc({"robot:", "  modl: ur5e", "duration: 1"}), {2, "robot.modl", "modl", "did you mean 'model'?"});

  // Another sidecar: the built-in URDF with two capsules only (the other links left without bodies on purpose).
  const fs::path dir = fs::temp_directory_path() / ("riskspace_sidecar_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "two.riskspace.yaml") << "flange: tool0\n"
                                               "unprotected: [base_link_inertia, shoulder_link, wrist_1_link, wrist_2_link, wrist_3_link]\n"
                                               "collision:\n"
                                               "  upper_arm_link: [{type: capsule, a: [0, 0, 0.138], b: [-0.425, 0, 0.138], radius: 0.06}]\n"
                                               "  forearm_link: [{type: capsule, a: [0, 0, 0.007], b: [-0.3922, 0, 0.007], radius: 0.045}]\n";
  const SimulationConfig s = loadScenarioString(doc({"robot: {model: ur5e, sidecar: two.riskspace.yaml}", "duration: 1"}), kSource,
                                                dir.string());
  EXPECT_EQ(s.model.numBodies(), 2);
  EXPECT_EQ(s.urdf_text, plain.urdf_text);
  try {
    loadScenarioString(doc({"robot: {model: ur5e_dh, sidecar: two.riskspace.yaml}", "duration: 1"}), kSource, dir.string());
    ADD_FAILURE() << "a DH table took a sidecar";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a DH table has no sidecar"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace riskspace

namespace riskspace {
namespace {

// Per-body buffers: a table gets a smaller d̄ than the person beside it; the pairs and the run say so.
TEST(ScenarioBuffers, EachBodyCanHaveItsOwnBuffer) {
  const SimulationConfig c = load(doc({"robot: ur5e", "duration: 0.05", "risk: {cartesian_buffer: 0.3}", "environment:",
                                       "  - {name: table, shape: {type: box, size: [1, 1, 0.1]}, pose: {xyz: [0.6, 0, -0.2]}, fixed: true, buffer: 0.05}",
                                       "  - {name: ball, shape: {type: sphere, radius: 0.05}, pose: {xyz: [0.5, 0.3, 0.5]}}"}));
  EXPECT_EQ(c.scene.bodies[0].buffer, 0.05);
  EXPECT_EQ(c.scene.bodies[1].buffer, 0.0);  // the default: d_C
  const RiskSpace space(c.model, c.scene, c.risk);
  int table = 0, ball = 0;
  for (const RiskPair& p : space.pairs()) {
    if (p.kind != PairKind::Environment) continue;
    if (p.body_b == 0) {
      EXPECT_EQ(p.buffer, 0.05) << p.name;
      ++table;
    } else {
      EXPECT_EQ(p.buffer, 0.3) << p.name;
      ++ball;
    }
  }
  EXPECT_GT(table, 0);
  EXPECT_GT(ball, 0);
  expectError(doc({"robot: ur5e", "duration: 1", "environment:", "  - {name: ball, shape: {type: sphere, radius: 0.05}, buffer: -1}"}),
              {4, "environment[0].buffer", "-1", "must be positive"});
}

}  // namespace
}  // namespace riskspace
