# The risk Jacobian J and the kinematics' Jacobians and bias accelerations from the bindings against central
# finite differences of quantities computed through the bindings.
import numpy as np
import pytest

import riskspace as rs
from conftest import ball_scene, translation


def risk_at(space, state, q):
    return space.evaluate(q, np.zeros(len(q)), state)


@pytest.mark.parametrize("robot", ["ur5e", "panda"])
def test_risk_jacobian_against_finite_differences(robot):
    model = rs.load_robot(robot)
    scene = ball_scene(0.06)
    space = rs.RiskSpace(model, scene, rs.RiskOptions())
    state = rs.SceneState(space.scene)
    rng = np.random.default_rng(3)
    fk = model.forward_kinematics(model.home)
    eps, worst, checked = 1e-6, 0.0, 0
    for _ in range(40):
        q = model.home + rng.uniform(-0.25, 0.25, model.dof)
        # The ball near a random link's origin, so that several pairs are active.
        link = int(rng.integers(2, model.num_links))
        state.set_still("ball", translation(fk[link][:3, 3] + rng.uniform(-0.15, 0.15, 3)))
        base = risk_at(space, state, q)
        if base.m == 0:
            continue
        fd = np.zeros_like(base.J)
        ok = True
        for j in range(model.dof):
            dq = np.zeros(model.dof)
            dq[j] = eps
            plus, minus = risk_at(space, state, q + dq), risk_at(space, state, q - dq)
            if plus.active != base.active or minus.active != base.active:
                ok = False  # a pair switched on or off within ±eps
                break
            fd[:, j] = (plus.r_plus - minus.r_plus) / (2 * eps)
        if not ok:
            continue
        checked += 1
        err = np.abs(fd - base.J).max() / max(1.0, np.abs(base.J).max())
        worst = max(worst, err)
        assert err < 1e-5, (base.active_names, err)
        # ṙ_+ = J q̇ for a still scene.
        qd = rng.uniform(-1, 1, model.dof)
        moving = space.evaluate(q, qd, state)
        np.testing.assert_allclose(moving.rdot_plus, moving.J @ qd, rtol=1e-12, atol=1e-12)
    assert checked >= 10
    print(f"{robot}: J against finite differences of r_+ on {checked} states, worst {worst:.2e}")


def test_frame_jacobian_and_bias_against_finite_differences(ur5e):
    rng = np.random.default_rng(5)
    kin = rs.Kinematics(ur5e)
    eps = 1e-6
    for _ in range(10):
        q = ur5e.home + rng.uniform(-1, 1, ur5e.dof)
        qd = rng.uniform(-1, 1, ur5e.dof)
        link = ur5e.flange
        J = ur5e.frame_jacobian(q, link)
        # Linear rows: d(origin)/dq; angular rows: the rotation's rate (R⁺ R⁻ᵀ ≈ I + [ω]× 2 eps).
        fd = np.zeros((6, ur5e.dof))
        for j in range(ur5e.dof):
            dq = np.zeros(ur5e.dof)
            dq[j] = eps
            Tp, Tm = ur5e.forward_kinematics(q + dq)[link], ur5e.forward_kinematics(q - dq)[link]
            fd[:3, j] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * eps)
            W = (Tp[:3, :3] @ Tm[:3, :3].T - (Tp[:3, :3] @ Tm[:3, :3].T).T) / 2 / (2 * eps)
            fd[3:, j] = [W[2, 1], W[0, 2], W[1, 0]]
        np.testing.assert_allclose(J, fd, atol=1e-7)
        # J̇q̇: the derivative of J q̇ along the motion q(t) = q + t q̇.
        bias = ur5e.frame_bias_acceleration(q, qd, link)
        Jdot = (ur5e.frame_jacobian(q + eps * qd, link) - ur5e.frame_jacobian(q - eps * qd, link)) / (2 * eps)
        np.testing.assert_allclose(bias, Jdot @ qd, atol=1e-7)
        kin.update(q, qd)
        p = kin.position(link) + np.array([0.0, 0.0, 0.1])
        np.testing.assert_allclose(kin.point_velocity(link, p), kin.point_jacobian(link, p) @ qd, atol=1e-12)
        p_local = np.linalg.solve(ur5e.forward_kinematics(q)[link], np.append(p, 1.0))  # fixed on the link

        def Jp(qq):
            return ur5e.point_jacobian(qq, link, (ur5e.forward_kinematics(qq)[link] @ p_local)[:3])

        Jpdot = (Jp(q + eps * qd) - Jp(q - eps * qd)) / (2 * eps)
        np.testing.assert_allclose(kin.point_bias_acceleration(link, p), Jpdot @ qd, atol=1e-7)
