// Is a placed person plausible (riskspace/human_placement.hpp): medians over tracked frames, the causes named.
#include "riskspace/human_placement.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <tuple>

#include "riskspace/format.hpp"

namespace riskspace {

using Eigen::Vector3d;
using J = HumanJoint;

namespace {

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// A joint of a frame in the world, when the recording has it and the frame tracks it.
struct Placed {
  const HumanRecording& rec;
  const Eigen::Isometry3d& pose;
  std::optional<Vector3d> at(const HumanFrame& f, J j) const {
    const size_t i = static_cast<size_t>(j);
    if (!rec.has[i] || f.state[i] != JointState::Tracked || !f.position[i].allFinite()) return std::nullopt;
    return pose * f.position[i];
  }
  // The top of the body: head, else neck, else spine_shoulder.
  std::optional<Vector3d> top(const HumanFrame& f) const {
    for (J j : {J::Head, J::Neck, J::SpineShoulder})
      if (auto p = at(f, j)) return p;
    return std::nullopt;
  }
  // The bottom of the torso: pelvis, else the hips' midpoint.
  std::optional<Vector3d> bottom(const HumanFrame& f) const {
    if (auto p = at(f, J::Pelvis)) return p;
    auto l = at(f, J::HipLeft), r = at(f, J::HipRight);
    if (l && r) return Vector3d(0.5 * (*l + *r));
    return std::nullopt;
  }
};

std::string m(double v) { return formatSignificant(v, 3) + " m"; }

// The unit hint for a length `ratio` times the range's edge.
std::string unitCause(double value, double low, double high) {
  if (value > 30.0 * high) return "the file's lengths are read in too large a unit: millimetres read as metres? (human.length_scale 0.001)";
  if (value > 5.0 * high) return "the file's lengths are read in too large a unit: centimetres read as metres? (human.length_scale 0.01)";
  if (value < low / 30.0) return "the file's lengths are read in too small a unit: metres read as millimetres? (check human.length_scale)";
  return "";
}

PlacementCheck range(const std::string& name, const std::vector<double>& values, double low, double high, const std::string& what,
                     const std::string& otherwise) {
  PlacementCheck c;
  c.check = name;
  c.low = low;
  c.high = high;
  c.frames = static_cast<long>(values.size());
  c.value = median(values);
  c.ok = c.value >= low && c.value <= high;
  if (!c.ok) {
    const std::string units = unitCause(c.value, low, high);
    c.message = what + " " + m(c.value) + " (median over " + std::to_string(c.frames) + " tracked frames), outside " +
                formatSignificant(low, 3) + " to " + m(high) + ": " + (units.empty() ? otherwise : units);
  }
  return c;
}

}  // namespace

std::vector<PlacementCheck> checkPlacement(const HumanRecording& rec, const Eigen::Isometry3d& world_T_sensor, const Vector3d& robot_base) {
  const Placed P{rec, world_T_sensor};
  std::vector<double> up, height, upper_arm, forearm, thigh, shin, distance;
  auto len = [&](const HumanFrame& f, J a, J b) -> std::optional<double> {
    auto pa = P.at(f, a), pb = P.at(f, b);
    if (!pa || !pb) return std::nullopt;
    return (*pa - *pb).norm();
  };
  for (const HumanFrame& f : rec.frames) {
    const auto top = P.top(f), bottom = P.bottom(f);
    if (top && bottom) up.push_back(top->z() - bottom->z());
    for (auto [a, b, out] : {std::tuple{J::ShoulderLeft, J::ElbowLeft, &upper_arm}, {J::ShoulderRight, J::ElbowRight, &upper_arm},
                             {J::ElbowLeft, J::WristLeft, &forearm}, {J::ElbowRight, J::WristRight, &forearm},
                             {J::HipLeft, J::KneeLeft, &thigh}, {J::HipRight, J::KneeRight, &thigh},
                             {J::KneeLeft, J::AnkleLeft, &shin}, {J::KneeRight, J::AnkleRight, &shin}})
      if (auto l = len(f, a, b)) out->push_back(*l);
    // Skeleton height: a leg (ankle → knee → hip, the mean of the sides tracked) plus pelvis → head.
    if (top && bottom) {
      double leg = 0.0;
      int sides = 0;
      for (auto [h, k, a] : {std::tuple{J::HipLeft, J::KneeLeft, J::AnkleLeft}, {J::HipRight, J::KneeRight, J::AnkleRight}}) {
        auto th = len(f, h, k), sh = len(f, k, a);
        if (th && sh) {
          leg += *th + *sh;
          ++sides;
        }
      }
      if (sides > 0) height.push_back(leg / sides + (*top - *bottom).norm());
    }
    // Where the person is: the pelvis, else the centre of the tracked joints.
    std::optional<Vector3d> where = P.bottom(f);
    if (!where) {
      Vector3d c = Vector3d::Zero();
      int n = 0;
      for (int j = 0; j < kHumanJoints; ++j)
        if (auto p = P.at(f, static_cast<J>(j))) {
          c += *p;
          ++n;
        }
      if (n > 0) where = Vector3d(c / n);
    }
    if (where) distance.push_back((*where - robot_base).norm());
  }
  std::vector<PlacementCheck> out;
  if (!up.empty()) {
    PlacementCheck c;
    c.check = "head_above_pelvis";
    c.low = 0.2;
    c.high = 1.2;
    c.frames = static_cast<long>(up.size());
    c.value = median(up);
    c.ok = c.value >= c.low && c.value <= c.high;
    const std::string measured = "the head is " + m(c.value) + " above the pelvis in the world (median over " +
                                 std::to_string(c.frames) + " tracked frames; a person: 0.2 to 1.2 m)";
    if (c.value < 0.0)
      c.message = measured + ": the sensor's axes put the person upside down: check sensor.axes (the sensor's up is "
                             "+Y for Kinect v2, -Y for Azure Kinect, ZED IMAGE, MediaPipe and OpenPose, whose +Y is down)";
    else if (c.value < c.low)
      c.message = measured + ": the person is lying on their side: check sensor.axes (the sensor's up axis is mapped to a "
                             "horizontal world axis?) and sensor.rpy";
    else if (!c.ok)
      c.message = measured + ": " + unitCause(c.value, c.low, c.high);
    if (!c.ok && c.value > c.high && unitCause(c.value, c.low, c.high).empty())
      c.message = measured + ": too far; the file's unit is not metres?";
    out.push_back(c);
  }
  const std::string mislabel = "a joint map that mislabels joints, or not a person's skeleton";
  if (!height.empty())
    out.push_back(range("height", height, 0.85, 2.1, "the skeleton height (ankle-knee-hip plus pelvis-head, about 0.9 of the standing height) is", mislabel));
  if (!upper_arm.empty()) out.push_back(range("upper_arm", upper_arm, 0.15, 0.45, "the upper arm (shoulder-elbow) is", mislabel));
  if (!forearm.empty()) out.push_back(range("forearm", forearm, 0.12, 0.40, "the forearm (elbow-wrist) is", mislabel));
  if (!thigh.empty()) out.push_back(range("thigh", thigh, 0.25, 0.65, "the thigh (hip-knee) is", mislabel));
  if (!shin.empty()) out.push_back(range("shin", shin, 0.25, 0.65, "the shin (knee-ankle) is", mislabel));
  if (!distance.empty()) {
    PlacementCheck c = range("distance", distance, 0.0, 5.0, "the person (pelvis) is at", "");
    if (!c.ok)
      c.message = "the person (pelvis, else the centre of the tracked joints) is " + m(c.value) + " from the robot's base (median over " +
                  std::to_string(c.frames) + " tracked frames; expected within 5 m): check sensor.xyz, sensor.axes and the file's unit" +
                  (unitCause(c.value, 0.0, 5.0).empty() ? std::string() : " (" + unitCause(c.value, 0.0, 5.0) + ")");
    out.push_back(c);
  }
  return out;
}

}  // namespace riskspace
