"""The built MarsRover.fmu in libcosim (through libcosimpy), against fmpy and reference.py.

libcosim (the OSP co-simulation library) loads the FMU with FMI Library, sets initial values in
initialization mode (before fmi2ExitInitializationMode), steps it with a fixed step of integer
nanoseconds and records variables with a time-series observer.  The same FMU and the same steps
in fmpy must give the same numbers (1e-12 relative to the peak; the step sizes differ only in
their last bits, since libcosim computes them as differences of time points in seconds), and
both must match the independent scipy solution of reference.py (1e-9 of the peak).

The switches (solver, coupling, front_mount, contact) are Integer parameters, which libcosim
sets like any other initial value; these runs set coupling = 1 and contact = 1 (the thesis's
model, which reference.py's bilateral solution is; the defaults are the full coupling and
unilateral contact since 2026-12-24) and leave the others at their defaults.

libcosimpy 0.0.6 note: time_series_real_samples trims its result by the number of zero step
numbers, so a sample of step 0 would drop the last sample; samples are read from step 1 on.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from fmpy import simulate_fmu
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

THESIS_IC = {"y_0": 0.041 * ref.FT, "theta_x_0": 0.016, "theta_z_0": 0.0293}
# The thesis's model, set explicitly as Integer initial values (not the defaults).
THESIS = {"coupling": 1, "contact": 1}
OBSERVED = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot", "F_fl", "N_rl"]
DISPLACEMENTS = ["y", "theta_x", "theta_z"]
STEP_NS = 1_000_000  # 0.001 s
N_STEPS = 1000  # 1 s


def run_libcosim(fmu_path, initial: dict, overrides=None, names=OBSERVED, n_steps=N_STEPS):
    """Run the FMU for n_steps of STEP_NS.  `initial` are initial values (parameters or inputs),
    `overrides` {step: {input: value}} are set with an override manipulator before that step.
    Returns {name: samples of steps 1..n_steps} and the time points (s)."""
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_size=STEP_NS)
    slave = CosimLocalSlave(fmu_path=fmu_path, instance_name="rover")
    index = execution.add_local_slave(local_slave=slave)
    assert index >= 0, "add_local_slave failed"
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    missing = [n for n in list(initial) + list(names) if n not in refs]
    assert not missing, f"libcosim does not see variables {missing}"
    for name, value in initial.items():
        if isinstance(value, int):
            assert execution.integer_initial_value(index, refs[name], value), name
        else:
            assert execution.real_initial_value(index, refs[name], float(value)), name
    observer = CosimObserver.create_time_series()
    assert execution.add_observer(observer)
    for name in names:
        assert observer.start_time_series(index, refs[name], CosimVariableType.REAL), name
    manipulator = None
    if overrides:
        manipulator = CosimManipulator.create_override()
        assert execution.add_manipulator(manipulator)
    done = 0
    for at in sorted(overrides or {}):
        assert execution.step(at - done), f"steps up to {at}"
        done = at
        for name, value in overrides[at].items():
            assert manipulator.slave_real_values(index, [refs[name]], [float(value)]), name
    assert execution.step(n_steps - done), "steps"
    out = {}
    times = None
    for name in names:
        t_ns, steps, values = observer.time_series_real_samples(index, refs[name], from_step=1,
                                                                 sample_count=n_steps)
        assert len(values) == n_steps, f"{name}: {len(values)} samples, expected {n_steps}"
        assert list(steps) == list(range(1, n_steps + 1)), f"{name}: step numbers"
        out[name] = np.array(values, dtype=float)
        times = np.array(t_ns, dtype=np.int64)
    assert np.array_equal(times, STEP_NS * np.arange(1, n_steps + 1)), "time points"
    del manipulator, observer, slave, execution
    return out, times * 1e-9


def run_fmpy(fmu_dir, start_values: dict, signal=None, names=OBSERVED, n_steps=N_STEPS):
    res = simulate_fmu(fmu_dir, start_values=dict(start_values), stop_time=n_steps * 0.001,
                       output_interval=0.001, input=signal, output=list(names))
    assert len(res) == n_steps + 1
    return {n: np.asarray(res[n], float)[1:] for n in names}, np.asarray(res["time"])[1:]


def reference_outputs(times, q0, pieces, side="before"):
    """reference.py at `times` (samples after each step, before the next inputs are set): the
    thesis's model."""
    p = ref.thesis_params()
    A, B0, B1 = ref.state_matrices(p)
    J = ref.step_jump_matrix(p)
    x0 = ref.initial_state(p, q0, (0.0, 0.0, 0.0), pieces[0].u(0.0))
    t_eval = np.concatenate([[0.0], times])
    X, U, UD = ref.integrate_linear(A, B0, B1, x0, pieces, t_eval, jump=J)
    if side == "before":
        for k in range(1, len(pieces)):
            t0 = pieces[k].t_start
            du = pieces[k].u(t0) - pieces[k - 1].u(t0)
            for i in np.nonzero(t_eval == t0)[0]:
                X[i] = X[i] - J @ du
                U[i] = pieces[k - 1].u(t0)
    out = ref.outputs_from_state(p, X, U, UD)
    return {n: v[1:] for n, v in out.items()}


def rel_err(a, b):
    peak = float(np.max(np.abs(b)))
    return float(np.max(np.abs(a - b))) / peak


def assert_agree(got, want, names, tol, label):
    errs = {n: rel_err(got[n], want[n]) for n in names}
    bad = {n: e for n, e in errs.items() if not e <= tol}
    assert not bad, (f"{label}: max|diff| / peak above {tol:g}: "
                     + ", ".join(f"{n}: {e:.3e}" for n, e in errs.items()))


def test_thesis_initial_conditions_libcosim_equals_fmpy(fmu_path, fmu_dir):
    cosim, t = run_libcosim(fmu_path, dict(THESIS, **THESIS_IC))
    fm, t_fmpy = run_fmpy(fmu_dir, dict(THESIS, **THESIS_IC))
    np.testing.assert_allclose(t, t_fmpy, rtol=0, atol=1e-12)
    assert_agree(cosim, fm, DISPLACEMENTS, 1e-12, "libcosim vs fmpy")
    assert_agree(cosim, fm, OBSERVED, 1e-12, "libcosim vs fmpy (all observed)")
    refo = reference_outputs(t, tuple(THESIS_IC[k] for k in ("y_0", "theta_x_0", "theta_z_0")),
                             ref.smooth_input())
    assert_agree(cosim, refo, OBSERVED, 1e-9, "libcosim vs reference.py")


def test_constant_input_from_the_start(fmu_path, fmu_dir):
    """z_fl set as an initial value in libcosim (once, in initialization mode), and as a
    constant input signal in fmpy (set at every communication point): no jump at the start, the
    same run, and reference.py's constant input."""
    q0 = tuple(THESIS_IC[k] for k in ("y_0", "theta_x_0", "theta_z_0"))
    cosim, t = run_libcosim(fmu_path, dict(THESIS, **THESIS_IC, z_fl=0.01))
    signal = np.array([(0.0, 0.01), (1.0, 0.01)], dtype=[("time", np.float64),
                                                         ("z_fl", np.float64)])
    fm, _ = run_fmpy(fmu_dir, dict(THESIS, **THESIS_IC), signal)
    assert_agree(cosim, fm, OBSERVED, 1e-12, "constant z_fl: libcosim vs fmpy")
    refo = reference_outputs(t, q0, ref.constant_input(ref.input_vector(z_fl=0.01)))
    assert_agree(cosim, refo, OBSERVED, 1e-9, "constant z_fl: libcosim vs reference.py")
    # the input acts: the run differs from the one without it
    plain, _ = run_libcosim(fmu_path, dict(THESIS, **THESIS_IC))
    assert rel_err(cosim["y"], plain["y"]) > 1e-3


def test_input_step_through_an_override_manipulator(fmu_path, fmu_dir):
    """z_rl = 0.01 from t = 0.5 s: an override manipulator in libcosim, a step signal in fmpy."""
    cosim, t = run_libcosim(fmu_path, dict(THESIS), overrides={500: {"z_rl": 0.01}})
    signal = np.array([(0.0, 0.0), (0.5, 0.0), (0.5, 0.01), (1.0, 0.01)],
                      dtype=[("time", np.float64), ("z_rl", np.float64)])
    fm, _ = run_fmpy(fmu_dir, dict(THESIS), signal)
    assert_agree(cosim, fm, OBSERVED, 1e-12, "step in z_rl: libcosim vs fmpy")
    t_step = t[499]  # the sample at 0.5 s is taken before the step is applied
    assert t_step == pytest.approx(0.5, abs=1e-15)
    pieces = ref.step_input(t_step, np.zeros(7), ref.input_vector(z_rl=0.01))
    refo = reference_outputs(t, (0.0, 0.0, 0.0), pieces)
    assert_agree(cosim, refo, OBSERVED, 1e-9, "step in z_rl: libcosim vs reference.py")
