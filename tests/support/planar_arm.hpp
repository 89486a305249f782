// A planar arm of three revolute joints about z, links of 0.4 m along x, each a capsule of radius 3 cm:
// cheap to evaluate, and its motion is easy to predict.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

#include "riskspace/model.hpp"
#include "riskspace/shapes.hpp"

namespace riskspace::test {

inline Model planarArm(const Eigen::Vector3d& velocity_limits = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                       const Eigen::Vector3d& acceleration_limits = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity())) {
  ModelBuilder b("planar3", "test");
  Link base;
  base.name = "base";
  b.addLink(base);
  std::string parent = "base";
  for (int i = 0; i < 3; ++i) {
    Link l;
    l.name = "link" + std::to_string(i + 1);
    l.parent_name = parent;
    l.joint.name = "joint" + std::to_string(i + 1);
    l.joint.type = JointType::Revolute;
    l.joint.axis = Eigen::Vector3d::UnitZ();
    if (i > 0) l.joint.origin.translation() = Eigen::Vector3d(0.4, 0, 0);
    l.joint.limits.has_position = true;
    l.joint.limits.lower = -3.0;
    l.joint.limits.upper = 3.0;
    l.joint.limits.velocity = velocity_limits[i];
    l.joint.limits.acceleration = acceleration_limits[i];
    l.bodies.push_back(CollisionBody{l.name + "/0", Capsule{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.4, 0, 0), 0.03}, "test"});
    b.addLink(l);
    parent = l.name;
  }
  return b.build();
}

}  // namespace riskspace::test
