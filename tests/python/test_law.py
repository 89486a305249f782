# The virtual impedance law re-implemented in numpy from docs/math.md §4 (thin SVD, the boundary layer ψ on the
# singular values, the nominal task in the null space, the variable damping) against the bindings: on given
# risk terms (riskspace.vic_law) and on the terms of real cycles of the avoidance controller.
import numpy as np
import pytest

import riskspace as rs
from conftest import ball_scene, translation

LAYERS = ["linear", "smoothstep", "smootherstep"]


def psi_of(layer, sigma, threshold):
    """(ψ, ψ/σ) of docs/math.md §4: ψ = 1 for σ >= σ_thre, else a polynomial in x = σ/σ_thre."""
    x = sigma / threshold
    inside = x < 1
    if layer == "linear":
        psi, psi_over_x = x, np.ones_like(x)
    elif layer == "smoothstep":
        psi, psi_over_x = 3 * x**2 - 2 * x**3, 3 * x - 2 * x**2
    else:
        psi, psi_over_x = 6 * x**5 - 15 * x**4 + 10 * x**3, 6 * x**4 - 15 * x**3 + 10 * x**2
    psi = np.where(inside, psi, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        over = np.where(inside, psi_over_x / threshold, 1.0 / sigma)
    return psi, over


def numpy_law(J, h, r_plus, rdot_plus, qdd_o, qd, k_r, b_r_desired, threshold, layer, qdot_threshold=10.0):
    """q̈_d = q̈_o + V Ψ [Σ⁻¹ Uᵀ y − Vᵀ q̈_o], y = −b_r ṙ_+ − k_r r_+ − h, b_r = b_f b_r,desired."""
    b_f = max(1.0, float(qd @ qd) / qdot_threshold**2)
    y = -b_f * b_r_desired * rdot_plus - k_r * r_plus - h
    if J.shape[0] == 0:
        return qdd_o.copy(), np.zeros(0), np.zeros(0), 0.0
    U, sigma, Vt = np.linalg.svd(J, full_matrices=False)
    psi, psi_over_sigma = psi_of(layer, sigma, threshold)
    qdd = qdd_o + Vt.T @ (psi_over_sigma * (U.T @ y) - psi * (Vt @ qdd_o))
    scale = np.linalg.norm(qdd_o) + np.linalg.norm(y) * np.max(psi_over_sigma)  # the law's own size (docs/math.md §4)
    return qdd, sigma, psi, scale


def random_jacobian(rng, m, n, sigmas):
    U, _ = np.linalg.qr(rng.standard_normal((m, m)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    k = min(m, n)
    S = np.zeros((m, n))
    S[np.arange(k), np.arange(k)] = sigmas[:k]
    return U @ S @ V.T


@pytest.mark.parametrize("layer", LAYERS)
def test_law_on_given_terms(layer):
    rng = np.random.default_rng(7)
    params = rs.VicParams()
    params.layer = layer
    params.sigma_threshold = 0.01
    params.gains = rs.ImpedanceGains(100.0, 20.0)
    worst, in_layer = 0.0, 0
    for trial in range(300):
        n = int(rng.integers(1, 8))
        m = int(rng.integers(1, 9))
        k = min(m, n)
        # Singular values from well inside the boundary layer to well outside it. The linear layer keeps
        # ψ/σ = 1/σ_thre as σ → 0, so its command's sensitivity to J grows like 1/(σ_thre σ) there (that of the
        # other two stays bounded): its singular values start at 10⁻² σ_thre, where rounding stays below 1e-12.
        lowest = -2 if layer == "linear" else -3
        sigmas = np.sort(params.sigma_threshold * 10.0 ** rng.uniform(lowest, 2, k))[::-1]
        J = random_jacobian(rng, m, n, sigmas)
        h, r_plus, rdot_plus = rng.standard_normal(m), rng.uniform(0, 1, m), rng.standard_normal(m)
        qdd_o, qd = rng.standard_normal(n) * 5, rng.standard_normal(n) * (20 if trial % 3 == 0 else 1)
        got = rs.vic_law(J, h, r_plus, rdot_plus, qdd_o, qd, params)
        want, sigma, psi, scale = numpy_law(J, h, r_plus, rdot_plus, qdd_o, qd, 100.0, 20.0, 0.01, layer)
        assert got.status == rs.ControlStatus.ok
        np.testing.assert_allclose(got.sigma, sigma, rtol=1e-12, atol=1e-14 * sigma[0])
        np.testing.assert_allclose(got.psi, psi, rtol=1e-9, atol=1e-14)
        err = np.linalg.norm(got.qdd - want) / scale  # relative to ‖q̈_o‖ + ‖y‖ max ψ/σ, the law's size
        worst = max(worst, err)
        assert err < 1e-12, (trial, err)
        in_layer += got.in_layer
        assert got.region == (rs.Region.S_B if np.any(psi < 1) else rs.Region.S_P)
    assert in_layer > 100  # the boundary layer was exercised
    print(f"vic_law vs numpy ({layer}): worst relative error {worst:.2e}")


def test_law_without_pairs_is_the_nominal():
    qdd_o = np.array([1.0, -2.0, 3.0])
    got = rs.vic_law(np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros(0), qdd_o)
    assert got.region == rs.Region.S_O
    np.testing.assert_array_equal(got.qdd, qdd_o)


@pytest.mark.parametrize("layer", LAYERS)
def test_cycle_matches_numpy_law(ur5e, layer):
    """Real cycles (UR5e, a moving ball near the elbow, limits off): q̈_d from the controller equals the numpy law
    on the cycle's own J, h, r_+, ṙ_+ and q̈_o."""
    config = rs.AvoidanceConfig()
    config.law = "vic"
    config.vic.layer = layer
    config.vic.sigma_threshold = 0.05  # a wide layer, so that many cycles are in S_B
    config.nominal.kind = "joint_impedance"
    config.nominal.joint = rs.JointImpedance.critical(ur5e.dof, 4.0)
    config.limits.saturate = False
    ctrl = rs.AvoidanceController(ur5e, ball_scene(), rs.RiskOptions(), config)
    state = rs.SceneState(ctrl.scene)
    rng = np.random.default_rng(11)
    worst, checked, boundary, undetermined = 0.0, 0, 0, 0
    for _ in range(300):
        q = ur5e.home + rng.uniform(-0.3, 0.3, ur5e.dof)
        qd = rng.uniform(-1, 1, ur5e.dof)
        ball = np.array([0.2, 0.13, 0.62]) + rng.uniform(-0.15, 0.15, 3)
        state.set_rigid("ball", translation(ball), rng.uniform(-0.5, 0.5, 3))
        res = ctrl.cycle(q, qd, state, q_ref=ur5e.home)
        assert res.status == rs.ControlStatus.ok
        risk = res.risk
        want, sigma, psi, scale = numpy_law(risk.J, risk.h, risk.r_plus, risk.rdot_plus, res.qdd_nominal, qd, 100.0, 20.0,
                                            0.05, layer)
        if risk.m == 0:
            np.testing.assert_array_equal(res.qdd, res.qdd_nominal)
            continue
        if layer == "linear" and sigma[-1] < 1e-9 * 0.05:
            # The linear layer keeps ψ/σ = 1/σ_thre at σ = 0, so a zero singular value's term v (uᵀy)/σ_thre
            # depends on the signs the SVD picks for its u and v (both are free there): not a defined command.
            undetermined += 1
            continue
        checked += 1
        boundary += res.region == rs.Region.S_B
        np.testing.assert_allclose(res.sigma, sigma, rtol=1e-10, atol=1e-13 * sigma[0])
        err = np.linalg.norm(res.qdd - want) / scale  # relative to ‖q̈_o‖ + ‖y‖ max ψ/σ, the law's size
        worst = max(worst, err)
        assert err < 1e-12, err
    assert checked > (50 if layer == "linear" else 100) and boundary > 20
    print(f"cycle vs numpy ({layer}): {checked} active cycles, {boundary} in S_B, worst relative error {worst:.2e}"
          f" ({undetermined} with a zero singular value left out)")
