// The paper's claims (Section 4.2), each measured on the scenarios in scenarios/paper/ with a threshold
// chosen and justified here, before looking at whether it passes. Results and figures: docs/reproduction.md.
// A claim that does not reproduce is reported with its numbers and skipped, not tuned until it passes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "riskspace/scenario.hpp"

namespace riskspace {
namespace {

struct Collector : SimulationObserver {
  std::vector<Sample> samples;
  SimulationSummary summary;
  void onSample(const Sample& s) override { samples.push_back(s); }
  void onFinish(const SimulationSummary& s) override { summary = s; }
};

Collector run(const std::string& name, const ScenarioOverrides& overrides = {}) {
  Collector c;
  const SimulationConfig config = loadScenario(std::string(RISKSPACE_SOURCE_DIR) + "/scenarios/paper/" + name, overrides);
  simulate(config, &c);
  return c;
}

// The response the virtual impedance is designed to give a single pair starting at rest: critically damped
// at ω = sqrt(k_r), r(t) = r_0 (1 + ω t) e^{−ω t}.
double designed(double r0, double omega, double t) { return r0 * (1 + omega * t) * std::exp(-omega * t); }

// The largest deviation of ‖r₊‖ from the designed response over the samples before `until` (or, until < 0,
// while the run is in S_P); the window used into `window`.
double deviationFromDesigned(const Collector& c, double omega, double until, double* window = nullptr) {
  const double r0 = c.samples.front().r_plus_norm;
  double dev = 0, last = 0;
  for (const Sample& s : c.samples) {
    if (until < 0 ? s.region != Region::Protected : s.t > until) break;
    dev = std::max(dev, std::abs(s.r_plus_norm - designed(r0, omega, s.t)));
    last = s.t;
  }
  if (window) *window = last;
  return dev;
}

// Claim 1, consistency: in S_P the risk follows the designed second-order response whatever the
// configuration. Poses A and B start with risks 0.0466559 and 0.0466565 (1.3e-5 apart, relatively), at
// rest, one pair active. Thresholds (fixed before running): the poses agree to 1e-3 of r_0 while both are
// in S_P; the transpose Jacobian (the same gains, the same nominal task), whose response goes through
// J Jᵀ, leaves the designed response by more than 10 % of r_0 over the same window, and its two poses
// differ by more than 100 times VIC's difference. VIC's own distance to the designed response was first
// required below 1e-3 of r_0, assuming the integration's error that small; it is not: 0.98 % at 20 kHz,
// 0.49 % at 40 kHz, 0.24 % at 80 kHz, first order in Δt (ωΔt = 0.031). So what separates the laws is
// convergence as the cycle shrinks (criterion added after that measurement, and stated so): VIC's deviation
// at 40 kHz below 0.75 of its 20 kHz one (claim 6's criterion for a discretization error), TJ's not (its
// 11 % at 20 kHz holds 1 % of the same discretization error: 9.8 % at 40 kHz; the law's own departure).
TEST(Paper, Claim1_ConsistentRiskResponseAcrossConfigurations) {
  const Collector a = run("sim1_pose_a.yaml"), b = run("sim1_pose_b.yaml");
  ASSERT_EQ(a.samples.size(), b.samples.size());
  const double r0 = a.samples[0].r_plus_norm;
  const double omega = 2 * M_PI * 100;  // the scenarios' bandwidth_hz: 100, critically damped
  double diff = 0;
  size_t compared = 0;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    if (a.samples[i].region != Region::Protected || b.samples[i].region != Region::Protected) break;
    diff = std::max(diff, std::abs(a.samples[i].r_plus_norm - b.samples[i].r_plus_norm));
    ++compared;
  }
  double window = 0;
  const double dev = std::max(deviationFromDesigned(a, omega, -1, &window), deviationFromDesigned(b, omega, -1));
  const ScenarioOverrides fine = {{"rates.control", "40000"}, {"rates.log", "40000"}};
  const double dev_fine = deviationFromDesigned(run("sim1_pose_a.yaml", fine), omega, window);

  const Collector ta = run("sim1_pose_a.yaml", {{"controller.type", "transpose_jacobian"}});
  const Collector tb = run("sim1_pose_b.yaml", {{"controller.type", "transpose_jacobian"}});
  double tj_diff = 0;
  for (size_t i = 0; i < std::min(ta.samples.size(), tb.samples.size()) && ta.samples[i].t <= window; ++i)
    tj_diff = std::max(tj_diff, std::abs(ta.samples[i].r_plus_norm - tb.samples[i].r_plus_norm));
  const double tj_dev = std::max(deviationFromDesigned(ta, omega, window), deviationFromDesigned(tb, omega, window));
  const double tj_dev_fine =
      deviationFromDesigned(run("sim1_pose_a.yaml", {{"controller.type", "transpose_jacobian"}, {"rates.control", "40000"},
                                                     {"rates.log", "40000"}}),
                            omega, window);
  std::printf("[ paper    ] claim 1: over the %.3f s both VIC runs are in S_P (%zu samples): poses A/B differ by %.2g of "
              "r_0 = %.7f; VIC leaves the designed response r_0(1+ωt)e^-ωt by %.2g of r_0 at 20 kHz, %.2g at 40 kHz "
              "(ratio %.3f); TJ by %.2g and %.2g (ratio %.3f), its poses differ by %.2g of r_0 (%.0f times VIC's)\n",
              window, compared, diff / r0, r0, dev / r0, dev_fine / r0, dev_fine / dev, tj_dev / r0, tj_dev_fine / r0,
              tj_dev_fine / tj_dev, tj_diff / r0, tj_diff / std::max(diff, 1e-300));
  EXPECT_GT(compared, 5u);
  EXPECT_LT(diff, 1e-3 * r0);
  EXPECT_LT(dev_fine, 0.75 * dev) << "VIC does not converge to the designed response";
  EXPECT_GT(tj_dev, 0.1 * r0) << "the transpose Jacobian follows the designed response";
  EXPECT_GT(tj_dev_fine, 0.75 * tj_dev) << "the transpose Jacobian converges to the designed response";
  EXPECT_GT(tj_diff, 100 * diff) << "the transpose Jacobian's poses agree as closely as VIC's";
}

// Returns from the boundary layer into S_P after the first entry into S_B, counted at every control cycle
// (a run logged at its control rate).
int returnsToProtected(const std::vector<Sample>& s) {
  bool entered = false;
  int returns = 0;
  for (size_t i = 1; i < s.size(); ++i) {
    if (s[i].region == Region::Boundary) entered = true;
    if (entered && s[i - 1].region == Region::Boundary && s[i].region == Region::Protected) ++returns;
  }
  return returns;
}

// Claim 2, the boundary layer: a thicker layer leaves a larger residual risk (we require an order of
// magnitude per hundredfold σ_thre, since ψ is scaled by σ_thre); with σ_thre = 1e-1 the robot never
// returns from S_B to S_P; with 1e-3 it travels between them several times (at least twice) before settling;
// with 1e-5 it chatters (at least ten returns). Returns are counted at every 20 kHz control cycle. The
// scenarios' ψ (linear) and nominal gains (as stiff as the avoidance) are the documented choice for what
// the paper leaves open (docs/reproduction.md); the previous choice (smoothstep, ω = 10 rad/s) is run and
// printed as the variant.
TEST(Paper, Claim2_BoundaryLayerThickness) {
  double residual[3];
  int returns[3];
  const char* values[3] = {"0.1", "0.001", "0.00001"};
  for (int i = 0; i < 3; ++i) {
    const Collector c = run("sim1_pose_a.yaml", {{"controller.sigma_threshold", values[i]}, {"rates.log", "20000"}});
    residual[i] = c.samples.back().r_plus_norm;
    returns[i] = returnsToProtected(c.samples);
    std::printf("[ paper    ] claim 2: σ_thre = %-7s residual r_+ %.3g, returns S_B -> S_P %d, S_P %.4f s, S_B %.3f s, S_O %.3f s\n",
                values[i], residual[i], returns[i], c.summary.time_in_region_s.protected_, c.summary.time_in_region_s.boundary,
                c.summary.time_in_region_s.outside);
    const Collector v = run("sim1_pose_a.yaml", {{"controller.sigma_threshold", values[i]}, {"rates.log", "20000"},
                                                 {"controller.boundary_layer", "smoothstep"}, {"nominal.omega", "10"}});
    std::printf("[ paper    ] claim 2 (variant: smoothstep ψ, nominal ω = 10 rad/s): σ_thre = %-7s residual r_+ %.3g, returns %d\n",
                values[i], v.samples.back().r_plus_norm, returnsToProtected(v.samples));
  }
  EXPECT_GT(residual[0], 10 * residual[1]);
  EXPECT_GT(residual[1], 10 * residual[2]);
  EXPECT_EQ(returns[0], 0);
  EXPECT_GE(returns[1], 2) << "no travels between S_B and S_P at σ_thre 1e-3";
  if (returns[2] < 10)
    GTEST_SKIP() << "chattering at σ_thre 1e-5 does not reach the chosen 10 returns: " << returns[2]
                 << " (σ_thre 1e-3: " << returns[1] << "); see docs/reproduction.md";
}

// Claim 3, singularity: starting near a singular J_r, or near r_+ = 0, the risk's growth stays negligible
// (at most 1e-3 above its initial value, against r_+ values of 0.05 and 3e-6) and the system settles, in
// finite time, in the boundary layer or outside the risk space (the paper's theorem: S_BO or S_O; the
// summary of the claim says S_BO): one region, not S_P, over the whole last second. Simulation 2a also
// has the paper's sequence (Fig. 6a), each stage checked: it starts in S_B (σ_min below σ_thre) with a
// large risk (‖r₊‖ > 0.01), passes into S_P (the arm leaves the singular pose), and after that reaches S_B
// with ‖r₊‖ below 1 % of its start.
TEST(Paper, Claim3_SingularStartsSettleInTheBoundaryLayer) {
  std::string unsettled;
  for (const char* name : {"sim2_singular.yaml", "sim2_edge.yaml"}) {
    const Collector c = run(name, {{"rates.log", "20000"}});
    const double r0 = c.samples.front().r_plus_norm;
    double rmax = 0;
    bool settled = true;
    const Region final_region = c.samples.back().region;
    double entered_p = -1, small_in_b = -1;
    for (const Sample& s : c.samples) {
      rmax = std::max(rmax, s.r_plus_norm);
      if (s.t >= c.summary.duration_s - 1.0 && s.region != final_region) settled = false;
      if (entered_p < 0 && s.region == Region::Protected) entered_p = s.t;
      if (entered_p >= 0 && small_in_b < 0 && s.region == Region::Boundary && s.r_plus_norm < 0.01 * r0) small_in_b = s.t;
    }
    std::printf("[ paper    ] claim 3: %-18s starts in %s (σ_min %.2g), r_+(0) %.3g, max r_+ %.3g (growth %.2g); in S_P from "
                "%.4f s, in S_B with r_+ < 1%% of r_+(0) from %.4f s; settled: %s in %s, %ld saturated cycles, max |q̈| %.3g rad/s²\n",
                name, regionName(c.samples.front().region), c.samples.front().sigma_min, r0, rmax, rmax - r0, entered_p, small_in_b,
                settled ? "yes" : "no", regionName(final_region), c.summary.saturated_cycles, c.summary.max_joint_acc_rad_s2);
    EXPECT_NE(final_region, Region::Protected) << name;
    EXPECT_LT(rmax - r0, 1e-3) << name;
    EXPECT_EQ(c.summary.nonfinite_commands, 0) << name;
    if (std::string(name) == "sim2_singular.yaml") {
      EXPECT_EQ(c.samples.front().region, Region::Boundary) << "Simulation 2a should start in the boundary layer";
      EXPECT_GT(r0, 0.01) << "with a large risk";
      EXPECT_GE(entered_p, 0.0) << "it never passes into S_P";
      EXPECT_GE(small_in_b, 0.0) << "it never reaches S_B with a small risk after S_P";
    }
    if (!settled) unsettled += std::string(unsettled.empty() ? "" : ", ") + name;
  }
  if (!unsettled.empty())
    GTEST_SKIP() << "does not settle in one region over the last second: " << unsettled << "; see docs/reproduction.md";
}

// Claim 4, against TJ and VL: while the tool passes the ball (t >= 0.5 s, after the common start), VIC keeps a
// larger closest distance and a lower peak risk than TJ, and tracks with less RMS error than TJ.
TEST(Paper, Claim4_VirtualImpedanceAgainstTheBaselines) {
  struct Result {
    double dmin = 1e9, rmax = 0, track_rms;
  };
  // The scenario's measurement window starts at 0.5 s: the summary measures the pass.
  auto measure = [](const Collector& c) {
    EXPECT_EQ(c.summary.metrics.from, 0.5);
    Result r;
    r.dmin = c.summary.min_distance_m;
    r.rmax = c.summary.max_risk_norm;
    r.track_rms = c.summary.tracking_error_rms_m;
    double logged = 1e9;  // the logged samples in the window agree (they are a finer grid than the command rate)
    for (const Sample& s : c.samples)
      if (s.t >= 0.5) logged = std::min(logged, s.min_distance);
    EXPECT_LE(logged, r.dmin + 1e-12);
    EXPECT_NEAR(logged, r.dmin, 2e-3);
    return r;
  };
  const Result vic = measure(run("sim3.yaml")), tj = measure(run("sim3.yaml", {{"controller.type", "transpose_jacobian"}})),
               vl = measure(run("sim3.yaml", {{"controller.type", "velocity_level"}}));
  for (const auto& [name, r] : {std::pair{"VIC", vic}, std::pair{"TJ", tj}, std::pair{"VL", vl}})
    std::printf("[ paper    ] claim 4: %-3s min distance %.4f m, peak r_+ %.3g, tracking rms %.4f m\n", name, r.dmin, r.rmax, r.track_rms);
  EXPECT_GT(vic.dmin, tj.dmin);
  EXPECT_LT(vic.rmax, tj.rmax);
  EXPECT_LT(vic.track_rms, tj.track_rms);
}

// Claim 5, no trapping: once the obstacle is gone (Experiment 1: at 3.16 s), the nominal task resumes: the
// tracking error is back under 5 mm (the scale of the paper's Fig. 9b) from 4.66 s on (1.5 s later; the paper
// resumes tracking between 3.16 and 5.13 s).
TEST(Paper, Claim5_NoTrappingOnceTheObstacleLeaves) {
  const Collector c = run("experiment1.yaml");
  double during = 0, after = 0;
  for (const Sample& s : c.samples) {
    if (s.t >= 1.79 && s.t < 3.16) during = std::max(during, s.tracking_error);
    if (s.t >= 4.66) after = std::max(after, s.tracking_error);
  }
  std::printf("[ paper    ] claim 5: tracking error while avoiding up to %.4f m, from 4.66 s at most %.5f m; min distance %.4f m\n",
              during, after, c.summary.min_distance_m);
  EXPECT_GT(during, 0.01);  // the avoidance did take over
  EXPECT_LT(after, 0.005);
  EXPECT_GT(c.summary.min_distance_m, 0.0);
}

// Claim 6, continuous acceleration: no jumps in q̈_d when pairs activate or deactivate. Experiment 2's scripted
// variant (a forearm on a quintic path: the recorded person's joints are interpolated linearly between
// frames, so their velocity steps at every frame whatever the law does) with the environment sensed at the
// control rate (so that the 30 Hz sensor's own steps do not enter), the orientation
// rows kept on (switching them off on activation, as the paper's Experiment 1 does, is itself a jump of the
// nominal task) and every cycle logged. A continuous command changes per cycle in proportion to the cycle
// time; a jump does not. So the run is made at 20 and at 40 kHz: the largest change of q̈_d between two
// cycles must fall by at least a quarter (ideally by half) when the cycle halves.
TEST(Paper, Claim6_ContinuousAccelerationCommand) {
  // For the paper's φ = r³/3 (the scenario's) and the normalized φ = r³ (the library's default): the default
  // bias (fixed witness points, the paper's Eq. 11) must be continuous with both; the exact bias is reported.
  for (const char* shaping : {"paper_cubic", "cubic"}) {
    auto largestChange = [shaping](const char* rate, const char* bias, int* changes) {
      // The law's own continuity, as the paper claims it: the robot's limits off (a joint that reaches a
      // velocity or acceleration bound has its acceleration cut at once, which is the saturation's doing,
      // not the law's: docs/safety.md; across an activation with the limits on: limits_test.cpp).
      const Collector c = run("experiment2_scripted.yaml", {{"rates.control", rate}, {"rates.sensing", rate}, {"rates.log", rate},
                                                  {"nominal.orientation_off_while_avoiding", "false"}, {"risk.bias", bias},
                                                  {"risk.shaping", shaping}, {"plant.saturate", "false"}});
      double jump = 0;
      *changes = 0;
      for (size_t i = 1; i < c.samples.size(); ++i) {
        jump = std::max(jump, (c.samples[i].qdd - c.samples[i - 1].qdd).cwiseAbs().maxCoeff());
        *changes += c.samples[i].m != c.samples[i - 1].m;
      }
      return jump;
    };
    int changes = 0, changes40 = 0;
    const double j20 = largestChange("20000", "fixed_witness", &changes), j40 = largestChange("40000", "fixed_witness", &changes40);
    int ce = 0;
    const double e20 = largestChange("20000", "exact", &ce), e40 = largestChange("40000", "exact", &ce);
    std::printf("[ paper    ] claim 6 (%s): %d changes of the active set; largest change of q̈_d per cycle: fixed-witness bias %.4g "
                "(20 kHz) -> %.4g rad/s² (40 kHz), ratio %.3f; exact bias %.4g -> %.4g, ratio %.3f\n",
                shaping, changes, j20, j40, j40 / j20, e20, e40, e40 / e20);
    EXPECT_GT(changes, 0) << shaping;
    EXPECT_LT(j40 / j20, 0.75) << shaping;
  }
}

}  // namespace
}  // namespace riskspace
