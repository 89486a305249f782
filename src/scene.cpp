#include "riskspace/scene.hpp"

#include <cmath>

#include "riskspace/errors.hpp"

namespace riskspace {

int Scene::bodyIndex(const std::string& name) const {
  for (size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].name == name) return static_cast<int>(i);
  return -1;
}

int Scene::body(const std::string& name) const {
  const int i = bodyIndex(name);
  if (i >= 0) return i;
  std::string names;
  for (const EnvironmentBody& b : bodies) names += (names.empty() ? "" : ", ") + b.name;
  throw InputError("scene", 0, "body", name, bodies.empty() ? "the scene has no bodies" : "no such body (the scene has " + names + ")");
}

std::uint64_t Scene::layout() const {
  // FNV-1a over the count, each name and each shape kind.
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](unsigned char c) { h = (h ^ c) * 1099511628211ull; };
  for (size_t k = bodies.size(), i = 0; i < 8; ++i) mix(static_cast<unsigned char>(k >> (8 * i)));
  for (const EnvironmentBody& b : bodies) {
    for (char c : b.name) mix(static_cast<unsigned char>(c));
    mix(0);
    mix(static_cast<unsigned char>(b.shape.index()));
  }
  return h;
}

SceneState::SceneState(const Scene& scene) : bodies(scene.bodies.size()), layout(scene.layout()) {
  for (size_t i = 0; i < scene.bodies.size(); ++i) bodies[i].pose = scene.bodies[i].pose;
}

void SceneState::setRigid(int body, const Eigen::Isometry3d& pose, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                          const Eigen::Vector3d& a, const Eigen::Vector3d& dw) {
  BodyMotion& m = bodies[static_cast<size_t>(body)];
  m.free_ends = false;
  m.visible = true;
  m.pose = pose;
  m.v = v;
  m.w = w;
  m.a = a;
  m.dw = dw;
}

void SceneState::setStill(int body, const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  setRigid(body, pose, z, z, z, z);
}

void SceneState::setEnds(int body, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& v0,
                         const Eigen::Vector3d& v1, const Eigen::Vector3d& a0, const Eigen::Vector3d& a1) {
  BodyMotion& m = bodies[static_cast<size_t>(body)];
  m.free_ends = true;
  m.visible = true;
  m.p0 = p0;
  m.p1 = p1;
  m.v0 = v0;
  m.v1 = v1;
  m.a0 = a0;
  m.a1 = a1;
  m.radius_offset = 0.0;
}

void SceneState::setEndsStill(int body, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1) {
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  setEnds(body, p0, p1, z, z, z, z);
}

bool SceneState::allFinite() const {
  if (!std::isfinite(time)) return false;
  for (const BodyMotion& m : bodies) {
    if (!m.visible) continue;
    if (m.free_ends) {
      if (!(m.p0.allFinite() && m.p1.allFinite() && m.v0.allFinite() && m.v1.allFinite() && m.a0.allFinite() &&
            m.a1.allFinite() && std::isfinite(m.radius_offset)))
        return false;
    } else if (!(m.pose.matrix().allFinite() && m.v.allFinite() && m.w.allFinite() && m.a.allFinite() && m.dw.allFinite())) {
      return false;
    }
  }
  return true;
}

}  // namespace riskspace
