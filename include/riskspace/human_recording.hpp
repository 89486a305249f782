// Human skeleton recordings: the readers of what body trackers produce (Kinect v2, Azure Kinect / Orbbec
// Femto body tracking, ZED body tracking, MediaPipe Pose, OpenPose BODY_25 and a 6-keypoint OpenPose 3D text,
// BVH motion capture, and riskspace's plain format for everything else) into the canonical skeleton of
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
  AzureKinectCsv,  ///< Azure Kinect / Orbbec Femto body tracking: timestamp_usec, body_id, 32 k4abt joints × (x, y, z [mm], confidence)
  ZedCsv,          ///< ZED body tracking: timestamp_ns, body_id, BODY_34 or BODY_38 keypoints × (x, y, z, confidence 0-100)
  MediaPipeJsonl,  ///< MediaPipe Pose world landmarks: JSON lines {timestamp_ms, world_landmarks: 33 × {x, y, z, visibility, presence}}
  OpenPoseJson,    ///< OpenPose BODY_25 `pose_keypoints_3d` JSON: one file per frame (a folder), one document, or JSON lines
};
const char* recordingFormatName(RecordingFormat format);
template <>
struct EnumNames<RecordingFormat> {
  static constexpr std::array<NamedValue<RecordingFormat>, 9> table{{{RecordingFormat::Auto, "auto"},
                                                                     {RecordingFormat::Kinect2Csv, "kinect2_csv"},
                                                                     {RecordingFormat::Bvh, "bvh"},
                                                                     {RecordingFormat::OpenPose3d, "openpose3d"},
                                                                     {RecordingFormat::RiskspaceCsv, "riskspace_csv"},
                                                                     {RecordingFormat::AzureKinectCsv, "azure_kinect_csv"},
                                                                     {RecordingFormat::ZedCsv, "zed_csv"},
                                                                     {RecordingFormat::MediaPipeJsonl, "mediapipe_jsonl"},
                                                                     {RecordingFormat::OpenPoseJson, "openpose_json"}}};
};

struct RecordingOptions {
  RecordingFormat format = RecordingFormat::Auto;
  double frame_rate_hz = 0.0;  ///< required for formats without timestamps (OpenPose); overrides nothing else
  double length_scale = 0.0;   ///< metres per file unit; 0: the format's default (BVH: CMU's 0.056444 when the file looks like CMU, else 1; Azure Kinect: 0.001; ZED: its `# coordinate_units:` comment, else 0.001, the SDK's default; OpenPose JSON: 1)
  long long body_id = -1;      ///< the body (person) to read from a file with several (Azure Kinect, ZED: body_id; OpenPose JSON: person_id); -1: the file's only one
};

/// Reads a recording; InputError (file, line, column, value) for a file it cannot read. A folder is read as
/// OpenPose JSON, one frame per `*.json` file in name order.
HumanRecording readRecording(const std::string& path, const RecordingOptions& options = {});
/// The same from text already in memory (`source` names it in errors).
HumanRecording readRecordingText(const std::string& text, const std::string& source, const RecordingOptions& options = {});
/// Writes the plain format (every joint the recording has, with its state); readRecording reads it back.
std::string writeRiskspaceCsv(const HumanRecording& recording);

}  // namespace riskspace
