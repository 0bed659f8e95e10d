"""Self-test of the unilateral contact law in reference.py (wheels that push and never pull),
before the FMU is compared against it: closed forms of free flight and of a bouncing heave, the
bilateral model wherever no support leaves the ground, the reaction moments W_on h theta of the
supports on the ground, the refusal of the thesis's coupling with the law, the impulse rule as
the limit of steep ramps, energy balance in every contact phase, switch times that do not move
with the integrator's tolerance or method, and symmetric supports that switch together whatever
the last bits of the BLAS kernel's dot products."""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate
import scipy.optimize

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

MARS_G = 3.72076
# a vehicle whose heave decouples: l_1 = l_2 and a = b (then y sees 4 k, 4 c and nothing else)
SYMMETRIC = dict(l_1=0.55, l_2=0.55, a=0.7, b=0.7)
COMPLIANT = dict(front_mount="compliant", k_2=1.0e4, c_2=100.0)
# Every coupling and mount; the unilateral law takes the full coupling (the thesis's is refused
# with it), so its own tests run UNILATERAL_VARIANTS, and the thesis's coupling only where every
# support is on the ground (the bilateral model).
VARIANTS = [
    dict(coupling="thesis"),
    dict(coupling="full"),
    dict(coupling="thesis", **COMPLIANT),
    dict(coupling="full", **COMPLIANT),
]
UNILATERAL_VARIANTS = [v for v in VARIANTS if v["coupling"] == "full"]
ALL_STATES = [(rl, rr, f) for rl in (True, False) for rr in (True, False) for f in (True, False)]
THESIS_Q0 = (0.041 * ref.FT, 0.016, 0.0293)


def held(times, u_of_t):
    """values[k] = u(t_k), slopes zero (the master holds each value over its step)."""
    return np.array([u_of_t(t) for t in times])


def mars_road(seed=7, amp=0.012):
    """A rough road (sum of sines, different on every wheel track) for the rover at 1 m/s."""
    rng = np.random.default_rng(seed)
    freqs = np.array([1.3, 2.9, 4.1, 6.7, 9.4])
    phases = rng.uniform(0, 2 * math.pi, size=(3, len(freqs)))
    wheelbase = 0.56515 + 0.88265

    def z(track, x):
        return amp * float(np.sum(np.sin(2 * math.pi * freqs * x + phases[track]) / np.sqrt(freqs)))

    def u(t):
        x_front, x_rear = t, t - wheelbase
        return ref.input_vector(z_rl=z(0, x_rear), z_rr=z(1, x_rear), z_fl=z(0, x_front) + 0.3 * amp,
                                z_fr=z(2, x_front))

    return u


# ----------------------------------------------------------------------------------------------
# The law's pieces
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_all_supports_on_is_the_bilateral_model(variant):
    p = ref.default_params(**variant)
    rng = np.random.default_rng(3)
    for _ in range(5):
        n = ref.n_states(p)
        x, u, ud = rng.normal(size=n) * 0.01, rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.1
        r_uni, info = ref._unilateral_rates(p, x, u, ud, ref.ALL_ON)
        r_bil, forces = ref._direct_rates(p, x, u, ud)
        np.testing.assert_allclose(r_uni, r_bil, rtol=1e-13, atol=1e-13)
        N0 = ref.static_loads(p)
        for w in ("rl", "rr", "fl", "fr"):
            assert info["F_" + w] == pytest.approx(forces["F_" + w], rel=1e-13, abs=1e-12)
            assert info["N_" + w] == pytest.approx(N0["N_" + w] + forces["F_" + w], rel=1e-13,
                                                   abs=1e-12)
        # in contact N_s = k_s p_s + c_s p_s'
        for s in ref.SUPPORTS:
            assert info["N_" + s] == pytest.approx(info["L_" + s], rel=1e-12, abs=1e-10)


@pytest.mark.parametrize("variant", UNILATERAL_VARIANTS)
def test_an_off_support_carries_nothing_and_pushes_minus_its_static_load(variant):
    p = ref.default_params(**variant)
    sc = ref.support_constants(p)
    rng = np.random.default_rng(4)
    n = ref.n_states(p)
    x, u, ud = rng.normal(size=n) * 0.01, rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.1
    for on in [(False, True, True), (True, False, True), (True, True, False), ref.ALL_OFF]:
        out = ref.contact_outputs(p, x, u, ud, on)
        for s, on_s in zip(ref.SUPPORTS, on):
            wheels = ("fl", "fr") if s == "f" else (s,)
            for w in wheels:
                share = 0.5 if s == "f" else 1.0
                if not on_s:
                    assert out["N_" + w] == 0.0
                    assert out["F_" + w] == pytest.approx(-share * sc[s][2], rel=1e-15)
        assert out["lift_off"] == (not all(on))
        assert [out[f] for f in ref.CONTACT_FLAGS] == list(on)


@pytest.mark.parametrize("variant", UNILATERAL_VARIANTS)
def test_reaction_moments_are_those_of_the_supports_on_the_ground(variant):
    """In every contact state the roll and pitch equations carry W_on h theta, W_on the static
    loads of the supports on the ground: read back from the accelerations and the wheel forces
    (I theta'' = moments of the forces + W_on h theta), m_r g with all on, zero in flight."""
    p = ref.default_params(g=MARS_G, **variant)
    sc = ref.support_constants(p)
    rng = np.random.default_rng(8)
    n = ref.n_states(p)
    x, u, ud = rng.normal(size=n) * 0.01, np.zeros(7), np.zeros(7)
    x[1], x[2] = 0.03, -0.02
    for on in ALL_STATES:
        rates, info = ref._unilateral_rates(p, x, u, ud, on)
        F_rr, F_rl, F_f = info["F_rr"], info["F_rl"], info["F_fl"] + info["F_fr"]
        w_roll = (p["I_xx"] * rates[4] + p["l_1"] * F_rr - p["l_2"] * F_rl) / (p["h"] * x[1])
        w_pitch = (p["I_zz"] * rates[5] + p["a"] * (F_rr + F_rl) - p["b"] * F_f) / (p["h"] * x[2])
        want = sum(sc[s][2] for s, on_s in zip(ref.SUPPORTS, on) if on_s)
        scale = p["m_r"] * p["g"]
        assert abs(w_roll - want) <= 1e-12 * scale and abs(w_pitch - want) <= 1e-12 * scale, on
    # every support on: the bilateral model's m_r g h theta, bit for bit
    assert np.array_equal(ref._unilateral_rates(p, x, u, ud, ref.ALL_ON)[0],
                          ref._direct_rates(p, x, u, ud)[0])


def test_the_thesis_coupling_is_refused_with_the_unilateral_law():
    """coupling 'thesis' with contact 'unilateral' is refused, saying why and what to set; with
    the bilateral law it is the thesis's model, and a support off the ground does not exist."""
    p = ref.thesis_params(g=MARS_G)
    times = np.array([0.0, 0.1])
    with pytest.raises(ValueError, match="coupling='full'.*contact='bilateral'"):
        ref.simulate_contact(p, times, np.zeros((2, 7)), q0=(0.05, 0.0, 0.0))
    with pytest.raises(ValueError, match="coupling 'full'"):
        ref._unilateral_rates(p, np.zeros(6), np.zeros(7), np.zeros(7), (False, True, True))
    bil = ref.simulate_contact(p, times, np.zeros((2, 7)), q0=(0.05, 0.0, 0.0),
                               contact="bilateral")
    simo = ref.simulate(p, times, q0=(0.05, 0.0, 0.0))
    assert bil.before["y"][-1] == pytest.approx(simo["y"][-1], rel=1e-9)


def test_parameter_sets_outside_the_model_are_refused():
    """model.md section 8: an all-contact system that is not asymptotically stable (h = 20 m
    tips the rover over), and a set whose state matrix overflows (m_r = 1e-300), are refused;
    the defaults, the thesis's model and Mars gravity are not."""
    for ok in (ref.default_params(), ref.thesis_params(), ref.default_params(g=MARS_G),
               ref.default_params(**COMPLIANT)):
        ref.check_valid(ok)
    with pytest.raises(ValueError, match="not asymptotically stable"):
        ref.check_valid(ref.default_params(h=20.0))
    with pytest.raises(ValueError, match="overflows"):
        ref.check_valid(ref.default_params(m_r=1e-300))
    # undamped modes: real parts of rounding size (either sign, by LAPACK kernel) count as zero
    with pytest.raises(ValueError, match="not asymptotically stable"):
        ref.check_valid(ref.default_params(c_r=0.0, c_f=0.0))
    # h = 20 m: the destabilising m_r g h exceeds the roll stiffness k_r (l_1^2 + l_2^2)
    p = ref.default_params(h=20.0)
    assert p["m_r"] * p["g"] * p["h"] > p["k_r"] * (p["l_1"] ** 2 + p["l_2"] ** 2)


def test_compliant_pair_decision_is_the_same_in_both_states():
    """With the compliant mount the pair's load in contact and its touchdown function in the air
    are positive multiples of each other: N_free = N_contact (2 c_f + c_2) / c_2."""
    p = ref.default_params(**COMPLIANT)
    rng = np.random.default_rng(5)
    for _ in range(20):
        x, u, ud = rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.01, rng.normal(size=7) * 0.1
        _, on = ref._unilateral_rates(p, x, u, ud, ref.ALL_ON)
        _, off = ref._unilateral_rates(p, x, u, ud, ref.ALL_OFF)
        ratio = (2 * p["c_f"] + p["c_2"]) / p["c_2"]
        assert off["L_f"] == pytest.approx(on["L_f"] * ratio, rel=1e-10, abs=1e-9)
        assert off["p_f"] == on["p_f"]


def test_compliant_mount_without_damper_is_refused():
    t = np.array([0.0, 0.1])
    with pytest.raises(ValueError, match="c_2"):
        ref.simulate_contact(dict(front_mount="compliant", k_2=1e4, c_2=0.0), t, np.zeros((2, 7)))


# ----------------------------------------------------------------------------------------------
# Closed forms: free flight, a bouncing heave
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", UNILATERAL_VARIANTS)
def test_free_flight_falls_at_g_and_turns_freely(variant):
    """Launched well above the ground every support is off: no reaction and no reaction moment,
    so y'' = -g and the roll and pitch rates stay constant (theta = theta_0 + theta_0' t)."""
    p = ref.default_params(g=MARS_G, **variant)
    q0, qd0 = (0.08, 0.004, -0.006), (0.3, 0.02, -0.05)
    times = np.linspace(0.0, 0.2, 21)
    run = ref.simulate_contact(p, times, np.zeros((len(times), 7)), q0=q0, qd0=qd0)
    assert run.initial_contact == ref.ALL_OFF and not run.switches and not run.decisions
    t = times
    y = q0[0] + qd0[0] * t - 0.5 * p["g"] * t * t
    assert np.max(np.abs(run.before["y"] - y)) <= 1e-12 * 0.1
    assert np.max(np.abs(run.before["y_ddot"] + p["g"])) <= 1e-12 * p["g"]
    for j, name in enumerate(("theta_x", "theta_z")):
        th = q0[1 + j] + qd0[1 + j] * t
        assert np.max(np.abs(run.before[name] - th)) <= 1e-12 * np.max(np.abs(th)), name
        assert np.max(np.abs(run.before[name + "_dot"] - qd0[1 + j])) <= 1e-12 * abs(qd0[1 + j])
        assert np.max(np.abs(run.before[name + "_ddot"])) <= 1e-12, name
    for w in ("N_rl", "N_rr", "N_fl", "N_fr"):
        assert np.all(run.before[w] == 0.0)
    if p["front_mount"] == "compliant":
        # the mount carries no load: W_f - k_2 (y_F - y_a) - c_2 (y_F' - y_a') = 0, so the pin
        # relaxes to the unloaded position y_F - W_f/k_2 with the pole -k_2/c_2
        fine = np.linspace(0.0, 0.2, 11)[1:]
        seg = run.segments
        W_f = ref.support_constants(p)["f"][2]
        for tt in fine:
            x = next(s for s in seg if s.t0 < tt <= s.t1).sol(tt)
            yF, yFd = x[0] + p["b"] * x[2], x[3] + p["b"] * x[5]
            rates, _ = ref._unilateral_rates(p, x, np.zeros(7), np.zeros(7), ref.ALL_OFF)
            load = W_f - p["k_2"] * (yF - x[6]) - p["c_2"] * (yFd - rates[6])
            assert abs(load) <= 1e-9 * W_f


def _sdof_state(t, x0, v0, wn, zeta):
    s = zeta * wn
    wd = wn * math.sqrt(1 - zeta * zeta)
    e = math.exp(-s * t)
    x = e * (x0 * math.cos(wd * t) + (v0 + s * x0) / wd * math.sin(wd * t))
    v = e * (v0 * math.cos(wd * t) - (s * v0 + wn * wn * x0) / wd * math.sin(wd * t))
    return x, v


@pytest.mark.parametrize("g", [9.825789473684212, MARS_G])
def test_dropped_heave_matches_closed_form(g):
    """The symmetric vehicle dropped level from above its free-wheel height: free fall until the
    wheels touch (p = 0: y = W/(4k), t = sqrt(2 (y_0 - W/(4k))/g)), the damped oscillator
    about equilibrium until the total load 4 (k p + c p') reaches zero, free flight again."""
    p = ref.default_params(g=g, **SYMMETRIC)
    m, k, c = p["m_r"], p["k_r"], p["c_r"]
    W = m * g
    y_free = W / (4 * k)
    y0 = y_free + 0.02
    t_td = math.sqrt(2 * (y0 - y_free) / g)
    v_td = -g * t_td
    wn = math.sqrt(4 * k / m)
    zeta = 4 * c / (2 * m * wn)

    def load(tau):  # total load in contact, tau after touchdown
        yy, vv = _sdof_state(tau, y_free, v_td, wn, zeta)
        return W - 4 * k * yy - 4 * c * vv

    # first zero of the load after touchdown (it is positive at touchdown: 4 c g t_td)
    grid = np.linspace(1e-6, 0.5, 5001)
    vals = [load(tau) for tau in grid]
    i = next(j for j, v in enumerate(vals) if v <= 0)
    tau_lo = scipy.optimize.brentq(load, grid[i - 1], grid[i], xtol=1e-15, rtol=1e-15)
    t_lo = t_td + tau_lo
    times = ref.communication_times(0.5, 0.01)
    run = ref.simulate_contact(p, times, np.zeros((len(times), 7)), q0=(y0, 0, 0))
    assert run.initial_contact == ref.ALL_OFF
    sw = run.switches
    # all three supports touch down together, then leave together
    assert [s for _, s, on in sw[:3] if on] and all(on for _, _, on in sw[:3]), run.describe()
    assert all(not on for _, _, on in sw[3:6]), run.describe()
    for t_s, _, _ in sw[:3]:
        assert abs(t_s - t_td) <= 1e-12, (t_s, t_td)
    for t_s, _, _ in sw[3:6]:
        assert abs(t_s - t_lo) <= 1e-11, (t_s, t_lo)
    # the state on the grid: free fall, oscillator, free flight
    yy_lo, vv_lo = _sdof_state(tau_lo, y_free, v_td, wn, zeta)
    # the second flight ends at the next touchdown the run reports (checked up to there)
    t_back = sw[6][0] if len(sw) > 6 else times[-1]
    checked = 0
    for t, y in zip(times, run.before["y"]):
        if t <= t_td:
            y_ex = y0 - 0.5 * g * t * t
        elif t <= t_lo:
            y_ex = _sdof_state(t - t_td, y_free, v_td, wn, zeta)[0]
        elif t <= t_back:
            tau = t - t_lo
            y_ex = yy_lo + vv_lo * tau - 0.5 * g * tau * tau
        else:
            break
        checked += 1
        assert abs(y - y_ex) <= 1e-11, (t, y, y_ex)
    assert checked >= 10


def test_launched_heave_touches_down_at_the_quadratic_root():
    """A heavily damped symmetric vehicle started at equilibrium height moving up: the wheels
    start off (the dampers would pull: W/4 - c v_0 < 0) although compressed, and touch down,
    still compressed, when each wheel's load function W/4 - k y - c y' turns positive on the
    parabola: (k g/2) t^2 + (c g - k v_0) t + (W/4 - c v_0) = 0."""
    p = ref.default_params(g=MARS_G, c_r=2000.0, c_f=2000.0, **SYMMETRIC)
    m, k, c, g = p["m_r"], p["k_r"], p["c_r"], p["g"]
    W = m * g
    v0 = 1.2 * W / (4 * c)
    times = ref.communication_times(0.3, 0.01)
    run = ref.simulate_contact(p, times, np.zeros((len(times), 7)), qd0=(v0, 0, 0))
    assert run.initial_contact == ref.ALL_OFF
    roots = np.roots([k * g / 2, c * g - k * v0, W / 4 - c * v0])
    roots = sorted(r.real for r in roots if abs(r.imag) < 1e-12 and r.real > 0)
    # the load function turns positive at the first root while p = W/(4k) - y > 0
    t_td = roots[0]
    assert W / (4 * k) - (v0 * t_td - 0.5 * g * t_td**2) > 0
    touch = [t for t, _, on in run.switches if on]
    assert len(touch) >= 3
    for t in touch[:3]:
        assert abs(t - t_td) <= 1e-12, (t, t_td, run.describe())


# ----------------------------------------------------------------------------------------------
# Bilateral wherever nothing leaves the ground
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("hold", ["held", "first-order"])
def test_no_lift_off_is_the_bilateral_reference(variant, hold):
    """Earth, inputs that never pull at a communication point (a rising staircase held, or a
    continuous piecewise-linear ground given with its slopes) and loads that stay positive: the
    unilateral run, its bilateral twin of the same driver, and ref.simulate (the bilateral
    reference) agree; with the thesis's coupling (the unilateral law refuses it) the bilateral
    twin and ref.simulate.  (A pulling jump is where the two laws differ even on the ground: the
    unilateral damper transmits nothing of it.)"""
    p = ref.default_params(**variant)
    times = ref.communication_times(1.0, 0.01)
    rng = np.random.default_rng(11)
    n = len(times)
    values, slopes = np.zeros((n, 7)), np.zeros((n, 7))
    if hold == "held":
        rises = rng.uniform(0.0, 0.0004, size=(n, 4)) * (rng.uniform(size=(n, 4)) < 0.3)
        rises[0] = 0.0
        values[:, :4] = np.cumsum(rises, axis=0)
    else:
        knots = rng.uniform(-0.05, 0.05, size=(n // 10 + 1, 4))  # slopes, changing every 0.1 s
        for k in range(n):
            slopes[k, :4] = knots[k // 10]
            if k > 0:
                values[k, :4] = values[k - 1, :4] + slopes[k - 1, :4] * (times[k] - times[k - 1])
    values[:, ref.I_FY] = 5.0 * np.sin(2 * times)
    values[:, ref.I_MX] = 2.0 * np.cos(3 * times)
    q0 = (0.002, 0.003, -0.002)
    bil = ref.simulate_contact(p, times, values, slopes, q0=q0, contact="bilateral")
    pieces = ref.sampled_input(times, values, slopes)
    simo = ref.simulate(p, times, q0=q0, inputs=pieces)
    assert np.min(bil.before["N_fl"]) > 10.0 and np.min(bil.before["N_rl"]) > 10.0
    runs = [bil]
    if variant["coupling"] == "full":
        uni = ref.simulate_contact(p, times, values, slopes, q0=q0)
        assert uni.initial_contact == ref.ALL_ON and not uni.switches and not uni.decisions
        if hold == "held":
            assert sum(eff > 0 for _, _, _, eff in uni.impulses) > 50
        runs.append(uni)
    else:
        with pytest.raises(ValueError, match="thesis"):
            ref.simulate_contact(p, times, values, slopes, q0=q0)
    for run in runs:
        for name in ref.OUTPUTS:
            peak = np.max(np.abs(simo[name]))
            assert np.max(np.abs(run.after[name] - simo[name])) <= 1e-10 * peak, name


def test_a_pulling_jump_differs_from_the_bilateral_model_by_its_impulse():
    """A wheel that stays on the ground through a held step down: bilateral, the damper pulls the
    body down by c dz (an impulse); unilateral it transmits nothing."""
    p = ref.default_params()
    times = np.array([0.0, 0.1, 0.2])
    du = ref.input_vector(z_rl=-0.002)
    values = np.array([np.zeros(7), du, du])
    uni = ref.simulate_contact(p, times, values)
    bil = ref.simulate_contact(p, times, values, contact="bilateral")
    assert uni.after["contact_rl"][1] and not uni.decisions
    assert uni.after["y_dot"][1] == uni.before["y_dot"][1] == 0.0
    assert (bil.after["y_dot"][1] - bil.before["y_dot"][1]) * p["m_r"] == pytest.approx(
        p["c_r"] * du[ref.I_ZRL], rel=1e-14)


def test_thesis_release_starts_with_the_front_wheels_in_the_air():
    """The thesis's release run: each front wheel's linear load starts at about -124 N (Earth);
    under the law the front pair starts off the ground and the rear wheels on it."""
    times = np.array([0.0, 0.01])
    bil = ref.simulate_contact({}, times, np.zeros((2, 7)), q0=THESIS_Q0, contact="bilateral")
    assert bil.after["N_fl"][0] == pytest.approx(-124.0, abs=1.0)
    assert bil.after["lift_off"][0]
    uni = ref.simulate_contact({}, times, np.zeros((2, 7)), q0=THESIS_Q0)
    assert uni.initial_contact == (True, True, False)
    assert uni.after["N_fl"][0] == 0.0 and uni.after["N_rl"][0] > 0.0


# ----------------------------------------------------------------------------------------------
# Loads, impulses, energy
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", UNILATERAL_VARIANTS)
def test_loads_never_negative_over_a_rough_mars_road(variant):
    p = ref.default_params(g=MARS_G, **variant)
    times = ref.communication_times(2.0, 0.01)
    run = ref.simulate_contact(p, times, held(times, mars_road()), q0=(0.0, 0.004, 0.0))
    assert len(run.switches) >= 10, run.describe()
    W = p["m_r"] * p["g"]
    fine = np.linspace(0.0, 2.0, 4001)[1:]
    dense = run.outputs_at(fine)
    for out in (run.before, run.after, dense):
        flags = np.array([out[f] for f in ref.CONTACT_FLAGS]).T
        for w, j in (("rl", 0), ("rr", 1), ("fl", 2), ("fr", 2)):
            assert np.min(out["N_" + w]) >= -1e-9 * W, w
            assert np.all(out["N_" + w][~flags[:, j]] == 0.0), w
        assert np.all(out["lift_off"] == ~np.all(flags, axis=1))


def _ramp_run(p, t0, eps, u_before, u_after, t_obs, q0, qd0):
    times = np.array([0.0, t0, t0 + eps, t_obs])
    values = np.array([u_before, u_before, u_after, u_after])
    slopes = np.zeros((4, 7))
    slopes[1] = (u_after - u_before) / eps
    return ref.simulate_contact(p, times, values, slopes, q0=q0, qd0=qd0)


IMPULSE_CASES = {
    # the rear-left wheel compressed, its ground jumps up: the full damper impulse c dz
    "push_on_ground": (dict(), (0.0, 0.0, 0.0), ref.input_vector(z_rl=0.01)),
    # the rear-left wheel 1 cm in the air (Mars, rolled), its ground jumps up 2 cm
    "push_from_the_air": (dict(g=MARS_G), (0.004, 0.04, 0.0), ref.input_vector(z_rl=0.03)),
    # the ground drops away under a compressed wheel: no impulse at all
    "pull": (dict(g=MARS_G), (0.0, 0.0, 0.0), ref.input_vector(z_rr=-0.01)),
    # the front pair (pinned) in the air, the ground under it jumps up by more than the gap
    "front_pair_from_the_air": (dict(g=MARS_G), (0.0, 0.0, 0.012),
                                ref.input_vector(z_fl=0.012, z_fr=0.006)),
    # the same with the compliant mount: compression read at the pin, dampers in series
    "compliant_pair_from_the_air": (dict(g=MARS_G, **COMPLIANT), (0.0, 0.0, 0.012),
                                    ref.input_vector(z_fl=0.012, z_fr=0.006)),
}


@pytest.mark.parametrize("name", list(IMPULSE_CASES))
def test_impulse_rule_is_the_limit_of_steep_ramps(name):
    """The ideal step's partial impulse c_s min(dz_s, p_s after the jump) (nothing when pulling)
    is what ever steeper ramps, integrated with the law's event location, converge to."""
    over, q0, du = IMPULSE_CASES[name]
    p = ref.default_params(**over)
    qd0 = (0.0, 0.0, 0.0)
    t0, t_obs = 0.0005, 0.06
    zero = np.zeros(7)
    times = np.array([0.0, t0, t_obs])
    ideal = ref.simulate_contact(p, times, np.array([zero, du, du]), q0=q0, qd0=qd0)
    # the case is what it says
    (s, dz, eff), = [(s, dz, eff) for _, s, dz, eff in ideal.impulses]
    if name == "push_on_ground":
        assert eff == dz > 0
    elif name == "pull":
        assert dz < 0 and eff == 0.0
    else:
        assert 0 < eff < dz, (dz, eff)
    names = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot", "y_a"]
    x_i = np.array([ideal.before[k][-1] for k in names])
    errs = []
    for eps in (2e-6, 1e-6, 5e-7):
        ramp = _ramp_run(p, t0, eps, zero, du, t_obs, q0, qd0)
        x_r = np.array([ramp.before[k][-1] for k in names])
        errs.append(np.max(np.abs(x_r - x_i) / np.maximum(np.abs(x_i), 1e-3)))
    if eff == 0.0:
        # nothing transmitted either way: the ramp's support is off while the ground moves
        assert max(errs) < 1e-9, errs
    else:
        assert errs[-1] < 1e-4, errs
        assert 1.7 < errs[0] / errs[1] < 2.3 and 1.7 < errs[1] / errs[2] < 2.3, errs


def test_impulse_values():
    """Momentum jump of one rear wheel: m dy' = c_r min(dz, p after), l_2 c_r min(...) in roll."""
    p = ref.default_params(g=MARS_G)
    x = np.zeros(6)
    x[1] = 0.04  # rear-left up by l_2 * 0.04 = 2.34 cm, its static compression is 0.55 cm
    zero = np.zeros(7)
    comp = ref._unilateral_rates(p, x, zero, zero, ref.ALL_ON)[1]["p_rl"]
    assert comp < 0
    for dz in (0.01, 0.03, -0.01):
        x_new, used = ref.unilateral_impulse(p, x, zero, ref.input_vector(z_rl=dz))
        eff = max(0.0, min(dz, comp + dz)) if dz > 0 else 0.0
        assert used["rl"] == (dz, pytest.approx(eff, abs=1e-17))
        assert (x_new[3] - x[3]) * p["m_r"] == pytest.approx(p["c_r"] * eff, rel=1e-14, abs=1e-18)
        assert (x_new[4] - x[4]) * p["I_xx"] == pytest.approx(p["l_2"] * p["c_r"] * eff,
                                                               rel=1e-14, abs=1e-18)
        assert np.all(x_new[:3] == x[:3])
    # all compressed and pushing: the bilateral jump J du
    J = ref.step_jump_matrix(p)
    du = ref.input_vector(z_rl=0.002, z_rr=0.001, z_fl=0.003, z_fr=0.001)
    x_new, _ = ref.unilateral_impulse(p, np.zeros(6), zero, du)
    np.testing.assert_allclose(x_new, J @ du, rtol=1e-14, atol=1e-18)


def _energy(p, x, u, on):
    """Kinetic + gravity + the potential of the reaction moments W_on h theta (the supports on
    the ground) + springs of the supports on the ground (and the compliant mount's spring), full
    coupling, deviation coordinates."""
    W = p["m_r"] * p["g"]
    _, info = ref._unilateral_rates(p, x, u, np.zeros(7), on)
    sc = ref.support_constants(p)
    W_on = sum(sc[s][2] for s, on_s in zip(ref.SUPPORTS, on) if on_s)
    E = 0.5 * (p["m_r"] * x[3] ** 2 + p["I_xx"] * x[4] ** 2 + p["I_zz"] * x[5] ** 2)
    E += W * x[0] - 0.5 * W_on * p["h"] * (x[1] ** 2 + x[2] ** 2)
    for s, on_s in zip(ref.SUPPORTS, on):
        if on_s:
            E += 0.5 * sc[s][0] * info["p_" + s] ** 2
    if p["front_mount"] == "compliant":
        r = sc["f"][2] / p["k_2"] - (x[0] + p["b"] * x[2] - x[6])
        E += 0.5 * p["k_2"] * r * r
    return E


def _dissipation_rate(p, x, u, on):
    rates, info = ref._unilateral_rates(p, x, u, np.zeros(7), on)
    sc = ref.support_constants(p)
    D = sum(sc[s][1] * info["pd_" + s] ** 2 for s, on_s in zip(ref.SUPPORTS, on) if on_s)
    if p["front_mount"] == "compliant":
        rd = -(x[3] + p["b"] * x[5] - rates[6])
        D += p["c_2"] * rd * rd
    return D


@pytest.mark.parametrize("mount", [{}, COMPLIANT])
def test_energy_balance_in_every_contact_phase(mount):
    """Fixed ground, full coupling (the conservative geometry): over every piece between
    switches the energy falls by exactly the dampers' dissipation."""
    p = ref.default_params(coupling="full", g=MARS_G, **mount)
    times = ref.communication_times(1.0, 0.05)
    u0 = ref.input_vector(z_rl=0.002, z_fl=-0.003, z_fr=0.001)
    run = ref.simulate_contact(p, times, np.array([u0] * len(times)),
                               q0=(0.01, 0.02, 0.015), qd0=(0.1, 0.0, -0.2))
    assert len(run.switches) >= 6, run.describe()
    checked = 0
    for seg in run.segments:
        if seg.t1 - seg.t0 < 1e-6:
            continue
        E0 = _energy(p, seg.x0, u0, seg.on)
        E1 = _energy(p, seg.sol(seg.t1), u0, seg.on)
        diss, _ = scipy.integrate.quad(lambda t: _dissipation_rate(p, seg.sol(t), u0, seg.on),
                                       seg.t0, seg.t1, epsabs=1e-14, epsrel=1e-12, limit=200)
        scale = 0.5 * p["m_r"] * 0.1**2
        assert abs(E1 - E0 + diss) <= 1e-9 * scale, (seg.t0, seg.t1, seg.on, E1 - E0, diss)
        checked += 1
    assert checked >= 6


# ----------------------------------------------------------------------------------------------
# Decisions at communication points, switch-time convergence
# ----------------------------------------------------------------------------------------------
def test_a_slope_that_pulls_lifts_the_wheel_at_the_communication_point():
    """A first-order hold whose new slope drops the ground under the rear-left wheel faster than
    its load can follow makes k p + c p' jump below zero: off at that point, no impulse."""
    p = ref.default_params(g=MARS_G)
    times = np.array([0.0, 0.1, 0.102, 0.3])
    values = np.zeros((4, 7))
    slopes = np.zeros((4, 7))
    sc = ref.support_constants(p)["rl"]
    fast = -1.5 * sc[2] / sc[1]  # c_r z' below -W_rl: the damper alone would pull
    slopes[1] = ref.input_vector(z_rl=fast)
    values[2] = values[3] = ref.input_vector(z_rl=fast * 0.002)
    run = ref.simulate_contact(p, times, values, slopes)
    assert (0.1, "rl", False) in run.decisions, run.describe()
    assert run.after["contact_rl"][1] == False and run.before["contact_rl"][1] == True  # noqa
    assert all(eff == 0.0 for _, _, _, eff in run.impulses)


SWITCH_CASES = {
    "rough_mars_road": dict(p=dict(g=MARS_G), h=0.01, road=True, q0=(0.0, 0.004, 0.0),
                            radau=True),
    "thesis_release": dict(p={}, h=0.01, road=False, q0=THESIS_Q0),
    "compliant_mars_road": dict(p=dict(g=MARS_G, coupling="full", **COMPLIANT), h=0.01,
                                road=True, q0=(0.0, 0.0, 0.0)),
}


@pytest.mark.parametrize("name", list(SWITCH_CASES))
def test_switch_times_do_not_move_with_tolerance_or_method(name):
    case = SWITCH_CASES[name]
    p = ref.default_params(**case["p"])
    times = ref.communication_times(1.5, case["h"])
    values = held(times, mars_road()) if case["road"] else np.zeros((len(times), 7))
    runs = {
        "DOP853 1e-12": ref.simulate_contact(p, times, values, q0=case["q0"]),
        "DOP853 1e-10": ref.simulate_contact(p, times, values, q0=case["q0"], rtol=1e-10,
                                             atol=1e-13),
    }
    if case.get("radau"):  # an implicit method of another family (slow: one case)
        runs["Radau 1e-12"] = ref.simulate_contact(p, times, values, q0=case["q0"],
                                                   method="Radau")
    base = runs["DOP853 1e-12"]
    assert len(base.switches) >= 3, base.describe()
    for label, run in runs.items():
        assert [(s, on) for _, s, on in run.switches] == [(s, on) for _, s, on in base.switches]
        assert run.decisions == base.decisions, label
        dt = max(abs(a[0] - b[0]) for a, b in zip(run.switches, base.switches))
        print(f"{name}: {label}: {len(run.switches)} switches, max |dt| = {dt:.2e} s")
        # two methods at rtol 1e-12 agree to ~1e-12 s; rtol 1e-10 is within a few 1e-10 s
        assert dt <= (3e-10 if "1e-10" in label else 1e-11), (label, dt)
        for key in ("y", "theta_x", "theta_z", "y_dot", "N_rl", "N_fl"):
            peak = np.max(np.abs(base.before[key]))
            assert np.max(np.abs(run.before[key] - base.before[key])) <= 1e-8 * peak, (label, key)
