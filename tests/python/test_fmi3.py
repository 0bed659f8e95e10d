"""The FMI 3.0 archives, MarsRover-fmi3.fmu and Terrain-fmi3.fmu, through fmpy (FMU3Slave and
FMU3Model) against reference.py and against the FMI 2.0 archives built from the same core.

What is checked:
  * fmpy's validate_fmu (the FMI 3.0 schema and fmpy's rules) finds nothing in either archive;
  * co-simulation (simulate_fmu and fmpy's FMU3Slave) against the scipy reference for the
    thesis release, input steps, Appendix B (compliant mount), Appendix C (k_r = 2 k_f) and the
    full coupling, at 1e-9 of each output's peak as the FMI 2.0 tests (test_fmu_fmpy.py);
  * model exchange (simulate_fmu with fmpy's CVode on FMU3Model) against the same reference at
    1e-6 of the peak as the FMI 2.0 tests (test_model_exchange.py: CVode's error at a relative
    tolerance of 1e-10, not the model's), an input step as a time event, the contact law's
    state events;
  * the FMI 2.0 and FMI 3.0 FMUs give the same co-simulation to 1e-12 of each output's peak
    (one core behind both; in practice bit for bit), a ramp given in FMI 2.0 with
    fmi2SetRealInputDerivatives and in FMI 3.0 through the ground rates zdot_* (FMI 3.0 has no
    input-derivative call), and the unilateral contact law (contact = 2, Mars gravity);
  * the switches are FMI 3.0 Enumerations set with fmi3SetInt64 (by simulate_fmu's
    start_values) and take effect;
  * early return: with eventModeUsed and earlyReturnAllowed a unilateral drop stepped 1 s at a
    time returns at each contact switch (and nowhere else), at the reference's switch time;
    bilateral, a step is never cut short; without early return one 1 s step runs through all
    the switches and ends on the reference.

Tolerances are requirements; do not loosen them to make a run pass.
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import reference as ref  # noqa: E402
import rover_cosim as rc  # noqa: E402
import test_model_exchange as me2  # noqa: E402
from test_fmu_fmpy import Slave as FmpySlave  # noqa: E402
from test_fmu_fmpy import (  # noqa: E402
    COMPLIANT,
    ENUMS,
    FULL_BILATERAL,
    K_DEFAULT,
    REAL_OUTPUTS,
    SCENARIOS,
    STATES,
    THESIS,
    THESIS_IC,
    THESIS_RUN,
    _fix_fmpy_derivative_buffer,
    _step_table,
    as_dict,
    assert_matches,
    held_pieces,
    normalized_errors,
    reference_run,
    split_case,
    start_of,
)

MARS_G = 3.71
FLAGS = list(ref.CONTACT_FLAGS)
BOOLEANS = FLAGS + ["lift_off"]
Z_INPUTS = ["z_rl", "z_rr", "z_fl", "z_fr"]
RATES = ["zdot_rl", "zdot_rr", "zdot_fl", "zdot_fr"]
CS_TOL = 1e-9  # co-simulation against reference.py, of the peak (as FMI 2.0)
ME_TOL = me2.TOL  # model exchange (CVode, rtol 1e-10) against reference.py (as FMI 2.0)
CONTACT_TOL = 1e-7  # unilateral contact against reference.py (as test_contact_vs_scipy.py)
SAME_TOL = 1e-12  # FMI 2.0 against FMI 3.0, of the peak


# ----------------------------------------------------------------------------------------------
# Drivers: one FMU3Slave or FMU2Slave addressed by names, with the same calls
# ----------------------------------------------------------------------------------------------
_DESCRIPTIONS = {}


def description(fmu_dir):
    if fmu_dir not in _DESCRIPTIONS:
        _DESCRIPTIONS[fmu_dir] = read_model_description(fmu_dir)
    return _DESCRIPTIONS[fmu_dir]


class Slave3:
    """One FMU3Slave instance addressed by variable names (switches by value or name)."""

    def __init__(self, fmu_dir, name="rover", event_mode=False, early_return=False):
        md = description(fmu_dir)
        assert md.fmiVersion == "3.0", md.fmiVersion
        self.vars = {v.name: v for v in md.modelVariables}
        self.event_mode = event_mode
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=fmu_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early_return)
        self.t = 0.0
        self.freed = False

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            if v.type in ("Enumeration", "Int64"):
                if isinstance(value, str):
                    value = ENUMS[name][value]
                self.fmu.setInt64([v.valueReference], [int(value)])
            elif v.type == "Int32":
                self.fmu.setInt32([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                assert v.type == "Float64", (name, v.type)
                self.fmu.setFloat64([v.valueReference], [float(value)])

    def set_slopes(self, **slopes):
        """The ground's slope over the coming step: FMI 3.0 has no input-derivative call, so
        the rover takes it through its inputs zdot_*."""
        self.set(**{"zdot_" + n[2:]: v for n, v in slopes.items()})

    def update_discrete_states(self):
        """Event Mode's fixed-point iteration; returns whether the FMU asked to terminate."""
        while True:
            needed, terminate, _, _, _, _ = self.fmu.updateDiscreteStates()
            if terminate or not needed:
                return terminate

    def initialize(self, params=None, inputs=None, start_time=0.0, stop_time=None):
        if params:
            self.set(**params)
        self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        if inputs:
            self.set(**inputs)
        self.fmu.exitInitializationMode()
        if self.event_mode:
            # with event mode the FMU is in Event Mode after initialization
            assert not self.update_discrete_states()
            self.fmu.enterStepMode()
        self.t = start_time

    def do_step(self, h):
        """fmi3DoStep from self.t over h: (eventHandlingNeeded, earlyReturn,
        lastSuccessfulTime); self.t moves to where the step ended."""
        event, terminate, early, last = self.fmu.doStep(currentCommunicationPoint=self.t,
                                                        communicationStepSize=h)
        assert not terminate, f"terminateSimulation at t = {self.t}"
        self.t = last if early else self.t + h
        return event, early, last

    def step_to(self, t_next):
        event, early, _ = self.do_step(t_next - self.t)
        assert not early, f"early return from a step to {t_next} without earlyReturnAllowed"
        self.t = t_next

    def get(self, names=None):
        names = REAL_OUTPUTS if names is None else names
        return np.array(self.fmu.getFloat64(self.vr(names)), dtype=float)

    def get_bools(self, names=BOOLEANS):
        return np.array(self.fmu.getBoolean(self.vr(names)), dtype=bool)

    def free(self):
        if not self.freed:
            self.freed = True
            self.fmu.terminate()
            self.fmu.freeInstance()


class Slave2(Slave3):
    """The same calls on an FMU2Slave; the slope through fmi2SetRealInputDerivatives."""

    def __init__(self, fmu_dir, name="rover"):
        md = description(fmu_dir)
        assert md.fmiVersion == "2.0", md.fmiVersion
        self.vars = {v.name: v for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmu_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.t = 0.0
        self.freed = False

    # The FMI 2.0 tests' setters (by type; the slope through fmi2SetRealInputDerivatives).
    set = FmpySlave.set
    set_slopes = FmpySlave.set_derivatives

    def initialize(self, params=None, inputs=None, start_time=0.0, stop_time=None):
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        if params:
            self.set(**params)
        self.fmu.enterInitializationMode()
        if inputs:
            self.set(**inputs)
        self.fmu.exitInitializationMode()
        self.t = start_time

    def step_to(self, t_next):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=t_next - self.t)
        self.t = t_next

    def get(self, names=None):
        names = REAL_OUTPUTS if names is None else names
        return np.array(self.fmu.getReal(self.vr(names)), dtype=float)


@pytest.fixture
def slaves():
    """Factory of Slave3 / Slave2 instances, all freed at teardown."""
    made = []

    def new(cls, *args, **kwargs):
        s = cls(*args, **kwargs)
        made.append(s)
        return s

    yield new
    for s in made:
        s.free()


def drive(s, params, times, values, slopes=None, booleans=True):
    """A master's run: values[k] (7-vectors, ref.INPUTS order) set at times[k], and with
    `slopes` the ground's slopes of z_* over the step (s.set_slopes). Outputs are read when
    each step returns ('before') and once the inputs of that point are set ('after')."""
    s.initialize(params=params, inputs=dict(zip(ref.INPUTS, map(float, values[0]))))
    rows = {"before": [], "after": []}
    bools = {"before": [], "after": []}

    def read(side):
        rows[side].append(s.get())
        if booleans:
            bools[side].append(s.get_bools())

    for k, tk in enumerate(times):
        if k > 0:
            s.step_to(float(tk))
            read("before")
            s.set(**dict(zip(ref.INPUTS, map(float, values[k]))))
        if slopes is not None:
            s.set_slopes(**dict(zip(Z_INPUTS, map(float, slopes[k][:4]))))
        if k == 0:
            read("before")
        read("after")
    out = {}
    for side in rows:
        out[side] = dict(zip(REAL_OUTPUTS, np.array(rows[side]).T))
        out[side]["t"] = np.asarray(times, float)
        if booleans:
            out[side].update(zip(BOOLEANS, np.array(bools[side]).T))
    return out


# ----------------------------------------------------------------------------------------------
# 1. validation and the declared interface
# ----------------------------------------------------------------------------------------------
def test_validate_fmu_reports_nothing_for_both_fmi3_archives(fmu3_path, terrain_fmu3_path):
    for path, identifier, n_states, n_events in ((fmu3_path, "MarsRover", 7, 6),
                                                 (terrain_fmu3_path, "Terrain", 0, 0)):
        problems = validate_fmu(path)
        assert problems == [], f"validate_fmu found problems in {path}: {problems}"
        md = read_model_description(path)
        assert md.fmiVersion == "3.0"
        assert md.coSimulation.modelIdentifier == identifier
        assert md.modelExchange.modelIdentifier == identifier
        assert len(md.derivatives) == n_states and md.numberOfEventIndicators == n_events


def test_the_fmi3_variables_are_the_fmi2_ones(fmu_dir, fmu3_dir, terrain_fmu_path,
                                              terrain_fmu3_path):
    """Same names, value references, causalities, variabilities and start values; Real ->
    Float64; the switches (FMI 2.0 Integers with named values) Enumerations whose items are
    those names and values; Terrain's seed Int32."""
    for two, three in ((fmu_dir, fmu3_dir), (terrain_fmu_path, terrain_fmu3_path)):
        md2 = read_model_description(two)
        v2 = {v.name: v for v in md2.modelVariables}
        v3 = {v.name: v for v in read_model_description(three).modelVariables}
        switches = rc.switch_values(md2)
        assert switches, "no switch found in the FMI 2.0 description"
        assert set(v3) - {"time"} == set(v2), set(v3) ^ set(v2)
        assert v3["time"].causality == "independent"
        for name, a in v2.items():
            b = v3[name]
            if name in switches:
                assert b.type == "Enumeration", (name, b.type)
                items = {it.name: int(it.value) for it in b.declaredType.items}
                assert items == switches[name], (name, items, switches[name])
            else:
                want = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}[a.type]
                assert b.type == want, (name, a.type, b.type)
            assert (a.valueReference, a.causality, a.variability) == (
                b.valueReference, b.causality, b.variability), name
            assert (a.start is None) == (b.start is None), name
            if a.start is not None:
                assert float(a.start) == float(b.start), name


# ----------------------------------------------------------------------------------------------
# 2. co-simulation against the scipy reference
# ----------------------------------------------------------------------------------------------
def _print_worst(got, refo, label):
    errs = normalized_errors(got, refo, REAL_OUTPUTS)
    worst = max(errs, key=errs.get)
    print(f"{label}: max |fmu - ref| / peak = {errs[worst]:.1e} ({worst})")


@pytest.mark.parametrize("h", [0.01, 0.0137])
def test_cs_thesis_release_matches_scipy(fmu3_dir, h):
    # the thesis's model (coupling = 1, contact = 1), set explicitly: not the defaults
    res = simulate_fmu(fmu3_dir, start_values=start_of(THESIS_RUN), output_interval=h,
                       output=REAL_OUTPUTS)
    got = as_dict(res)
    t = got["time"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(2.0, abs=1e-12), "DefaultExperiment 0..2 s"
    refo = reference_run(THESIS_RUN, t)
    _print_worst(got, refo, f"FMI 3.0 CS thesis release, h={h}")
    assert_matches(got, refo, REAL_OUTPUTS, CS_TOL, f"FMI 3.0 thesis release, h={h}")


CS_SCENARIOS = dict(SCENARIOS)
CS_SCENARIOS["rear_pair_step_appendix_c"] = (
    dict(THESIS_RUN, k_r=2 * K_DEFAULT), {"z_rl": [(0.5, 0.01)], "z_rr": [(0.5, 0.008)]})


@pytest.mark.parametrize("name", list(CS_SCENARIOS))
def test_cs_input_steps_match_scipy(fmu3_dir, name):
    """Ideal steps given as fmpy input tables (thesis, full coupling, Appendix B and C): fmpy's
    FMI 3.0 co-simulation sets them at the communication points, the dampers pass the impulse."""
    case, steps = CS_SCENARIOS[name]
    _, _, _, start = split_case(case)
    table, value = _step_table(steps)
    res = simulate_fmu(fmu3_dir, start_values=start, stop_time=2.0, output_interval=0.01,
                       input=table, output=REAL_OUTPUTS)
    got = as_dict(res)
    t = got["time"]
    values = [ref.input_vector(**{n: value(n, tk, True) for n in steps}) for tk in t]
    refo = reference_run(case, t, held_pieces(t, values), side="before")
    _print_worst(got, refo, f"FMI 3.0 CS {name}")
    assert_matches(got, refo, REAL_OUTPUTS, CS_TOL, f"FMI 3.0 {name}")


def sampled_road(times):
    """A 3 Hz road under the front pair and 5 rad/s under the rear right, with a held lateral
    force: values and exact slopes at the communication points (7-vectors)."""
    w = 2 * math.pi * 3.0
    values = np.array([ref.input_vector(z_fl=0.005 * math.sin(w * t), z_fr=0.004 * math.sin(w * t),
                                        z_rr=0.002 * math.sin(5 * t), F_y=3.0 if t >= 0.4 else 0.0)
                       for t in times])
    slopes = np.array([ref.input_vector(z_fl=0.005 * w * math.cos(w * t),
                                        z_fr=0.004 * w * math.cos(w * t),
                                        z_rr=0.01 * math.cos(5 * t)) for t in times])
    return values, slopes


# against the bilateral reference: the law and the coupling set explicitly
@pytest.mark.parametrize("case", [dict(THESIS_RUN), dict(FULL_BILATERAL, **COMPLIANT),
                                  dict(FULL_BILATERAL, **THESIS_IC, k_r=2 * K_DEFAULT)],
                         ids=["thesis", "appendix_b_full", "appendix_c_full"])
def test_cs_first_order_hold_through_zdot_matches_scipy(slaves, fmu3_dir, case):
    """FMU3Slave with the road's value set as z_* and its slope as zdot_* at every point (h =
    0.0137 s, not a divisor of 2 s): the input is linear over each step, as the reference's
    first-order hold, before and after the inputs of each point are set."""
    times = ref.communication_times(2.0, 0.0137)
    values, slopes = sampled_road(times)
    _, _, _, start = split_case(case)
    got = drive(slaves(Slave3, fmu3_dir), start, times, values, slopes, booleans=False)
    pieces = ref.sampled_input(times, values, slopes)
    for side in ("before", "after"):
        refo = reference_run(case, times, pieces, side=side)
        _print_worst(got[side], refo, f"FMI 3.0 CS zdot road, {side}")
        assert_matches(got[side], refo, REAL_OUTPUTS, CS_TOL, f"FMI 3.0 zdot road, {side}")


# ----------------------------------------------------------------------------------------------
# 3. model exchange (fmpy's CVode on FMU3Model) against the scipy reference
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(me2.CASES))
def test_me_cvode_matches_scipy(fmu3_dir, name):
    """The thesis release under the thesis model, the full coupling, Appendix B and C."""
    params = me2.CASES[name]
    q0 = (THESIS_IC["y_0"], THESIS_IC["theta_x_0"], THESIS_IC["theta_z_0"])
    names = me2.STATES + me2.FURTHER
    got = me2.run_me(fmu3_dir, me2.fmu_start(params, THESIS_IC), 2.0, 0.01, names)
    want = ref.simulate(me2.ref_params(params), t_eval=got["time"], q0=q0)
    errs = me2.peak_errors(got, want, names)
    print("FMI 3.0 ME", name, {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= ME_TOL, errs


def test_me_input_step_is_an_event_with_the_dampers_impulse(fmu3_dir):
    """A step under the rear pair at 0.5 s (fmpy input table: a time event, the new value set
    in Event Mode), Appendix C's stiffer rear wheels, the thesis's model (coupling = 1,
    contact = 1, set explicitly)."""
    params = dict(THESIS, k_r=2 * K_DEFAULT)
    t0, dz = 0.5, (0.01, 0.008)
    table = np.array([(0.0, 0.0, 0.0), (t0, 0.0, 0.0), (t0, *dz), (2.0, *dz)],
                     dtype=[("time", float), ("z_rl", float), ("z_rr", float)])
    names = me2.STATES + me2.FURTHER
    got = me2.run_me(fmu3_dir, me2.fmu_start(params, {}), 2.0, 0.01, names, inputs=table)
    want = ref.simulate(me2.ref_params(params), t_eval=got["time"],
                        inputs=ref.step_input(t0, ref.input_vector(),
                                              ref.input_vector(z_rl=dz[0], z_rr=dz[1])))
    errs = me2.peak_errors(got, want, names)
    print("FMI 3.0 ME rear pair step", {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= ME_TOL, errs
    i = int(np.searchsorted(got["time"], t0 + 0.01))
    assert abs(got["theta_z_dot"][i] - want["theta_z_dot"][i]) <= ME_TOL * np.max(
        np.abs(want["theta_z_dot"]))


# ----------------------------------------------------------------------------------------------
# 4. FMI 2.0 and FMI 3.0: the same co-simulation
# ----------------------------------------------------------------------------------------------
def _variable_times(t_end):
    pattern = [0.001, 0.0137, 0.005, 0.02, 0.0003, 0.011, 0.0071]
    times, t, k = [0.0], 0.0, 0
    while t < t_end - 1e-12:
        t = min(t + pattern[k % len(pattern)], t_end)
        times.append(t)
        k += 1
    return np.array(times)


def _steps_case():
    times = _variable_times(1.5)
    values = np.zeros((len(times), 7))
    values[:, ref.I_ZRL] = 0.004
    values[:, ref.I_MX] = -2.0
    values[times >= 0.7, ref.I_ZFL] = 0.01
    values[times >= 1.1, ref.I_FY] = 6.0
    return dict(THESIS_IC, coupling=2, front_mount=2, k_2=2.0e4, c_2=200.0), times, values, None


def _ramp_case():
    times = ref.communication_times(2.0, 0.0137)
    values, slopes = sampled_road(times)
    return dict(THESIS_IC, coupling=2), times, values, slopes


def _mars_drop_case():
    times = ref.communication_times(1.0, 0.01)
    return ({"contact": 2, "g": MARS_G, "y_0": 0.05, "theta_x_0": 0.01}, times,
            np.zeros((len(times), 7)), None)


def _mars_bump_case():
    """The 2 cm, 0.3 m bump at 1 m/s under unilateral contact, with its slopes."""
    h, wheelbase = 0.005, 0.56515 + 0.88265
    times = ref.communication_times(2.2, h)

    def bump(x):
        s = x - 0.5
        return (0.02 * math.sin(math.pi * s / 0.3), 0.02 * math.pi / 0.3 * math.cos(
            math.pi * s / 0.3)) if 0.0 <= s <= 0.3 else (0.0, 0.0)

    values, slopes = np.zeros((len(times), 7)), np.zeros((len(times), 7))
    for k, t in enumerate(times):
        (zf, sf), (zr, sr) = bump(t), bump(t - wheelbase)
        values[k, :4] = (zr, zr, zf, zf)
        slopes[k, :4] = (sr, sr, sf, sf)
    return {"contact": 2, "g": MARS_G, "coupling": 2}, times, values, slopes


SAME_CASES = {
    "steps_variable_compliant_full": _steps_case,
    "ramp_zdot_vs_derivatives": _ramp_case,
    "unilateral_mars_drop": _mars_drop_case,
    "unilateral_mars_bump_ramps": _mars_bump_case,
}


@pytest.mark.parametrize("name", list(SAME_CASES))
def test_fmi2_and_fmi3_give_the_same_cosimulation(slaves, fmu_dir, fmu3_dir, name):
    """The same calls on both FMUs (the ramp: fmi2SetRealInputDerivatives in FMI 2.0, zdot_* in
    FMI 3.0): every Real output within 1e-12 of its peak, the contact flags and lift_off equal,
    when each step returns and once the inputs of that point are set."""
    params, times, values, slopes = SAME_CASES[name]()
    two = drive(slaves(Slave2, fmu_dir), params, times, values, slopes)
    three = drive(slaves(Slave3, fmu3_dir), params, times, values, slopes)
    worst = 0.0
    for side in ("before", "after"):
        errs = normalized_errors(three[side], two[side], REAL_OUTPUTS)
        worst = max(worst, max(errs.values()))
        bad = {k: f"{v:.2e}" for k, v in errs.items() if not v <= SAME_TOL}
        assert not bad, f"{name}, {side}: FMI 3.0 vs FMI 2.0 above {SAME_TOL:g} of the peak: {bad}"
        for b in BOOLEANS:
            diff = np.nonzero(three[side][b] != two[side][b])[0]
            assert diff.size == 0, f"{name}, {side}: {b} differs at t = {times[diff][:5]}"
    print(f"{name}: max |FMI 3.0 - FMI 2.0| / peak = {worst:.1e}")
    if params.get("contact") == 2:
        # the run is unilateral: some support leaves the ground
        assert not np.all(two["before"]["contact_f"] & two["before"]["contact_rl"]), name


def test_fmpy_input_derivatives_in_fmi2_equal_zdot_in_fmi3(fmu_dir, fmu3_dir, slaves,
                                                          monkeypatch):
    """Ramps given as an fmpy input table: FMI 2.0 through simulate_fmu(set_input_derivatives=
    True) (fmi2SetRealInputDerivatives with the slope of fmpy's interpolation), FMI 3.0 through
    an FMU3Slave loop setting at each communication point fmpy's own interpolation
    (fmpy.simulation.Input.interpolate) as z_* and its slope as zdot_*: the same run to 1e-12
    of each output's peak. Knots off the communication points make a kink inside a step."""
    from fmpy.simulation import Input

    _fix_fmpy_derivative_buffer(monkeypatch)
    names = ["z_rl", "z_fl"]
    table = np.array([(0.0, 0.0, 0.0), (0.3, 0.003, -0.002), (0.8037, 0.008, 0.004),
                      (2.0, 0.008, 0.001)],
                     dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    case = dict(THESIS_IC, coupling=2)
    res = simulate_fmu(fmu_dir, start_values=case, stop_time=2.0, output_interval=0.01,
                       input=table, output=REAL_OUTPUTS, set_input_derivatives=True)
    two = as_dict(res)
    times = two["time"]
    knots = np.stack([table[n] for n in names])
    values, slopes = np.zeros((len(times), 7)), np.zeros((len(times), 7))
    for k, tk in enumerate(times):
        v, d = Input.interpolate(time=tk, t=table["time"], table=knots, after_event=True)
        for j, n in enumerate(names):
            values[k, ref.INPUTS.index(n)] = v[j]
            slopes[k, ref.INPUTS.index(n)] = d[j]
    assert np.ptp(slopes[:, ref.I_ZFL]) > 0.01, "the slopes change over the run"
    three = drive(slaves(Slave3, fmu3_dir), case, times, values, slopes, booleans=False)
    errs = normalized_errors(three["before"], two, REAL_OUTPUTS)
    print(f"fmpy input derivatives (FMI 2.0) vs zdot_* (FMI 3.0): max |diff| / peak = "
          f"{max(errs.values()):.1e}")
    bad = {k: f"{v:.2e}" for k, v in errs.items() if not v <= SAME_TOL}
    assert not bad, f"FMI 3.0 (zdot_*) vs FMI 2.0 (input derivatives) above {SAME_TOL:g}: {bad}"


# ----------------------------------------------------------------------------------------------
# 5. the switches are Enumerations (fmi3SetInt64)
# ----------------------------------------------------------------------------------------------
def test_enumerations_set_by_simulate_fmu_take_effect(fmu3_dir):
    """coupling and contact as simulate_fmu start values: fmpy sets FMI 3.0 Enumerations with
    fmi3SetInt64.  A Mars drop with a roll and pitch offset under each admitted pair (1, 1: the
    thesis's model; 2, 1; 2, 2: the defaults) matches its reference and neither of the other
    two; (1, 2) is refused (test_validity.py)."""
    md = description(fmu3_dir)
    by_name = {v.name: v for v in md.modelVariables}
    for name in ("coupling", "contact", "front_mount", "solver"):
        assert by_name[name].type == "Enumeration" and by_name[name].declaredType is not None
    ic = {"y_0": 0.05, "theta_x_0": 0.02, "theta_z_0": 0.03}
    q0 = (ic["y_0"], ic["theta_x_0"], ic["theta_z_0"])
    runs, wants = {}, {}
    for coupling, contact in ((1, 1), (2, 1), (2, 2)):
        start = dict(ic, coupling=coupling, contact=contact, g=MARS_G)
        res = simulate_fmu(fmu3_dir, start_values=start, stop_time=1.0, output_interval=0.01,
                           output=STATES + FLAGS + ["coupling", "contact"])
        got = as_dict(res)
        assert np.all(got["coupling"] == coupling) and np.all(got["contact"] == contact)
        times = got["time"]
        p = ref.default_params(g=MARS_G, coupling={1: "thesis", 2: "full"}[coupling])
        law = {1: "bilateral", 2: "unilateral"}[contact]
        want = ref.simulate_contact(p, times, np.zeros((len(times), 7)), q0=q0,
                                    contact=law).before
        errs = normalized_errors(got, want, STATES)
        print(f"coupling = {coupling}, contact = {contact}: max |fmu - ref| / peak = "
              f"{max(errs.values()):.1e}")
        assert_matches(got, want, STATES, CONTACT_TOL, f"FMI 3.0 coupling = {coupling}, "
                       f"contact = {contact}")
        for f in FLAGS:
            assert np.array_equal(got[f], want[f]), (coupling, contact, f)
        runs[coupling, contact], wants[coupling, contact] = got, want
    assert not np.all(runs[2, 2]["contact_f"]), "no support left the ground"
    for key, got in runs.items():
        for other, want in wants.items():
            if other != key:
                diff = max(normalized_errors(got, want, ["theta_x", "theta_z"]).values())
                print(f"  {key} against the {other} reference: {diff:.1e} of the peak")
                assert diff > 1e-3, f"the {key} run is also the {other} one ({diff:.1e})"


# ----------------------------------------------------------------------------------------------
# 6. early return at a contact switch
# ----------------------------------------------------------------------------------------------
def _drop_reference(law):
    """The drop from 5 cm at 1 ms communication points (for the peaks) through 1 s."""
    times = ref.communication_times(1.0, 0.001)
    return ref.simulate_contact(ref.default_params(g=MARS_G), times,
                                np.zeros((len(times), 7)), q0=(0.05, 0.0, 0.0), contact=law)


def _states_against(s, run, label):
    got = dict(zip(REAL_OUTPUTS, s.get()))
    errs = {n: abs(got[n] - run.before[n][-1]) / float(np.max(np.abs(run.before[n])))
            for n in STATES}
    print(label, {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= CONTACT_TOL, (
        f"{label}: states at 1 s off the reference by {errs} of their peaks: y = {got['y']!r} m "
        f"(reference {run.before['y'][-1]!r} m)")


# s: the switch time against the reference's event location (solve_ivp, rtol 1e-12), as
# test_contact_vs_scipy.py's; the FMU locates switches to 1e-13 s, reached to about 1.5e-13 s.
EARLY_TOL = 1e-9


def test_early_return_at_each_contact_switch(slaves, fmu3_dir):
    """Mars drop from 5 cm, unilateral, stepped 1 s at a time with eventModeUsed and
    earlyReturnAllowed: fmi3DoStep returns early (earlyReturn, eventHandlingNeeded,
    lastSuccessfulTime < the step's end) at each contact switch; after Event Mode
    (fmi3UpdateDiscreteStates) and Step Mode the master continues from lastSuccessfulTime.
    Each return is at a switch the reference (solve_ivp event location, rtol 1e-12) locates,
    to EARLY_TOL, with the reference's contact state after it; at 1 s the states are the
    reference's."""
    q0 = (0.05, 0.0, 0.0)
    s = slaves(Slave3, fmu3_dir, event_mode=True, early_return=True)
    s.initialize(params={"contact": 2, "g": MARS_G, "y_0": q0[0]})
    assert not np.any(s.get_bools(FLAGS)), "dropped from 5 cm, every support is in the air"
    t_end = 1.0
    run = ref.simulate_contact(ref.default_params(g=MARS_G), [0.0, t_end], np.zeros((2, 7)),
                               q0=q0)
    history = run.history()[1:]  # (t, contact state from t on) at each reference switch
    assert len(history) >= 10, run.describe()
    returns = []
    while s.t < t_end:
        t_from = s.t
        event, early, last = s.do_step(t_end - t_from)
        if not early:
            assert not event and s.t == t_end
            break
        assert event and t_from < last < t_end, (t_from, last)
        s.fmu.enterEventMode()
        assert not s.update_discrete_states()
        s.fmu.enterStepMode()
        returns.append((last, tuple(s.get_bools(FLAGS))))
        assert len(returns) <= 4 * len(history), "early returns without progress"
    # the returns at which the contact state changed, against the reference's switches
    previous, changes = (False, False, False), []
    for t, on in returns:
        if on != previous:
            changes.append((t, on))
        previous = on
    got_t = np.array([t for t, _ in changes])
    want_t = np.array([t for t, _ in history])
    print(f"early returns: {len(returns)}, of which {len(changes)} change the contact state; "
          f"reference switches: {len(history)}")
    assert len(changes) == len(history), (
        f"contact changes at {got_t}, the reference's switches at {want_t}:\n{run.describe()}")
    dt = np.abs(got_t - want_t)
    print(f"max |t_return - t_switch| = {dt.max():.1e} s")
    assert dt.max() <= EARLY_TOL, f"switch times off by up to {dt.max():.2e} s: {dt}"
    for (t, on), (_, want_on) in zip(changes, history):
        assert on == want_on, f"contact state after the return at {t}: {on}, reference {want_on}"
    _states_against(s, _drop_reference("unilateral"), "unilateral drop, early returns")
    # an early return only where the contact state changes: the first at the first switch
    idle = [t for t, _ in returns if t not in set(got_t)]
    assert not idle, (f"{len(idle)} early returns without a change of the contact state, at "
                      f"t = {idle} (the first return at {returns[0][0]!r} s, the first switch "
                      f"at {want_t[0]!r} s)")



def test_no_early_return_without_a_contact_switch(slaves, fmu3_dir):
    """Bilateral (no contact switches) with earlyReturnAllowed: the 1 s step is never cut
    short, and ends on the reference."""
    s = slaves(Slave3, fmu3_dir, event_mode=True, early_return=True)
    s.initialize(params={"contact": 1, "g": MARS_G, "y_0": 0.05})
    event, early, last = s.do_step(1.0)
    assert not early and not event and s.t == 1.0, (event, early, last)
    _states_against(s, _drop_reference("bilateral"), "bilateral drop, one 1 s step")


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_one_long_step_through_many_contact_switches(slaves, fmu_dir, fmu3_dir, version):
    """The unilateral drop over one 1 s communication step without early return: the step
    runs through the reference's contact switches (the supports bounce several times) and
    ends on the reference, as 0.5 s steps do."""
    run = _drop_reference("unilateral")
    assert len(run.switches) >= 10, run.describe()
    s = (slaves(Slave3, fmu3_dir, event_mode=True) if version == "fmi3"
         else slaves(Slave2, fmu_dir))
    s.initialize(params={"contact": 2, "g": MARS_G, "y_0": 0.05})
    s.step_to(1.0)
    _states_against(s, run, f"{version}: unilateral drop, one 1 s step")


def test_me_unilateral_contact_events_match_the_reference(fmu3_dir):
    """FMU3Model under fmpy's CVode with the contact law's state events (the six event
    indicators, FMI 3.0 variables): the FMI 2.0 test of test_model_exchange.py on the FMI 3.0
    archive, at its tolerance (1e-6 of the peak, flags equal away from the switches)."""
    me2.test_unilateral_contact_events_match_the_reference(fmu3_dir)
