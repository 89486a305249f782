// The soak test's short version (docs/soak.md): 60 simulated seconds of random people around the UR5e at
// 20 kHz, in six segments, with sensor faults injected; riskspace_soak run as a program, its soak.json read.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"

namespace riskspace {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::readJson;
using test::shell;
using test::TempDir;

constexpr const char* kSoak = RISKSPACE_SOAK;
constexpr int kSeed = 7;            // fixed: a failure reproduces with `riskspace_soak --seed 7 ...`
constexpr double kSegment = 10.0;   // [s]
constexpr int kSegments = 6;
constexpr double kRate = 20000.0, kLogRate = 50.0;

class Soak : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    result_ = new CliRun(shell(std::string(kSoak) + " --duration 60 --segment 10 --seed " + std::to_string(kSeed) +
                               " --out " + dir_->str("soak")));
    std::cout << result_->out;
    if (fs::exists(dir_->path() / "soak" / "soak.json")) doc_ = new nlohmann::json(readJson(dir_->path() / "soak" / "soak.json"));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete result_;
    delete doc_;
  }
  static const nlohmann::json& doc() { return *doc_; }
  static inline TempDir* dir_ = nullptr;
  static inline CliRun* result_ = nullptr;
  static inline nlohmann::json* doc_ = nullptr;
};

TEST_F(Soak, PassesAndWritesItsSummary) {
  EXPECT_EQ(result_->status, 0) << result_->out;
  EXPECT_NE(result_->out.find("seed " + std::to_string(kSeed)), std::string::npos) << result_->out;
  EXPECT_NE(result_->out.find("PASS"), std::string::npos) << result_->out;
  ASSERT_NE(doc_, nullptr) << result_->out;
  EXPECT_TRUE(doc()["ok"].get<bool>());
  ASSERT_EQ(doc()["segments"].size(), static_cast<size_t>(kSegments));
}

// Every segment ran to its end at the control rate: no exception, every cycle, every logged sample.
TEST_F(Soak, EverySegmentRanEveryCycle) {
  ASSERT_NE(doc_, nullptr);
  EXPECT_EQ(doc()["exceptions"].get<long>(), 0);
  const long cycles = static_cast<long>(kSegment * kRate) + 1, samples = static_cast<long>(kSegment * kLogRate) + 1;
  for (const auto& s : doc()["segments"]) {
    EXPECT_TRUE(s["error"].is_null()) << s["error"];
    EXPECT_EQ(s["control_cycles"].get<long>(), cycles);
    EXPECT_EQ(s["logged_samples"].get<long>(), samples);
    // Each logged sample has one status.
    long counted = 0;
    for (const auto& [name, n] : s["logged_statuses"].items()) counted += n.get<long>();
    EXPECT_EQ(counted, samples);
  }
  EXPECT_EQ(doc()["control_cycles"].get<long>(), kSegments * cycles);
}

// No NaN or Inf in q, q̇ or the commanded q̈ (a non-finite command once would stay in the integrated state).
TEST_F(Soak, NoNonFiniteCommandOrState) {
  ASSERT_NE(doc_, nullptr);
  EXPECT_EQ(doc()["nonfinite"].get<long>(), 0);
  for (const auto& s : doc()["segments"]) EXPECT_EQ(s["nonfinite_logged_samples"].get<long>(), 0);
  // Nor a cycle braked on a status other than ok (a NaN of the law's, caught by the safe command): the
  // injected faults are all absorbed by the sensing model (hidden joints, stale data).
  EXPECT_EQ(doc()["nonok_cycles"].get<long>(), 0);
  for (const auto& s : doc()["segments"]) EXPECT_EQ(s["nonok_cycles"].get<long>(), 0);
}

// The resident memory after the last segment is within the bound of that after the middle one (the third).
TEST_F(Soak, MemoryStaysFlat) {
  ASSERT_NE(doc_, nullptr);
  const auto& rss = doc()["rss"];
  ASSERT_TRUE(rss["measured"].get<bool>());
  EXPECT_EQ(rss["reference_segment"].get<int>(), (kSegments - 1) / 2);
  EXPECT_GT(rss["first_kib"].get<long>(), 0);
  EXPECT_LE(rss["growth_kib"].get<double>(), rss["bound_kib"].get<double>()) << rss.dump();
  EXPECT_TRUE(rss["ok"].get<bool>());
}

// Not vacuous: people came inside the buffer of the robot (d_C = 0.25 m in the demo's task), entered and left,
// and the injected faults happened (dropouts make the person stale: the robot was braked).
TEST_F(Soak, PeopleCameNearEnteredLeftAndFaultsHappened) {
  ASSERT_NE(doc_, nullptr);
  bool near = false;
  for (const auto& s : doc()["segments"]) near |= !s["min_distance_m"].is_null() && s["min_distance_m"].get<double>() < 0.25;
  EXPECT_TRUE(near);
  EXPECT_GT(doc()["time_in_buffer_s"].get<double>(), 0.0);
  EXPECT_GT(doc()["people_appeared"].get<long>(), 0);
  EXPECT_GT(doc()["people_left"].get<long>(), 0);
  EXPECT_GT(doc()["injected"]["dropouts"].get<long>(), 0);
  EXPECT_GT(doc()["injected"]["jumps_1m"].get<long>(), 0);
  EXPECT_GT(doc()["injected"]["nan_joints"].get<long>(), 0);
  EXPECT_GT(doc()["stale_cycles"].get<long>(), 0);
}

// The checks can fail: a memory bound no run meets gives exit status 1 and FAIL.
TEST(SoakChecks, FailsWhenMemoryGrowsBeyondTheBound) {
  const CliRun r = shell(std::string(kSoak) + " --duration 0.03 --segment 0.01 --rss-bound -1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("FAIL"), std::string::npos) << r.out;
}

TEST(SoakChecks, RefusesBadArguments) {
  EXPECT_EQ(shell(std::string(kSoak) + " --robot kuka").status, 2);
  EXPECT_EQ(shell(std::string(kSoak) + " --segment 0").status, 2);
}

}  // namespace
}  // namespace riskspace
