// Human skeleton recordings: the readers of what body trackers produce (Kinect v2, BVH motion capture,
// OpenPose 3D, and riskspace's plain format for everything else) into the canonical skeleton of
// riskspace/human_skeleton.hpp, and the writer of the plain format.
//
// Positions are in metres in the SENSOR's frame as the file gives them (the scenario places the sensor in
// the world); times in seconds from the file's first frame. Readers never guess silently: joints the file
// marks as untracked, NaN joints, frames out of time order and gaps are counted in the report, and a file
// that cannot be read is an InputError naming the file, line, column and value.
#pragma once

#include <string>

#include "riskspace/enum_names.hpp"
#include "riskspace/human_skeleton.hpp"

namespace riskspace {

/// Recording formats riskspace reads.
enum class RecordingFormat {
  Auto,          ///< from the extension and content: .bvh, .csv with 102 fields (Kinect v2), .txt with 18 columns (OpenPose), riskspace_csv header
  Kinect2Csv,    ///< Kinect v2 joint CSV: 100 ns timestamp, 25 × (x, y, z, tracking state)
  Bvh,           ///< BVH motion capture (hierarchy, channels, frame time)
  OpenPose3d,    ///< 18 columns: wrists, elbows, shoulders (left, right) xyz; no timestamps
  RiskspaceCsv,  ///< the plain format (docs/human-formats.md): a header `t,<joint>_x,<joint>_y,<joint>_z[,<joint>_state]...`
};
const char* recordingFormatName(RecordingFormat format);
template <>
struct EnumNames<RecordingFormat> {
  static constexpr std::array<NamedValue<RecordingFormat>, 5> table{{{RecordingFormat::Auto, "auto"},
                                                                     {RecordingFormat::Kinect2Csv, "kinect2_csv"},
                                                                     {RecordingFormat::Bvh, "bvh"},
                                                                     {RecordingFormat::OpenPose3d, "openpose3d"},
                                                                     {RecordingFormat::RiskspaceCsv, "riskspace_csv"}}};
};

struct RecordingOptions {
  RecordingFormat format = RecordingFormat::Auto;
  double frame_rate_hz = 0.0;  ///< required for formats without timestamps (OpenPose); overrides nothing else
  double length_scale = 0.0;   ///< metres per file unit; 0: the format's default (BVH: CMU's 0.056444 when the file looks like CMU, else 1)
};

/// Reads a recording; InputError (file, line, column, value) for a file it cannot read.
HumanRecording readRecording(const std::string& path, const RecordingOptions& options = {});
/// The same from text already in memory (`source` names it in errors).
HumanRecording readRecordingText(const std::string& text, const std::string& source, const RecordingOptions& options = {});
/// Writes the plain format (every joint the recording has, with its state); readRecording reads it back.
std::string writeRiskspaceCsv(const HumanRecording& recording);

}  // namespace riskspace
