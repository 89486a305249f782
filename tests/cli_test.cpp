// The riskspace program: `info` on built-ins and files, text and JSON, and its errors.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

#include "cli_support.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/robots.hpp"

namespace riskspace {
namespace {

using test::CliRun;
using test::run;

TEST(Cli, InfoJsonMatchesTheLibrary) {
  const CliRun r = run("info ur5e --json --q 0.1,-1.2,1.3,-0.4,0.5,0.6");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["schema"], "riskspace.info/1");
  EXPECT_EQ(j["dof"], 6);
  EXPECT_EQ(j["flange"], "tool0");
  EXPECT_EQ(j["collision_bodies"].size(), 8u);
  EXPECT_EQ(j["joints"][1]["name"], "shoulder_pan_joint");
  EXPECT_DOUBLE_EQ(j["joints"][3]["upper"].get<double>(), 3.141592653589793);
  EXPECT_DOUBLE_EQ(j["joints"][1]["acceleration"].get<double>(), 15.0);  // the sidecar's (derived from the torques)
  EXPECT_DOUBLE_EQ(j["joints"][1]["effort"].get<double>(), 150.0);
  {
    const CliRun dh = run("info ur5e_dh --json");  // the DH table gives no acceleration limits
    ASSERT_EQ(dh.status, 0) << dh.out;
    EXPECT_TRUE(nlohmann::json::parse(dh.out)["joints"][0]["acceleration"].is_null());  // unknown: null, not infinity
  }
  const Model m = loadBuiltinRobot("ur5e");
  KinematicsWorkspace ws(m);
  Eigen::VectorXd q(6);
  q << 0.1, -1.2, 1.3, -0.4, 0.5, 0.6;
  forwardKinematics(m, ws, q);
  const auto& p = ws.links[static_cast<size_t>(m.flange())].pose.translation();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(j["flange_pose"]["position"][i].get<double>(), p[i], 1e-12);
  ASSERT_EQ(j["link_poses"].size(), static_cast<size_t>(m.numLinks()));
  EXPECT_EQ(j["link_poses"][5]["link"], m.link(5).name);
}

TEST(Cli, InfoTextListsJointsBodiesAndPoses) {
  const CliRun r = run("info panda --q home");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("panda_joint4"), std::string::npos);
  EXPECT_NE(r.out.find("-3.0718"), std::string::npos);
  EXPECT_NE(r.out.find("collision bodies (13"), std::string::npos);
  EXPECT_NE(r.out.find("<- flange"), std::string::npos);
}

TEST(Cli, InfoOnAFilePath) {
  const CliRun r = run(std::string("info ") + RISKSPACE_SOURCE_DIR "/data/robots/ur5e_dh.yaml --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["robot"], "ur5e_dh");
}

TEST(Cli, ErrorsAreClearAndNonZero) {
  CliRun r = run("info ur5e --q 1,2,3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("expected 6 comma-separated values"), std::string::npos) << r.out;
  r = run("info no_such_robot");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("neither a built-in robot"), std::string::npos) << r.out;
  r = run("info ur5e --q 1,2,x,4,5,6");
  EXPECT_NE(r.out.find("(value: 'x')"), std::string::npos) << r.out;
  r = run("frobnicate");
  EXPECT_NE(r.status, 0);
}

}  // namespace
}  // namespace riskspace
