// Scenes (the environment's bodies), scene states (where they are and how they move), and the risk space.
#include <memory>

#include "common.hpp"
#include "risk_result.hpp"
#include "riskspace/risk.hpp"
#include "riskspace/scene.hpp"

namespace riskspace::python {
namespace {

void checkBody(const SceneState& s, int body) {
  if (body < 0 || body >= static_cast<int>(s.bodies.size()))
    fail("body", std::to_string(body), "out of range (" + std::to_string(s.bodies.size()) + " bodies)");
}
int bodyArg(const SceneState& s, const Scene* scene, const py::object& body) {
  if (py::isinstance<py::str>(body)) {
    if (!scene) fail("body", body.cast<std::string>(), "a body by name needs the scene: use scene.body(name)");
    const int b = scene->body(body.cast<std::string>());
    checkBody(s, b);
    return b;
  }
  if (!py::isinstance<py::int_>(body)) fail("body", py::str(body).cast<std::string>(), "a body is an index or a name");
  const long b = body.cast<long>();
  checkBody(s, static_cast<int>(b));
  return static_cast<int>(b);
}

// A SceneState that remembers its scene's body names.
struct PySceneState : SceneState {
  PySceneState(const Scene& s) : SceneState(s), scene(s) {}
  Scene scene;
};

}  // namespace

void bindRisk(py::module_& m) {
  py::class_<EnvironmentBody>(m, "EnvironmentBody",
                              "A body that is not the robot: name, shape (body frame), rest pose (4x4), fixed (a fixture "
                              "never moves), buffer d̄ [m] (0: the risk space's cartesian_buffer).")
      .def(py::init([](std::string name, const Shape& shape, const Eigen::Matrix4d& pose, bool fixed, double buffer) {
        if (!(buffer >= 0) || !std::isfinite(buffer)) fail("buffer", std::to_string(buffer), "must be >= 0");
        return EnvironmentBody{std::move(name), shape, toIsometry(pose, "pose"), fixed, buffer};
      }), py::arg("name"), py::arg("shape"), py::arg("pose") = Eigen::Matrix4d::Identity(), py::arg("fixed") = false, py::arg("buffer") = 0.0)
      .def_readonly("name", &EnvironmentBody::name)
      .def_readonly("shape", &EnvironmentBody::shape)
      .def_property_readonly("pose", [](const EnvironmentBody& b) { return toMatrix(b.pose); })
      .def_readonly("fixed", &EnvironmentBody::fixed)
      .def_readonly("buffer", &EnvironmentBody::buffer);

  py::class_<Scene>(m, "Scene", "The environment's bodies (what they are; where they are comes in a SceneState).")
      .def(py::init<>())
      .def(py::init([](const std::vector<EnvironmentBody>& bodies) { return Scene{bodies}; }), py::arg("bodies"))
      .def("add", [](Scene& s, const EnvironmentBody& b) {
        if (s.bodyIndex(b.name) >= 0) fail("body", b.name, "the scene has a body of this name already");
        s.bodies.push_back(b);
        return static_cast<int>(s.bodies.size()) - 1;
      }, py::arg("body"), "Adds a body; returns its index.")
      .def_property_readonly("bodies", [](const Scene& s) { return s.bodies; }, "A copy of the body list.")
      .def_property_readonly("body_names", [](const Scene& s) {
        std::vector<std::string> names;
        for (const auto& b : s.bodies) names.push_back(b.name);
        return names;
      })
      .def("body", &Scene::body, py::arg("name"), "Index of the body called name; InputError when there is none.")
      .def("__len__", [](const Scene& s) { return s.bodies.size(); });

  py::class_<BodyMotion>(m, "BodyMotion", "One body's state at one instant (world frame, SI units).")
      .def_property_readonly("pose", [](const BodyMotion& b) { return toMatrix(b.pose); })
      .def_readonly("v", &BodyMotion::v)
      .def_readonly("w", &BodyMotion::w)
      .def_readonly("a", &BodyMotion::a)
      .def_readonly("dw", &BodyMotion::dw)
      .def_readonly("free_ends", &BodyMotion::free_ends)
      .def_readonly("p0", &BodyMotion::p0)
      .def_readonly("p1", &BodyMotion::p1)
      .def_readonly("v0", &BodyMotion::v0)
      .def_readonly("v1", &BodyMotion::v1)
      .def_readonly("a0", &BodyMotion::a0)
      .def_readonly("a1", &BodyMotion::a1)
      .def_readonly("radius_offset", &BodyMotion::radius_offset)
      .def_readonly("visible", &BodyMotion::visible);

  py::class_<SceneState>(m, "_SceneStateBase", "The C++ SceneState (use SceneState).");
  py::class_<PySceneState, SceneState>(m, "SceneState",
                           "Where every body of a scene is and how it moves at one instant. Bodies by index (or by "
                           "name); every body starts visible, still, at its rest pose. Non-finite values are not "
                           "errors here: the risk space and the controller report them as a status.")
      .def(py::init<const Scene&>(), py::arg("scene"))
      .def_property("time", [](const PySceneState& s) { return s.time; }, [](PySceneState& s, double t) { s.time = t; }, "[s]")
      .def_property("stale", [](const PySceneState& s) { return s.stale; }, [](PySceneState& s, bool v) { s.stale = v; },
                    "The data is older than its sensor's timeout: the controller brakes.")
      .def_property_readonly("num_bodies", [](const PySceneState& s) { return s.bodies.size(); })
      .def("body", [](const PySceneState& s, const py::object& b) { return s.bodies[static_cast<size_t>(bodyArg(s, &s.scene, b))]; },
           py::arg("body"))
      .def("set_rigid", [](PySceneState& s, const py::object& b, const Eigen::Matrix4d& pose, const Eigen::Vector3d& v, const Eigen::Vector3d& w,
                           const Eigen::Vector3d& a, const Eigen::Vector3d& dw) {
        s.setRigid(bodyArg(s, &s.scene, b), toIsometry(pose, "pose"), v, w, a, dw);
      }, py::arg("body"), py::arg("pose"), py::arg("v"), py::arg("w") = Eigen::Vector3d::Zero(), py::arg("a") = Eigen::Vector3d::Zero(),
         py::arg("dw") = Eigen::Vector3d::Zero(),
           "A rigid motion: 4x4 pose, linear velocity of its origin v [m/s], angular velocity w [rad/s], accelerations a, dw.")
      .def("set_still", [](PySceneState& s, const py::object& b, const Eigen::Matrix4d& pose) { s.setStill(bodyArg(s, &s.scene, b), toIsometry(pose, "pose")); },
           py::arg("body"), py::arg("pose"))
      .def("set_ends", [](PySceneState& s, const py::object& b, const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& v0,
                          const Eigen::Vector3d& v1, const Eigen::Vector3d& a0, const Eigen::Vector3d& a1) {
        const int i = bodyArg(s, &s.scene, b);
        const Shape& shape = s.scene.bodies[static_cast<size_t>(i)].shape;
        if (!std::holds_alternative<Capsule>(shape) && !std::holds_alternative<Sphere>(shape))
          fail("body", s.scene.bodies[static_cast<size_t>(i)].name, "free ends are for capsules and spheres");
        s.setEnds(i, p0, p1, v0, v1, a0, a1);
      }, py::arg("body"), py::arg("p0"), py::arg("p1"), py::arg("v0") = Eigen::Vector3d::Zero(), py::arg("v1") = Eigen::Vector3d::Zero(),
         py::arg("a0") = Eigen::Vector3d::Zero(), py::arg("a1") = Eigen::Vector3d::Zero(),
           "A capsule (or sphere at p0) by its moving end points [m], velocities [m/s], accelerations [m/s^2].")
      .def("set_visible", [](PySceneState& s, const py::object& b, bool v) { s.setVisible(bodyArg(s, &s.scene, b), v); }, py::arg("body"),
           py::arg("visible"))
      .def("set_radius_offset", [](PySceneState& s, const py::object& b, double r) {
        s.bodies[static_cast<size_t>(bodyArg(s, &s.scene, b))].radius_offset = r;
      }, py::arg("body"), py::arg("offset"), "Free ends only: added to the radius [m] in this state.")
      .def("all_finite", &SceneState::allFinite);

  bindEnum<RiskShaping>(m, "RiskShaping", "φ of Eq. 3-4: cubic (φ = r³, default), paper_cubic (r³/3), quartic.");
  bindEnum<RiskBias>(m, "RiskBias", "How h treats the closest points: fixed_witness (the paper's, default) or exact.");
  bindEnum<PairKind>(m, "PairKind", "environment, self, joint_upper, joint_lower.");
  bindEnum<RiskStatus>(m, "RiskStatus", "ok, non_finite_state, non_finite_scene, scene_mismatch.");
  m.def("shape_risk", [](RiskShaping s, double r) {
    const Shaped v = shapeRisk(s, r);
    return py::make_tuple(v.phi, v.dphi, v.ddphi);
  }, py::arg("shaping"), py::arg("r"), "(φ(r), φ'(r), φ''(r)) for r >= 0.");

  py::class_<RiskOptions>(m, "RiskOptions", "Buffers and options of the risk space (docs/math.md §3).")
      .def(py::init<>())
      .def_readwrite("cartesian_buffer", &RiskOptions::cartesian_buffer, "d_C [m] of robot-environment pairs.")
      .def_readwrite("self_buffer", &RiskOptions::self_buffer, "[m] buffer of self pairs.")
      .def_readwrite("joint_buffer", &RiskOptions::joint_buffer, "d_J [rad or m].")
      .def_readwrite("shaping", &RiskOptions::shaping)
      .def_readwrite("bias", &RiskOptions::bias)
      .def_readwrite("self_collision", &RiskOptions::self_collision)
      .def_readwrite("joint_limits", &RiskOptions::joint_limits)
      .def_readwrite("exclude_overlapping", &RiskOptions::exclude_overlapping)
      .def_readwrite("excluded", &RiskOptions::excluded, "[(link, link or body name), ...] pairs left out.")
      .def_readwrite("min_core_distance", &RiskOptions::min_core_distance, "[m]");

  py::class_<RiskPair>(m, "RiskPair", "One possible collision: one entry of the risk vector.")
      .def_readonly("kind", &RiskPair::kind)
      .def_readonly("body_a", &RiskPair::body_a, "Robot body index (RiskSpace.robot_bodies).")
      .def_readonly("body_b", &RiskPair::body_b, "Robot body (self) or environment body index.")
      .def_readonly("dof", &RiskPair::dof, "Joint-limit pairs: the dof.")
      .def_readonly("buffer", &RiskPair::buffer, "d̄ [m or rad].")
      .def_readonly("name", &RiskPair::name)
      .def("__repr__", [](const RiskPair& p) { return "<riskspace.RiskPair " + p.name + ">"; });
  py::class_<RobotBody>(m, "RobotBody", "One collision body of one link.")
      .def_readonly("link", &RobotBody::link)
      .def_readonly("name", &RobotBody::name);
  py::class_<ExcludedPair>(m, "ExcludedPair", "A pair left out of the risk space, and why.")
      .def_readonly("a", &ExcludedPair::a)
      .def_readonly("b", &ExcludedPair::b)
      .def_readonly("reason", &ExcludedPair::reason);

  py::class_<RiskResult>(m, "RiskEvaluation",
                         "One evaluation of the risk space; m active pairs (rows), n dofs (columns): r, r_plus (φ(r)), "
                         "rdot_plus (ṙ_+ = J q̇ + rdot_env), h (r̈_+ = J q̈ + h) are (m,); J = ∂r_+/∂q and J_r = ∂r/∂q "
                         "are (m, n); point_a, point_b, normal (m, 3) the witness points of Cartesian pairs (NaN rows "
                         "for joint-limit pairs); active: the pair indices, active_names their names.")
      .def_readonly("status", &RiskResult::status)
      .def_readonly("m", &RiskResult::m)
      .def_readonly("active", &RiskResult::active)
      .def_readonly("active_names", &RiskResult::active_names)
      .def_readonly("r", &RiskResult::r)
      .def_readonly("r_plus", &RiskResult::r_plus)
      .def_readonly("rdot_plus", &RiskResult::rdot_plus)
      .def_readonly("rdot_env", &RiskResult::rdot_env)
      .def_readonly("h", &RiskResult::h)
      .def_readonly("h_fixed", &RiskResult::h_fixed)
      .def_readonly("J", &RiskResult::J)
      .def_readonly("J_r", &RiskResult::J_r)
      .def_readonly("point_a", &RiskResult::point_a)
      .def_readonly("point_b", &RiskResult::point_b)
      .def_readonly("normal", &RiskResult::normal)
      .def_readonly("active_distance", &RiskResult::active_distance, "(m,) [m or rad] the active pairs' distances.")
      .def_readonly("distance", &RiskResult::distance, "(pairs,) every pair's distance (its buffer where the broad phase skipped it, inf hidden).")
      .def_readonly("min_evaluated_distance", &RiskResult::min_evaluated_distance)
      .def_readonly("min_evaluated_self_distance", &RiskResult::min_evaluated_self_distance)
      .def_readonly("min_joint_margin", &RiskResult::min_joint_margin)
      .def_readonly("evaluated_pairs", &RiskResult::evaluated_pairs);

  py::class_<RiskSpace, std::shared_ptr<RiskSpace>>(m, "RiskSpace",
                                                    "Every possible collision of a model with a scene's bodies (and itself, "
                                                    "and its joint limits) as one pair, in a fixed order.")
      .def(py::init([](const Model& model, const Scene& scene, const RiskOptions& options) {
        return std::make_shared<RiskSpace>(model, scene, options);
      }), py::arg("model"), py::arg("scene") = Scene{}, py::arg("options") = RiskOptions{})
      .def_property_readonly("model", [](const RiskSpace& s) { return std::make_shared<Model>(s.model()); }, "A copy of its model.")
      .def_property_readonly("scene", [](const RiskSpace& s) { return s.scene(); }, "A copy of its scene (make SceneStates from it).")
      .def_property_readonly("options", [](const RiskSpace& s) { return s.options(); })
      .def_property_readonly("pairs", [](const RiskSpace& s) { return s.pairs(); })
      .def_property_readonly("pair_names", [](const RiskSpace& s) {
        std::vector<std::string> names;
        for (const auto& p : s.pairs()) names.push_back(p.name);
        return names;
      })
      .def_property_readonly("robot_bodies", [](const RiskSpace& s) { return s.robotBodies(); })
      .def_property_readonly("excluded", [](const RiskSpace& s) { return s.excluded(); })
      .def("evaluate", [](const RiskSpace& s, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const SceneState& state) {
        requireSize(q, s.model().dof(), "q");
        requireSize(qd, s.model().dof(), "qd");
        if (state.bodies.size() != s.scene().bodies.size()) fail("scene_state", "", "made for another scene");
        RiskWorkspace ws(s);
        evaluateRisk(s, ws, q, qd, state);
        return RiskResult::from(s, ws);
      }, py::arg("q"), py::arg("qd"), py::arg("scene_state"),
           "r_+, ṙ_+, J, h and the active pairs at q (n,), qd (n,) and a SceneState of this scene. Non-finite "
           "inputs give a status and no active pairs.")
      .def("__repr__", [](const RiskSpace& s) {
        return "<riskspace.RiskSpace " + std::to_string(s.pairs().size()) + " pairs>";
      });
}

}  // namespace riskspace::python
