// The avoidance laws and the cycle object: parameters, the virtual impedance law on given risk terms, the
// nominal controllers, and AvoidanceController.cycle() with its telemetry.
#include <memory>

#include "common.hpp"
#include "risk_result.hpp"
#include "riskspace/avoidance.hpp"
#include "riskspace/baselines.hpp"
#include "riskspace/controller.hpp"
#include "riskspace/kinematics.hpp"
#include "riskspace/nominal.hpp"

namespace riskspace::python {
namespace {

// The controller with its workspace and the cycle's buffers (one Python object: not shared between threads).
struct PyController {
  PyController(const Model& model, const Scene& scene, const RiskOptions& risk, const AvoidanceConfig& config)
      : ctrl(std::make_shared<AvoidanceController>(model, scene, risk, config)),
        ws(std::make_unique<AvoidanceWorkspace>(*ctrl)),
        state(ctrl->dof()),
        refs(ctrl->dof()),
        cmd(ctrl->dof()) {}
  std::shared_ptr<AvoidanceController> ctrl;
  std::unique_ptr<AvoidanceWorkspace> ws;
  RobotState state;
  References refs;
  Command cmd;
  bool has_cmd = false;
};

struct CycleResult {
  ControlStatus status = ControlStatus::Ok;
  CommandKind kind = CommandKind::Acceleration;
  Eigen::VectorXd qdd, qd, qdd_lo, qdd_hi, qd_lo, qd_hi, qdd_nominal, sigma, psi;
  CycleTelemetry telemetry;
  double b_r = 0;
  RiskResult risk;
};

// A chain of n revolute joints about z without bodies: the model a law on given risk terms needs.
Model chainModel(int n) {
  ModelBuilder b("law", "python");
  Link root;
  root.name = "l0";
  b.addLink(root);
  for (int i = 1; i <= n; ++i) {
    Link l;
    l.name = "l" + std::to_string(i);
    l.parent_name = "l" + std::to_string(i - 1);
    l.joint.name = "j" + std::to_string(i);
    l.joint.type = JointType::Revolute;
    b.addLink(l);
  }
  return b.build();
}

struct LawResult {
  ControlStatus status;
  Region region;
  Eigen::VectorXd qdd, sigma, psi;
  double b_f, b_r;
  int in_layer;
};

LawResult vicLaw(const RowMatrixXd& J, const Eigen::VectorXd& h, const Eigen::VectorXd& r_plus, const Eigen::VectorXd& rdot_plus,
                 const Eigen::VectorXd& qdd_nominal, const std::optional<Eigen::VectorXd>& qd_arg, const VicParams& params) {
  const int m = static_cast<int>(J.rows()), n = static_cast<int>(J.cols());
  if (n < 1 || n > kMaxDof) fail("J", std::to_string(n) + " columns", "1 to " + std::to_string(kMaxDof) + " columns (dofs)");
  requireSize(h, m, "h");
  requireSize(r_plus, m, "r_plus");
  requireSize(rdot_plus, m, "rdot_plus");
  requireSize(qdd_nominal, n, "qdd_nominal");
  const Eigen::VectorXd qd = qd_arg ? *qd_arg : Eigen::VectorXd::Zero(n);
  requireSize(qd, n, "qd");
  RiskOptions ro;
  ro.joint_limits = false;
  ro.self_collision = false;
  const VirtualImpedance vic(RiskSpace(chainModel(n), Scene{}, ro), params);
  VicWorkspace ws(vic);
  // The risk terms as given, in a workspace sized for them.
  RiskWorkspace& r = ws.risk;
  r.m = m;
  r.active.resize(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) r.active[static_cast<size_t>(i)] = i;
  r.J = J;
  r.r_plus = r_plus;
  r.rdot_plus = rdot_plus;
  r.h = h;
  ws.svd = ThinSvd(std::max(m, 1), n);
  ws.y.resize(std::max(m, 1));
  ws.prev_active.assign(static_cast<size_t>(m), -1);
  ws.prev_m = -1;
  ws.evaluated = true;
  ws.telemetry.status = ControlStatus::Ok;
  const bool finite = J.allFinite() && h.allFinite() && r_plus.allFinite() && rdot_plus.allFinite() && qd.allFinite();
  LawResult out;
  out.qdd.resize(n);
  if (!finite) {
    brakingCommand(vic.model(), params.brake_gain, qd, out.qdd);
    ws.telemetry.status = ControlStatus::NonFiniteState;
  } else {
    command(vic, ws, qd, qdd_nominal, out.qdd);
  }
  const Telemetry& t = ws.telemetry;
  out.status = t.status;
  out.region = t.region;
  out.sigma = ws.sigma.head(t.k);
  out.psi = ws.psi.head(t.k);
  out.b_f = t.b_f;
  out.b_r = t.b_r;
  out.in_layer = t.in_layer;
  return out;
}

CycleResult runCycle(PyController& c, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const SceneState& scene,
                     const std::optional<Eigen::VectorXd>& q_ref, const std::optional<Eigen::VectorXd>& qd_ref,
                     const std::optional<Eigen::VectorXd>& qdd_ref, const std::optional<CartesianTarget>& target) {
  const int n = c.ctrl->dof();
  requireSize(q, n, "q");
  requireSize(qd, n, "qd");
  if (scene.bodies.size() != c.ctrl->scene().bodies.size()) fail("scene_state", "", "made for another scene than the controller's");
  c.state.q = q;
  c.state.qd = qd;
  if (q_ref) {
    requireSize(*q_ref, n, "q_ref");
    c.refs.q = *q_ref;
  }
  if (qd_ref) {
    requireSize(*qd_ref, n, "qd_ref");
    c.refs.qd = *qd_ref;
  }
  if (qdd_ref) {
    requireSize(*qdd_ref, n, "qdd_ref");
    c.refs.qdd = *qdd_ref;
  }
  if (target) c.refs.cartesian = *target;
  cycle(*c.ctrl, *c.ws, c.state, scene, c.refs, c.cmd);
  c.has_cmd = true;
  CycleResult out;
  out.status = c.cmd.telemetry.status;
  out.kind = c.cmd.kind;
  out.qdd = c.cmd.qdd;
  if (c.cmd.kind == CommandKind::Velocity) out.qd = c.cmd.qd;
  out.qdd_lo = c.cmd.qdd_lo;
  out.qdd_hi = c.cmd.qdd_hi;
  out.qd_lo = c.cmd.qd_lo;
  out.qd_hi = c.cmd.qd_hi;
  out.qdd_nominal = c.ws->qdd_nominal;
  out.telemetry = c.cmd.telemetry;
  const AvoidanceKind law = c.ctrl->config().law;
  const RiskWorkspace& risk = c.ws->risk();
  if (out.status != ControlStatus::Ok) {
    // The braking command: no law ran (sigma, psi empty).
  } else if (law == AvoidanceKind::VirtualImpedance) {
    const Telemetry& t = c.ws->vic.telemetry;
    out.sigma = c.ws->vic.sigma.head(t.k);
    out.psi = c.ws->vic.psi.head(t.k);
    out.b_r = t.b_r;
  } else if (risk.m > 0 && risk.status == RiskStatus::Ok) {
    const ThinSvd& svd = law == AvoidanceKind::TransposeJacobian ? c.ws->tj.svd : c.ws->regions;
    out.sigma = svd.singularValues();
  }
  out.risk = RiskResult::from(c.ctrl->space(), risk);
  return out;
}

}  // namespace

void bindController(py::module_& m) {
  bindEnum<BoundaryLayer>(m, "BoundaryLayer", "ψ below σ_thre: linear, smoothstep (default), smootherstep (x = σ/σ_thre).");
  bindEnum<Region>(m, "Region", "S_O (no active pair), S_P (active, every ψ = 1), S_B (some ψ < 1) (Eq. 25).");
  bindEnum<ControlStatus>(m, "ControlStatus", "ok, or why the command is the braking command.");
  bindEnum<AvoidanceKind>(m, "AvoidanceKind", "vic (the paper's law), transpose_jacobian (Eq. 34), velocity_level (Eq. 35-36), none.");
  bindEnum<NominalTaskParams::Kind>(m, "NominalKind", "joint_impedance, cartesian_impedance, none.");
  bindEnum<Saturation>(m, "Saturation", "priority (default) or uniform.");
  bindEnum<CommandKind>(m, "CommandKind", "acceleration (q̈ in qdd) or velocity (q̇ in qd).");
  bindEnum<OrientationMode>(m, "OrientationMode", "free, damping, pose.");

  m.def("boundary_layer", [](BoundaryLayer layer, double sigma, double sigma_threshold) {
    if (!(sigma_threshold > 0)) fail("sigma_threshold", std::to_string(sigma_threshold), "must be > 0");
    const LayerValue v = boundaryLayer(layer, sigma, sigma_threshold);
    return py::make_tuple(v.psi, v.psi_over_sigma);
  }, py::arg("layer"), py::arg("sigma"), py::arg("sigma_threshold"), "(ψ(σ), ψ(σ)/σ).");

  py::class_<ImpedanceGains>(m, "ImpedanceGains", "k_r [1/s²] and b_r [1/s] of r̈_+ + b_r ṙ_+ + k_r r_+ = 0.")
      .def(py::init([](double k_r, double b_r) { return ImpedanceGains{k_r, b_r}; }), py::arg("k_r") = 100.0, py::arg("b_r") = 20.0)
      .def_readwrite("k_r", &ImpedanceGains::k_r)
      .def_readwrite("b_r", &ImpedanceGains::b_r)
      .def_static("from_bandwidth", &ImpedanceGains::fromBandwidth, py::arg("omega"), py::arg("zeta") = 1.0);
  py::class_<VicParams>(m, "VicParams", "The virtual impedance law's parameters.")
      .def(py::init<>())
      .def_readwrite("gains", &VicParams::gains)
      .def_readwrite("sigma_threshold", &VicParams::sigma_threshold, "σ_thre")
      .def_readwrite("layer", &VicParams::layer)
      .def_readwrite("qdot_threshold", &VicParams::qdot_threshold, "q̇_thre [rad/s] of the variable damping.")
      .def_readwrite("variable_damping", &VicParams::variable_damping)
      .def_readwrite("brake_gain", &VicParams::brake_gain, "B [1/s] of the safe command q̈ = −B q̇.");
  py::class_<TransposeJacobianParams>(m, "TransposeJacobianParams", "Eq. 34's gains.")
      .def(py::init<>())
      .def_readwrite("k_r", &TransposeJacobianParams::k_r)
      .def_readwrite("b_r", &TransposeJacobianParams::b_r)
      .def_readwrite("k_x", &TransposeJacobianParams::k_x)
      .def_readwrite("b_x", &TransposeJacobianParams::b_x)
      .def_readwrite("rank_tolerance", &TransposeJacobianParams::rank_tolerance);
  py::class_<VelocityLevelParams>(m, "VelocityLevelParams", "Eq. 35-36's parameters.")
      .def(py::init<>())
      .def_readwrite("v0", &VelocityLevelParams::v0, "[m/s]")
      .def_readwrite("d_m", &VelocityLevelParams::d_m, "[m]")
      .def_readwrite("n", &VelocityLevelParams::n)
      .def_readwrite("k_x", &VelocityLevelParams::k_x);

  py::class_<JointImpedance>(m, "JointImpedance", "q̈_o = q̈_r + K (q_r − q) + B (q̇_r − q̇), diagonal K [1/s²], B [1/s] (n,).")
      .def(py::init([](const Eigen::VectorXd& K, const Eigen::VectorXd& B) {
        requireSize(B, K.size(), "damping");
        return JointImpedance{K, B};
      }), py::arg("stiffness"), py::arg("damping"))
      .def_static("critical", [](int dof, double omega) {
        if (dof < 1 || dof > kMaxDof) fail("dof", std::to_string(dof), "1 to " + std::to_string(kMaxDof));
        return JointImpedance::critical(dof, omega);
      }, py::arg("dof"), py::arg("omega"), "Critically damped at ω [rad/s] on every dof.")
      .def_readwrite("stiffness", &JointImpedance::stiffness)
      .def_readwrite("damping", &JointImpedance::damping)
      .def("compute", [](const JointImpedance& j, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& q_ref,
                         const std::optional<Eigen::VectorXd>& qd_ref, const std::optional<Eigen::VectorXd>& qdd_ref) {
        const Eigen::Index n = q.size();
        requireSize(j.stiffness, n, "stiffness");
        requireSize(j.damping, n, "damping");
        requireSize(qd, n, "qd");
        requireSize(q_ref, n, "q_ref");
        const Eigen::VectorXd vr = qd_ref ? *qd_ref : Eigen::VectorXd::Zero(n), ar = qdd_ref ? *qdd_ref : Eigen::VectorXd::Zero(n);
        requireSize(vr, n, "qd_ref");
        requireSize(ar, n, "qdd_ref");
        Eigen::VectorXd out(n);
        j.compute(q, qd, q_ref, vr, ar, out);
        return out;
      }, py::arg("q"), py::arg("qd"), py::arg("q_ref"), py::arg("qd_ref") = py::none(), py::arg("qdd_ref") = py::none(), "q̈_o (n,).");

  py::class_<CartesianTarget>(m, "CartesianTarget", "The tool's target: position (3,) [m], velocity, acceleration, orientation (w, x, y, z), angular velocity, acceleration.")
      .def(py::init([](const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& a) {
        CartesianTarget t;
        t.position = p;
        t.velocity = v;
        t.acceleration = a;
        return t;
      }), py::arg("position") = Eigen::Vector3d::Zero(), py::arg("velocity") = Eigen::Vector3d::Zero(), py::arg("acceleration") = Eigen::Vector3d::Zero())
      .def_readwrite("position", &CartesianTarget::position)
      .def_readwrite("velocity", &CartesianTarget::velocity)
      .def_readwrite("acceleration", &CartesianTarget::acceleration)
      .def_property("orientation", [](const CartesianTarget& t) { return Eigen::Vector4d(t.orientation.w(), t.orientation.x(), t.orientation.y(), t.orientation.z()); },
                    [](CartesianTarget& t, const Eigen::Vector4d& wxyz) {
                      if (!(wxyz.norm() > 0) || !wxyz.allFinite()) fail("orientation", "", "a non-zero finite quaternion (w, x, y, z)");
                      t.orientation = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized();
                    })
      .def_readwrite("angular_velocity", &CartesianTarget::angular_velocity)
      .def_readwrite("angular_acceleration", &CartesianTarget::angular_acceleration);
  py::class_<CartesianImpedanceParams>(m, "CartesianImpedanceParams", "Cartesian impedance on the tool point (Eq. 32).")
      .def(py::init<>())
      .def_readwrite("link", &CartesianImpedanceParams::link, "-1: the flange.")
      .def_readwrite("tool_offset", &CartesianImpedanceParams::tool_offset, "(3,) [m] in the link frame.")
      .def_readwrite("k_x", &CartesianImpedanceParams::k_x)
      .def_readwrite("b_x", &CartesianImpedanceParams::b_x)
      .def_readwrite("orientation", &CartesianImpedanceParams::orientation)
      .def_readwrite("k_w", &CartesianImpedanceParams::k_w)
      .def_readwrite("b_w", &CartesianImpedanceParams::b_w)
      .def_readwrite("null_damping", &CartesianImpedanceParams::null_damping)
      .def_readwrite("singular_region", &CartesianImpedanceParams::singular_region)
      .def_readwrite("max_damping", &CartesianImpedanceParams::max_damping);
  struct PyCartesian {
    Model model;
    CartesianImpedance task;
    KinematicsWorkspace kin;
  };
  py::class_<PyCartesian>(m, "CartesianImpedance",
                          "Cartesian impedance on the tool point (Eq. 32): q̈_o = J⁺ (ẍ_r − K_x (x − x_r) − B_x (ẋ − ẋ_r) − "
                          "J̇q̇) + (I − J⁺J)(−B_null q̇), orientation rows per the mode, J⁺ damped near singularities.")
      .def(py::init([](const Model& model, const CartesianImpedanceParams& p) {
        if (p.link < -1 || p.link >= model.numLinks()) fail("link", std::to_string(p.link), "out of range");
        return std::make_unique<PyCartesian>(PyCartesian{model, CartesianImpedance(model, p), KinematicsWorkspace(model)});
      }), py::arg("model"), py::arg("params") = CartesianImpedanceParams{})
      .def("compute", [](PyCartesian& c, const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const CartesianTarget& target) {
        requireSize(q, c.model.dof(), "q");
        requireSize(qd, c.model.dof(), "qd");
        forwardKinematics(c.model, c.kin, q, qd);
        Eigen::VectorXd out(c.model.dof());
        c.task.compute(c.model, c.kin, qd, target, out);
        return out;
      }, py::arg("q"), py::arg("qd"), py::arg("target"), "q̈_o (n,) [rad/s²] at q, qd (n,) for the target.")
      .def("tool_position", [](PyCartesian& c, const Eigen::VectorXd& q) {
        requireSize(q, c.model.dof(), "q");
        forwardKinematics(c.model, c.kin, q, Eigen::VectorXd::Zero(q.size()));
        return c.task.toolPosition(c.kin);
      }, py::arg("q"), "(3,) [m]")
      .def_property_readonly("last_sigma_min", [](const PyCartesian& c) { return c.task.lastSigmaMin(); },
                             "The last task Jacobian's smallest singular value.")
      .def_property_readonly("last_damping", [](const PyCartesian& c) { return c.task.lastDamping(); }, "λ² used last.");
  py::class_<NominalTaskParams>(m, "NominalTaskParams", "The robot's own task q̈_o.")
      .def(py::init<>())
      .def_readwrite("kind", &NominalTaskParams::kind)
      .def_readwrite("joint", &NominalTaskParams::joint)
      .def_readwrite("cartesian", &NominalTaskParams::cartesian)
      .def_readwrite("orientation_off_while_avoiding", &NominalTaskParams::orientation_off_while_avoiding);
  py::class_<LimitOptions>(m, "LimitOptions", "saturate (False: the law's command as it is) and saturation.")
      .def(py::init<>())
      .def_readwrite("saturate", &LimitOptions::saturate)
      .def_readwrite("saturation", &LimitOptions::saturation);
  py::class_<AvoidanceConfig>(m, "AvoidanceConfig", "The cycle's law, nominal task, limits and rate.")
      .def(py::init<>())
      .def_readwrite("law", &AvoidanceConfig::law)
      .def_readwrite("vic", &AvoidanceConfig::vic)
      .def_readwrite("transpose_jacobian", &AvoidanceConfig::transpose_jacobian)
      .def_readwrite("velocity_level", &AvoidanceConfig::velocity_level)
      .def_readwrite("nominal", &AvoidanceConfig::nominal)
      .def_readwrite("limits", &AvoidanceConfig::limits)
      .def_readwrite("control_rate", &AvoidanceConfig::control_rate, "[Hz]")
      .def_readwrite("velocity_gain", &AvoidanceConfig::velocity_gain, "[1/s]; 0: the control rate.");

  py::class_<LawResult>(m, "LawResult", "vic_law()'s result: qdd (n,), sigma and psi (k,) = min(m, n), status, region, b_f, b_r, in_layer.")
      .def_readonly("status", &LawResult::status)
      .def_readonly("region", &LawResult::region)
      .def_readonly("qdd", &LawResult::qdd)
      .def_readonly("sigma", &LawResult::sigma)
      .def_readonly("psi", &LawResult::psi)
      .def_readonly("b_f", &LawResult::b_f)
      .def_readonly("b_r", &LawResult::b_r)
      .def_readonly("in_layer", &LawResult::in_layer);
  m.def("vic_law", &vicLaw, py::arg("J"), py::arg("h"), py::arg("r_plus"), py::arg("rdot_plus"), py::arg("qdd_nominal"),
        py::arg("qd") = py::none(), py::arg("params") = VicParams{},
        "The virtual impedance law (the library's code) on given risk terms: J (m, n), h, r_plus, rdot_plus (m,), "
        "qdd_nominal (n,), qd (n,) for the variable damping (default zeros). q̈_d = q̈_o + V Ψ [Σ⁻¹ Uᵀ y − Vᵀ q̈_o], "
        "y = −b_r ṙ_+ − k_r r_+ − h.");

  py::class_<CycleTelemetry>(m, "CycleTelemetry", "What one cycle did.")
      .def_readonly("status", &CycleTelemetry::status)
      .def_readonly("region", &CycleTelemetry::region)
      .def_readonly("m", &CycleTelemetry::m)
      .def_readonly("in_layer", &CycleTelemetry::in_layer)
      .def_readonly("sigma_min", &CycleTelemetry::sigma_min)
      .def_readonly("r_plus_norm", &CycleTelemetry::r_plus_norm)
      .def_readonly("b_f", &CycleTelemetry::b_f)
      .def_readonly("avoiding", &CycleTelemetry::avoiding)
      .def_readonly("saturated", &CycleTelemetry::saturated)
      .def_readonly("stale", &CycleTelemetry::stale)
      .def_readonly("task_scale", &CycleTelemetry::task_scale)
      .def_readonly("avoidance_scale", &CycleTelemetry::avoidance_scale)
      .def_readonly("saturated_joints", &CycleTelemetry::saturated_joints);

  py::class_<CycleResult>(m, "CycleResult",
                          "One cycle's command and telemetry: qdd (n,) [rad/s²] (velocity law: K (q̇_c − q̇)), qd (n,) "
                          "the velocity command (kind velocity) or None, the bounds qdd_lo/hi, qd_lo/hi, qdd_nominal "
                          "(n,) q̈_o, sigma (k,) the risk Jacobian's singular values and psi (k,) their ψ (law vic), "
                          "b_r the damping used, telemetry, and risk (RiskEvaluation: J, h, r_plus, rdot_plus, active "
                          "pairs).")
      .def_readonly("status", &CycleResult::status)
      .def_readonly("kind", &CycleResult::kind)
      .def_readonly("qdd", &CycleResult::qdd)
      .def_property_readonly("qd", [](const CycleResult& r) -> py::object {
        if (r.kind != CommandKind::Velocity) return py::none();
        return py::cast(r.qd);
      })
      .def_readonly("qdd_lo", &CycleResult::qdd_lo)
      .def_readonly("qdd_hi", &CycleResult::qdd_hi)
      .def_readonly("qd_lo", &CycleResult::qd_lo)
      .def_readonly("qd_hi", &CycleResult::qd_hi)
      .def_readonly("qdd_nominal", &CycleResult::qdd_nominal)
      .def_readonly("sigma", &CycleResult::sigma)
      .def_readonly("psi", &CycleResult::psi)
      .def_readonly("b_r", &CycleResult::b_r)
      .def_readonly("telemetry", &CycleResult::telemetry)
      .def_readonly("risk", &CycleResult::risk)
      .def_property_readonly("region", [](const CycleResult& r) { return r.telemetry.region; });

  py::class_<PyController>(m, "AvoidanceController",
                           "The avoidance cycle (docs/math.md §6): risk evaluation, nominal task, law, stale-data "
                           "braking, limits. Built once; cycle() per control cycle.")
      .def(py::init<const Model&, const Scene&, const RiskOptions&, const AvoidanceConfig&>(), py::arg("model"), py::arg("scene") = Scene{},
           py::arg("risk") = RiskOptions{}, py::arg("config") = AvoidanceConfig{})
      .def_property_readonly("dof", [](const PyController& c) { return c.ctrl->dof(); })
      .def_property_readonly("model", [](const PyController& c) { return std::make_shared<Model>(c.ctrl->model()); })
      .def_property_readonly("scene", [](const PyController& c) { return c.ctrl->scene(); }, "Its scene: make the SceneState from this.")
      .def_property_readonly("config", [](const PyController& c) { return c.ctrl->config(); })
      .def_property_readonly("pair_names", [](const PyController& c) {
        std::vector<std::string> names;
        for (const auto& p : c.ctrl->space().pairs()) names.push_back(p.name);
        return names;
      })
      .def_property_readonly("command_kind", [](const PyController& c) { return c.ctrl->commandKind(); })
      .def_property_readonly("velocity_gain", [](const PyController& c) { return c.ctrl->velocityGain(); })
      .def("tool_position", [](const PyController& c, const Eigen::VectorXd& q) {
        requireSize(q, c.ctrl->dof(), "q");
        KinematicsWorkspace kin(c.ctrl->model());
        forwardKinematics(c.ctrl->model(), kin, q, Eigen::VectorXd::Zero(q.size()));
        return c.ctrl->cartesianTask().toolPosition(kin);
      }, py::arg("q"), "(3,) [m] the Cartesian task's tool point at q.")
      .def("cycle", &runCycle, py::arg("q"), py::arg("qd"), py::arg("scene_state"), py::arg("q_ref") = py::none(),
           py::arg("qd_ref") = py::none(), py::arg("qdd_ref") = py::none(), py::arg("target") = py::none(),
           "One control cycle for the measured q, qd (n,) and the sensed SceneState; references (n,) for the joint "
           "impedance (they persist between calls; default zeros), a CartesianTarget for the Cartesian task. "
           "Returns a CycleResult. Bad values give a status and the braking command, never an exception.")
      .def("integrate_velocity", [](PyController& c, double dt, const Eigen::VectorXd& qd_command, bool take_velocity) {
        if (!c.has_cmd) fail("integrate_velocity", "", "call cycle() first");
        requireSize(qd_command, c.ctrl->dof(), "qd_command");
        if (!(dt > 0) || !std::isfinite(dt)) fail("dt", std::to_string(dt), "must be > 0");
        Eigen::VectorXd out = qd_command;
        integrateVelocity(*c.ctrl, c.cmd, dt, out, take_velocity);
        return out;
      }, py::arg("dt"), py::arg("qd_command"), py::arg("take_velocity") = true,
           "The last command integrated over dt [s] into a joint velocity command (n,), within the velocity bounds.")
      .def("reset", [](PyController& c) {
        c.ws = std::make_unique<AvoidanceWorkspace>(*c.ctrl);
        c.has_cmd = false;
      }, "Forgets the state kept between cycles (the Cartesian task's, the last command).");

  m.def("braking_command", [](const Model& model, double brake_gain, const Eigen::VectorXd& qd) {
    requireSize(qd, model.dof(), "qd");
    Eigen::VectorXd out(model.dof());
    brakingCommand(model, brake_gain, qd, out);
    return out;
  }, py::arg("model"), py::arg("brake_gain"), py::arg("qd"), "q̈ = −B q̇ within the acceleration limits (n,).");
}

}  // namespace riskspace::python
