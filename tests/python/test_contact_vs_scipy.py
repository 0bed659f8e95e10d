"""MarsRover.fmu under the unilateral contact law (`contact` = 2) against reference.py's
independent solve_ivp reference with located switches, through fmpy's FMU2Slave.

A master's run is a list of communication times t_k with the inputs set at each (held, or with
fmi2SetRealInputDerivatives: a first-order hold).  Both sides see exactly the same calls:
`ref.simulate_contact(times, values, slopes)` is the reference of the FMU2Slave loop below.
At every t_k the outputs are read twice: when fmi2DoStep returns (`before`: the previous
step's inputs extrapolated) and once the new inputs are set (`after`: after the damper impulse
and the contact decision of that point).  Checks:
  * every Real output within 1e-7 of its peak, the contact flags and lift_off equal, at every
    communication point (flags: except within 1e-9 s of a switch);
  * every switch the reference locates inside a step, to 1e-9 s: from the FMU state saved at
    the step's start, fmi2DoStep to t_switch - 1e-9 s and, restored, to t_switch + 1e-9 s; the
    flags must be the reference's before and after the switch;
  * the answer does not depend on the communication step (1 ms, 10 ms, random steps);
  * the defaults are coupling = 2 (full) and contact = 2 (unilateral), bit for bit, and
    `contact` = 1 is the bilateral model.
The scenarios leave the coupling at its default (full, as reference.py's) unless they set it;
coupling = 1 (thesis) is refused with the unilateral law (test_validity.py).
Tolerances are requirements; do not loosen them to make a run pass.
"""

import dataclasses
import functools
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402
from test_fmu_fmpy import (  # noqa: E402,F401  (md, slaves: the FMU2Slave fixtures)
    INITIAL_NAMES,
    REAL_OUTPUTS,
    THESIS_IC,
    md,
    slaves,
)

BILATERAL, UNILATERAL = 1, 2
MARS_G = 3.72076
FLAGS = list(ref.CONTACT_FLAGS)
BOOLEANS = FLAGS + ["lift_off"]
Z_INPUTS = ("z_rl", "z_rr", "z_fl", "z_fr")
SWITCH_NAMES = {"coupling": {1: "thesis", 2: "full"}, "front_mount": {1: "pinned", 2: "compliant"}}
REF_PARAMS = {"m_r", "I_xx", "I_zz", "a", "b", "l_1", "l_2", "h", "g", "k_r", "k_f", "c_r", "c_f",
              "k_2", "c_2"}
WHEELBASE = 0.56515 + 0.88265
DELTA = 1e-9  # the switch-time tolerance, s
TOL = 1e-7  # states and loads, of the peak


@pytest.fixture(autouse=True)
def _the_fmu_has_the_contact_law(md):
    names = {v.name for v in md.modelVariables}
    missing = [n for n in ["contact"] + BOOLEANS if n not in names]
    if missing:
        pytest.fail(f"the FMU has no variable {', '.join(missing)}: the unilateral contact law "
                    f"(parameter `contact`, outputs contact_rl, contact_rr, contact_f) is missing")


# ----------------------------------------------------------------------------------------------
# Scenarios: what the master sets at each communication point
# ----------------------------------------------------------------------------------------------
@dataclass
class Scenario:
    """FMU start values (FMU names, switches as integers), communication times, the inputs
    set at each (values[k], and slopes[k] given with fmi2SetRealInputDerivatives if foh)."""

    params: dict
    times: np.ndarray
    values: np.ndarray
    slopes: np.ndarray = None
    foh: bool = False
    expect: dict = field(default_factory=dict)  # properties the scenario is designed to have

    def reference(self, contact="unilateral") -> ref.ContactRun:
        p = {k: v for k, v in self.params.items() if k in REF_PARAMS}
        for k, names in SWITCH_NAMES.items():
            if k in self.params:
                p[k] = names[int(self.params[k])]
        q0 = tuple(float(self.params.get(k, 0.0)) for k in INITIAL_NAMES[:3])
        qd0 = tuple(float(self.params.get(k, 0.0)) for k in INITIAL_NAMES[3:])
        return ref.simulate_contact(p, self.times, self.values, self.slopes if self.foh else None,
                                    q0=q0, qd0=qd0, contact=contact)


def held_steps(t_end, h, steps):
    """Communication grid of step h; steps: [(t0, 7-vector added from t0 on)], held."""
    times = ref.communication_times(t_end, h)
    values = np.zeros((len(times), 7))
    for t0, du in steps:
        values[times >= t0 - 1e-12] += du
    return times, values


def bump_under(x):
    """A half-sine bump 2 cm high, 0.3 m long, starting 0.5 m ahead: (z, dz/dx) at x."""
    s = x - 0.5
    if 0.0 <= s <= 0.3:
        k = math.pi / 0.3
        return 0.02 * math.sin(k * s), 0.02 * k * math.cos(k * s)
    return 0.0, 0.0


def bump_traverse(h, speed=1.0):
    """Both tracks over the bump at `speed`, the rear wheels one wheelbase behind: values and
    slopes (the ground's rate under each wheel) at every communication point."""
    t_end = (0.5 + 0.3 + WHEELBASE) / speed + 0.75
    times = ref.communication_times(t_end, h)
    values, slopes = np.zeros((len(times), 7)), np.zeros((len(times), 7))
    for k, t in enumerate(times):
        zf, sf = bump_under(speed * t)
        zr, sr = bump_under(speed * t - WHEELBASE)
        values[k, :4] = zr, zr, zf, zf
        slopes[k, :4] = np.array([sr, sr, sf, sf]) * speed
    return times, values, slopes


def rough_road(t_end, h, seed=7, amp=0.012):
    """A rough road (sum of sines, different on every track) at 1 m/s, sampled every h and held."""
    rng = np.random.default_rng(seed)
    freqs = np.array([1.3, 2.9, 4.1, 6.7, 9.4])
    phases = rng.uniform(0, 2 * math.pi, size=(3, len(freqs)))

    def z(track, x):
        return amp * float(np.sum(np.sin(2 * math.pi * freqs * x + phases[track]) / np.sqrt(freqs)))

    times = ref.communication_times(t_end, h)
    values = np.zeros((len(times), 7))
    for k, t in enumerate(times):
        xr = t - WHEELBASE
        values[k, :4] = z(0, xr), z(1, xr), z(0, t) + 0.3 * amp, z(2, t)
    return times, values


def iso8608_road(road_class, speed, t_end, h, seed=1):
    """An ISO 8608 road of class D, E or F (displacement PSD G_d(n) = G_d(n_0) (n/n_0)^-2,
    n_0 = 0.1 cycle/m, the class's geometric mean G_d(n_0)), as a sum of 60 sines with random
    phases over 0.05..3 cycles/m, independent tracks; at `speed` the master sets value and slope
    at every communication point (a first-order hold)."""
    gd0 = {"D": 1024e-6, "E": 4096e-6, "F": 16384e-6}[road_class]
    rng = np.random.default_rng(seed)
    n = np.linspace(0.05, 3.0, 60)
    dn = n[1] - n[0]
    amp = np.sqrt(2.0 * gd0 * (n / 0.1) ** -2 * dn)
    phases = rng.uniform(0, 2 * math.pi, size=(3, len(n)))
    w = 2 * math.pi * n

    def z(track, x):
        arg = w * x + phases[track]
        return float(np.sum(amp * np.sin(arg))), float(np.sum(amp * w * np.cos(arg)))

    times = ref.communication_times(t_end, h)
    values, slopes = np.zeros((len(times), 7)), np.zeros((len(times), 7))
    for k, t in enumerate(times):
        xf, xr = 5.0 + speed * t, 5.0 + speed * t - WHEELBASE
        for j, (track, x) in enumerate(((0, xr), (1, xr), (0, xf), (2, xf))):
            zz, dz = z(track, x)
            values[k, j], slopes[k, j] = zz, dz * speed
    # the ground under each wheel measured from where it stands at the start
    offset = values[0].copy()
    values -= offset
    return times, values, slopes


def _scenarios():
    iv = ref.input_vector
    mars = {"g": MARS_G}
    sc = {}
    t, v = held_steps(1.0, 0.01, [])
    sc["thesis_release_earth"] = Scenario(dict(THESIS_IC), t, v, expect={"start_f_off": True})
    sc["thesis_release_mars"] = Scenario(dict(THESIS_IC, **mars), t, v,
                                         expect={"start_f_off": True})
    t, v, s = bump_traverse(0.002)
    sc["mars_bump_first_order_hold"] = Scenario(dict(mars), t, v, s, foh=True)
    # a 5 cm hole under the rear-left wheel, 7 cm long at 1 m/s: the wheel is still falling when
    # the ground comes back (a pushing jump onto a wheel in the air: the partial impulse)
    t, v = held_steps(1.5, 0.01, [(0.3, iv(z_rl=-0.05)), (0.37, iv(z_rl=0.05))])
    sc["rear_hole"] = Scenario({}, t, v, expect={"partial_impulse": True})
    t, v = held_steps(1.5, 0.01, [(0.3, iv(z_fl=0.03, z_fr=0.03))])
    sc["front_curb"] = Scenario({}, t, v)
    t, v = held_steps(1.5, 0.01, [(0.3, iv(z_rl=0.03, z_rr=0.03, z_fl=0.03, z_fr=0.03))])
    sc["heave_all_four"] = Scenario({}, t, v, expect={"all_off": True})
    t, v = rough_road(2.0, 0.01)
    sc["held_road_10ms_mars"] = Scenario(dict(mars, theta_x_0=0.004), t, v,
                                         expect={"partial_impulse": True, "pull_in_air": True})
    # the compliant mount, soft enough to matter (k_2 ~ the pair's 2 k_f, c_2 ~ 2 c_f x 1.7)
    compliant = dict(front_mount=2, k_2=1.0e4, c_2=100.0)
    t, v = held_steps(1.5, 0.01, [(0.2, iv(z_fl=0.03, z_fr=0.02)), (0.6, iv(z_fl=-0.05, z_fr=-0.04)),
                                  (0.9, iv(z_rl=0.01, z_fl=0.02, z_fr=0.02))])
    sc["compliant_mount_mars"] = Scenario(dict(compliant, **mars, theta_z_0=0.01), t, v)
    t, v = rough_road(1.5, 0.01, seed=3)
    sc["compliant_mount_road"] = Scenario(dict(compliant, **mars, coupling=2), t, v)
    t, v = held_steps(1.5, 0.01, [(0.3, iv(z_rl=-0.05)), (0.35, iv(z_rl=0.05)),
                                  (0.7, iv(z_fl=0.03, z_fr=0.01))])
    sc["full_coupling"] = Scenario(dict(THESIS_IC, **mars, coupling=2), t, v)
    return sc


SCENARIOS = _scenarios()


@functools.lru_cache(maxsize=None)
def reference_of(name, contact="unilateral") -> ref.ContactRun:
    return SCENARIOS[name].reference(contact)


# ----------------------------------------------------------------------------------------------
# The FMU side: the same master loop through FMU2Slave
# ----------------------------------------------------------------------------------------------
def read(s):
    reals = dict(zip(REAL_OUTPUTS, s.get(REAL_OUTPUTS)))
    bools = dict(zip(BOOLEANS, (bool(b) for b in s.fmu.getBoolean(s.vr(BOOLEANS)))))
    return reals, bools


def set_inputs(s, scen, k):
    """Set the ground inputs of point k (all of them; unchanged ones are no step), then their
    derivatives if the scenario is a first-order hold (after the values: the slope holds)."""
    s.set(**{n: float(scen.values[k, ref.INPUTS.index(n)]) for n in Z_INPUTS})
    others = {n: float(scen.values[k, j]) for j, n in enumerate(ref.INPUTS) if n not in Z_INPUTS}
    s.set(**others)
    if scen.foh:
        s.set_derivatives(**{n: float(scen.slopes[k, ref.INPUTS.index(n)]) for n in Z_INPUTS})


def run_fmu(s, scen, contact=UNILATERAL, probes=None):
    """The master loop; returns (before, after) as {name: array} over the communication points,
    and, for probes {k: [t, ...]}, the flags read after fmi2DoStep from the state of point k
    (restored after each) to every t: {t: flags}."""
    times = scen.times
    params = dict(scen.params)
    if contact is not None:
        params["contact"] = contact
    start = {n: float(scen.values[0, j]) for j, n in enumerate(ref.INPUTS)}
    s.initialize(params=params, inputs=start)
    if scen.foh:
        s.set_derivatives(**{n: float(scen.slopes[0, ref.INPUTS.index(n)]) for n in Z_INPUTS})
    rows_b, rows_a, probed = [read(s)], [read(s)], {}
    for k in range(1, len(times)):
        for t_p in (probes or {}).get(k - 1, []):
            state = s.fmu.getFMUstate()
            s.fmu.doStep(currentCommunicationPoint=s.t, communicationStepSize=t_p - s.t)
            probed[t_p] = read(s)[1]
            s.fmu.setFMUstate(state)
            s.fmu.freeFMUstate(state)
        s.step_to(float(times[k]))
        rows_b.append(read(s))
        set_inputs(s, scen, k)
        rows_a.append(read(s))

    def table(rows):
        out = {n: np.array([r[0][n] for r in rows]) for n in REAL_OUTPUTS}
        out.update({n: np.array([r[1][n] for r in rows]) for n in BOOLEANS})
        out["t"] = np.asarray(times)
        return out

    return table(rows_b), table(rows_a), probed


def assert_close(got, refo, label, tol=TOL):
    errs, worst = {}, {}
    for name in REAL_OUTPUTS:
        peak = float(np.max(np.abs(refo[name])))
        diff = np.abs(np.asarray(got[name], float) - refo[name])
        errs[name] = float(np.max(diff)) / peak if peak > 0 else float(np.max(diff))
        if not errs[name] <= tol:
            i = int(np.argmax(diff))
            worst[name] = (float(refo["t"][i]), float(got[name][i]), float(refo[name][i]))
    assert not worst, (f"{label}: max|fmu - ref| / peak|ref| above {tol:g}: "
                       + ", ".join(f"{k}: {v:.3e}" for k, v in errs.items())
                       + f"; worst (t, fmu, ref): {worst}")


def switch_times(run):
    return sorted(t for t, _, _ in run.switches)


def assert_flags(got, refo, run, label, skip_near_switch):
    ts = switch_times(run)
    for i, t in enumerate(refo["t"]):
        if skip_near_switch and any(abs(t - t_s) <= DELTA for t_s in ts):
            continue
        want = {n: bool(refo[n][i]) for n in BOOLEANS}
        have = {n: bool(got[n][i]) for n in BOOLEANS}
        assert have == want, f"{label}: at t = {t:.12g} s the FMU says {have}, the reference {want}"


def assert_scenario_design(name, run):
    """The scenario does what it is there for (guards the test's own relevance)."""
    exp = SCENARIOS[name].expect
    assert run.switches, f"{name}: no switch at all\n{run.describe()}"
    if exp.get("start_f_off"):
        assert run.initial_contact == (True, True, False), run.initial_contact
    if exp.get("all_off"):
        assert any(on == ref.ALL_OFF for _, on in run.history()), run.describe()
    if exp.get("partial_impulse"):
        assert any(0.0 < eff < dz for _, _, dz, eff in run.impulses), run.impulses
    if exp.get("pull_in_air"):
        # pulling jumps (no impulse), some of them under a support that is off the ground
        pulls = [(t, s) for t, s, dz, eff in run.impulses if dz < 0]
        in_air = [(t, s) for t, s in pulls
                  if not run.before[ref.CONTACT_FLAGS[ref.SUPPORTS.index(s)]][
                      int(np.argmin(np.abs(run.times - t)))]]
        assert len(pulls) >= 20 and len(in_air) >= 1, (len(pulls), len(in_air))


# ----------------------------------------------------------------------------------------------
# 1. every scenario: outputs and flags at every communication point
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_outputs_and_contact_flags_match_the_reference(slaves, name):
    scen = SCENARIOS[name]
    run = reference_of(name)
    assert_scenario_design(name, run)
    got_b, got_a, _ = run_fmu(slaves(), scen)
    for side, got, refo in (("before", got_b, run.before), ("after", got_a, run.after)):
        assert_close(got, refo, f"{name} ({side} setting the inputs)")
        assert_flags(got, refo, run, f"{name} ({side})", skip_near_switch=(side == "before"))
        assert_contact_properties(got, scen, f"{name} ({side})")


# ----------------------------------------------------------------------------------------------
# 2. every switch located to 1e-9 s
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(SCENARIOS))
def test_switch_times_within_1e9_s(slaves, name):
    scen = SCENARIOS[name]
    run = reference_of(name)
    times = scen.times
    ts = switch_times(run)
    probes, expected = {}, {}
    for t_s in ts:
        k = int(np.searchsorted(times, t_s, side="right")) - 1
        isolated = all(abs(t_s - o) > 2 * DELTA for o in ts if o != t_s)
        inside = times[k] + 2 * DELTA < t_s < times[k + 1] - 2 * DELTA
        if not (isolated and inside):
            continue
        for t_p in (t_s - DELTA, t_s + DELTA):
            probes.setdefault(k, []).append(t_p)
            expected[t_p] = (t_s, dict(zip(FLAGS, run.contact_at(t_p))))
    assert len(expected) >= 2, f"{name}: no isolated switch inside a step to check"
    _, _, probed = run_fmu(slaves(), scen, probes=probes)
    bad = []
    for t_p, (t_s, want) in expected.items():
        have = {n: probed[t_p][n] for n in FLAGS}
        if have != want:
            bad.append(f"t_switch = {t_s:.12f} s, at {t_p - t_s:+.0e} s: FMU {have}, ref {want}")
    assert not bad, f"{name}: {len(bad)} of {len(expected)} probes wrong:\n" + "\n".join(bad)


# ----------------------------------------------------------------------------------------------
# 2b. properties over ISO 8608 roads on Mars (and the reference there too)
# ----------------------------------------------------------------------------------------------
def assert_contact_properties(got, scen, label):
    """No load below zero; a support off the ground carries exactly zero (its dynamic force is
    minus its static load); while every support is off the c.g. falls freely, y'' = -g, and
    the body turns freely: no reaction moment, theta'' = 0 (to the rounding of the off supports'
    static moments, which balance)."""
    p = ref.default_params(**{k: v for k, v in scen.params.items() if k in REF_PARAMS})
    W0 = ref.static_loads(p)
    for w, flag in (("rl", "contact_rl"), ("rr", "contact_rr"), ("fl", "contact_f"),
                    ("fr", "contact_f")):
        N, F, on = got["N_" + w], got["F_" + w], got[flag].astype(bool)
        assert np.min(N) >= 0.0, f"{label}: N_{w} below zero: {np.min(N)}"
        assert np.all(N[~on] == 0.0), f"{label}: N_{w} not zero off the ground"
        assert np.max(np.abs(F[~on] + W0["N_" + w]), initial=0.0) <= 1e-12 * W0["N_" + w], (
            f"{label}: F_{w} off the ground is not minus its static load")
    assert np.array_equal(got["lift_off"].astype(bool),
                          ~(got["contact_rl"] & got["contact_rr"] & got["contact_f"]).astype(bool))
    flying = ~(got["contact_rl"] | got["contact_rr"] | got["contact_f"]).astype(bool)
    g = p["g"]
    assert np.max(np.abs(got["y_ddot"][flying] + g), initial=0.0) <= 1e-12 * g, (
        f"{label}: y'' is not -g while every support is off")
    for name, inertia in (("theta_x_ddot", p["I_xx"]), ("theta_z_ddot", p["I_zz"])):
        # the scale: a static load's moment arm over the inertia, rad/s^2
        scale = p["m_r"] * g * max(p["a"], p["b"], p["l_1"], p["l_2"]) / inertia
        assert np.max(np.abs(got[name][flying]), initial=0.0) <= 1e-12 * scale, (
            f"{label}: {name} not zero while every support is off (a reaction moment in flight)")
    return int(np.sum(flying))


ISO_CASES = [("D", 2.0), ("E", 1.0), ("E", 2.0), ("F", 1.0)]


@pytest.mark.parametrize("road_class,speed", ISO_CASES)
def test_iso8608_roads_on_mars(slaves, road_class, speed):
    t, v, s = iso8608_road(road_class, speed, 2.0, 0.005, seed=ISO_CASES.index((road_class,
                                                                                  speed)))
    scen = Scenario(dict(g=MARS_G), t, v, s, foh=True)
    run = scen.reference()
    # (a support leaves the ground and lands again at least)
    assert len(run.switches) >= 2, f"class {road_class} at {speed} m/s: hardly any switch"
    got_b, got_a, _ = run_fmu(slaves(), scen)
    label = f"ISO 8608 class {road_class} at {speed} m/s"
    for side, got, refo in (("before", got_b, run.before), ("after", got_a, run.after)):
        assert_contact_properties(got, scen, f"{label} ({side})")
        assert_close(got, refo, f"{label} ({side})")
        assert_flags(got, refo, run, f"{label} ({side})", skip_near_switch=(side == "before"))


# ----------------------------------------------------------------------------------------------
# 3. the answer does not depend on the communication step
# ----------------------------------------------------------------------------------------------
def _grid(kind, t_end=1.5, every=0.05):
    """Communication grid: 1 ms, 10 ms, or random steps (0.1 ms .. 17 ms), all through the
    multiples of `every` (where the inputs change and the runs are compared)."""
    if kind != "random":
        return ref.communication_times(t_end, kind)
    rng = np.random.default_rng(2024)
    times = [0.0]
    marks = [m * every for m in range(1, int(round(t_end / every)) + 1)]
    for m in marks:
        while True:
            t = times[-1] + rng.uniform(1e-4, 0.017)
            if t >= m - 1e-5:
                break
            times.append(t)
        times.append(m)
    return np.array(times)


def _independence_scenario(times):
    """Mars, the thesis's release, a 5 cm rear-left hole (0.3-0.35 s), a curb under the front pair
    at 0.7 s, a heave of all four at 1.1 s: held inputs changing only at multiples of 0.05 s."""
    iv = ref.input_vector
    values = np.zeros((len(times), 7))
    for t0, du in [(0.3, iv(z_rl=-0.05)), (0.35, iv(z_rl=0.05)), (0.7, iv(z_fl=0.03, z_fr=0.01)),
                   (1.1, iv(z_rl=0.02, z_rr=0.02, z_fl=0.02, z_fr=0.02))]:
        values[times >= t0 - 1e-9] += du
    return Scenario(dict(THESIS_IC, g=MARS_G), times, values)


def test_answer_does_not_depend_on_the_communication_step(slaves):
    common = np.round(np.arange(0.0, 1.5 + 1e-9, 0.05), 12)
    runs = {}
    for kind in (0.001, 0.01, "random"):
        times = _grid(kind)
        scen = _independence_scenario(times)
        _, after, _ = run_fmu(slaves(), scen)
        idx = [int(np.argmin(np.abs(times - t))) for t in common]
        assert np.max(np.abs(times[idx] - common)) < 1e-12
        runs[kind] = {n: after[n][idx] for n in REAL_OUTPUTS + BOOLEANS}
    refrun = _independence_scenario(ref.communication_times(1.5, 0.05)).reference()
    assert len(refrun.switches) >= 6, refrun.describe()
    base = runs[0.001]
    for kind in (0.01, "random"):
        for n in REAL_OUTPUTS:
            peak = float(np.max(np.abs(base[n])))
            diff = float(np.max(np.abs(runs[kind][n] - base[n])))
            assert diff <= 1e-9 * peak, f"{n}: step {kind} vs 1 ms: {diff / peak:.3e} of the peak"
        for n in BOOLEANS:
            assert np.array_equal(runs[kind][n], base[n]), (kind, n)
    # and all of them are the reference's
    refo = {n: refrun.after[n] for n in REAL_OUTPUTS + BOOLEANS}
    refo["t"] = common
    assert_close(base, refo, "step independence, 1 ms vs the reference")


# ----------------------------------------------------------------------------------------------
# 4. the defaults are coupling = full and contact = unilateral, bit for bit; contact = 1 is the
#    bilateral model
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["mars_bump_first_order_hold", "held_road_10ms_mars",
                                  "compliant_mount_road"])
def test_the_defaults_are_full_and_unilateral_bit_for_bit(slaves, name):
    scen = SCENARIOS[name]
    plain = dataclasses.replace(scen, params={k: v for k, v in scen.params.items()
                                              if k != "coupling"})
    default_b, default_a, _ = run_fmu(slaves(), plain, contact=None)
    explicit = dataclasses.replace(scen, params=dict(plain.params, coupling=2))
    uni_b, uni_a, _ = run_fmu(slaves(), explicit, contact=UNILATERAL)
    bil_b, bil_a, _ = run_fmu(slaves(), explicit, contact=BILATERAL)
    for side, d, u, b in (("before", default_b, uni_b, bil_b), ("after", default_a, uni_a, bil_a)):
        for n in REAL_OUTPUTS + BOOLEANS:
            assert [float(v).hex() for v in d[n]] == [float(v).hex() for v in u[n]], (side, n)
        for f in FLAGS:
            assert np.all(b[f]), f"{name}: {f} false under the bilateral law"
        loads = np.array([b[w] for w in ("N_rl", "N_rr", "N_fl", "N_fr")])
        assert np.array_equal(b["lift_off"], np.any(loads < 0.0, axis=0)), name
    # it really lifts a wheel (so the two laws differ here), and it is the bilateral reference
    assert np.any(bil_b["lift_off"]) and not np.all(uni_b["contact_f"] & uni_b["contact_rl"]
                                                     & uni_b["contact_rr"]), name
    refb = reference_of(name, "bilateral")
    assert_close(bil_b, refb.before, f"{name}: bilateral vs the reference", tol=1e-9)
    assert_close(bil_a, refb.after, f"{name}: bilateral vs the reference", tol=1e-9)
