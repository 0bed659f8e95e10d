"""Self-test of reference.py (the independent numpy/scipy model): it must agree with the thesis's
Appendix A listing, with closed-form solutions, and with itself along independent paths, before
the Rust model is compared against it."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

VARIANTS = [
    dict(coupling="thesis", front_mount="pinned"),
    dict(coupling="full", front_mount="pinned"),
    dict(coupling="thesis", front_mount="compliant", k_2=2.0e4, c_2=200.0),
    dict(coupling="full", front_mount="compliant", k_2=2.0e4, c_2=200.0),
]


def rel_err(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    return float(np.max(np.abs(x - y)) / max(np.max(np.abs(y)), 1e-300))


# ----------------------------------------------------------------------------------------------
# Parameters
# ----------------------------------------------------------------------------------------------
def test_defaults_are_the_exact_conversions():
    p = ref.default_params()
    conv = {
        "m_r": 1.52 * ref.SLUG,
        "I_xx": 3.73 * ref.SLUG * ref.FT**2,
        "I_zz": 6.67 * ref.SLUG * ref.FT**2,
        "a": 22.25 * ref.IN,
        "b": 34.75 * ref.IN,
        "l_1": 21.0 * ref.IN,
        "l_2": 23.0 * ref.IN,
        "h": 10.0 * ref.IN,
        "g": 49.0 * ref.LBF / (1.52 * ref.SLUG),
        "k_r": 298.0 * ref.LBF / ref.FT,
        "k_f": 298.0 * ref.LBF / ref.FT,
        "c_r": 2.0 * ref.LBF / ref.FT,
        "c_f": 2.0 * ref.LBF / ref.FT,
    }
    for key, val in conv.items():
        assert p[key] == pytest.approx(val, rel=4e-16), key
    # the FMU's defaults: the full coupling (the thesis's model is thesis_params())
    assert p["coupling"] == "full" and p["front_mount"] == "pinned"
    assert ref.thesis_params() == dict(p, coupling="thesis")
    # w_r = 49 lbf
    assert p["m_r"] * p["g"] == pytest.approx(49.0 * ref.LBF, rel=1e-15)


# ----------------------------------------------------------------------------------------------
# Assembly against the Appendix A listing
# ----------------------------------------------------------------------------------------------
LISTING_LAYOUT = {
    # (row, column of q or q') -> listing name; rows y, theta_x, theta_z
    (0, "d0"): "A11", (0, "q0"): "A12", (0, "d1"): "B11", (0, "q1"): "B12",
    (0, "d2"): "C11", (0, "q2"): "C12",
    (1, "d0"): "A21", (1, "q0"): "A22", (1, "d1"): "B21", (1, "q1"): "B22",
    (2, "d0"): "A31", (2, "q0"): "A32", (2, "d2"): "C31", (2, "q2"): "C32",
}

LISTING_PARAM_SETS = [
    {},
    # an arbitrary other vehicle (identical wheels), so that no coincidence hides a slip
    dict(m_r=31.7, I_xx=7.3, I_zz=13.1, a=0.41, b=1.07, l_1=0.47, l_2=0.66, h=0.37, g=3.72076,
         k_r=6100.0, k_f=6100.0, c_r=55.0, c_f=55.0),
]


def _rate_coefficients_from_state_matrix(A):
    """-M^-1 K, -M^-1 C as they appear in the listing's Y2DOT/R2DOT/P2DOT lines."""
    coeff = {}
    for row in range(3):
        for j in range(3):
            coeff[(row, f"q{j}")] = A[3 + row, j]
            coeff[(row, f"d{j}")] = A[3 + row, 3 + j]
    return coeff


@pytest.mark.parametrize("overrides", LISTING_PARAM_SETS)
def test_thesis_assembly_equals_listing(overrides):
    p = ref.default_params(coupling="thesis", **overrides)
    L = ref.listing_coefficients(p)
    A, _, _ = ref.state_matrices(p)
    M, C, K, _, _ = ref.second_order_matrices(p)
    Minv = np.linalg.inv(M)
    A_mat = np.block([[np.zeros((3, 3)), np.eye(3)], [-Minv @ K, -Minv @ C]])
    for name, AA in (("physics path", A), ("matrix path", A_mat)):
        coeff = _rate_coefficients_from_state_matrix(AA)
        for key, val in coeff.items():
            if key in LISTING_LAYOUT:
                expect = L[LISTING_LAYOUT[key]]
                assert val == pytest.approx(expect, rel=1e-12, abs=0.0), (name, key)
            else:
                # the thesis has no pitch terms in the roll equation and no roll terms in pitch
                assert val == 0.0, (name, key, val)
        assert np.array_equal(AA[:3, :3], np.zeros((3, 3)))
        assert np.array_equal(AA[:3, 3:6], np.eye(3))


def test_listing_examples_of_model_md():
    """Spot values of the thesis listing's coefficients: A11 = -4c/m_r, B12 = (l_1-l_2)k/m_r, ..."""
    p = ref.default_params()
    L = ref.listing_coefficients(p)
    k, c, m = p["k_r"], p["c_r"], p["m_r"]
    wrh = p["m_r"] * p["g"] * p["h"]
    assert L["A11"] == pytest.approx(-4 * c / m, rel=1e-15)
    assert L["B12"] == pytest.approx((p["l_1"] - p["l_2"]) * k / m, rel=1e-15)
    assert L["C12"] == pytest.approx(2 * (p["a"] - p["b"]) * k / m, rel=1e-15)
    assert L["B22"] == pytest.approx(-(p["l_1"] ** 2 + p["l_2"] ** 2) * k / p["I_xx"]
                                     + wrh / p["I_xx"], rel=1e-15)
    assert L["C32"] == pytest.approx(-2 * (p["a"] ** 2 + p["b"] ** 2) * k / p["I_zz"]
                                     + wrh / p["I_zz"], rel=1e-15)


# ----------------------------------------------------------------------------------------------
# The two assembly paths agree; coupling structure
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("coupling", ["thesis", "full"])
@pytest.mark.parametrize("wheels", [{}, dict(k_r=2 * 4348.983075287496, c_r=2 * 29.187805874412724)])
def test_physics_path_equals_matrix_path(coupling, wheels):
    p = ref.default_params(coupling=coupling, **wheels)
    A, B0, B1 = ref.state_matrices(p)
    M, C, K, Cw, Kw = ref.second_order_matrices(p)
    Minv = np.linalg.inv(M)
    np.testing.assert_allclose(A[3:, :3], -Minv @ K, rtol=1e-13, atol=0)
    np.testing.assert_allclose(A[3:, 3:], -Minv @ C, rtol=1e-13, atol=0)
    np.testing.assert_allclose(B0[3:], Minv @ Kw, rtol=1e-13, atol=0)
    np.testing.assert_allclose(B1[3:], Minv @ Cw, rtol=1e-13, atol=0)
    assert not B0[:3].any() and not B1[:3].any()


def test_full_coupling_adds_the_rear_cross_terms():
    kr, cr = 5000.0, 40.0
    pt = ref.default_params(coupling="thesis", k_r=kr, c_r=cr)
    pf = ref.default_params(coupling="full", k_r=kr, c_r=cr)
    _, Ct, Kt, _, _ = ref.second_order_matrices(pt)
    _, Cf, Kf, _, _ = ref.second_order_matrices(pf)
    a, l1, l2 = pf["a"], pf["l_1"], pf["l_2"]
    # on the right-hand side: + a (l_2 - l_1)(k_r + c_r s) theta_z in roll and theta_x in pitch
    dK = np.zeros((3, 3))
    dK[1, 2] = dK[2, 1] = -a * (l2 - l1) * kr
    dC = np.zeros((3, 3))
    dC[1, 2] = dC[2, 1] = -a * (l2 - l1) * cr
    np.testing.assert_allclose(Kf - Kt, dK, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(Cf - Ct, dC, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(Kf, Kf.T, rtol=1e-14)
    np.testing.assert_allclose(Cf, Cf.T, rtol=1e-14)
    np.testing.assert_allclose(Kt, Kt.T, rtol=1e-14)


@pytest.mark.parametrize("variant", VARIANTS[1::2])
def test_full_coupling_forces_balance_the_equations(variant):
    """With the consistent geometry the wheel forces reproduce the accelerations exactly."""
    p = ref.default_params(k_r=6000.0, c_r=45.0, **variant)
    rng = np.random.default_rng(1)
    n = ref.n_states(p)
    for _ in range(5):
        x, u, ud = rng.normal(size=n) * 0.01, rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.1
        rates, F = ref._direct_rates(p, x, u, ud)
        F_f = F["F_fl"] + F["F_fr"]
        W = p["m_r"] * p["g"]
        ydd = (F["F_rr"] + F["F_rl"] + F_f + u[ref.I_FY]) / p["m_r"]
        txdd = (-p["l_1"] * F["F_rr"] + p["l_2"] * F["F_rl"] + W * p["h"] * x[1]
                + u[ref.I_MX]) / p["I_xx"]
        tzdd = (-p["a"] * (F["F_rr"] + F["F_rl"]) + p["b"] * F_f + W * p["h"] * x[2]
                + u[ref.I_MZ]) / p["I_zz"]
        np.testing.assert_allclose(rates[3:6], [ydd, txdd, tzdd], rtol=1e-12, atol=1e-12)


def test_compliant_front_force_is_consistent_both_ways():
    """F_f from the mount spring/damper equals the wheel pair's force on the axle (massless)."""
    p = ref.default_params(front_mount="compliant", k_2=3.0e4, c_2=150.0)
    rng = np.random.default_rng(2)
    for _ in range(5):
        x, u, ud = rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.1
        rates, F = ref._direct_rates(p, x, u, ud)
        ya, yad = x[6], rates[6]
        zbar = 0.5 * (u[ref.I_ZFL] + u[ref.I_ZFR])
        zbard = 0.5 * (ud[ref.I_ZFL] + ud[ref.I_ZFR])
        F_wheels = -2 * (p["k_f"] * (ya - zbar) + p["c_f"] * (yad - zbard))
        assert F["F_fl"] + F["F_fr"] == pytest.approx(F_wheels, rel=1e-12, abs=1e-12)


# ----------------------------------------------------------------------------------------------
# Solver against closed forms
# ----------------------------------------------------------------------------------------------
def _sdof(t, x0, v0, wn, zeta):
    """Closed-form free response of x'' + 2 zeta wn x' + wn^2 x = 0 (underdamped)."""
    s = zeta * wn
    wd = wn * math.sqrt(1.0 - zeta**2)
    e = np.exp(-s * t)
    return (e * (x0 * np.cos(wd * t) + (v0 + s * x0) / wd * np.sin(wd * t)),
            e * ((v0 * np.cos(wd * t)) - (s * v0 + wn**2 * x0) / wd * np.sin(wd * t)))


def test_integrator_matches_closed_form_sdof():
    wn, zeta = 2 * math.pi * 4.2, 0.08
    A = np.array([[0.0, 1.0], [-wn**2, -2 * zeta * wn]])
    t = np.linspace(0.0, 2.0, 401)
    X, _, _ = ref.integrate_linear(A, np.zeros((2, 7)), np.zeros((2, 7)), [0.0125, -0.3],
                                   ref.smooth_input(), t)
    x, v = _sdof(t, 0.0125, -0.3, wn, zeta)
    assert rel_err(X[:, 0], x) <= 1e-10
    assert rel_err(X[:, 1], v) <= 1e-10


# a vehicle whose heave decouples: l_1 = l_2 and a = b (then y sees 4 k, 4 c and nothing else)
SYMMETRIC = dict(l_1=0.55, l_2=0.55, a=0.7, b=0.7)


@pytest.mark.parametrize("coupling", ["thesis", "full"])
def test_rover_heave_matches_closed_form_sdof(coupling):
    p = ref.default_params(coupling=coupling, **SYMMETRIC)
    k, c, m = p["k_r"], p["c_r"], p["m_r"]
    wn = math.sqrt(4 * k / m)
    zeta = 4 * c / (2 * m * wn)
    t = np.linspace(0.0, 2.0, 2001)
    out = ref.simulate(p, t, q0=(0.0124968, 0.0, 0.0), qd0=(0.05, 0.0, 0.0))
    x, v = _sdof(t, 0.0124968, 0.05, wn, zeta)
    assert rel_err(out["y"], x) <= 1e-10
    assert rel_err(out["y_dot"], v) <= 1e-10
    assert np.max(np.abs(out["theta_x"])) == 0.0 and np.max(np.abs(out["theta_z"])) == 0.0


@pytest.mark.parametrize("coupling", ["thesis", "full"])
def test_rover_heave_ground_step_matches_laplace_closed_form(coupling):
    """All four wheels' ground steps up by dz at t0 (pinned front axle).  The step response of
    m y'' + C (y' - z') + K (y - z) = 0 from the Laplace transform,
        Y(s)/dz = (C s + K) / (s (m s^2 + C s + K)),
        y(t) = dz [1 - exp(-s t)(cos(wd t) - s/wd sin(wd t))],   s = C/(2m),
    contains the damper's velocity jump C dz/m implicitly; it checks the impulse handling."""
    p = ref.default_params(coupling=coupling, **SYMMETRIC)
    K, C, m = 4 * p["k_r"], 4 * p["c_r"], p["m_r"]
    dz, t0 = 0.01, 0.3
    t = np.linspace(0.0, 2.0, 2001)
    after = ref.input_vector(z_rl=dz, z_rr=dz, z_fl=dz, z_fr=dz)
    out = ref.simulate(p, t, inputs=ref.step_input(t0, np.zeros(7), after))
    s = C / (2 * m)
    wd = math.sqrt(K / m - s * s)
    tau = np.clip(t - t0, 0.0, None)
    e = np.exp(-s * tau)
    y = np.where(t >= t0, dz * (1 - e * (np.cos(wd * tau) - s / wd * np.sin(wd * tau))), 0.0)
    yd = np.where(t >= t0, dz * e * ((s * s + wd * wd) / wd * np.sin(wd * tau) + 2 * s
                                     * np.cos(wd * tau) - 2 * s * s / wd * np.sin(wd * tau)), 0.0)
    assert rel_err(out["y"], y) <= 1e-10
    assert rel_err(out["y_dot"], yd) <= 1e-10
    i0 = int(np.argmin(np.abs(t - t0)))
    assert out["y_dot"][i0] == pytest.approx(C * dz / m, rel=1e-12)


# ----------------------------------------------------------------------------------------------
# Step jumps: the impulse derivation vs the first-order form and vs ever faster ramps
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_step_jump_equals_first_order_input_rate_matrix(variant):
    p = ref.default_params(k_r=5200.0, c_r=37.0, **variant)
    _, _, B1 = ref.state_matrices(p)
    J = ref.step_jump_matrix(p)
    np.testing.assert_allclose(J, B1, rtol=1e-13, atol=1e-15)


def test_compliant_pin_jump_fraction():
    p = ref.default_params(front_mount="compliant", k_2=2.0e4, c_2=200.0)
    J = ref.step_jump_matrix(p)
    frac = 2 * p["c_f"] / (2 * p["c_f"] + p["c_2"])
    assert J[6, ref.I_ZFL] + J[6, ref.I_ZFR] == pytest.approx(frac, rel=1e-15)
    assert J[6, ref.I_ZRL] == 0.0 and J[6, ref.I_FY] == 0.0
    # front impulse on the body is the series damper 2 c_f c_2/(2 c_f + c_2) times d(zbar)
    cs = 2 * p["c_f"] * p["c_2"] / (2 * p["c_f"] + p["c_2"])
    assert (J[3, ref.I_ZFL] + J[3, ref.I_ZFR]) * p["m_r"] == pytest.approx(cs, rel=1e-14)
    assert (J[5, ref.I_ZFL] + J[5, ref.I_ZFR]) * p["I_zz"] == pytest.approx(cs * p["b"], rel=1e-14)


@pytest.mark.parametrize("variant", VARIANTS)
def test_step_is_the_limit_of_fast_ramps(variant):
    """Replace the step at t0 by a ramp of duration eps (given with its derivative); the state at
    a later time converges to the ideal-step answer linearly in eps."""
    p = ref.default_params(**variant)
    t0, t_obs = 0.2, 0.35
    du = ref.input_vector(z_rl=0.01, z_rr=-0.004, z_fl=0.006, z_fr=0.012, F_y=5.0)
    t = np.array([0.0, t_obs])
    ideal = ref.simulate(p, t, q0=(0.003, 0.01, -0.004), inputs=ref.step_input(t0, np.zeros(7), du))
    errs = []
    for eps in (1e-4, 5e-5, 2.5e-5):
        pieces = [
            ref.Piece(0.0, lambda tt: np.zeros(7), lambda tt: np.zeros(7)),
            ref.Piece(t0, lambda tt, eps=eps: du * (tt - t0) / eps, lambda tt, eps=eps: du / eps),
            ref.Piece(t0 + eps, lambda tt: du, lambda tt: np.zeros(7)),
        ]
        ramp = ref.simulate(p, t, q0=(0.003, 0.01, -0.004), inputs=pieces)
        x_i = np.array([ideal[k][-1] for k in ("y", "theta_x", "theta_z", "y_dot", "theta_x_dot",
                                                "theta_z_dot", "y_a")])
        x_r = np.array([ramp[k][-1] for k in ("y", "theta_x", "theta_z", "y_dot", "theta_x_dot",
                                               "theta_z_dot", "y_a")])
        errs.append(np.max(np.abs(x_r - x_i) / np.maximum(np.abs(x_i), 1e-3)))
    # first order in eps: halving eps halves the error
    assert 1.8 < errs[0] / errs[1] < 2.2 and 1.8 < errs[1] / errs[2] < 2.2, errs
    assert errs[-1] < 2e-3, errs


# ----------------------------------------------------------------------------------------------
# solve_ivp against the exact discrete map (matrix exponential of an augmented matrix)
# ----------------------------------------------------------------------------------------------
def _expm_solution(A, B0, B1, J, x0, t0_step, u_before, u_after_fn_coeffs, t_eval):
    """Exact solution for inputs u = c0 + c1 t (constant coefficients on each of two pieces)."""
    n = A.shape[0]
    out = np.empty((len(t_eval), n))

    def propagate(x, u0, u1, tau):
        # z = (x, u(t), u'), with u(t) = u0 + u1 t over the interval: d/dt u = u1, d/dt u1 = 0
        Z = np.zeros((n + 14, n + 14))
        Z[:n, :n] = A
        Z[:n, n:n + 7] = B0
        Z[:n, n + 7:] = B1
        Z[n:n + 7, n + 7:] = np.eye(7)
        E = scipy.linalg.expm(Z * tau)
        return (E @ np.concatenate([x, u0, u1]))[:n]

    c0a, c1a = u_before
    c0b, c1b = u_after_fn_coeffs
    x_step = propagate(x0, c0a, c1a, t0_step)
    du = (c0b + c1b * t0_step) - (c0a + c1a * t0_step)
    x_step = x_step + J @ du
    for i, t in enumerate(t_eval):
        if t < t0_step:
            out[i] = propagate(x0, c0a, c1a, t)
        else:
            out[i] = propagate(x_step, c0b + c1b * t0_step, c1b, t - t0_step)
    return out


@pytest.mark.parametrize("variant", VARIANTS + [dict(coupling="full", k_r=2 * 4348.983075287496,
                                                     c_r=2 * 29.187805874412724)])
def test_solve_ivp_matches_matrix_exponential(variant):
    p = ref.default_params(**variant)
    A, B0, B1 = ref.state_matrices(p)
    J = ref.step_jump_matrix(p)
    c0a = ref.input_vector(z_rl=0.004, F_y=3.0, M_z=-1.0)
    c1a = ref.input_vector(z_fr=0.02, M_x=2.0)
    c0b = ref.input_vector(z_rl=-0.006, z_rr=0.01, z_fl=0.008, F_y=3.0)
    c1b = ref.input_vector(z_fr=0.02, z_rr=-0.01, M_x=2.0)
    t0 = 0.5
    pieces = [
        ref.Piece(0.0, lambda t: c0a + c1a * t, lambda t: c1a),
        ref.Piece(t0, lambda t: c0b + c1b * t, lambda t: c1b),
    ]
    t = np.linspace(0.0, 2.0, 201)
    q0, qd0 = (0.0124968, 0.016, 0.0293), (0.02, -0.1, 0.05)
    out = ref.simulate(p, t, q0=q0, qd0=qd0, inputs=pieces)
    x0 = ref.initial_state(p, q0, qd0, c0a)
    X = _expm_solution(A, B0, B1, J, x0, t0, (c0a, c1a), (c0b, c1b), t)
    names = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot"]
    if ref.n_states(p) == 7:
        names.append("y_a")
    for j, name in enumerate(names):
        assert rel_err(out[name], X[:, j]) <= 1e-10, name


# ----------------------------------------------------------------------------------------------
# Appendix B tends to the pinned model
# ----------------------------------------------------------------------------------------------
def test_compliant_tends_to_pinned():
    t = np.linspace(0.0, 1.0, 101)
    q0 = (0.0124968, 0.016, 0.0293)
    inputs = ref.step_input(0.3, np.zeros(7), ref.input_vector(z_fl=0.01, z_fr=0.01))
    pinned = ref.simulate(dict(front_mount="pinned"), t, q0=q0, inputs=inputs)
    peak = np.max(np.abs(pinned["y"]))
    diffs = []
    for k2 in (1e5, 1e6, 1e7):
        comp = ref.simulate(dict(front_mount="compliant", k_2=k2, c_2=k2 / 1000), t, q0=q0,
                            inputs=inputs)
        diffs.append(np.max(np.abs(comp["y"] - pinned["y"])) / peak)
    r1, r2 = diffs[0] / diffs[1], diffs[1] / diffs[2]
    assert 7 < r1 < 13 and 7 < r2 < 13, diffs


# ----------------------------------------------------------------------------------------------
# Modal data and static loads
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_modal_data_shape(variant):
    modes = ref.modal_data(variant)
    assert len(modes) == 3
    fs = [f for f, _ in modes]
    assert fs == sorted(fs)
    for f, z in modes:
        assert 1.0 < f < 10.0 and 0.0 < z < 1.0


@pytest.mark.parametrize("coupling", ["thesis", "full"])
def test_undamped_modal_frequencies(coupling):
    p = ref.default_params(coupling=coupling, c_r=0.0, c_f=0.0)
    M, _, K, _, _ = ref.second_order_matrices(p)
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    modes = ref.modal_data(p)
    np.testing.assert_allclose([f for f, _ in modes], np.sqrt(w2) / (2 * math.pi), rtol=1e-10)
    np.testing.assert_allclose([z for _, z in modes], 0.0, atol=1e-10)


def test_modal_damping_of_heave_sdof():
    p = ref.default_params(**SYMMETRIC)
    wn = math.sqrt(4 * p["k_r"] / p["m_r"])
    zeta = 4 * p["c_r"] / (2 * p["m_r"] * wn)
    modes = ref.modal_data(p)
    assert any(abs(f - wn / (2 * math.pi)) < 1e-9 * f and abs(z - zeta) < 1e-9 for f, z in modes)


def test_static_loads():
    p = ref.default_params()
    N = ref.static_loads(p)
    W = p["m_r"] * p["g"]
    assert sum(N.values()) == pytest.approx(W, rel=1e-14)
    # pitch moment about the c.g.: rear pair at a behind, front at b ahead
    assert (N["N_rl"] + N["N_rr"]) * p["a"] == pytest.approx((N["N_fl"] + N["N_fr"]) * p["b"],
                                                             rel=1e-14)
    # roll moment of the rear pair about the roll axis
    assert N["N_rr"] * p["l_1"] == pytest.approx(N["N_rl"] * p["l_2"], rel=1e-14)
    assert N["N_fl"] == N["N_fr"]
    assert W == pytest.approx(49.0 * ref.LBF, rel=1e-15)
