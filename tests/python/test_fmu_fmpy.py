"""The built MarsRover.fmu through fmpy (FMI 2.0 co-simulation) against reference.py.

reference.py is the independent numpy/scipy model of the documented physics (docs/rover.md); these tests check that
the FMU honours its interface (docs/variables.md: names, units, causalities, capabilities) and the
co-simulation semantics of docs/rover.md (inputs between communication points), through fmpy's simulate_fmu and through its
low-level FMU2Slave API.

How a master's calls map onto reference.py (docs/rover.md): the inputs a master sets at the
communication points t_k are the pieces of `ref.sampled_input` (held, or linear with their
derivatives); a change at t_k is an ideal step (the dampers' impulse makes the velocities jump).
Outputs read at t_k *after* the master set the new inputs are the values after the jump; fmpy's
recorder samples right after fmi2DoStep, *before* the inputs of t_k are applied, so it sees the
values before the jump (with the previous piece's input extrapolated to t_k).

Notes on fmpy 0.3.32 (the pinned version):
  * simulate_fmu(..., set_input_derivatives=True) fails as shipped: Input allocates its derivative
    buffer as `(fmi2Real * 9)()`, and assigning a vector of another length raises ValueError, so
    it only works with exactly nine continuous Real inputs. The test of that path resizes the
    buffer (and nothing else); the ramp and first-order-hold cases also drive FMU2Slave directly.
  * Input.apply interpolates continuous signals linearly and sets only their values (held over
    the step); tunable parameters in the signal are set like discrete inputs.

The FMU's defaults are the full coupling and unilateral contact (since 2026-12-24);
reference_run is the bilateral model, so every case compared with it sets coupling and
contact = bilateral explicitly (THESIS, the thesis's model: coupling = 1, contact = 1; or
FULL_BILATERAL), and reference_run refuses a case that does not.

Tolerances are requirements; do not loosen them to make a run pass.
"""

import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Error
from fmpy.validation import validate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

HERE = Path(__file__).resolve().parent
CHILD = HERE / "fmu_restore_child.py"

FT, IN, LBF, SLUG = ref.FT, ref.IN, ref.LBF, ref.SLUG
K_DEFAULT = 4348.983075287496
C_DEFAULT = 29.187805874412724

# the thesis run (Figures 14, 15): y = 0.041 ft, theta_x = 0.016 rad, theta_z = 0.0293 rad
THESIS_IC = {"y_0": 0.041 * FT, "theta_x_0": 0.016, "theta_z_0": 0.0293}
COMPLIANT = {"front_mount": "compliant", "k_2": 2.0e4, "c_2": 200.0}
# The thesis's model, set explicitly as start values (coupling = 1, contact = 1): the FMU's
# defaults are coupling = full and contact = unilateral since 2026-12-24.  Its answers for
# this model are those of before, bit for bit, so the tests comparing with it keep theirs.
THESIS = {"coupling": "thesis", "contact": "bilateral"}
# The bilateral law with the consistent geometry (reference_run's model, coupling = full).
FULL_BILATERAL = {"coupling": "full", "contact": "bilateral"}
# The thesis's release run (Figures 14, 15) under the thesis's model.
THESIS_RUN = dict(THESIS, **THESIS_IC)

ENUMS = {
    "front_mount": {"pinned": 1, "compliant": 2},
    "coupling": {"thesis": 1, "full": 2},
    "solver": {"exact": 1, "euler": 2},
    "contact": {"bilateral": 1, "unilateral": 2},
}
REF_PARAMS = {"m_r", "I_xx", "I_zz", "a", "b", "l_1", "l_2", "h", "g", "k_r", "k_f", "c_r", "c_f",
              "k_2", "c_2", "coupling", "front_mount"}
INITIAL_NAMES = ("y_0", "theta_x_0", "theta_z_0", "y_dot_0", "theta_x_dot_0", "theta_z_dot_0")

STATES = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot"]
REAL_OUTPUTS = list(ref.OUTPUTS)
INPUTS = list(ref.INPUTS)
MODAL = ["f_1", "f_2", "f_3", "zeta_1", "zeta_2", "zeta_3"]

# ----------------------------------------------------------------------------------------------
# The contract (the interface, docs/variables.md)
# ----------------------------------------------------------------------------------------------
PARAMETERS = {  # name: (unit, variability)
    "m_r": ("kg", "fixed"), "I_xx": ("kg.m2", "fixed"), "I_zz": ("kg.m2", "fixed"),
    "a": ("m", "fixed"), "b": ("m", "fixed"), "l_1": ("m", "fixed"), "l_2": ("m", "fixed"),
    "h": ("m", "fixed"), "g": ("m/s2", "fixed"),
    "k_r": ("N/m", "tunable"), "k_f": ("N/m", "tunable"),
    "c_r": ("N.s/m", "tunable"), "c_f": ("N.s/m", "tunable"),
    "k_2": ("N/m", "tunable"), "c_2": ("N.s/m", "tunable"),
    "solver_step": ("s", "fixed"),
    "y_0": ("m", "fixed"), "theta_x_0": ("rad", "fixed"), "theta_z_0": ("rad", "fixed"),
    "y_dot_0": ("m/s", "fixed"), "theta_x_dot_0": ("rad/s", "fixed"),
    "theta_z_dot_0": ("rad/s", "fixed"),
}
PARAMETER_STARTS = {
    "m_r": 22.18273246455367, "I_xx": 5.057200947276123, "I_zz": 9.043305715370439,
    "a": 0.56515, "b": 0.88265, "l_1": 0.5334, "l_2": 0.5842, "h": 0.254,
    "g": 9.825789473684212, "k_r": K_DEFAULT, "k_f": K_DEFAULT, "c_r": C_DEFAULT,
    "c_f": C_DEFAULT, "solver_step": 0.001, "y_0": 0.0, "theta_x_0": 0.0, "theta_z_0": 0.0,
    "y_dot_0": 0.0, "theta_x_dot_0": 0.0, "theta_z_dot_0": 0.0,
}
# coupling = full and contact = unilateral by default since 2026-12-24 (were thesis, bilateral)
ENUM_STARTS = {"front_mount": 1, "coupling": 2, "solver": 1, "contact": 2}
INPUT_UNITS = {"z_rl": "m", "z_rr": "m", "z_fl": "m", "z_fr": "m", "F_y": "N", "M_x": "N.m",
               "M_z": "N.m"}
OUTPUT_UNITS = {
    "y": "m", "y_dot": "m/s", "y_ddot": "m/s2",
    "theta_x": "rad", "theta_x_dot": "rad/s", "theta_x_ddot": "rad/s2",
    "theta_z": "rad", "theta_z_dot": "rad/s", "theta_z_ddot": "rad/s2",
    "y_a": "m", "F_rl": "N", "F_rr": "N", "F_fl": "N", "F_fr": "N",
    "N_rl": "N", "N_rr": "N", "N_fl": "N", "N_fr": "N",
}
CALCULATED_UNITS = {"f_1": "Hz", "f_2": "Hz", "f_3": "Hz", "zeta_1": "1", "zeta_2": "1",
                    "zeta_3": "1"}
# SI base-unit exponents (kg, m, s, rad); rad may be declared dimensionless (0) or as rad (1)
BASE_UNITS = {
    "m": (0, 1, 0, 0), "kg": (1, 0, 0, 0), "kg.m2": (1, 2, 0, 0), "s": (0, 0, 1, 0),
    "m/s": (0, 1, -1, 0), "m/s2": (0, 1, -2, 0), "N": (1, 1, -2, 0), "N.m": (1, 2, -2, 0),
    "N/m": (1, 0, -2, 0), "N.s/m": (1, 0, -1, 0), "rad": (0, 0, 0, 1), "rad/s": (0, 0, -1, 1),
    "rad/s2": (0, 0, -2, 1), "Hz": (0, 0, -1, 0), "1": (0, 0, 0, 0),
}
# display units of the thesis (FMI: display value = factor * value + offset)
DISPLAY_UNITS = {
    "m": {"ft": 1.0 / FT, "in": 1.0 / IN},
    "N": {"lbf": 1.0 / LBF},
    "kg": {"slug": 1.0 / SLUG},
    "kg.m2": {"slug.ft2": 1.0 / (SLUG * FT * FT)},
    "N/m": {"lbf/ft": FT / LBF},
    "N.s/m": {"lbf.s/ft": FT / LBF},
    "rad": {"deg": 180.0 / math.pi},
    "rad/s": {"deg/s": 180.0 / math.pi},
}


# ----------------------------------------------------------------------------------------------
# Fixtures and the low-level driver
# ----------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def md(fmu_dir):
    return read_model_description(fmu_dir)


class Slave:
    """One FMU2Slave instance addressed by variable names."""

    def __init__(self, fmu_dir, md, name="rover"):
        self.md = md
        self.vars = {v.name: v for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmu_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.t = 0.0
        self.freed = False

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            if v.type in ("Enumeration", "Integer"):
                if isinstance(value, str):
                    value = ENUMS[name][value]
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def set_derivatives(self, **slopes):
        names = list(slopes)
        self.fmu.setRealInputDerivatives(self.vr(names), [1] * len(names),
                                         [float(slopes[n]) for n in names])

    def initialize(self, params=None, inputs=None, start_time=0.0):
        self.fmu.setupExperiment(startTime=start_time)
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

    def get_dict(self, names=None):
        names = REAL_OUTPUTS if names is None else names
        return dict(zip(names, self.get(names)))

    def free(self):
        if not self.freed:
            self.freed = True
            self.fmu.freeInstance()


@pytest.fixture
def slaves(fmu_dir, md):
    """Factory of Slave instances, all freed at teardown."""
    made = []

    def new(name="rover"):
        s = Slave(fmu_dir, md, name)
        made.append(s)
        return s

    yield new
    for s in made:
        s.free()


# ----------------------------------------------------------------------------------------------
# Reference helpers
# ----------------------------------------------------------------------------------------------
def split_case(case: dict):
    """(reference.py parameters, q0, qd0, FMU start values) of a case written with FMU names."""
    params = {k: v for k, v in case.items() if k in REF_PARAMS}
    q0 = tuple(float(case.get(k, 0.0)) for k in INITIAL_NAMES[:3])
    qd0 = tuple(float(case.get(k, 0.0)) for k in INITIAL_NAMES[3:])
    start = {}
    for k, v in case.items():
        start[k] = ENUMS[k][v] if k in ENUMS and isinstance(v, str) else v
    return params, q0, qd0, start


def start_of(case: dict) -> dict:
    """The FMU start values of a case (switches as their integers), for simulate_fmu."""
    return split_case(case)[3]


def reference_run(case: dict, times, pieces=None, side="after", ya0=None) -> dict:
    """reference.py at `times` for the inputs `pieces` (default zero).

    At a piece start where the inputs step, side='after' gives the values after the step (what
    fmi2GetReal returns once the master has set the new inputs), side='before' the values before
    it, with the previous piece's inputs (what fmpy's recorder sees).  The reference is the
    bilateral model: the case must set contact = bilateral and the coupling explicitly (the
    FMU's defaults are the unilateral law and the full coupling)."""
    if case.get("contact") not in ("bilateral", 1) or "coupling" not in case:
        raise ValueError(f"reference_run compares with the bilateral model: set coupling and "
                         f"contact = bilateral in the case explicitly ({case})")
    params, q0, qd0, _ = split_case(case)
    p = ref.default_params(**params)
    times = np.asarray(times, float)
    pieces = pieces if pieces is not None else ref.smooth_input()
    A, B0, B1 = ref.state_matrices(p)
    J = ref.step_jump_matrix(p)
    method = "Radau" if np.max(np.abs(np.linalg.eigvals(A))) > 1e4 else "DOP853"
    x0 = ref.initial_state(p, q0, qd0, pieces[0].u(pieces[0].t_start), ya0)
    X, U, UD = ref.integrate_linear(A, B0, B1, x0, pieces, times, jump=J, method=method)
    if side == "before":
        for k in range(1, len(pieces)):
            t0 = pieces[k].t_start
            u_prev = np.asarray(pieces[k - 1].u(t0), float)
            du = np.asarray(pieces[k].u(t0), float) - u_prev
            for i in np.nonzero(times == t0)[0]:
                X[i] = X[i] - J @ du
                U[i] = u_prev
                UD[i] = np.asarray(pieces[k - 1].ud(t0), float)
    elif side != "after":
        raise ValueError(side)
    out = ref.outputs_from_state(p, X, U, UD)
    out["t"] = times
    return out


def held_pieces(times, values):
    """Zero-order hold of `values[k]` (7-vectors) from times[k]; pieces only where they change."""
    starts, vals = [float(times[0])], [np.asarray(values[0], float)]
    for t, v in zip(times[1:], values[1:]):
        v = np.asarray(v, float)
        if np.any(v != vals[-1]):
            starts.append(float(t))
            vals.append(v)
    return ref.sampled_input(starts, vals)


def normalized_errors(got: dict, refo: dict, names) -> dict:
    errs = {}
    for name in names:
        peak = float(np.max(np.abs(refo[name])))
        diff = float(np.max(np.abs(np.asarray(got[name], float) - refo[name])))
        errs[name] = diff / peak if peak > 0 else diff
    return errs


def assert_matches(got: dict, refo: dict, names, tol: float, label: str):
    errs = normalized_errors(got, refo, names)
    bad = {k: v for k, v in errs.items() if not (v <= tol)}
    worst = {}
    for k in bad:
        i = int(np.argmax(np.abs(np.asarray(got[k], float) - refo[k])))
        worst[k] = (float(refo["t"][i]), float(got[k][i]), float(refo[k][i]))
    detail = ", ".join(f"{k}: {v:.3e}" for k, v in errs.items())
    assert not bad, (f"{label}: max|fmu - ref| / peak|ref| above {tol:g}: {detail}; "
                     f"worst (t, fmu, ref): {worst}")


def as_dict(result) -> dict:
    return {name: np.asarray(result[name]) for name in result.dtype.names}




def hexes(values):
    return [float(v).hex() for v in np.ravel(values)]


def feedthrough_reference(params) -> np.ndarray:
    """d outputs / d inputs at a communication point from reference.py: an input change du
    moves the state by the ideal-step jump J du and enters the outputs directly."""
    p = ref.default_params(**params)
    n = ref.n_states(p)
    J = ref.step_jump_matrix(p)
    zero_x, zero_u = np.zeros(n), np.zeros(7)
    base = ref.outputs_from_state(p, [zero_x], [zero_u], [zero_u])
    D = np.zeros((len(REAL_OUTPUTS), 7))
    for j in range(7):
        e = np.zeros(7)
        e[j] = 1.0
        out = ref.outputs_from_state(p, [J @ e], [e], [zero_u])
        D[:, j] = [out[o][0] - base[o][0] for o in REAL_OUTPUTS]
    return D


GROUND_RATES = ["zdot_rl", "zdot_rr", "zdot_fl", "zdot_fr"]
# The continuous states of model exchange (x less B1 u: with the inputs held, d/ds = d/dx).
ME_STATES = ["y", "theta_x", "theta_z", "s_y_dot", "s_theta_x_dot", "s_theta_z_dot", "s_y_a"]


def state_feedthrough_reference(params) -> np.ndarray:
    """d outputs / d (continuous states) from reference.py's output map (x = s + B1 u with u
    held, so the same columns as d outputs / d x); the axle pin's column only when compliant."""
    p = ref.default_params(**params)
    n = ref.n_states(p)
    zero_x, zero_u = np.zeros(n), np.zeros(7)
    base = ref.outputs_from_state(p, [zero_x], [zero_u], [zero_u])
    D = np.zeros((len(REAL_OUTPUTS), len(ME_STATES)))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        out = ref.outputs_from_state(p, [e], [zero_u], [zero_u])
        D[:, j] = [out[o][0] - base[o][0] for o in REAL_OUTPUTS]
    return D


def rate_feedthrough_reference(params) -> np.ndarray:
    """d outputs / d zdot_* (the slopes u' of z_rl..z_fr) at a communication point from
    reference.py: the slopes enter the outputs directly, the state not at all."""
    p = ref.default_params(**params)
    zero_x, zero_u = np.zeros(ref.n_states(p)), np.zeros(7)
    base = ref.outputs_from_state(p, [zero_x], [zero_u], [zero_u])
    D = np.zeros((len(REAL_OUTPUTS), 4))
    for j in range(4):
        e = np.zeros(7)
        e[j] = 1.0
        out = ref.outputs_from_state(p, [zero_x], [zero_u], [e])
        D[:, j] = [out[o][0] - base[o][0] for o in REAL_OUTPUTS]
    return D


# ----------------------------------------------------------------------------------------------
# 1. validation, model description, capabilities
# ----------------------------------------------------------------------------------------------
def test_validate_fmu_reports_no_problems(fmu_path):
    problems = validate_fmu(fmu_path)
    assert problems == [], f"validate_fmu found problems: {problems}"


def test_archive_layout(fmu_path):
    with zipfile.ZipFile(fmu_path) as zf:
        names = set(zf.namelist())
    assert "modelDescription.xml" in names
    assert "binaries/linux64/MarsRover.so" in names, sorted(names)
    assert "binaries/linux64/libMarsRover.so" not in names


def test_model_description_header_and_capabilities(md):
    assert md.fmiVersion == "2.0"
    cs = md.coSimulation
    assert cs is not None, "no CoSimulation element"
    assert cs.modelIdentifier == "MarsRover"
    flags = {
        "canHandleVariableCommunicationStepSize": cs.canHandleVariableCommunicationStepSize,
        "canInterpolateInputs": cs.canInterpolateInputs,
        "canGetAndSetFMUstate": cs.canGetAndSetFMUstate,
        "canSerializeFMUstate": cs.canSerializeFMUstate,
        "providesDirectionalDerivative": cs.providesDirectionalDerivative,
        "canNotUseMemoryManagementFunctions": cs.canNotUseMemoryManagementFunctions,
    }
    assert all(flags.values()), f"capabilities not declared: {[k for k, v in flags.items() if not v]}"
    assert cs.maxOutputDerivativeOrder == 1
    assert cs.canBeInstantiatedOnlyOncePerProcess is False
    assert cs.needsExecutionTool is False
    de = md.defaultExperiment
    assert de is not None, "no DefaultExperiment"
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 2.0, 0.001)


def test_variables_of_the_interface(md):
    by_name = {v.name: v for v in md.modelVariables}
    problems = []

    def check(name, causality, type_, unit=None, variability=None, initial=None):
        v = by_name.get(name)
        if v is None:
            problems.append(f"{name}: missing")
            return
        if v.causality != causality:
            problems.append(f"{name}: causality {v.causality!r}, expected {causality!r}")
        if v.type != type_:
            problems.append(f"{name}: type {v.type!r}, expected {type_!r}")
        if variability is not None and v.variability != variability:
            problems.append(f"{name}: variability {v.variability!r}, expected {variability!r}")
        if initial is not None and v.initial not in (initial, None):
            problems.append(f"{name}: initial {v.initial!r}, expected {initial!r}")
        if unit is not None:
            declared = v.unit if v.unit is not None else (
                v.declaredType.unit if v.declaredType is not None else None)
            ok = declared == unit or (unit == "1" and declared in (None, "1"))
            if not ok:
                problems.append(f"{name}: unit {declared!r}, expected {unit!r}")

    for name, (unit, variability) in PARAMETERS.items():
        check(name, "parameter", "Real", unit, variability, "exact")
    for name in ENUMS:
        check(name, "parameter", "Integer", None, "fixed", "exact")
    for name, unit in INPUT_UNITS.items():
        check(name, "input", "Real", unit, "continuous")
    for name, unit in OUTPUT_UNITS.items():
        check(name, "output", "Real", unit, "continuous")
    check("lift_off", "output", "Boolean", None, "discrete")
    for name, unit in CALCULATED_UNITS.items():
        check(name, "calculatedParameter", "Real", unit)
    assert not problems, "interface mismatches:\n  " + "\n  ".join(problems)

    # start values (docs/variables.md, docs/rover.md)
    starts = {}
    for name, value in PARAMETER_STARTS.items():
        s = by_name[name].start
        if s is None or not math.isclose(float(s), value, rel_tol=1e-15, abs_tol=0.0):
            starts[name] = (s, value)
    for name, value in ENUM_STARTS.items():
        s = by_name[name].start
        if s is None or int(s) != value:
            starts[name] = (s, value)
    for name in INPUT_UNITS:
        s = by_name[name].start
        if s is None or float(s) != 0.0:
            starts[name] = (s, 0.0)
    assert not starts, f"start values (got, expected): {starts}"

    # the switches: Integers (libcosim ignores FMI 2.0 Enumerations) whose min and max are their
    # values' range and whose description names every value, "...: 1 = pinned, 2 = compliant"
    assert not md.typeDefinitions, [t.name for t in md.typeDefinitions]
    for name, items in ENUMS.items():
        v = by_name[name]
        assert (int(v.min), int(v.max)) == (min(items.values()), max(items.values())), name
        named = ", ".join(f"{value} = {item}" for item, value in sorted(items.items(),
                                                                      key=lambda kv: kv[1]))
        assert v.description.endswith(": " + named), f"{name}: {v.description!r}"


def test_unit_definitions(md):
    units = {u.name: u for u in md.unitDefinitions}
    used = set(PARAMETERS[n][0] for n in PARAMETERS) | set(INPUT_UNITS.values()) | set(
        OUTPUT_UNITS.values()) | {"Hz"}
    problems = []
    for name in sorted(used):
        u = units.get(name)
        if u is None:
            problems.append(f"unit {name!r} not declared")
            continue
        bu = u.baseUnit
        if bu is None:
            problems.append(f"unit {name!r} has no BaseUnit")
            continue
        kg, m, s, rad = BASE_UNITS[name]
        got = (bu.kg, bu.m, bu.s, bu.rad)
        ok = got[:3] == (kg, m, s) and bu.rad in ((0, 1) if rad else (0,))
        others = (bu.A, bu.K, bu.mol, bu.cd)
        if not ok or any(others) or float(bu.factor) != 1.0 or float(bu.offset) != 0.0:
            problems.append(f"unit {name!r}: BaseUnit kg,m,s,rad={got} A,K,mol,cd={others} "
                            f"factor={bu.factor} offset={bu.offset}, expected kg,m,s,rad="
                            f"{(kg, m, s, rad)}")
        for dname, factor in DISPLAY_UNITS.get(name, {}).items():
            du = {d.name: d for d in u.displayUnits}.get(dname)
            if du is None:
                problems.append(f"unit {name!r}: display unit {dname!r} missing")
            elif not (math.isclose(float(du.factor), factor, rel_tol=1e-12)
                      and float(du.offset) == 0.0):
                problems.append(f"unit {name!r}: display unit {dname!r} factor {du.factor} "
                                f"offset {du.offset}, expected factor {factor!r}")
    assert not problems, "\n".join(problems)


def test_model_structure_dependencies_are_exact(md):
    """ModelStructure/Outputs lists every output with its dependencies, exactly: the union over
    the configurations (pinned/compliant, thesis/full) of the inputs that reach it at a
    communication point (reference.py's jump and feedthrough), the ground rates zdot_* where the
    outputs take the ground's slope (accelerations, forces, loads: not the positions and
    velocities), and the model-exchange states it is computed from (none for an output that is
    a state itself)."""
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    listed = [u.variable.name for u in md.outputs]
    assert sorted(listed) == sorted(outputs), "ModelStructure/Outputs must list all outputs"
    configs = [{"coupling": "thesis"}, {"coupling": "full"}, dict(COMPLIANT, coupling="thesis"),
               dict(COMPLIANT, coupling="full"),
               {"k_r": 2 * K_DEFAULT, "c_f": 1.5 * C_DEFAULT}]
    knowns = INPUTS + GROUND_RATES + ME_STATES
    nz = np.zeros((len(REAL_OUTPUTS), len(knowns)), bool)
    for params in configs:
        D = np.hstack([feedthrough_reference(params), rate_feedthrough_reference(params),
                       state_feedthrough_reference(params)])
        scale = np.max(np.abs(D), axis=0)
        nz |= np.abs(D) > 1e-12 * np.where(scale > 0, scale, 1.0)
    expected = {o: {knowns[j] for j in range(len(knowns)) if nz[i, j]}
                for i, o in enumerate(REAL_OUTPUTS)}
    expected["lift_off"] = set().union(*(expected[n] for n in ("N_rl", "N_rr", "N_fl", "N_fr")))
    # each support's contact flag follows its own load
    expected["contact_rl"], expected["contact_rr"] = expected["N_rl"], expected["N_rr"]
    expected["contact_f"] = expected["N_fl"] | expected["N_fr"]
    # An output that is a continuous state is a known itself: no dependencies.
    for o in ("y", "theta_x", "theta_z"):
        expected[o] = set()
    assert expected["y_a"] == {"z_fl", "z_fr", "y", "theta_z", "s_y_a"}
    for o in ("y_dot", "theta_x_dot", "theta_z_dot"):
        assert not expected[o] & set(GROUND_RATES), o
    assert set(GROUND_RATES) <= expected["y_ddot"] and "zdot_fl" in expected["N_fl"]
    problems = []
    for u in md.outputs:
        name = u.variable.name
        if u.dependencies is None:
            problems.append(f"{name}: no dependencies attribute (means: depends on everything)")
            continue
        got = {d.name for d in u.dependencies}
        if got != expected[name]:
            problems.append(f"{name}: dependencies {sorted(got)}, expected "
                            f"{sorted(expected[name])}")
    assert not problems, "\n".join(problems)


# ----------------------------------------------------------------------------------------------
# 2. the euler solver: the thesis's DYNAMO run
# ----------------------------------------------------------------------------------------------
def _euler_reference(x0, n_steps, dt, stride):
    A, _, _ = ref.state_matrices(ref.thesis_params())
    x = np.array(x0, float)
    out = [x.copy()]
    for k in range(1, n_steps + 1):
        x = x + dt * (A @ x)
        if k % stride == 0:
            out.append(x.copy())
    return np.array(out)


def test_euler_solver_reproduces_the_thesis_run(fmu_dir):
    # the thesis's model (coupling = 1, contact = 1), set explicitly
    res = simulate_fmu(fmu_dir, start_values=start_of(dict(THESIS_RUN, solver=2)), stop_time=1.0,
                       output_interval=0.02, output=REAL_OUTPUTS)
    t = res["time"]
    assert len(t) == 51 and t[-1] == pytest.approx(1.0, abs=1e-12)
    y = res["y"]
    # peaks of the vertical motion as printed every 0.02 s: the initial value, then local maxima
    maxima = [i for i in range(1, len(y) - 1) if y[i] > y[i - 1] and y[i] >= y[i + 1]]
    peaks = [y[0]] + [y[i] for i in maxima]
    assert len(peaks) >= 5, f"peaks of y: {peaks}"
    ratio = peaks[0] / peaks[1]
    assert abs(ratio - 2.1) <= 0.05, f"ratio of the first two peaks {ratio:.4f}, thesis 2.1"
    assert peaks[4] > peaks[3], f"5th peak {peaks[4]:.6g} not above the 4th {peaks[3]:.6g}"
    # the same trajectory by forward Euler (DT = 0.001) of reference.py's state matrix
    x0 = [THESIS_IC["y_0"], THESIS_IC["theta_x_0"], THESIS_IC["theta_z_0"], 0.0, 0.0, 0.0]
    X = _euler_reference(x0, 1000, 0.001, 20)
    refo = {n: X[:, j] for j, n in enumerate(STATES)}
    refo["t"] = t
    assert_matches(as_dict(res), refo, STATES, 1e-9, "euler vs numpy forward Euler")


def test_euler_solver_with_inputs_and_a_step_not_a_multiple_of_dt(slaves):
    """Forward Euler (DT = solver_step = 0.001) of x' = A x + B0 u + B1 u' with the inputs held
    or ramped over each internal step, the ideal-step jump at a communication point, and one
    shorter internal step when h = 0.0137 is not a multiple of DT."""
    case = dict(FULL_BILATERAL, **THESIS_IC, solver="euler")
    params, _, _, start = split_case(case)
    p = ref.default_params(**params)
    A, B0, B1 = ref.state_matrices(p)
    J = ref.step_jump_matrix(p)
    dt = 0.001
    s = slaves()
    s.initialize(params=start, inputs=dict(F_y=3.0))
    slope = ref.input_vector(z_fl=0.02)
    s.set_derivatives(z_fl=0.02)
    times = ref.communication_times(1.0, 0.0137)
    i_step = int(np.argmin(np.abs(times - 0.3)))
    x = np.array([THESIS_IC["y_0"], THESIS_IC["theta_x_0"], THESIS_IC["theta_z_0"], 0, 0, 0.0])
    u = ref.input_vector(F_y=3.0)
    rows, want = [s.get(STATES)], [x.copy()]
    for i, tk in enumerate(times[1:], start=1):
        H = tk - times[i - 1]
        n = int(math.floor(H / dt + 1e-9))
        subs = [dt] * n + ([H - n * dt] if H - n * dt > 1e-9 * dt else [])
        tau = 0.0
        for sub in subs:
            x = x + sub * (A @ x + B0 @ (u + slope * tau) + B1 @ slope)
            tau += sub
        u = u + slope * H
        s.step_to(tk)
        rows.append(s.get(STATES))
        want.append(x.copy())
        if i == i_step:
            s.set(z_rl=0.01)  # held from here (z_fl keeps its derivative)
            du = ref.input_vector(z_rl=0.01)
            u = u + du
            x = x + J @ du
    got = dict(zip(STATES, np.array(rows).T))
    refo = dict(zip(STATES, np.array(want).T))
    refo["t"] = times
    assert_matches(got, refo, STATES, 1e-10, "euler with inputs, h = 0.0137")


# ----------------------------------------------------------------------------------------------
# 3. the exact solver against solve_ivp; modal data
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("h", [0.01, 0.0137])
def test_exact_solver_thesis_run_matches_solve_ivp(fmu_dir, h):
    # the thesis's model (coupling = 1, contact = 1), set explicitly
    res = simulate_fmu(fmu_dir, start_values=start_of(THESIS_RUN), output_interval=h,
                       output=REAL_OUTPUTS + ["lift_off"] + MODAL)
    got = as_dict(res)
    t = got["time"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(2.0, abs=1e-12), "DefaultExperiment 0..2 s"
    np.testing.assert_allclose(np.diff(t[:-1]), h, rtol=1e-9)
    refo = reference_run(THESIS_RUN, t)
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"exact h={h}")
    # lift_off: true while any wheel load is below zero (where the sign is unambiguous)
    loads = np.stack([refo[n] for n in ("N_rl", "N_rr", "N_fl", "N_fr")])
    margin = 1e-9 * np.max(np.abs(loads))
    clear = np.all(np.abs(loads) > margin, axis=0)
    expected = np.any(loads < 0.0, axis=0)
    mism = np.nonzero(clear & (got["lift_off"] != expected))[0]
    assert mism.size == 0, f"lift_off wrong at t = {t[mism][:10]}"
    # modal data vs numpy eigenvalues of reference.py's state matrix
    modes = ref.modal_data(ref.thesis_params())
    assert len(modes) == 3
    for k, (f, zeta) in enumerate(modes, start=1):
        for name, value in ((f"f_{k}", f), (f"zeta_{k}", zeta)):
            col = got[name]
            assert np.all(col == col[0]), f"{name} changes during the run"
            assert col[0] == pytest.approx(value, rel=1e-9), f"{name}: {col[0]!r} vs {value!r}"


@pytest.mark.parametrize("params", [dict(THESIS), {}, dict(COMPLIANT),
                                    {"k_r": 2 * K_DEFAULT, "c_r": 2 * C_DEFAULT}],
                         ids=["thesis", "defaults", "compliant", "appendix_c"])
def test_modal_data_after_initialization(slaves, params):
    s = slaves()
    ref_params, _, _, start = split_case(params)
    s.initialize(params=start)
    got = s.get(MODAL)
    modes = ref.modal_data(ref.default_params(**ref_params))
    want = [m[0] for m in modes] + [m[1] for m in modes]
    np.testing.assert_allclose(got, want, rtol=1e-9, err_msg=f"modal data {params}")
    assert got[0] < got[1] < got[2], "f_1 < f_2 < f_3"


# ----------------------------------------------------------------------------------------------
# 4. inputs through fmpy's input signals (sampled and held)
# ----------------------------------------------------------------------------------------------
def _signal_table(t_end=2.1, dt=0.0037):
    tt = np.arange(0.0, t_end + dt, dt)
    sig = {
        "z_fl": 0.005 * np.sin(2 * math.pi * 3.0 * tt),
        "z_fr": 0.004 * np.sin(2 * math.pi * 3.0 * tt + 0.3),
        "z_rl": 0.002 * np.sin(2 * math.pi * 5.0 * tt),
        "F_y": 5.0 * np.sin(2 * math.pi * 2.0 * tt),
    }
    table = np.zeros(len(tt), dtype=[("time", np.float64)] + [(n, np.float64) for n in sig])
    table["time"] = tt
    for n, v in sig.items():
        table[n] = v
    return table, tt, sig


@pytest.mark.parametrize("h", [0.01, 0.0137])
def test_input_signal_sampled_and_held_matches_reference(fmu_dir, h):
    """fmpy sets the linearly interpolated signal value at every communication point and holds
    it over the step; the FMU must integrate that piecewise-constant input exactly, with the
    dampers' impulse at every change."""
    table, tt, sig = _signal_table()
    # the thesis's model (coupling = 1, contact = 1), set explicitly
    res = simulate_fmu(fmu_dir, start_values=start_of(THESIS_RUN), stop_time=2.0,
                       output_interval=h, input=table, output=REAL_OUTPUTS)
    got = as_dict(res)
    t = got["time"]
    values = [ref.input_vector(**{n: float(np.interp(tk, tt, sig[n])) for n in sig}) for tk in t]
    refo = reference_run(THESIS_RUN, t, ref.sampled_input(t, values), side="before")
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"sampled and held, h={h}")


def _fix_fmpy_derivative_buffer(monkeypatch):
    """fmpy 0.3.32's Input sizes its input-derivative buffer for exactly nine inputs (an fmpy
    bug: `(value_type * 9)()`); resize it to the inputs it drives, nothing else changed."""
    import fmpy.simulation as sim

    original = sim.Input.__init__

    def init(self, *args, **kwargs):
        original(self, *args, **kwargs)
        self.continuous = [
            c._replace(derivatives=(c.derivatives._type_ * len(c.vrs))())
            for c in self.continuous
        ]

    monkeypatch.setattr(sim.Input, "__init__", init)


@pytest.mark.parametrize("h", [0.01, 0.0137])
def test_input_signal_with_set_input_derivatives_is_the_exact_first_order_hold(fmu_dir, h, monkeypatch):
    """simulate_fmu(set_input_derivatives=True): at every communication point t_k fmpy sets the
    signal's value and, as its derivative, the slope of the segment ending at t_k (its
    interpolation looks up the knot from the left; zero at the first point). The FMU must
    integrate exactly that: value plus slope over each step, and a jump to the next value."""
    _fix_fmpy_derivative_buffer(monkeypatch)
    t = ref.communication_times(2.0, h)
    sig = {
        "z_fl": 0.005 * np.sin(2 * math.pi * 3.0 * t),
        "z_fr": 0.004 * np.sin(2 * math.pi * 3.0 * t + 0.3),
        "z_rl": 0.002 * np.sin(2 * math.pi * 5.0 * t),
        "F_y": 5.0 * np.sin(2 * math.pi * 2.0 * t),
    }
    table = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in sig])
    table["time"] = t
    for n, v in sig.items():
        table[n] = v
    # the thesis's model (coupling = 1, contact = 1), set explicitly
    res = simulate_fmu(fmu_dir, start_values=start_of(THESIS_RUN), stop_time=float(t[-1]),
                       output_interval=h, input=table, output=REAL_OUTPUTS,
                       set_input_derivatives=True)
    got = as_dict(res)
    tt = got["time"]
    assert np.allclose(tt, t[: len(tt)], rtol=0, atol=1e-12)
    values = [ref.input_vector(**{n: sig[n][k] for n in sig}) for k in range(len(tt))]
    slopes = [
        ref.input_vector(**{n: (sig[n][k] - sig[n][k - 1]) / (t[k] - t[k - 1]) if k > 0 else 0.0 for n in sig})
        for k in range(len(tt))
    ]
    refo = reference_run(THESIS_RUN, tt, ref.sampled_input(tt, values, slopes), side="before")
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"fmpy set_input_derivatives, h={h}")


# ----------------------------------------------------------------------------------------------
# 5. the low-level API
# ----------------------------------------------------------------------------------------------
def test_variable_steps_and_input_step_at_a_communication_point(slaves):
    case = dict(FULL_BILATERAL, **THESIS_IC)
    u0 = dict(z_rl=0.004, M_x=-2.0)
    _, _, _, start = split_case(case)
    s = slaves()
    s.initialize(params=start, inputs=u0)
    pattern = [0.001, 0.0137, 0.005, 0.02, 0.0003, 0.011, 0.0071]
    times, t = [0.0], 0.0
    k = 0
    while t < 1.5 - 1e-12:
        t = min(t + pattern[k % len(pattern)], 1.5)
        times.append(t)
        k += 1
    times = np.array(times)
    i_step = int(np.argmin(np.abs(times - 0.7)))
    t_step = times[i_step]
    u_after = dict(u0, z_fl=0.01)
    rows_before, rows_after = [s.get()], [s.get()]
    for tk in times[1:]:
        s.step_to(tk)
        rows_before.append(s.get())
        if tk == t_step:
            s.set(z_fl=0.01)
        rows_after.append(s.get())
    pieces = ref.step_input(t_step, ref.input_vector(**u0), ref.input_vector(**u_after))
    for side, rows in (("before", rows_before), ("after", rows_after)):
        got = dict(zip(REAL_OUTPUTS, np.array(rows).T))
        refo = reference_run(case, times, pieces, side=side)
        assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"variable steps, read {side} setting")
    # the step made the velocities jump (an impulse through the dampers), not the displacements
    jump = rows_after[i_step] - rows_before[i_step]
    d = dict(zip(REAL_OUTPUTS, jump))
    assert d["y"] == 0.0 and d["theta_x"] == 0.0 and d["theta_z"] == 0.0
    J = ref.step_jump_matrix(ref.default_params(coupling="full"))
    assert d["y_dot"] == pytest.approx(J[3, ref.I_ZFL] * 0.01, rel=1e-9)
    assert d["theta_z_dot"] == pytest.approx(J[5, ref.I_ZFL] * 0.01, rel=1e-9)


def test_input_derivatives_ramp_extrapolation_and_hold(slaves):
    """A derivative set once keeps the input ramping (the FMU extrapolates u + h u' step after
    step); setting the value again without a derivative holds it from then on."""
    s = slaves()
    s.initialize(params=start_of(THESIS_RUN))  # the thesis's model, set explicitly
    s.set_derivatives(z_rl=0.01, z_fl=-0.02)
    times = ref.communication_times(2.0, 0.01)
    i_hold = 100
    assert times[i_hold] == 1.0
    rows_before, rows_after = [s.get()], [s.get()]
    for i, tk in enumerate(times[1:], start=1):
        s.step_to(tk)
        rows_before.append(s.get())
        if i == i_hold:
            s.set(z_rl=0.01 * 1.0)  # its extrapolated value: no step, only the slope ends
        rows_after.append(s.get())
    slope1 = ref.input_vector(z_rl=0.01, z_fl=-0.02)
    slope2 = ref.input_vector(z_fl=-0.02)
    pieces = [ref.Piece(0.0, lambda t: slope1 * t, lambda t: slope1),
              ref.Piece(1.0, lambda t: ref.input_vector(z_rl=0.01, z_fl=-0.02 * t),
                        lambda t: slope2)]
    for side, rows in (("before", rows_before), ("after", rows_after)):
        got = dict(zip(REAL_OUTPUTS, np.array(rows).T))
        refo = reference_run(THESIS_RUN, times, pieces, side=side)
        assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"ramp, read {side} setting")


@pytest.mark.parametrize("h", [0.01, 0.0137])
def test_first_order_hold_of_a_sampled_road(slaves, h):
    """At every communication point the master sets value and derivative of a sine (what
    simulate_fmu(set_input_derivatives=True) would do): the input is linear over each step."""
    case = dict(FULL_BILATERAL, **COMPLIANT)
    _, _, _, start = split_case(case)
    s = slaves()
    s.initialize(params=start)
    w = 2 * math.pi * 3.0
    times = ref.communication_times(2.0, h)

    def road(t):
        return (ref.input_vector(z_fl=0.005 * math.sin(w * t), z_fr=0.004 * math.sin(w * t),
                                 z_rr=0.002 * math.sin(5 * t)),
                ref.input_vector(z_fl=0.005 * w * math.cos(w * t),
                                 z_fr=0.004 * w * math.cos(w * t), z_rr=0.01 * math.cos(5 * t)))

    names = ["z_fl", "z_fr", "z_rr"]
    rows, values, slopes = [], [], []
    for i, tk in enumerate(times):
        if i > 0:
            s.step_to(tk)
            rows.append(s.get())  # before setting: the previous piece extrapolated to tk
        v, d = road(tk)
        values.append(v)
        slopes.append(d)
        s.set(**{n: v[INPUTS.index(n)] for n in names})
        s.set_derivatives(**{n: d[INPUTS.index(n)] for n in names})
        if i == 0:
            rows.append(s.get())  # at the start: with the first value and slope
    got = dict(zip(REAL_OUTPUTS, np.array(rows).T))
    refo = reference_run(case, times, ref.sampled_input(times, values, slopes), side="before")
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"first-order hold h={h}")


def _run_steps(s, steps):
    rows = []
    for h in steps:
        s.step_to(s.t + h)
        rows.append(s.get())
    return np.array(rows)


def _prepare_busy_state(s, case, t_end=0.5):
    """A run with every kind of history: non-default parameters, inputs from the start, a step,
    a tunable change and an input derivative; ends at t_end."""
    _, _, _, start = split_case(case)
    s.initialize(params=start, inputs=dict(z_fl=0.003, F_y=4.0))
    for tk in ref.communication_times(t_end, 0.01)[1:]:
        s.step_to(tk)
        if abs(tk - 0.3) < 1e-12:
            s.set(z_rr=0.005)
        if abs(tk - 0.4) < 1e-12:
            s.set(k_r=5000.0)
        if abs(tk - 0.45) < 1e-12:
            s.set_derivatives(z_rl=0.02)


BUSY_CASE = dict(FULL_BILATERAL, **THESIS_IC, front_mount="compliant", k_2=2.0e4, c_2=200.0)
# The same history under the FMU's defaults (unilateral contact, full coupling) on Mars, where
# the front pair starts in the air and supports leave and meet the ground: the contact state is
# part of the FMU state.
BUSY_UNILATERAL = dict(THESIS_IC, g=3.72076, front_mount="compliant", k_2=2.0e4, c_2=200.0)
BUSY_CASES = {"bilateral": BUSY_CASE, "unilateral_defaults": BUSY_UNILATERAL}
CONTINUATION = [0.01] * 20 + [0.0037, 0.02, 0.001, 0.013]


@pytest.mark.parametrize("busy", list(BUSY_CASES))
def test_get_set_fmu_state_continues_bit_for_bit(slaves, busy):
    case = BUSY_CASES[busy]
    a = slaves("a")
    _prepare_busy_state(a, case)
    t0 = a.t
    state = a.fmu.getFMUstate()
    first = _run_steps(a, CONTINUATION)
    a.fmu.setFMUstate(state)
    a.t = t0
    again = _run_steps(a, CONTINUATION)
    assert hexes(again) == hexes(first), "continuation after fmi2SetFMUstate differs"
    a.fmu.freeFMUstate(state)
    # and both equal a run that never touched its state
    b = slaves("b")
    _prepare_busy_state(b, case)
    plain = _run_steps(b, CONTINUATION)
    assert hexes(plain) == hexes(first), "get/set of the state changed the run"


@pytest.mark.parametrize("busy", list(BUSY_CASES))
@pytest.mark.parametrize("child_config", ["same_parameters", "defaults"])
def test_serialized_state_restores_in_a_fresh_process(slaves, fmu_dir, tmp_path, child_config,
                                                      busy):
    """fmi2SerializeFMUstate bytes, de-serialized by a new instance in a new process, continue
    bit for bit like the original (the state is complete: with 'defaults' the child's instance
    was initialised with default parameters, so the state must carry them too)."""
    BUSY = BUSY_CASES[busy]
    a = slaves()
    _prepare_busy_state(a, BUSY)
    t0 = a.t
    state = a.fmu.getFMUstate()
    blob = a.fmu.serializeFMUstate(state)
    assert isinstance(blob, bytes) and len(blob) > 0
    state_file = tmp_path / "state.bin"
    state_file.write_bytes(blob)
    expected = _run_steps(a, CONTINUATION)
    # de-serializing in the same instance works too
    state2 = a.fmu.deSerializeFMUstate(blob)
    a.fmu.setFMUstate(state2)
    a.t = t0
    again = _run_steps(a, CONTINUATION)
    assert hexes(again) == hexes(expected), "de-serialized state (same process) differs"
    a.fmu.freeFMUstate(state2)
    a.fmu.freeFMUstate(state)

    _, _, _, start = split_case(BUSY)
    params = start if child_config == "same_parameters" else {}
    spec = {"fmu_dir": fmu_dir, "state_file": str(state_file), "t0": t0, "steps": CONTINUATION,
            "outputs": REAL_OUTPUTS, "params": params}
    spec_file = tmp_path / "spec.json"
    spec_file.write_text(json.dumps(spec))
    proc = subprocess.run([sys.executable, str(CHILD), str(spec_file)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, f"child failed ({proc.returncode}):\n{proc.stderr[-4000:]}"
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    assert lines, f"no JSON from the child:\n{proc.stdout[-2000:]}"
    child = json.loads(lines[-1])
    assert child["rows"] == [hexes(r) for r in expected], (
        "the fresh process continued differently: first rows parent "
        f"{[float.fromhex(x) for x in hexes(expected[0])][:6]} child "
        f"{[float.fromhex(x) for x in child['rows'][0]][:6]}")


@pytest.mark.parametrize("case", [dict(THESIS_RUN), dict(FULL_BILATERAL, **THESIS_IC),
                                  dict(BUSY_CASE)], ids=["thesis", "full", "compliant_full"])
def test_directional_derivatives_match_finite_differences(slaves, case):
    s = slaves()
    _, _, _, start = split_case(case)
    s.initialize(params=start, inputs=dict(z_rl=0.002, z_fr=-0.001, F_y=3.0, M_z=1.0))
    for tk in ref.communication_times(0.37, 0.01)[1:]:
        s.step_to(tk)
    out_vr, base = s.vr(REAL_OUTPUTS), s.get()
    state = s.fmu.getFMUstate()
    u_now = dict(zip(INPUTS, s.fmu.getReal(s.vr(INPUTS))))
    deltas = {"z_rl": 1e-3, "z_rr": 1e-3, "z_fl": 1e-3, "z_fr": 1e-3, "F_y": 1.0, "M_x": 1.0,
              "M_z": 1.0}
    dd = np.zeros((len(REAL_OUTPUTS), 7))
    fd = np.zeros((len(REAL_OUTPUTS), 7))
    for j, name in enumerate(INPUTS):
        dd[:, j] = s.fmu.getDirectionalDerivative(out_vr, s.vr([name]), [1.0])
        s.set(**{name: u_now[name] + deltas[name]})
        fd[:, j] = (s.get() - base) / deltas[name]
        s.fmu.setFMUstate(state)
        assert hexes(s.get()) == hexes(base), f"restoring after perturbing {name}"
    s.fmu.freeFMUstate(state)
    scale = np.max(np.abs(fd), axis=0)
    err = np.abs(dd - fd)
    bad = err > 1e-6 * np.abs(fd) + 1e-12 * scale
    where = [(REAL_OUTPUTS[i], INPUTS[j], dd[i, j], fd[i, j]) for i, j in zip(*np.nonzero(bad))]
    assert not bad.any(), f"directional derivative vs finite difference (out, in, dd, fd): {where}"
    # exact: the reference's feedthrough (jump + direct terms)
    params, _, _, _ = split_case(case)
    D = feedthrough_reference(params)
    bad = np.abs(dd - D) > 1e-9 * np.abs(D) + 1e-12 * np.max(np.abs(D), axis=0)
    where = [(REAL_OUTPUTS[i], INPUTS[j], dd[i, j], D[i, j]) for i, j in zip(*np.nonzero(bad))]
    assert not bad.any(), f"directional derivative vs reference.py (out, in, dd, ref): {where}"
    # a seed vector over several inputs gives the linear combination
    seed = [0.3, -1.2, 0.7, 2.0, 0.01, -0.05, 0.02]
    comb = s.fmu.getDirectionalDerivative(out_vr, s.vr(INPUTS), seed)
    np.testing.assert_allclose(comb, dd @ np.array(seed), rtol=1e-12,
                               atol=1e-12 * float(np.max(np.abs(dd))))


def test_output_derivatives_match_finite_differences(slaves):
    s = slaves()
    _, _, _, start = split_case(BUSY_CASE)
    s.initialize(params=start, inputs=dict(z_rl=0.004, F_y=5.0, M_x=-1.0))
    vr = s.vr(REAL_OUTPUTS)
    eps = 1e-5
    ders, fds = [], []
    times = ref.communication_times(1.2, 0.01)
    probe = {25, 61, 113}
    for i, tk in enumerate(times[1:], start=1):
        s.step_to(tk)
        if i not in probe:
            continue
        f0 = s.get()
        der = np.array(s.fmu.getRealOutputDerivatives(vr, [1] * len(vr)))
        state = s.fmu.getFMUstate()
        s.fmu.doStep(currentCommunicationPoint=tk, communicationStepSize=eps)
        f1 = s.get()
        s.fmu.setFMUstate(state)
        s.fmu.doStep(currentCommunicationPoint=tk, communicationStepSize=2 * eps)
        f2 = s.get()
        s.fmu.setFMUstate(state)
        s.fmu.freeFMUstate(state)
        assert hexes(s.get()) == hexes(f0)
        ders.append(der)
        fds.append((-3.0 * f0 + 4.0 * f1 - f2) / (2.0 * eps))
        d = dict(zip(REAL_OUTPUTS, der))
        o = dict(zip(REAL_OUTPUTS, f0))
        for q, qd in (("y", "y_dot"), ("theta_x", "theta_x_dot"), ("theta_z", "theta_z_dot"),
                      ("y_dot", "y_ddot"), ("theta_x_dot", "theta_x_ddot"),
                      ("theta_z_dot", "theta_z_ddot")):
            assert d[q] == pytest.approx(o[qd], rel=1e-10, abs=1e-13), f"d{q}/dt vs {qd}"
    ders, fds = np.array(ders), np.array(fds)
    peak = np.max(np.abs(fds), axis=0)
    rel = np.max(np.abs(ders - fds), axis=0) / np.where(peak > 0, peak, 1.0)
    bad = {REAL_OUTPUTS[i]: float(rel[i]) for i in range(len(rel)) if not rel[i] <= 1e-5}
    assert not bad, f"output derivatives vs finite differences (error / peak): {bad}"


def test_tunable_parameter_mid_run_matches_piecewise_reference(slaves, fmu_dir):
    k_new = 2.0 * K_DEFAULT
    times = ref.communication_times(2.0, 0.01)
    i1 = 100
    assert times[i1] == 1.0
    s = slaves()
    s.initialize(params=start_of(THESIS_RUN))  # the thesis's model, set explicitly
    rows = [s.get()]
    modal_before = modal_after = None
    for i, tk in enumerate(times[1:], start=1):
        s.step_to(tk)
        rows.append(s.get())
        if i == i1:
            modal_before = s.get(MODAL)
            s.set(k_r=k_new)
        if i == i1 + 1:
            modal_after = s.get(MODAL)
    rows = np.array(rows)
    got = dict(zip(REAL_OUTPUTS, rows.T))
    # reference: old k_r up to 1.0, then new k_r from the same physical state
    part1 = reference_run(THESIS_RUN, times[: i1 + 1])
    x1 = {n: float(part1[n][-1]) for n in STATES}
    case2 = {**THESIS, "k_r": k_new, "y_0": x1["y"], "theta_x_0": x1["theta_x"],
             "theta_z_0": x1["theta_z"], "y_dot_0": x1["y_dot"],
             "theta_x_dot_0": x1["theta_x_dot"], "theta_z_dot_0": x1["theta_z_dot"]}
    part2 = reference_run(case2, times[i1:] - 1.0)
    refo = {n: np.concatenate([part1[n], part2[n][1:]]) for n in REAL_OUTPUTS}
    refo["t"] = times
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, "k_r changed at t = 1.0")
    old = ref.modal_data(ref.thesis_params())
    new = ref.modal_data(ref.thesis_params(k_r=k_new))
    np.testing.assert_allclose(modal_before, [m[0] for m in old] + [m[1] for m in old], rtol=1e-9)
    np.testing.assert_allclose(modal_after, [m[0] for m in new] + [m[1] for m in new], rtol=1e-9,
                               err_msg="modal data must follow the tunable parameter")
    # the same through fmpy: k_r as a (tunable, held) column of the input signal
    table = np.array([(0.0, K_DEFAULT), (1.0, K_DEFAULT), (1.0, k_new), (2.0, k_new)],
                     dtype=[("time", np.float64), ("k_r", np.float64)])
    res = simulate_fmu(fmu_dir, start_values=start_of(THESIS_RUN), stop_time=2.0,
                       output_interval=0.01, input=table, output=REAL_OUTPUTS)
    via_fmpy = as_dict(res)
    np.testing.assert_allclose(via_fmpy["time"], times, rtol=0, atol=1e-12)
    assert_matches(via_fmpy, refo, REAL_OUTPUTS, 1e-9, "k_r via fmpy input signal")


TUNABLE_CASES = {
    # the damping enters the input path (the dampers' impulse): the physical state must stay
    # continuous across the change, with held inputs present
    "c_r_c_f_full": (dict(FULL_BILATERAL, **THESIS_IC), dict(z_rl=0.004, z_fl=0.003),
                     dict(c_r=2.0 * C_DEFAULT, c_f=1.5 * C_DEFAULT)),
    "k_2_c_2_compliant": (dict(THESIS_RUN, **COMPLIANT), dict(z_fl=0.005, z_fr=0.002),
                          dict(k_2=5.0e3, c_2=50.0)),
    "k_f_c_f_compliant": (dict(THESIS_RUN, **COMPLIANT), dict(z_fl=0.005, z_rr=-0.002),
                          dict(k_f=6000.0, c_f=60.0)),
}


@pytest.mark.parametrize("name", list(TUNABLE_CASES))
def test_tunable_change_keeps_the_physical_state(slaves, name):
    """docs/rover.md, inputs between communication points: a tunable parameter changed at a communication point keeps q, q'
    and y_a continuous; the new values act from that point on."""
    case, inputs, change = TUNABLE_CASES[name]
    _, _, _, start = split_case(case)
    s = slaves()
    s.initialize(params=start, inputs=inputs)
    times = ref.communication_times(2.0, 0.01)
    i1 = 100
    rows = [s.get()]
    for i, tk in enumerate(times[1:], start=1):
        s.step_to(tk)
        rows.append(s.get())
        if i == i1:
            s.set(**change)
    got = dict(zip(REAL_OUTPUTS, np.array(rows).T))
    u = ref.constant_input(ref.input_vector(**inputs))
    part1 = reference_run(case, times[: i1 + 1], u)
    x1 = {n: float(part1[n][-1]) for n in STATES}
    case2 = dict(case, **change)
    case2.update({"y_0": x1["y"], "theta_x_0": x1["theta_x"], "theta_z_0": x1["theta_z"],
                  "y_dot_0": x1["y_dot"], "theta_x_dot_0": x1["theta_x_dot"],
                  "theta_z_dot_0": x1["theta_z_dot"]})
    ya0 = float(part1["y_a"][-1]) if case.get("front_mount") == "compliant" else None
    part2 = reference_run(case2, times[i1:] - 1.0, u, ya0=ya0)
    refo = {n: np.concatenate([part1[n], part2[n][1:]]) for n in REAL_OUTPUTS}
    refo["t"] = times
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, f"{name}: changed at t = 1.0")


def test_wrong_calls_are_errors(slaves):
    # fmi2DoStep before fmi2ExitInitializationMode
    s = slaves("early")
    with pytest.raises(FMICallException) as exc:
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert exc.value.status == fmi2Error and exc.value.function == "fmi2DoStep"
    s = slaves("in_init")
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    with pytest.raises(FMICallException) as exc:
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert exc.value.status == fmi2Error, "doStep in initialization mode"
    # fmi2SetReal on an output, and on a fixed parameter after initialization
    for target in ("y", "m_r"):
        s = slaves(f"set_{target}")
        s.initialize(params=dict(THESIS_IC))
        with pytest.raises(FMICallException) as exc:
            s.fmu.setReal(s.vr([target]), [1.0])
        assert exc.value.status == fmi2Error, f"setReal({target}) must be fmi2Error"


def test_error_state_and_recovery_with_set_fmu_state(slaves):
    """After an fmi2Error the instance is in the Error state: fmi2DoStep is refused until
    fmi2SetFMUstate restores a saved state; then the run continues bit for bit like a run
    without the bad call.  fmi2Reset also recovers (a new initialisation runs like a fresh
    instance)."""
    case = dict(THESIS_IC, coupling="full")
    _, _, _, start = split_case(case)
    steps = [0.01] * 30 + [0.007, 0.02]
    good = slaves("good")
    good.initialize(params=start, inputs=dict(z_rl=0.003))
    _run_steps(good, [0.01] * 30)
    expected = _run_steps(good, steps)

    bad = slaves("bad")
    bad.initialize(params=start, inputs=dict(z_rl=0.003))
    _run_steps(bad, [0.01] * 30)
    t_saved = bad.t
    saved = bad.fmu.getFMUstate()
    with pytest.raises(FMICallException) as exc:
        bad.fmu.setReal(bad.vr(["y_dot"]), [1.0])
    assert exc.value.status == fmi2Error
    with pytest.raises(FMICallException) as exc:
        bad.fmu.doStep(currentCommunicationPoint=bad.t, communicationStepSize=0.01)
    assert exc.value.status == fmi2Error, "fmi2DoStep in the Error state must be refused"
    bad.fmu.setFMUstate(saved)
    bad.t = t_saved
    bad.fmu.freeFMUstate(saved)
    recovered = _run_steps(bad, steps)
    assert hexes(recovered) == hexes(expected), "run after the error and SetFMUstate differs"

    # fmi2Reset, then a new initialisation: like a fresh instance
    with pytest.raises(FMICallException):
        bad.fmu.setReal(bad.vr(["F_rl"]), [0.0])
    bad.fmu.reset()
    bad.initialize(params=start, inputs=dict(z_rl=0.003))
    _run_steps(bad, [0.01] * 30)
    after_reset = _run_steps(bad, steps)
    assert hexes(after_reset) == hexes(expected), "run after fmi2Reset differs"


def test_two_instances_in_one_process_are_independent(slaves):
    a, b = slaves("a"), slaves("b")
    _, _, _, start_b = split_case(BUSY_CASE)
    times = ref.communication_times(1.0, 0.01)
    a.initialize(params=dict(THESIS_IC))
    b.initialize(params=start_b, inputs=dict(z_fl=0.01))
    rows_a, rows_b = [a.get()], [b.get()]
    for tk in times[1:]:
        a.step_to(tk)
        rows_a.append(a.get())
        b.step_to(tk)
        rows_b.append(b.get())
    solo = slaves("solo")
    solo.initialize(params=dict(THESIS_IC))
    rows_solo = [solo.get()]
    for tk in times[1:]:
        solo.step_to(tk)
        rows_solo.append(solo.get())
    assert hexes(rows_a) == hexes(rows_solo), "an interleaved second instance changed the run"
    got_b = dict(zip(REAL_OUTPUTS, np.array(rows_b).T))
    refo = reference_run(BUSY_CASE, times, ref.constant_input(ref.input_vector(z_fl=0.01)))
    assert_matches(got_b, refo, REAL_OUTPUTS, 1e-9, "second instance")


# ----------------------------------------------------------------------------------------------
# 6. scenarios against an independent scipy solution
# ----------------------------------------------------------------------------------------------
SCENARIOS = {
    # compared with the bilateral reference: the law and the coupling set explicitly
    "rear_pair_step": (dict(THESIS), {"z_rl": [(0.5, 0.01)], "z_rr": [(0.5, 0.01)]}),
    "rear_pair_step_full": (dict(FULL_BILATERAL), {"z_rl": [(0.5, 0.01)],
                                                    "z_rr": [(0.5, 0.01)]}),
    "rear_pair_step_compliant": (dict(THESIS, **COMPLIANT), {"z_rl": [(0.5, 0.01)],
                                                             "z_rr": [(0.5, 0.01)],
                                                             "z_fl": [(1.2, 0.006)]}),
    "compliant_full_thesis_ic": (dict(FULL_BILATERAL, **COMPLIANT, **THESIS_IC),
                                 {"z_rl": [(0.5, 0.01)], "z_rr": [(0.5, 0.01)],
                                  "z_fr": [(1.0, -0.004)]}),
}


def _step_table(steps: dict, t_end=2.0):
    """fmpy input signal with ideal steps: a duplicated time row at each step time."""
    names = list(steps)
    times = sorted({t for seq in steps.values() for t, _ in seq})

    def value(name, t, after):
        # fmpy treats times within math.isclose (rel 1e-9) of a step time as that time
        v = 0.0
        for ts, vs in steps[name]:
            same = math.isclose(ts, t)
            if (ts < t and not same) or (after and same):
                v = vs
        return v

    rows = [(0.0,) + tuple(value(n, 0.0, False) for n in names)]
    for ts in times:
        rows.append((ts,) + tuple(value(n, ts, False) for n in names))
        rows.append((ts,) + tuple(value(n, ts, True) for n in names))
    rows.append((t_end,) + tuple(value(n, t_end, True) for n in names))
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names]), value


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_step_scenarios_match_scipy(fmu_dir, name):
    case, steps = SCENARIOS[name]
    _, _, _, start = split_case(case)
    table, value = _step_table(steps)
    res = simulate_fmu(fmu_dir, start_values=start, stop_time=2.0, output_interval=0.01,
                       input=table, output=REAL_OUTPUTS)
    got = as_dict(res)
    t = got["time"]
    # what the FMU was given: at each communication point the value after any step there
    values = [ref.input_vector(**{n: value(n, tk, True) for n in steps}) for tk in t]
    refo = reference_run(case, t, held_pieces(t, values), side="before")
    assert_matches(got, refo, REAL_OUTPUTS, 1e-9, name)
