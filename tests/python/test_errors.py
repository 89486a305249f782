# Bad input from Python: exceptions (riskspace.InputError, a ValueError, with the C++ message; TypeError for
# arrays that are not arrays of numbers), or the cycle's status for non-finite values; never a crash.
import subprocess
import sys

import numpy as np
import pytest

import riskspace as rs
from conftest import CLI, ball_scene, translation


def test_input_error_is_a_value_error():
    assert issubclass(rs.InputError, ValueError) and issubclass(rs.InputError, rs.Error)
    with pytest.raises(rs.InputError) as e:
        rs.load_robot("no_such_robot")
    assert e.value.field == "robot" and e.value.value == "no_such_robot"
    assert str(e.value) == f"{e.value.source}: {e.value.field}: {e.value.problem} (value: '{e.value.value}')"
    with pytest.raises(ValueError):
        rs.load_robot("no_such_robot.urdf")


@pytest.mark.skipif(not CLI, reason="the command line program is not built")
def test_same_message_as_the_cli(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nrobot: ur5e\nduration: 1\ncontroler: {type: vic}\n")
    with pytest.raises(rs.InputError) as e:
        rs.load_scenario(str(bad))
    assert e.value.source == str(bad) and e.value.line == 4 and e.value.field.startswith("controler")
    cli = subprocess.run([CLI, "run", str(bad), "-o", str(tmp_path / "out"), "-q"], capture_output=True, text=True)
    assert cli.returncode != 0 and str(e.value) in cli.stderr


def test_bad_scenarios(tmp_path):
    with pytest.raises(rs.InputError):
        rs.load_scenario(str(tmp_path / "missing.yaml"))
    with pytest.raises(rs.InputError):
        rs.load_scenario_string("name: x\nrobot: ur5e\nduration: -1\n")
    with pytest.raises(rs.InputError):
        rs.load_scenario_string("name: x\nrobot: ur5e\n", overrides={"controller.sigma_threshold": "-1"})
    with pytest.raises(rs.InputError):
        rs.load_scenario_string("name: [unclosed\n")


def test_wrong_shapes(ur5e):
    ctrl = rs.AvoidanceController(ur5e, ball_scene(), rs.RiskOptions(), joint_config())
    state = rs.SceneState(ctrl.scene)
    with pytest.raises(rs.InputError, match="expected 6 entries"):
        ctrl.cycle(np.zeros(5), np.zeros(6), state)
    with pytest.raises(rs.InputError):
        ctrl.cycle(ur5e.home, np.zeros(7), state)
    with pytest.raises(rs.InputError):
        ctrl.cycle(ur5e.home, np.zeros(6), state, q_ref=np.zeros(3))
    with pytest.raises(TypeError):
        ctrl.cycle(np.zeros((6, 2)), np.zeros(6), state)
    with pytest.raises(TypeError):
        ctrl.cycle(np.array(["a"] * 6), np.zeros(6), state)
    with pytest.raises(rs.InputError):  # a scene state of another scene
        ctrl.cycle(ur5e.home, np.zeros(6), rs.SceneState(rs.Scene()))
    with pytest.raises(rs.InputError):
        ur5e.frame_jacobian(np.zeros(3), ur5e.flange)
    with pytest.raises(rs.InputError):
        ur5e.frame_jacobian(ur5e.home, 99)
    with pytest.raises(rs.InputError):
        ur5e.frame_jacobian(ur5e.home, "no_such_link")
    with pytest.raises(rs.InputError):
        state.set_still(5, np.eye(4))
    with pytest.raises(rs.InputError):
        state.set_still("ball", np.ones((4, 4)))  # not a rigid transform
    with pytest.raises(TypeError):
        state.set_still("ball", np.eye(3))
    with pytest.raises(rs.InputError):
        rs.vic_law(np.zeros((2, 3)), np.zeros(3), np.zeros(2), np.zeros(2), np.zeros(3))
    with pytest.raises(rs.InputError):
        rs.vic_law(np.zeros((2, 20)), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(20))
    with pytest.raises(rs.InputError):
        rs.Sphere(np.zeros(3), -1.0)
    with pytest.raises(rs.InputError):
        rs.Convex(np.zeros((0, 3)))
    kin = rs.Kinematics(ur5e)
    with pytest.raises(rs.InputError):
        kin.frame_jacobian(ur5e.flange)  # no update yet
    kin.update(ur5e.home)
    with pytest.raises(rs.InputError):
        kin.frame_velocity(ur5e.flange)  # no velocities
    config = rs.SimulationConfig(ur5e)
    config.q0 = np.zeros(4)
    with pytest.raises(rs.InputError):
        rs.simulate(config)
    with pytest.raises(rs.InputError):
        rs.AvoidanceController(ur5e, rs.Scene(), rs.RiskOptions(), bad_gains())
    with pytest.raises(rs.InputError, match="one of vic, transpose_jacobian"):
        rs.AvoidanceKind("no_such_law")
    with pytest.raises(TypeError):  # pybind11's implicit conversion reports the failed one as a TypeError
        rs.AvoidanceConfig().law = "no_such_law"


def joint_config(dof=6):
    config = rs.AvoidanceConfig()
    config.nominal.joint = rs.JointImpedance.critical(dof, 4.0)
    return config


def bad_gains():
    config = joint_config()
    config.vic.gains.k_r = -1.0
    return config


def test_non_finite_values_give_a_status(ur5e):
    ctrl = rs.AvoidanceController(ur5e, ball_scene(), rs.RiskOptions(), joint_config())
    state = rs.SceneState(ctrl.scene)
    state.set_still("ball", translation([0.2, 0.13, 0.62]))
    q = ur5e.home.copy()
    q[2] = np.nan
    res = ctrl.cycle(q, np.zeros(6), state)
    assert res.status == rs.ControlStatus.non_finite_state and np.all(np.isfinite(res.qdd))
    res = ctrl.cycle(ur5e.home, np.full(6, np.inf), state)
    assert res.status == rs.ControlStatus.non_finite_state and np.all(np.isfinite(res.qdd))
    with pytest.raises(rs.InputError):  # a non-finite pose is refused where it is set...
        state.set_still("ball", translation([np.nan, 0.13, 0.62]))
    state.set_rigid("ball", translation([0.2, 0.13, 0.62]), [np.nan, 0, 0])  # ...a non-finite velocity is a status
    res = ctrl.cycle(ur5e.home, np.zeros(6), state)
    assert res.status == rs.ControlStatus.non_finite_scene and np.all(np.isfinite(res.qdd))
    state.set_rigid("ball", translation([0.2, 0.13, 0.62]), [0, 0, 0])
    res = ctrl.cycle(ur5e.home, np.zeros(6), state, q_ref=np.full(6, np.nan))
    assert res.status == rs.ControlStatus.non_finite_nominal and np.all(np.isfinite(res.qdd))
    space = rs.RiskSpace(ur5e, ctrl.scene)
    assert space.evaluate(q, np.zeros(6), state).status == rs.RiskStatus.non_finite_state
    law = rs.vic_law(np.full((1, 6), np.nan), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(6))
    assert law.status != rs.ControlStatus.ok and np.all(np.isfinite(law.qdd))


def test_bad_input_never_crashes_the_interpreter():
    # The same misuse in a fresh interpreter: it must end with exceptions caught, not a signal.
    code = """
import numpy as np, riskspace as rs
m = rs.load_robot("ur5e")
bad = [lambda: m.link(-1), lambda: m.forward_kinematics([]), lambda: m.point_jacobian(m.home, 0, [1, 2]),
       lambda: rs.SceneState(rs.Scene()).set_ends(0, [0, 0, 0], [1, 1, 1]), lambda: rs.read_recording("/nonexistent"),
       lambda: rs.Trajectory(np.zeros((1, 3)), [0.0]), lambda: rs.HumanTrack(rs.read_recording_text("t\\n", "x")),
       lambda: rs.JointImpedance.critical(-1, 4.0), lambda: rs.Trajectory(np.zeros((2, 3)), [0.0, 1.0, 2.0])]
for f in bad:
    try:
        f()
    except (ValueError, TypeError, rs.Error):
        pass
    else:
        raise SystemExit("no error")
print("survived")
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and "survived" in out.stdout, out.stderr


def test_nominal_controllers(ur5e):
    # Joint impedance: q̈_o = q̈_r + K (q_r − q) + B (q̇_r − q̇), checked on numbers.
    K, B = np.arange(1.0, 7.0), np.arange(2.0, 8.0)
    ji = rs.JointImpedance(K, B)
    q, qd, qr = np.full(6, 0.1), np.full(6, -0.2), np.zeros(6)
    np.testing.assert_allclose(ji.compute(q, qd, qr), K * (qr - q) + B * (0 - qd))
    with pytest.raises(rs.InputError):
        ji.compute(np.zeros(5), np.zeros(5), np.zeros(5))
    # Cartesian impedance: at rest on its target it asks for nothing; off target it accelerates the tool
    # towards it (ẍ = J q̈_o points at the target).
    params = rs.CartesianImpedanceParams()
    params.orientation = "free"
    ci = rs.CartesianImpedance(ur5e, params)
    x = ci.tool_position(ur5e.home)
    np.testing.assert_allclose(ci.compute(ur5e.home, np.zeros(6), rs.CartesianTarget(x)), 0, atol=1e-9)
    goal = x + np.array([0.05, 0.0, 0.0])
    qdd = ci.compute(ur5e.home, np.zeros(6), rs.CartesianTarget(goal))
    xdd = ur5e.point_jacobian(ur5e.home, ur5e.flange, x) @ qdd
    np.testing.assert_allclose(xdd, params.k_x * (goal - x), rtol=1e-6, atol=1e-9)
