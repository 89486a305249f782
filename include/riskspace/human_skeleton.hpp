// The canonical human skeleton and a recording of it: 21 joints, frames of their positions with how sure the
// tracker was of each, and the report of what a reader found. The readers that fill a HumanRecording from a
// file (Kinect v2, Azure Kinect, ZED, MediaPipe, OpenPose, BVH, riskspace CSV) are in riskspace/human_recording.hpp (riskspace::io); the
// body model and the sensing model that use one are in riskspace/human.hpp.
//
// Positions are in metres in the SENSOR's frame as the file gives them (the scenario places the sensor in
// the world); times in seconds from the recording's first frame.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace riskspace {

/// The canonical skeleton every reader maps to. A format fills the joints it has (`HumanRecording::has`).
enum class HumanJoint : int {
  Head,           ///< top/centre of the head
  Neck,
  SpineShoulder,  ///< between the shoulders (top of the torso)
  SpineMid,
  Pelvis,         ///< spine base / hips centre
  ShoulderLeft,
  ElbowLeft,
  WristLeft,
  HandLeft,       ///< hand tip (or the hand's far end)
  ShoulderRight,
  ElbowRight,
  WristRight,
  HandRight,
  HipLeft,
  KneeLeft,
  AnkleLeft,
  FootLeft,       ///< toe
  HipRight,
  KneeRight,
  AnkleRight,
  FootRight,
  Count
};
constexpr int kHumanJoints = static_cast<int>(HumanJoint::Count);

/// snake_case name ("elbow_left"); inverse: humanJointFromName (returns Count when unknown).
const char* humanJointName(HumanJoint joint);
HumanJoint humanJointFromName(const std::string& name);

/// How sure the tracker is of a joint in one frame (Kinect's TrackingState).
enum class JointState : std::uint8_t {
  Missing = 0,   ///< not tracked, NaN, or not in this format: the position is meaningless
  Inferred = 1,  ///< the tracker guessed it (occluded)
  Tracked = 2,
};

struct HumanFrame {
  double t = 0.0;  ///< [s] from the recording's first frame
  std::array<Eigen::Vector3d, kHumanJoints> position;
  std::array<JointState, kHumanJoints> state;
  HumanFrame() {
    position.fill(Eigen::Vector3d::Zero());
    state.fill(JointState::Missing);
  }
};

/// What a reader found, counted (nothing is dropped or fixed without being counted here).
struct RecordingReport {
  long frames = 0;                ///< frames kept
  long lines = 0;                 ///< data lines read
  long nan_joints = 0;            ///< joint samples with a NaN/inf coordinate (made Missing)
  long untracked_joints = 0;      ///< joint samples the file marks as not tracked (made Missing)
  long inferred_joints = 0;       ///< joint samples the file marks as inferred
  long out_of_order_frames = 0;   ///< frames whose time is not after the previous kept frame's (dropped)
  long gaps = 0;                  ///< intervals longer than 1.5 nominal frame periods (dropped frames)
  double longest_gap_s = 0.0;
  std::vector<std::string> notes; ///< anything else worth knowing, one sentence each
};

struct HumanRecording {
  std::string source;  ///< file path
  std::string format;  ///< the RecordingFormat's name: "kinect2_csv", "bvh", "openpose3d", "riskspace_csv", "azure_kinect_csv", ...
  std::vector<HumanFrame> frames;                 ///< in time order, t strictly increasing
  std::array<bool, kHumanJoints> has{};           ///< joints this format provides
  double nominal_rate_hz = 0.0;                   ///< the format's or the file's stated frame rate
  RecordingReport report;
  double duration() const { return frames.empty() ? 0.0 : frames.back().t - frames.front().t; }
};

}  // namespace riskspace
