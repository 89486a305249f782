// The canonical skeleton's joint names (include/riskspace/human_skeleton.hpp).
#include <string>

#include "riskspace/human_skeleton.hpp"

namespace riskspace {
namespace {

constexpr const char* kJointNames[kHumanJoints] = {
    "head",         "neck",        "spine_shoulder", "spine_mid",   "pelvis",     "shoulder_left", "elbow_left",
    "wrist_left",   "hand_left",   "shoulder_right", "elbow_right", "wrist_right", "hand_right",   "hip_left",
    "knee_left",    "ankle_left",  "foot_left",      "hip_right",   "knee_right", "ankle_right",   "foot_right"};

}  // namespace

const char* humanJointName(HumanJoint joint) {
  const int i = static_cast<int>(joint);
  return i >= 0 && i < kHumanJoints ? kJointNames[i] : "unknown";
}

HumanJoint humanJointFromName(const std::string& name) {
  for (int i = 0; i < kHumanJoints; ++i)
    if (name == kJointNames[i]) return static_cast<HumanJoint>(i);
  return HumanJoint::Count;
}

}  // namespace riskspace
