// Robot models (built-in or from a file), their joints, limits and bodies, and the kinematics: forward
// kinematics, point and frame Jacobians, velocities and bias accelerations.
#include <memory>

#include "common.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/robots.hpp"

namespace riskspace::python {
namespace {

using ModelPtr = std::shared_ptr<Model>;

// A model's kinematics at one state: the model (shared) and its workspace.
struct Kinematics {
  explicit Kinematics(ModelPtr m) : model(std::move(m)), ws(*model) {}
  ModelPtr model;
  KinematicsWorkspace ws;
  bool updated = false;

  void update(const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& qd) {
    requireSize(q, model->dof(), "q");
    if (qd) {
      requireSize(*qd, model->dof(), "qd");
      forwardKinematics(*model, ws, q, *qd);
    } else {
      forwardKinematics(*model, ws, q);
    }
    updated = true;
  }
  void needState() const {
    if (!updated) fail("kinematics", "", "call update(q) first");
  }
  void needVelocities() const {
    if (!updated || !ws.has_velocities) fail("kinematics", "", "velocities and bias accelerations need update(q, qd) first");
  }
  Eigen::Matrix3Xd pointJac(int link, const Eigen::Vector3d& p) const {
    needState();
    Eigen::Matrix3Xd J(3, model->dof());
    pointJacobian(*model, ws, link, p, J);
    return J;
  }
  Matrix6Xd frameJac(int link) const {
    needState();
    Matrix6Xd J(6, model->dof());
    frameJacobian(*model, ws, link, J);
    return J;
  }
};

Kinematics kinematicsAt(const ModelPtr& model, const Eigen::VectorXd& q, const std::optional<Eigen::VectorXd>& qd) {
  Kinematics k(model);
  k.update(q, qd);
  return k;
}

}  // namespace

void bindModel(py::module_& m) {
  bindEnum<JointType>(m, "JointType", "How a joint moves: fixed, revolute or prismatic.");

  py::class_<JointLimits>(m, "JointLimits", "Limits of one joint; +/-inf where unknown.")
      .def_readonly("has_position", &JointLimits::has_position, "False for continuous joints.")
      .def_readonly("lower", &JointLimits::lower, "[rad or m]")
      .def_readonly("upper", &JointLimits::upper, "[rad or m]")
      .def_readonly("velocity", &JointLimits::velocity, "[rad/s or m/s]")
      .def_readonly("acceleration", &JointLimits::acceleration, "[rad/s^2 or m/s^2]")
      .def_readonly("effort", &JointLimits::effort, "[N m or N]")
      .def_readonly("jerk", &JointLimits::jerk, "[rad/s^3 or m/s^3]");

  py::class_<Joint>(m, "Joint", "The joint from a link's parent to the link: pose = origin * motion(value) * tip.")
      .def_readonly("name", &Joint::name)
      .def_readonly("type", &Joint::type)
      .def_property_readonly("origin", [](const Joint& j) { return toMatrix(j.origin); }, "4x4, joint frame in the parent link frame.")
      .def_readonly("axis", &Joint::axis, "(3,) unit axis in the joint frame.")
      .def_property_readonly("tip", [](const Joint& j) { return toMatrix(j.tip); }, "4x4, link frame in the moved joint frame.")
      .def_readonly("dof", &Joint::dof, "Index into q; -1 when the joint does not move.")
      .def_readonly("multiplier", &Joint::multiplier)
      .def_readonly("offset", &Joint::offset)
      .def_readonly("mimic", &Joint::mimic)
      .def_readonly("limits", &Joint::limits)
      .def_readonly("note", &Joint::note);

  py::class_<Inertial>(m, "Inertial", "Mass [kg], centre of mass (3,) [m] and inertia (3, 3) [kg m^2] about it, link frame.")
      .def_readonly("mass", &Inertial::mass)
      .def_readonly("com", &Inertial::com)
      .def_readonly("inertia", &Inertial::inertia);

  py::class_<CollisionBody>(m, "CollisionBody", "One convex collision body fixed on a link (link frame).")
      .def_readonly("name", &CollisionBody::name)
      .def_readonly("shape", &CollisionBody::shape)
      .def_readonly("origin", &CollisionBody::from, "Where it came from (\"sidecar\", \"urdf cylinder + 2 spheres\", ...).");

  py::class_<Link>(m, "Link", "A link: its frame, the joint from its parent, its inertial and its collision bodies.")
      .def_readonly("name", &Link::name)
      .def_readonly("parent_name", &Link::parent_name)
      .def_readonly("parent", &Link::parent, "Index of the parent link; -1 for the root.")
      .def_readonly("joint", &Link::joint)
      .def_readonly("inertial", &Link::inertial)
      .def_readonly("bodies", &Link::bodies)
      .def("__repr__", [](const Link& l) { return "<riskspace.Link " + l.name + ">"; });

  py::class_<Model::DisabledPair>(m, "DisabledPair", "Two links never checked against each other, and why.")
      .def_readonly("link_a", &Model::DisabledPair::link_a)
      .def_readonly("link_b", &Model::DisabledPair::link_b)
      .def_readonly("reason", &Model::DisabledPair::reason);

  py::enum_<Model::Limit>(m, "Limit", "Which limit Model.with_limit replaces.")
      .value("velocity", Model::Limit::Velocity)
      .value("acceleration", Model::Limit::Acceleration)
      .value("effort", Model::Limit::Effort)
      .value("jerk", Model::Limit::Jerk);

  py::class_<Model, std::shared_ptr<Model>>(m, "Model",
                                            "An immutable kinematic tree with joint limits, inertials and collision "
                                            "bodies. Load one with load_robot(). Units: m, rad, s, kg.")
      .def_property_readonly("name", &Model::name)
      .def_property_readonly("source", &Model::source, "A file path, or 'builtin:<name>'.")
      .def_property_readonly("dof", &Model::dof, "n, the number of entries of q.")
      .def_property_readonly("num_links", &Model::numLinks)
      .def_property_readonly("links", [](const Model& model) { return std::vector<Link>(model.links().begin(), model.links().end()); },
                             "Every link, parents first (link 0 is the root).")
      .def("link", [](const Model& model, const py::object& link) { return model.link(linkIndex(model, link)); }, py::arg("link"),
           "The link with this index or name.")
      .def("link_index", [](const Model& model, const std::string& name) { return model.linkIndex(name); }, py::arg("name"),
           "Index of the link called name, or -1.")
      .def_property_readonly("link_names", [](const Model& model) {
        std::vector<std::string> names;
        for (const Link& l : model.links()) names.push_back(l.name);
        return names;
      })
      .def_property_readonly("dof_names", &Model::dofNames, "The joint driving each dof, in q's order.")
      .def("dof_index", [](const Model& model, const std::string& name) { return model.dofIndex(name); }, py::arg("joint_name"),
           "Index of the dof driven by this joint, or -1.")
      .def("dof_link", [](const Model& model, int i) {
        if (i < 0 || i >= model.dof()) fail("dof", std::to_string(i), "out of range");
        return model.dofLink(i);
      }, py::arg("dof"))
      .def("support", [](const Model& model, const py::object& link) {
        const auto s = model.support(linkIndex(model, link));
        return std::vector<int>(s.begin(), s.end());
      }, py::arg("link"), "Links whose joints move this link, root first.")
      .def_property_readonly("flange", &Model::flange, "Index of the tool flange link.")
      .def_property_readonly("base", [](const Model& model) { return toMatrix(model.base()); }, "4x4 pose of the root in the world.")
      .def("with_base", [](const Model& model, const Eigen::Matrix4d& T) { return std::make_shared<Model>(model.withBase(toIsometry(T, "base"))); },
           py::arg("world_T_root"), "A copy placed at this 4x4 pose.")
      .def("with_limit", [](const Model& model, int dof, Model::Limit which, double value) {
        return std::make_shared<Model>(model.withLimit(dof, which, value, "python"));
      }, py::arg("dof"), py::arg("which"), py::arg("value"), "A copy with one dof's limit replaced.")
      .def_property_readonly("lower_limits", &Model::lowerLimits, "(n,) [rad or m]; -inf where none.")
      .def_property_readonly("upper_limits", &Model::upperLimits, "(n,) [rad or m]; +inf where none.")
      .def_property_readonly("velocity_limits", &Model::velocityLimits, "(n,) [rad/s or m/s]")
      .def_property_readonly("acceleration_limits", &Model::accelerationLimits, "(n,) [rad/s^2 or m/s^2]")
      .def_property_readonly("effort_limits", &Model::effortLimits, "(n,) [N m or N]")
      .def_property_readonly("jerk_limits", &Model::jerkLimits, "(n,) [rad/s^3 or m/s^3]")
      .def("has_position_limits", [](const Model& model, int i) {
        if (i < 0 || i >= model.dof()) fail("dof", std::to_string(i), "out of range");
        return model.hasPositionLimits(i);
      }, py::arg("dof"))
      .def_property_readonly("home", &Model::home, "(n,) a rest configuration inside the limits.")
      .def_property_readonly("disabled_collisions", &Model::disabledCollisions)
      .def_property_readonly("warnings", &Model::warnings)
      .def_property_readonly("num_bodies", &Model::numBodies)
      // One-shot kinematics (each builds a workspace: for loops use Kinematics).
      .def("forward_kinematics", [](const ModelPtr& model, const Eigen::VectorXd& q) {
        const Kinematics k = kinematicsAt(model, q, std::nullopt);
        py::array_t<double> out({model->numLinks(), 4, 4});
        auto o = out.mutable_unchecked<3>();
        for (int l = 0; l < model->numLinks(); ++l)
          for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) o(l, i, j) = k.ws.links[static_cast<size_t>(l)].pose.matrix()(i, j);
        return out;
      }, py::arg("q"), "(num_links, 4, 4): world_T_link of every link at q (n,).")
      .def("point_jacobian", [](const ModelPtr& model, const Eigen::VectorXd& q, const py::object& link, const Eigen::Vector3d& p) {
        return kinematicsAt(model, q, std::nullopt).pointJac(linkIndex(*model, link), p);
      }, py::arg("q"), py::arg("link"), py::arg("point"),
           "(3, n): linear-velocity Jacobian of the point fixed on `link` that is at `point` (world, m) at q.")
      .def("frame_jacobian", [](const ModelPtr& model, const Eigen::VectorXd& q, const py::object& link) {
        return kinematicsAt(model, q, std::nullopt).frameJac(linkIndex(*model, link));
      }, py::arg("q"), py::arg("link"), "(6, n): [linear velocity of the origin; angular velocity] (world) per unit q̇.")
      .def("frame_bias_acceleration", [](const ModelPtr& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const py::object& link) {
        const int l = linkIndex(*model, link);
        return Vector6d(frameBiasAcceleration(kinematicsAt(model, q, qd).ws, l));
      }, py::arg("q"), py::arg("qd"), py::arg("link"), "(6,): J̇q̇ of the link frame [m/s^2; rad/s^2].")
      .def("point_bias_acceleration", [](const ModelPtr& model, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const py::object& link,
                                         const Eigen::Vector3d& p) {
        const int l = linkIndex(*model, link);
        return Eigen::Vector3d(pointBiasAcceleration(kinematicsAt(model, q, qd).ws, l, p));
      }, py::arg("q"), py::arg("qd"), py::arg("link"), py::arg("point"), "(3,): J̇q̇ of the point [m/s^2].")
      .def("__repr__", [](const Model& model) {
        return "<riskspace.Model " + model.name() + ": " + std::to_string(model.dof()) + " dof, " + std::to_string(model.numLinks()) +
               " links, " + std::to_string(model.numBodies()) + " bodies>";
      });

  py::class_<Kinematics>(m, "Kinematics",
                         "A model's kinematics at one state, for repeated queries: update(q[, qd]), then poses, "
                         "Jacobians, velocities and bias accelerations (all world frame; hybrid Jacobians as "
                         "KDL and Pinocchio's LOCAL_WORLD_ALIGNED).")
      .def(py::init([](const ModelPtr& model) { return Kinematics(model); }), py::arg("model"))
      .def_property_readonly("model", [](const Kinematics& k) { return k.model; })
      .def("update", &Kinematics::update, py::arg("q"), py::arg("qd") = py::none(),
           "Forward kinematics at q (n,) [rad, m]; with qd (n,) [rad/s, m/s] also velocities and bias accelerations.")
      .def("pose", [](const Kinematics& k, const py::object& link) {
        k.needState();
        return toMatrix(k.ws.links[static_cast<size_t>(linkIndex(*k.model, link))].pose);
      }, py::arg("link"), "4x4 world_T_link.")
      .def("position", [](const Kinematics& k, const py::object& link) {
        k.needState();
        return Eigen::Vector3d(k.ws.links[static_cast<size_t>(linkIndex(*k.model, link))].pose.translation());
      }, py::arg("link"), "(3,) link frame origin [m].")
      .def("point_jacobian", [](const Kinematics& k, const py::object& link, const Eigen::Vector3d& p) {
        return k.pointJac(linkIndex(*k.model, link), p);
      }, py::arg("link"), py::arg("point"), "(3, n): ṗ = J q̇ for the point fixed on link at `point` (world, m).")
      .def("frame_jacobian", [](const Kinematics& k, const py::object& link) { return k.frameJac(linkIndex(*k.model, link)); },
           py::arg("link"), "(6, n): [v of the origin; ω] = J q̇.")
      .def("point_velocity", [](const Kinematics& k, const py::object& link, const Eigen::Vector3d& p) {
        k.needVelocities();
        return Eigen::Vector3d(pointVelocity(k.ws, linkIndex(*k.model, link), p));
      }, py::arg("link"), py::arg("point"), "(3,) [m/s].")
      .def("point_bias_acceleration", [](const Kinematics& k, const py::object& link, const Eigen::Vector3d& p) {
        k.needVelocities();
        return Eigen::Vector3d(pointBiasAcceleration(k.ws, linkIndex(*k.model, link), p));
      }, py::arg("link"), py::arg("point"), "(3,) J̇q̇ [m/s^2]: p̈ = J q̈ + this.")
      .def("frame_velocity", [](const Kinematics& k, const py::object& link) {
        k.needVelocities();
        return Vector6d(frameVelocity(k.ws, linkIndex(*k.model, link)));
      }, py::arg("link"), "(6,) [m/s; rad/s].")
      .def("frame_bias_acceleration", [](const Kinematics& k, const py::object& link) {
        k.needVelocities();
        return Vector6d(frameBiasAcceleration(k.ws, linkIndex(*k.model, link)));
      }, py::arg("link"), "(6,) J̇q̇ [m/s^2; rad/s^2].");

  m.def("builtin_robot_names", &builtinRobotNames, "Names of the built-in robots (ur5e, panda, ur5e_dh, panda_dh).");
  m.def("load_robot", [](const std::string& name_or_path, const std::string& sidecar, std::vector<std::string> package_path) {
    if (sidecar.empty() && package_path.empty()) return std::make_shared<Model>(loadRobot(name_or_path));
    UrdfOptions options;
    options.sidecar_path = sidecar;
    options.package_path = std::move(package_path);
    return std::make_shared<Model>(loadRobot(name_or_path, options));
  }, py::arg("name_or_path"), py::arg("sidecar") = "", py::arg("package_path") = std::vector<std::string>{},
        "A built-in robot by name, or a URDF (.urdf, .xml) or DH table (.yaml) file. InputError when it does not load.");
}

}  // namespace riskspace::python
