// `riskspace recording`: what a human recording contains (docs/human-formats.md), and its conversion to the
// plain riskspace CSV.
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"
#include "riskspace/human_recording.hpp"

namespace riskspace::cli {
namespace {

using nlohmann::json;

struct RecordingCliOptions {
  std::string file;
  std::string format = "auto";
  double rate = 0.0;
  double scale = 0.0;
  long long body = -1;
  std::string output;
  bool json = false;
};

// The formats' names, "auto, kinect2_csv, ... or openpose_json".
std::string formatNames() {
  const auto& table = EnumNames<RecordingFormat>::table;
  std::string s;
  for (size_t i = 0; i < table.size(); ++i) s += (i == 0 ? "" : i + 1 == table.size() ? " or " : ", ") + std::string(table[i].name);
  return s;
}

RecordingFormat parseFormat(const std::string& name) {
  for (const auto& e : EnumNames<RecordingFormat>::table)
    if (name == e.name) return e.value;
  throw InputError("command line", 0, "--format", name, "expected " + formatNames());
}

json number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

struct JointCounts {
  long tracked = 0, inferred = 0, missing = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
};

std::array<JointCounts, kHumanJoints> countJoints(const HumanRecording& rec) {
  std::array<JointCounts, kHumanJoints> c{};
  for (const HumanFrame& f : rec.frames)
    for (size_t j = 0; j < static_cast<size_t>(kHumanJoints); ++j) {
      if (!rec.has[j]) continue;
      switch (f.state[j]) {
        case JointState::Tracked: ++c[j].tracked; break;
        case JointState::Inferred: ++c[j].inferred; break;
        case JointState::Missing: ++c[j].missing; continue;
      }
      c[j].lo = c[j].lo.cwiseMin(f.position[j]);
      c[j].hi = c[j].hi.cwiseMax(f.position[j]);
    }
  return c;
}

json vec(const Eigen::Vector3d& v) { return json::array({number(v.x()), number(v.y()), number(v.z())}); }

void runRecording(const RecordingCliOptions& o) {
  RecordingOptions options;
  options.format = parseFormat(o.format);
  options.frame_rate_hz = o.rate;
  options.length_scale = o.scale;
  options.body_id = o.body;
  const HumanRecording rec = readRecording(o.file, options);
  const RecordingReport& r = rec.report;
  const auto counts = countJoints(rec);
  if (!o.output.empty()) {
    std::ofstream out(o.output, std::ios::binary);
    if (!out) throw InputError(o.output, 0, "-o", o.output, "cannot write the file");
    out << writeRiskspaceCsv(rec);
  }
  if (o.json) {
    json joints = json::array();
    for (size_t j = 0; j < static_cast<size_t>(kHumanJoints); ++j) {
      if (!rec.has[j]) continue;
      const JointCounts& c = counts[j];
      const bool any = c.tracked + c.inferred > 0;
      joints.push_back(json{{"name", humanJointName(static_cast<HumanJoint>(j))},
                            {"tracked", c.tracked},
                            {"inferred", c.inferred},
                            {"missing", c.missing},
                            {"min", any ? vec(c.lo) : json(nullptr)},
                            {"max", any ? vec(c.hi) : json(nullptr)}});
    }
    const json j{{"schema", "riskspace.recording/1"},
                 {"source", rec.source},
                 {"format", rec.format},
                 {"frames", r.frames},
                 {"duration_s", rec.duration()},
                 {"nominal_rate_hz", number(rec.nominal_rate_hz)},
                 {"joints", joints},
                 {"report",
                  {{"frames", r.frames},
                   {"lines", r.lines},
                   {"nan_joints", r.nan_joints},
                   {"untracked_joints", r.untracked_joints},
                   {"inferred_joints", r.inferred_joints},
                   {"out_of_order_frames", r.out_of_order_frames},
                   {"gaps", r.gaps},
                   {"longest_gap_s", r.longest_gap_s},
                   {"notes", r.notes}}},
                 {"output", o.output.empty() ? json(nullptr) : json(o.output)}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("%s (%s)\n", rec.source.c_str(), rec.format.c_str());
  std::printf("  %ld frames (%ld data lines), %s s, nominal %s Hz\n", r.frames, r.lines, formatFixed(rec.duration(), 3).c_str(),
              formatFixed(rec.nominal_rate_hz, 3).c_str());
  std::printf("  joint samples: %ld untracked, %ld inferred, %ld NaN; %ld frames out of order (dropped), %ld gaps",
              r.untracked_joints, r.inferred_joints, r.nan_joints, r.out_of_order_frames, r.gaps);
  if (r.gaps > 0) std::printf(" (longest %s ms)", formatFixed(1000.0 * r.longest_gap_s, 1).c_str());
  std::printf("\n\n  %-15s %8s %8s %8s   %-26s %-26s\n", "joint", "tracked", "inferred", "missing", "min [m]", "max [m]");
  for (size_t j = 0; j < static_cast<size_t>(kHumanJoints); ++j) {
    if (!rec.has[j]) continue;
    const JointCounts& c = counts[j];
    std::string lo = "-", hi = "-";
    if (c.tracked + c.inferred > 0) {
      lo = formatVector(c.lo, 3);
      hi = formatVector(c.hi, 3);
    }
    std::printf("  %-15s %8ld %8ld %8ld   %-26s %-26s\n", humanJointName(static_cast<HumanJoint>(j)), c.tracked,
                c.inferred, c.missing, lo.c_str(), hi.c_str());
  }
  if (!r.notes.empty()) std::printf("\nnotes:\n");
  for (const std::string& n : r.notes) std::printf("  - %s\n", n.c_str());
  if (!o.output.empty()) std::printf("\nwrote %s (riskspace_csv)\n", o.output.c_str());
}

}  // namespace

void addRecordingCommand(CLI::App& app) {
  auto opt = std::make_shared<RecordingCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "recording",
      "Read a human recording (Kinect v2, Azure Kinect, ZED, MediaPipe, OpenPose, BVH, riskspace CSV): what it contains");
  cmd->add_option("file", opt->file, "the recording (a folder: OpenPose JSON, one frame per file)")->required();
  cmd->add_option("--format,--from", opt->format, formatNames() + " (default auto: from the extension and content)");
  cmd->add_option("--rate", opt->rate, "frame rate [Hz], for formats without timestamps (OpenPose 3D, OpenPose JSON)");
  cmd->add_option("--scale", opt->scale,
                  "metres per file unit (default: the format's; BVH: CMU's 0.056444 for CMU files, else 1; Azure Kinect: "
                  "0.001; ZED: from its coordinate_units comment, else 0.001 (the SDK's default millimetres); OpenPose "
                  "JSON: 1)");
  cmd->add_option("--body", opt->body, "the body id to read from a file with several (Azure Kinect, ZED body_id; OpenPose person_id)");
  cmd->add_option("-o,--output", opt->output, "also write the recording in the plain riskspace CSV format");
  cmd->add_flag("--json", opt->json, "machine-readable output (schema: docs/human-formats.md)");
  cmd->callback([opt] { runRecording(*opt); });
}

}  // namespace riskspace::cli
