// The catalogue of bad input (docs/reliability.md), case by case through the riskspace program: each is
// exit status 2 with an error naming the file, field and value (never 3, an internal error), within a
// bounded time (each command runs under `timeout 60`: a hang reads 124), and no run folder left behind.
// Before these limits the cases below ran for hours, ended with exit 3 and a bare library message
// (std::stod, nlohmann's number overflow, std::filesystem), read /dev/zero forever, or ran to the end with
// every command non-finite and exit 0.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <string>
#include <vector>

#include "cli_support.hpp"

namespace riskspace {
namespace {

using test::CliRun;
namespace fs = std::filesystem;

// The riskspace program under `timeout 60`: a command that hangs ends with status 124.
CliRun run(const std::string& args) { return test::shell("timeout 60 " + std::string(RISKSPACE_CLI) + " " + args); }

class CliReliability : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("riskspace_cli_reliability_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string demo() const { return std::string(RISKSPACE_SOURCE_DIR) + "/scenarios/demo.yaml"; }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // Runs the demo with overrides into out/ and checks the error: exit 2, the fragment, no folder.
  void expectRefused(const std::string& sets, const std::string& fragment) {
    const std::string out = path("out");
    const CliRun r = run("run " + demo() + " -q -o " + out + " " + sets);
    SCOPED_TRACE(sets);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find(fragment), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("error: std::"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(out)) << "a run folder was left behind";
  }
  fs::path dir_;
};

TEST_F(CliReliability, DurationsAndRatesBeyondTheDocumentedBoundsAreRefusedAtLoad) {
  expectRefused("--set duration=1e10", "duration: a magnitude above 1e9");
  expectRefused("--set duration=100000", "duration: above the largest value riskspace takes, 86400 s");
  expectRefused("--set duration=20000", "duration: at rates.control 20000 Hz this is 400000000 control cycles, more than the 200000000 a run may take");
  expectRefused("--set duration=5000 --set rates.log=1000", "log rows, more than the 2000000 a run may write");
  expectRefused("--set duration=1e-12", "shorter than one control cycle");
  expectRefused("--set rates.control=1e12", "rates.control: a magnitude above 1e9");
  expectRefused("--set rates.control=5e6", "rates.control: above the largest value riskspace takes, 1000000 Hz");
  expectRefused("--set rates.control=1 --set rates.log=1 --set rates.command=1 --set rates.sensing=1",
                "below the least control rate riskspace runs, 10 Hz");
}

TEST_F(CliReliability, AbsurdFiniteValuesAreRefusedAtLoad) {
  expectRefused("--set controller.k_r=1e308", "controller.k_r: a magnitude above 1e9");
  // Finite and below the magnitude bound, but more than 20 kHz integrates (ω Δt = 1.58).
  expectRefused("--set controller.k_r=1e9", "controller.k_r: k_r 1e+09 is a bandwidth √k_r of 3.162e+04 rad/s, more than 20000 Hz control integrates (ω Δt = 1.58, at most 0.5)");
  expectRefused("--set controller.b_r=1e5", "controller.b_r: b_r 1e+05 is a damping rate of 1e+05 1/s, more than 20000 Hz control integrates (b Δt = 5, at most 1)");
  expectRefused("--set nominal.k_x=1e9", "nominal.k_x:");
  expectRefused("--set risk.cartesian_buffer=100", "risk.cartesian_buffer: above the largest value riskspace takes, 10 m");
  expectRefused("--set environment.0.human.inflate_by=100", "inflate_by: above the largest value riskspace takes, 10 m");
  expectRefused("--set 'initial.qd=[100,0,0,0,0,0]'", "initial.qd: joint shoulder_pan_joint starts faster than its velocity limit");
  expectRefused("--set 'nominal.trajectory.times=[0,1e-300,2e-300,3e-300]'", "less than 1 ms after the waypoint before");
}

TEST_F(CliReliability, NumbersBeyondTheDoubleRangeAreInputErrors) {
  expectRefused("--set 'initial.q=[1e999 pi,0,0,0,0,0]'", "initial.q[0]: not a finite number");
  // A 50 000-digit angle factor: parsed without recursion (std::regex overflowed its stack on such text).
  expectRefused("--set 'initial.q=[" + std::string(50000, '7') + "pi,0,0,0,0,0]'", "not a finite number");
}

TEST_F(CliReliability, TextThatIsNotUtf8IsAnInputError) {
  std::string text = test::slurp(demo());
  const size_t at = text.find("name: demo");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 10, "name: \"d\xff\xfe\"");
  // The scenario's relative paths start at its folder: write it next to the original.
  const std::string file = std::string(RISKSPACE_SOURCE_DIR) + "/scenarios/.utf8_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(file, std::ios::binary) << text;
  const CliRun r = run("run " + file + " -q -o " + path("out"));
  fs::remove(file);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(": text: not valid UTF-8 (byte "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("name: \"d\\xff\\xfe\""), std::string::npos) << r.out;  // the bytes shown escaped
  EXPECT_FALSE(fs::exists(path("out")));
  // The same bytes from the command line.
  expectRefused("--set \"name=d$(printf '\\377')\"", "name: not valid UTF-8 text (from --set name=d\\xff) (value: 'd\\xff')");
  // And in a URDF (a link's name): refused before the XML parser, with the line.
  const std::string urdf = path("bad.urdf");
  std::ofstream(urdf, std::ios::binary) << "<robot name=\"r\">\n  <link name=\"\xff\"/>\n</robot>\n";
  const CliRun u = run("info " + urdf);
  EXPECT_EQ(u.status, 2) << u.out;
  EXPECT_NE(u.out.find(urdf + ":2: text: not valid UTF-8"), std::string::npos) << u.out;
}

TEST_F(CliReliability, SpecialFilesAreRefusedInsteadOfReadForever) {
  expectRefused("--set environment.0.human.file=/dev/zero", "/dev/zero: file: is not a regular file (a device, FIFO or socket)");
  const std::string fifo = path("fifo");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expectRefused("--set environment.0.human.file=" + fifo, "is not a regular file");
  expectRefused("--set environment.0.human.file=" + dir_.string(), "");  // a folder: OpenPose frames, none here
  const CliRun r = run("run " + fifo + " -q -o " + path("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("is not a regular file"), std::string::npos) << r.out;
}

TEST_F(CliReliability, OutputOntoAFileIsAnInputError) {
  const std::string file = path("a_file");
  std::ofstream(file) << "x";
  CliRun r = run("sweep " + demo() + " -o " + file + " --set controller.k_r=50,100");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(file + ": --output: exists and is not a folder"), std::string::npos) << r.out;
  r = run("run " + demo() + " -q -o " + file + " --set duration=0.1");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("exists and is not a folder"), std::string::npos) << r.out;
  EXPECT_EQ(test::slurp(file), "x");
}

TEST_F(CliReliability, AFailedRunLeavesNoHalfWrittenFolder) {
  // A live person: the scenario loads, and simulate() refuses it after the run folder was set up.
  std::string text = test::slurp(demo());
  const size_t at = text.find("      file: ../data/humans/kinect2_reach_toward_sensor.csv\n      format: kinect2_csv\n");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("      file: ../data/humans/kinect2_reach_toward_sensor.csv\n      format: kinect2_csv\n").size(),
               "      source: tcp://127.0.0.1:5599\n");
  for (const char* key : {"      time_offset: -1.2\n", "      time_scale: 1\n"}) text.replace(text.find(key), std::string(key).size(), "");
  const std::string file = path("live.yaml");
  std::ofstream(file) << text;
  const CliRun r = run("run " + file + " -q -o " + path("out"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("is a live person"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(path("out"))) << "the run folder it created is removed";
  // Into a folder that exists, only riskspace's files are removed; the user's stay.
  fs::create_directories(path("mine"));
  std::ofstream(path("mine/notes.txt")) << "keep";
  const CliRun r2 = run("run " + file + " -q -o " + path("mine"));
  EXPECT_EQ(r2.status, 2) << r2.out;
  EXPECT_TRUE(fs::exists(path("mine/notes.txt")));
  EXPECT_FALSE(fs::exists(path("mine/timeseries.csv")));
  EXPECT_FALSE(fs::exists(path("mine/run.json")));
}

TEST_F(CliReliability, ARunFolderWithNumbersBeyondTheDoubleRangeIsAnInputError) {
  const std::string out = path("run");
  ASSERT_EQ(run("run " + demo() + " -q -o " + out + " --set duration=0.05").status, 0);
  std::string summary = test::slurp(out + "/summary.json");
  const size_t at = summary.find("\"duration_s\": ");
  ASSERT_NE(at, std::string::npos);
  summary.insert(at + 14, "1e999, \"was\": ");
  std::ofstream(out + "/summary.json") << summary;
  for (const std::string cmd : {"report " + out + " -o " + path("r.html"), "export " + out + " --mcap " + path("r.mcap")}) {
    const CliRun r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << "\n" << r.out;
    EXPECT_NE(r.out.find("summary.json: summary.json: not readable JSON"), std::string::npos) << r.out;
  }
}

TEST_F(CliReliability, ARobotInMillimetresReadAsMetresIsWarnedAbout) {
  // A UR5e-sized arm written in millimetres: its joint offsets add up to 1 000 m.
  const std::string urdf = path("mm.urdf");
  std::ofstream(urdf) << "<robot name=\"mm\"><link name=\"base\"/>"
                         "<link name=\"arm\"><collision><geometry><sphere radius=\"50\"/></geometry></collision></link>"
                         "<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>"
                         "<origin xyz=\"0 0 1000\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>"
                         "</joint></robot>\n";
  const CliRun r = run("info " + urdf);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("the robot reaches up to 1e+03 m from its base"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("a model in millimetres read as metres?"), std::string::npos) << r.out;
  // The built-in robots are not warned about.
  const CliRun ur = run("info ur5e");
  EXPECT_EQ(ur.out.find("reaches up to"), std::string::npos) << ur.out;
}

}  // namespace
}  // namespace riskspace
