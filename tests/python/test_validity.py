"""Physical by default, never silently wrong (model.md sections 7 and 8), through fmpy.

  * The rough road on which the thesis's coupling with a wheel off the ground climbed without
    bound (a class E random road, both tracks, at 3 m/s on Mars: to 1e70 m in 20 s) stays
    bounded for 20 s with the rover's defaults (full coupling, unilateral contact) in FMI 2.0
    and FMI 3.0 co-simulation (Terrain -> rover, z_* and zdot_* connected, 1 ms steps) and in
    model exchange (fmpy's CVode on the rover, the terrain's model exchange evaluated inside the
    right-hand side), and its first seconds are reference.py's.
  * coupling = 1 (thesis) with contact = 2 (unilateral), h = 20 m (the all-contact system tips
    over) and m_r = 1e-300 (its ratios overflow) are refused at fmi2ExitInitializationMode /
    fmi3ExitInitializationMode, never at the first step, with fmi2Error / fmi3Error whether
    logging is on or off, and a logged message that names the cause (and, for the coupling,
    what to set); reference.py refuses the same sets.
  * The first time |theta_x| or |theta_z| exceeds 0.2 rad the step returns a warning and logs,
    once, the time, the angle and its value; the results go on.
  * A flight with every support off is the closed form: y = y_0 + v t - g t^2/2, the angles
    theta_0 + omega t, up to the first touchdown (computed from the same closed form).
"""

import math
import re
import sys
from ctypes import byref
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "examples"))
import reference as ref  # noqa: E402
import rover_cosim as rc  # noqa: E402
from test_model_exchange import own_cvode_master  # noqa: E402
from test_system_fmi3 import run_pair3  # noqa: E402

MARS_G = 3.72076
LOADS = ["N_rl", "N_rr", "N_fl", "N_fr"]
ANGLES = ["theta_x", "theta_z"]
FLAGS = ["contact_rl", "contact_rr", "contact_f", "lift_off"]
STATUS_OK, STATUS_WARNING, STATUS_ERROR = 0, 1, 3  # fmi2Status and fmi3Status alike
NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


# ----------------------------------------------------------------------------------------------
# Drivers that keep the log: FMU2Slave and FMU3Slave instantiated with a logger callback
# ----------------------------------------------------------------------------------------------
class Logged:
    """One instance of the rover (FMI 2.0 or 3.0 co-simulation) whose log messages are kept as
    (status, category, message); the raw fmi2DoStep / fmi3DoStep status is returned by step."""

    def __init__(self, fmu_dir, version, logging_on=True, name="rover"):
        from fmpy import read_model_description

        self.version = version
        self.log = []
        md = read_model_description(fmu_dir)
        self.vars = {v.name: v for v in md.modelVariables}
        if version == "fmi2":
            from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE,
                                   fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                                   fmi2CallbackLoggerTYPE, free)
            from fmpy.logging import addLoggerProxy

            def logger(env, instance, status, category, message):
                self.log.append((int(status), category.decode(), message.decode()))

            cb = fmi2CallbackFunctions()
            cb.logger = fmi2CallbackLoggerTYPE(logger)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            addLoggerProxy(byref(cb))  # formats the variadic message for Python
            self._keep = (logger, cb)
            self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmu_dir, instanceName=name,
                                 modelIdentifier=md.coSimulation.modelIdentifier)
            self.fmu.instantiate(callbacks=cb, loggingOn=logging_on)
        else:
            from fmpy.fmi3 import FMU3Slave

            def logger(env, status, category, message):
                self.log.append((int(status), category.decode(), message.decode()))

            self._keep = logger
            self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=fmu_dir, instanceName=name,
                                 modelIdentifier=md.coSimulation.modelIdentifier)
            self.fmu.instantiate(loggingOn=logging_on, logMessage=logger)
        self.t = 0.0

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            if v.type in ("Integer", "Enumeration", "Int64"):
                if self.version == "fmi2":
                    self.fmu.setInteger([v.valueReference], [int(value)])
                else:
                    self.fmu.setInt64([v.valueReference], [int(value)])
            elif self.version == "fmi2":
                self.fmu.setReal([v.valueReference], [float(value)])
            else:
                self.fmu.setFloat64([v.valueReference], [float(value)])

    def enter_initialization(self, params):
        if self.version == "fmi2":
            self.fmu.setupExperiment(startTime=0.0)
            self.set(**params)
            self.fmu.enterInitializationMode()
        else:
            self.set(**params)
            self.fmu.enterInitializationMode(startTime=0.0)

    def initialize(self, params):
        self.enter_initialization(params)
        self.fmu.exitInitializationMode()

    def step(self, h):
        """One step from self.t; returns its status (an error raises)."""
        if self.version == "fmi2":
            status = self.fmu.fmi2DoStep(self.fmu.component, self.t, h, 1)
        else:
            from fmpy.fmi3 import fmi3Boolean, fmi3Float64

            flags = [fmi3Boolean() for _ in range(3)]
            last = fmi3Float64()
            status = self.fmu.fmi3DoStep(self.fmu.component, self.t, h, fmi3Boolean(True),
                                         *(byref(f) for f in flags), byref(last))
            assert not any(f.value for f in flags), "event, termination or early return"
        self.t += h
        return int(status)

    def get(self, names):
        if self.version == "fmi2":
            return np.array(self.fmu.getReal(self.vr(names)), float)
        return np.array(self.fmu.getFloat64(self.vr(names)), float)

    def get_bools(self, names):
        return np.array(self.fmu.getBoolean(self.vr(names)), bool)

    def free(self):
        try:
            self.fmu.terminate()
        except Exception:  # an instance in the Error state may refuse to terminate
            pass
        self.fmu.freeInstance()

    def messages(self, status):
        return [m for s, _, m in self.log if s == status]


@pytest.fixture
def logged(fmu_dir, fmu3_dir):
    made = []

    def new(version, logging_on=True):
        s = Logged(fmu_dir if version == "fmi2" else fmu3_dir, version, logging_on)
        made.append(s)
        return s

    yield new
    for s in made:
        s.free()


# ----------------------------------------------------------------------------------------------
# (a) the rough road stays bounded
# ----------------------------------------------------------------------------------------------
ROUGH_TERRAIN = {"profile": 5, "road_class": 5, "seed": 1, "tracks": 1, "speed": 3.0}
ROUGH_ROVER = {"g": MARS_G}  # the defaults: coupling = 2 (full), contact = 2 (unilateral)
ROUGH_T_END, ROUGH_H = 20.0, 0.001
ROUGH_OUTPUTS = ["y"] + ANGLES + LOADS
# The bounds.  On this road the rover bounces: found, a support off the ground 89 % of the time,
# |y| up to 0.175 m (the ground itself spans 0.18 m), roll up to 0.26 rad (past the small-angle
# limit, which the FMU reports), pitch 0.16 rad, and the same to 2e-10 as reference.py over the
# first 6 s; so |y| < 0.1 m and angles < 0.1 rad (what the bilateral law gives: 0.08 m, 0.08
# rad, with loads down to -204 N) do not hold, and the bounds are the model's own range.  The
# thesis's coupling under the same law reached 1e70 m.
Y_BOUND, ANGLE_BOUND = 0.3, 0.5  # m, rad


def assert_bounded(run, label):
    """|y| < Y_BOUND, |theta_x|, |theta_z| < ANGLE_BOUND, every load >= 0, all finite; and the
    road is rough enough to lift the supports (the run is not bounded trivially)."""
    for n in ROUGH_OUTPUTS:
        assert np.all(np.isfinite(run[n])), f"{label}: {n} not finite"
    peak = np.max(np.abs(run["y"]))
    assert peak < Y_BOUND, f"{label}: max |y| = {peak:.3g} m"
    for n in ANGLES:
        peak = np.max(np.abs(run[n]))
        assert peak < ANGLE_BOUND, f"{label}: max |{n}| = {peak:.3g} rad"
    for n in LOADS:
        assert np.min(run[n]) >= 0.0, f"{label}: {n} below zero: {np.min(run[n])!r}"
    off = np.asarray(run["lift_off"], bool)
    assert off.any() and not off.all(), f"{label}: lift_off {off.sum()} of {off.size} samples"
    print(f"{label}: max |y| {np.max(np.abs(run['y'])):.4f} m, max |theta_x| "
          f"{np.max(np.abs(run['theta_x'])):.4f} rad, max |theta_z| "
          f"{np.max(np.abs(run['theta_z'])):.4f} rad, a support off in {off.mean():.1%} of "
          f"the samples")


def test_rough_mars_road_stays_bounded_fmi2(fmu_path, terrain_fmu_path):
    run = rc.run_pair(fmu_path, terrain_fmu_path, rover=ROUGH_ROVER, terrain=ROUGH_TERRAIN,
                      t_end=ROUGH_T_END, h=ROUGH_H, outputs=ROUGH_OUTPUTS, booleans=FLAGS,
                      derivatives="zdot")
    assert len(run["t"]) == round(ROUGH_T_END / ROUGH_H) + 1
    assert np.ptp(run["z_fl"]) > 0.05, "not a rough road"
    assert_bounded(run, "FMI 2.0 CS")


def test_rough_mars_road_is_the_reference_for_its_first_seconds(terrain_fmu_path, fmu_path):
    """The first 3 s of the rough road (a few tens of switches) against reference.py driven by
    the terrain's own samples and ground rates (a first-order hold), at 1e-7 of each peak."""
    t_end = 3.0
    n = round(t_end / ROUGH_H)
    terrain = rc.Slave(terrain_fmu_path, "terrain")
    values, slopes = np.zeros((n + 1, 7)), np.zeros((n + 1, 7))
    try:
        terrain.initialize(params=ROUGH_TERRAIN, stop_time=t_end)
        for k in range(n + 1):
            if k > 0:
                terrain.do_step((k - 1) * ROUGH_H, ROUGH_H)
            values[k, :4] = terrain.get(list(rc.WHEELS))
            slopes[k, :4] = terrain.get(list(rc.RATES))
    finally:
        terrain.free()
    names = ROUGH_OUTPUTS + ["y_dot", "theta_x_dot", "theta_z_dot"]
    run = rc.run_pair(fmu_path, terrain_fmu_path, rover=ROUGH_ROVER, terrain=ROUGH_TERRAIN,
                      t_end=t_end, h=ROUGH_H, outputs=names, booleans=FLAGS, derivatives="zdot")
    assert np.array_equal(run["z_fl"], values[:, ref.I_ZFL])
    want = ref.simulate_contact(ref.default_params(g=MARS_G), np.arange(n + 1) * ROUGH_H, values,
                                slopes)
    assert len(want.switches) >= 20, want.describe()
    for name in names:
        peak = float(np.max(np.abs(want.after[name])))
        err = float(np.max(np.abs(run[name] - want.after[name]))) / peak
        assert err <= 1e-7, f"{name}: max |fmu - ref| / peak = {err:.2e}"
    # the flags, away from the reference's switches (a switch within rounding of a
    # communication point may fall on either side of it)
    times = np.arange(n + 1) * ROUGH_H
    near = np.zeros(n + 1, bool)
    for t_s, _, _ in want.switches:
        near |= np.abs(times - t_s) <= 1e-9
    for flag in ("contact_rl", "contact_rr", "contact_f"):
        differ = np.nonzero((run[flag] != want.after[flag]) & ~near)[0]
        assert differ.size == 0, f"{flag} differs at t = {times[differ[:5]]}"


def test_rough_mars_road_stays_bounded_fmi3(fmu3_dir, terrain_fmu3_dir):
    n = round(ROUGH_T_END / ROUGH_H)
    run = run_pair3(fmu3_dir, terrain_fmu3_dir, ROUGH_ROVER, ROUGH_TERRAIN, n, ROUGH_H,
                    ROUGH_OUTPUTS, FLAGS, "after")
    assert np.ptp(run["z_fl"]) > 0.05, "not a rough road"
    assert_bounded(run, "FMI 3.0 CS")


def test_rough_mars_road_stays_bounded_model_exchange(fmu_path, terrain_fmu_path):
    """The rover under fmpy's CVode (its contact switches as state events), the ground and its
    rates read from the terrain's model exchange at every time CVode evaluates."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model

    md = read_model_description(terrain_fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    terrain = FMU2Model(guid=md.guid, unzipDirectory=extract(terrain_fmu_path),
                        modelIdentifier=md.modelExchange.modelIdentifier, instanceName="terrain")
    terrain.instantiate()
    try:
        terrain.setupExperiment(startTime=0.0)
        terrain.enterInitializationMode()
        for name, value in ROUGH_TERRAIN.items():
            if isinstance(value, int):
                terrain.setInteger([vr[name]], [value])
            else:
                terrain.setReal([vr[name]], [float(value)])
        terrain.exitInitializationMode()
        while terrain.newDiscreteStates()[0]:
            pass
        terrain.enterContinuousTimeMode()
        ground = [vr[n] for n in rc.WHEELS + rc.RATES]

        def u_of_t(t):
            terrain.setTime(t)
            return terrain.getReal(ground)

        t_out = np.arange(1, round(ROUGH_T_END / 0.01) + 1) * 0.01
        got = own_cvode_master(fmu_path, ROUGH_ROVER, list(rc.WHEELS + rc.RATES), u_of_t, t_out,
                               ROUGH_OUTPUTS + FLAGS, rtol=1e-8)
    finally:
        terrain.terminate()
        terrain.freeInstance()
    assert got["events"] > 10, got["events"]
    assert_bounded(got, "model exchange")


# ----------------------------------------------------------------------------------------------
# (b), (c) refused at initialisation
# ----------------------------------------------------------------------------------------------
REFUSED = {
    # the thesis's coupling with the unilateral law: the message names coupling and says what
    # to set (coupling = 2, or contact = 1 for the thesis's own model)
    "thesis_coupling_unilateral": ({"coupling": 1, "contact": 2},
                                   [r"\bcoupling\b", r"\bcontact\b",
                                    r"\bset\b[^.;]*\bcoupling\s*=\s*2"]),
    # the rover tips over: the destabilising m_r g h above the roll and pitch stiffness
    "h_20": ({"h": 20.0}, [r"\bh\b", r"tip"]),
    # the ratios of the springs and dampers to the mass overflow
    "m_r_1e-300": ({"m_r": 1e-300}, [r"\bm_r\b"]),
}
REF_SETS = {"thesis_coupling_unilateral": None, "h_20": {"h": 20.0}, "m_r_1e-300": {"m_r": 1e-300}}


@pytest.mark.parametrize("logging_on", [True, False], ids=["logging_on", "logging_off"])
@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("name", list(REFUSED))
def test_refused_at_initialisation(logged, name, version, logging_on):
    params, patterns = REFUSED[name]
    from fmpy.fmi1 import FMICallException

    s = logged(version, logging_on)
    s.enter_initialization(params)
    with pytest.raises(FMICallException) as exc:
        s.fmu.exitInitializationMode()
    assert exc.value.status == STATUS_ERROR, exc.value
    assert exc.value.function == f"{version}ExitInitializationMode", exc.value.function
    # the instance stays refused: no step
    with pytest.raises(FMICallException):
        s.step(0.001)
    if logging_on:
        errors = s.messages(STATUS_ERROR)
        found = [m for m in errors if all(re.search(p, m) for p in patterns)]
        assert found, (f"{name}: no error message matching {patterns}; the log: {s.log}")
        print(f"{name} ({version}): {found[0]}")


def test_the_reference_refuses_the_same_sets():
    with pytest.raises(ValueError, match="coupling"):
        ref.simulate_contact(ref.thesis_params(g=MARS_G), [0.0, 0.1], np.zeros((2, 7)))
    for name, over in REF_SETS.items():
        if over is not None:
            with pytest.raises(ValueError):
                ref.check_valid(ref.default_params(**over))


VALID = {
    "defaults": {},
    "thesis_model": {"coupling": 1, "contact": 1},
    "full_bilateral": {"coupling": 2, "contact": 1},
    "mars": {"g": MARS_G},
    "h_1_m": {"h": 1.0},  # high but still stable (k_r (l_1^2 + l_2^2) > m_r g h)
}


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("name", list(VALID))
def test_valid_sets_initialise_and_step_without_a_message(logged, name, version):
    """The control: admitted sets initialise and step with fmi2OK, logging nothing above OK
    (logging on)."""
    params = VALID[name]
    ref.check_valid(ref.default_params(**{k: v for k, v in params.items()
                                          if k not in ("coupling", "contact")}))
    s = logged(version)
    s.initialize(params)
    statuses = {s.step(0.01) for _ in range(100)}
    assert statuses == {STATUS_OK}, statuses
    loud = [(st, m) for st, _, m in s.log if st != STATUS_OK]
    assert not loud, loud


# ----------------------------------------------------------------------------------------------
# (e) the flight with every support off, and (d) the small-angle warning
# ----------------------------------------------------------------------------------------------
def flight(q0, qd0, t, g=MARS_G):
    """The closed form of a flight: (y, theta_x, theta_z) and their rates at times t."""
    t = np.asarray(t, float)
    y = q0[0] + qd0[0] * t - 0.5 * g * t * t
    return {"y": y, "theta_x": q0[1] + qd0[1] * t, "theta_z": q0[2] + qd0[2] * t,
            "y_dot": qd0[0] - g * t, "theta_x_dot": np.full_like(t, qd0[1]),
            "theta_z_dot": np.full_like(t, qd0[2])}


def first_touchdown(q0, qd0, p):
    """The first time a support's compression p_s = W_s/k_s - d_s reaches zero on the closed
    form (d_s = P_s . q, P_s its generalized-force vector): a root of a quadratic in t."""
    sc = ref.support_constants(p)
    P = {"rl": (1.0, p["l_2"], -p["a"]), "rr": (1.0, -p["l_1"], -p["a"]), "f": (1.0, 0.0, p["b"])}
    times = []
    for s, (k_s, _, W_s) in sc.items():
        # (plain floats and the quadratic formula: no LAPACK, whose last bits vary by kernel)
        d0 = sum(float(a) * float(b) for a, b in zip(P[s], q0))
        d1 = sum(float(a) * float(b) for a, b in zip(P[s], qd0))
        # (g/2) t^2 - d1 t + (W_s/k_s - d0) = 0, the support above its free height at t = 0
        qa, qb, qc = 0.5 * p["g"], -d1, W_s / k_s - d0
        assert qc < 0.0, f"{s} not in the air at the start"
        times.append((-qb + math.sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa))
    return min(times)


FLIGHT_Q0 = (0.2, 0.01, -0.005)
FLIGHT_QD0 = (0.1, 0.05, -0.04)
FLIGHT_NAMES = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot", "y_ddot",
                "theta_x_ddot", "theta_z_ddot"] + LOADS


def _start(q0, qd0, g=MARS_G):
    names = ("y_0", "theta_x_0", "theta_z_0", "y_dot_0", "theta_x_dot_0", "theta_z_dot_0")
    return dict(zip(names, tuple(q0) + tuple(qd0)), g=g)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_flight_with_every_support_off_is_the_closed_form(logged, version):
    """Released 0.2 m up with small rates (defaults: unilateral, full coupling): no reaction and
    no reaction moment until the first touchdown, so y falls at g and the angles turn at their
    initial rates, to rounding; the reference's first switch is the closed form's touchdown."""
    p = ref.default_params(g=MARS_G)
    t_td = first_touchdown(FLIGHT_Q0, FLIGHT_QD0, p)
    run = ref.simulate_contact(p, [0.0, 0.5], np.zeros((2, 7)), q0=FLIGHT_Q0, qd0=FLIGHT_QD0)
    assert run.initial_contact == ref.ALL_OFF
    assert abs(run.switches[0][0] - t_td) <= 1e-9, (run.switches[0], t_td)
    assert 0.2 < t_td < 0.5, t_td
    h = 0.001
    s = logged(version)
    s.initialize(_start(FLIGHT_Q0, FLIGHT_QD0))
    rows, times = [s.get(FLIGHT_NAMES)], [0.0]
    flags = [s.get_bools(FLAGS)]
    k = 0
    while (k + 1) * h < t_td:
        assert s.step(h) == STATUS_OK
        k += 1
        times.append(k * h)
        rows.append(s.get(FLIGHT_NAMES))
        flags.append(s.get_bools(FLAGS))
    got = dict(zip(FLIGHT_NAMES, np.array(rows).T))
    want = flight(FLIGHT_Q0, FLIGHT_QD0, times)
    errs = {}
    for n, w in want.items():
        errs[n] = float(np.max(np.abs(got[n] - w)) / np.max(np.abs(w)))
    print(f"{version}: flight of {t_td:.4f} s, max |fmu - closed form| / peak: "
          + ", ".join(f"{n} {e:.1e}" for n, e in errs.items()))
    assert max(errs.values()) <= 1e-13, errs
    assert np.max(np.abs(got["y_ddot"] + MARS_G)) <= 1e-13 * MARS_G
    for n in ("theta_x_ddot", "theta_z_ddot"):
        assert np.max(np.abs(got[n])) <= 1e-13, (n, np.max(np.abs(got[n])))
    for n in LOADS:
        assert np.all(got[n] == 0.0), n
    flags = np.array(flags)
    assert not flags[:, :3].any() and flags[:, 3].all(), "every support off, lift_off true"


SMALL_ANGLE = 0.2  # rad


@pytest.mark.parametrize("logging_on", [True, False], ids=["logging_on", "logging_off"])
@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("angle", ANGLES)
def test_the_small_angle_warning(logged, angle, version, logging_on):
    """A flight 0.5 m up turning at 1.9 rad/s about one axis: the angle passes 0.2 rad at
    t* = 0.2/1.9 s, inside the step [0.105, 0.106] s.  That step returns a warning, the others
    OK (whether logging is on or off); once, a warning names the angle, the time (within that
    step) and the value (above 0.2 rad, at most the angle at the step's end); the results go on
    (the closed form of the flight through 0.2 s)."""
    omega, h, t_end = 1.9, 0.001, 0.2
    rates = (0.0, omega, 0.0) if angle == "theta_x" else (0.0, 0.0, omega)
    q0 = (0.5, 0.0, 0.0)
    p = ref.default_params(g=MARS_G)
    assert first_touchdown(q0, rates, p) > t_end  # all of it in the air
    t_star = SMALL_ANGLE / omega
    k_star = math.floor(t_star / h)
    assert k_star * h + 1e-4 < t_star < (k_star + 1) * h - 1e-4
    s = logged(version, logging_on)
    s.initialize(_start(q0, rates))
    statuses, rows = [], [s.get(FLIGHT_NAMES[:6])]
    for _ in range(round(t_end / h)):
        statuses.append(s.step(h))
        rows.append(s.get(FLIGHT_NAMES[:6]))
    warned = [k for k, st in enumerate(statuses) if st != STATUS_OK]
    assert warned == [k_star], f"non-OK steps {warned} ({[statuses[k] for k in warned]})"
    assert statuses[k_star] == STATUS_WARNING
    # the results go on: the flight's closed form through the warning
    got = dict(zip(FLIGHT_NAMES[:6], np.array(rows).T))
    want = flight(q0, rates, np.arange(len(rows)) * h)
    for n, w in want.items():
        assert np.max(np.abs(got[n] - w)) <= 1e-13 * max(np.max(np.abs(w)), 1.0), n
    if not logging_on:
        return
    warnings = s.messages(STATUS_WARNING)
    assert len(warnings) == 1, f"warnings logged: {warnings}"
    message = warnings[0]
    print(f"{version}, {angle}: {message!r}")
    other = "theta_z" if angle == "theta_x" else "theta_x"
    assert re.search(rf"\b{angle}\b", message) and not re.search(rf"\b{other}\b", message), message
    numbers = [float(x) for x in NUMBER.findall(message)]
    t0, t1 = k_star * h, (k_star + 1) * h
    assert any(t0 - 1e-12 <= x <= t1 + 1e-12 for x in numbers), (
        f"no time in [{t0}, {t1}] s in {message!r}")
    assert any(SMALL_ANGLE < x <= omega * t1 + 1e-12 for x in numbers), (
        f"no value in (0.2, {omega * t1}] rad in {message!r}")
