// Human recordings: the writer of riskspace's plain CSV (docs/human-formats.md), which readRecording reads back
// exactly (numbers in their shortest round-trip text).
#include "riskspace/human_recording.hpp"

#include <filesystem>
#include <string>

#include "human_recording_internal.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

using detail::jointName;
using detail::kStateNames;

std::string writeRiskspaceCsv(const HumanRecording& recording) {
  std::string out;
  out += "# riskspace human recording (docs/human-formats.md): t [s], positions [m] in the sensor frame\n";
  if (!recording.source.empty() || !recording.format.empty())
    out += "# converted from " + std::filesystem::path(recording.source).filename().string() + " (" +
           recording.format + ")\n";
  if (recording.nominal_rate_hz > 0.0) out += "# nominal_rate_hz: " + formatNumber(recording.nominal_rate_hz) + "\n";
  out += "t";
  for (int j = 0; j < kHumanJoints; ++j) {
    if (!recording.has[static_cast<size_t>(j)]) continue;
    for (const char* suffix : {"_x", "_y", "_z", "_state"}) {
      out += ',';
      out += jointName(j);
      out += suffix;
    }
  }
  out += "\n";
  for (const HumanFrame& f : recording.frames) {
    out += formatNumber(f.t);
    for (int j = 0; j < kHumanJoints; ++j) {
      if (!recording.has[static_cast<size_t>(j)]) continue;
      const Eigen::Vector3d& p = f.position[static_cast<size_t>(j)];
      for (int a = 0; a < 3; ++a) {
        out += ',';
        out += formatNumber(p[a]);
      }
      out += ",";
      out += kStateNames[static_cast<int>(f.state[static_cast<size_t>(j)])];
    }
    out += "\n";
  }
  return out;
}

}  // namespace riskspace
