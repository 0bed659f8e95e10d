"""The Rust model (through its `simulate` example program) against reference.py, the independent
numpy/scipy implementation of the documented model (docs/rover.md).

The program is built by `cargo build --release --examples`; its path is $MARS_ROVER_SIMULATE or
target/release/examples/simulate.  These tests fail (they do not skip) when it is missing: CI
always builds it.

    simulate [name=value ...]     parameters, t_end=, h=, and inputs <input>=<spec> with spec
        const:<v> | step:<t0>:<v> | ramp:<slope> | sine:<amp>:<f_hz> | sined:<amp>:<f_hz>
    stdout: CSV with the header HEADER below, a row at t=0 and after every communication step.

reference.py's solution here is the bilateral linear model, so every case sets the coupling and
contact=bilateral explicitly (THESIS: the thesis's model, coupling = thesis and contact =
bilateral; FULL_BILATERAL): the model's defaults are the full coupling and unilateral contact
since 2026-12-24.

Tolerances are requirements; do not loosen them to make a run pass.
"""

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
DEFAULT_SIMULATE = REPO / "target" / "release" / "examples" / "simulate"

HEADER = ("t,y,y_dot,y_ddot,theta_x,theta_x_dot,theta_x_ddot,theta_z,theta_z_dot,theta_z_ddot,"
          "y_a,F_rl,F_rr,F_fl,F_fr,N_rl,N_rr,N_fl,N_fr").split(",")

STATES = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot"]
FURTHER = ["y_ddot", "theta_x_ddot", "theta_z_ddot", "y_a", "F_rl", "F_rr", "F_fl", "F_fr",
           "N_rl", "N_rr", "N_fl", "N_fr"]

PARAM_NAMES = {"m_r", "I_xx", "I_zz", "a", "b", "l_1", "l_2", "h", "g", "k_r", "k_f", "c_r",
               "c_f", "k_2", "c_2", "coupling", "front_mount"}
INITIAL_NAMES = ("y_0", "theta_x_0", "theta_z_0", "y_dot_0", "theta_x_dot_0", "theta_z_dot_0")

# the thesis run (Figures 14, 15): y = 0.041 ft, theta_x = 0.016 rad, theta_z = 0.0293 rad
THESIS_IC = {"y_0": 0.041 * 0.3048, "theta_x_0": 0.016, "theta_z_0": 0.0293}
# The thesis's model, set explicitly (not the defaults); and the bilateral law, full coupling.
THESIS = {"coupling": "thesis", "contact": "bilateral"}
FULL_BILATERAL = {"coupling": "full", "contact": "bilateral"}


# ----------------------------------------------------------------------------------------------
# Running the Rust program
# ----------------------------------------------------------------------------------------------
def simulate_path() -> Path:
    env = os.environ.get("MARS_ROVER_SIMULATE")
    return Path(env) if env else DEFAULT_SIMULATE


def _fmt(value) -> str:
    if isinstance(value, str):
        return value
    return repr(float(value))  # shortest round-trip form, exact


_RUNS = {}


def run_simulate(args: dict) -> dict:
    """Run `simulate name=value ...`; return {column: numpy array} (runs are cached)."""
    exe = simulate_path()
    key = (str(exe), tuple((k, _fmt(v)) for k, v in args.items()))
    if key not in _RUNS:
        _RUNS[key] = _run_simulate(exe, args)
    return {k: v.copy() for k, v in _RUNS[key].items()}


def _run_simulate(exe: Path, args: dict) -> dict:
    if not exe.is_file() or not os.access(exe, os.X_OK):
        pytest.fail(f"the Rust simulate program is missing: {exe} (build it with "
                    f"`cargo build --release --examples`, or set MARS_ROVER_SIMULATE)")
    argv = [str(exe)] + [f"{k}={_fmt(v)}" for k, v in args.items()]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        pytest.fail(f"{' '.join(argv)} exited with {proc.returncode}:\n{proc.stderr[-4000:]}")
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    assert lines, f"no output from {' '.join(argv)}"
    header = lines[0].strip().split(",")
    assert header == HEADER, f"unexpected CSV header {lines[0]!r}"
    data = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]], dtype=float)
    assert data.ndim == 2 and data.shape[1] == len(HEADER)
    return {name: data[:, j] for j, name in enumerate(HEADER)}




# ----------------------------------------------------------------------------------------------
# What a master does with the input specs, for reference.py
# ----------------------------------------------------------------------------------------------
def _parse_spec(spec: str):
    kind, *rest = spec.split(":")
    vals = [float(v) for v in rest]
    expected = {"const": 1, "step": 2, "ramp": 1, "sine": 2, "sined": 2}
    assert kind in expected and len(vals) == expected[kind], spec
    return kind, vals


def _channel_at(kind, vals, t_k, h_tol):
    """(value set at communication point t_k, derivative set with it)."""
    if kind == "const":
        return vals[0], 0.0
    if kind == "step":
        t0, v = vals
        return (v if t_k >= t0 - h_tol else 0.0), 0.0
    if kind == "ramp":
        return vals[0] * t_k, vals[0]
    amp, f = vals
    w = 2.0 * math.pi * f
    if kind == "sine":
        return amp * math.sin(w * t_k), 0.0
    return amp * math.sin(w * t_k), amp * w * math.cos(w * t_k)  # sined


def master_inputs(specs: dict, times: np.ndarray):
    """reference.py pieces reproducing what simulate feeds the model: at every communication
    point each input is set (and, for ramp/sined, its derivative), then held or extrapolated
    linearly over the step.  Where nothing is sampled the pieces are merged (exact)."""
    parsed = {name: _parse_spec(spec) for name, spec in specs.items()}
    sampled = any(kind in ("sine", "sined") for kind, _ in parsed.values())
    h_tol = 1e-9 * (times[1] - times[0]) if len(times) > 1 else 0.0
    if sampled:
        breaks = list(times)
    else:
        breaks = [0.0] + sorted({vals[0] for kind, vals in parsed.values() if kind == "step"
                                 and vals[0] > 0.0})
        # a step lands on the first communication point at or after t0
        breaks = [breaks[0]] + [float(times[np.argmax(times >= tb - h_tol)]) for tb in breaks[1:]]
    values, slopes = [], []
    for t_k in breaks:
        u, s = np.zeros(7), np.zeros(7)
        for name, (kind, vals) in parsed.items():
            j = ref.INPUTS.index(name)
            u[j], s[j] = _channel_at(kind, vals, t_k, h_tol)
        values.append(u)
        slopes.append(s)
    return ref.sampled_input(breaks, values, slopes)


def smooth_inputs(specs: dict):
    """The smooth signals the specs sample (sine and sined both become amp sin(2 pi f t))."""
    parsed = {ref.INPUTS.index(n): _parse_spec(s) for n, s in specs.items()}
    for kind, _ in parsed.values():
        assert kind in ("sine", "sined", "ramp", "const"), kind

    def u(t):
        out = np.zeros(7)
        for j, (kind, vals) in parsed.items():
            if kind == "const":
                out[j] = vals[0]
            elif kind == "ramp":
                out[j] = vals[0] * t
            else:
                out[j] = vals[0] * math.sin(2 * math.pi * vals[1] * t)
        return out

    def ud(t):
        out = np.zeros(7)
        for j, (kind, vals) in parsed.items():
            if kind == "ramp":
                out[j] = vals[0]
            elif kind in ("sine", "sined"):
                w = 2 * math.pi * vals[1]
                out[j] = vals[0] * w * math.cos(w * t)
        return out

    return ref.smooth_input(u, ud)


def reference_run(case: dict, times: np.ndarray, smooth: bool = False) -> dict:
    if case.get("contact") != "bilateral" or "coupling" not in case:
        raise ValueError(f"the reference is the bilateral model: set coupling and "
                         f"contact=bilateral in the case explicitly ({case})")
    params = {k: v for k, v in case.items() if k in PARAM_NAMES}
    q0 = tuple(case.get(k, 0.0) for k in INITIAL_NAMES[:3])
    qd0 = tuple(case.get(k, 0.0) for k in INITIAL_NAMES[3:])
    specs = {k: v for k, v in case.items() if k in ref.INPUTS}
    inputs = smooth_inputs(specs) if smooth else master_inputs(specs, times)
    return ref.simulate(params, times, q0=q0, qd0=qd0, inputs=inputs)


def rust_run(case: dict, t_end: float, h: float, **extra) -> dict:
    args = dict(case)
    args.update(t_end=t_end, h=h, **extra)
    out = run_simulate(args)
    times = ref.communication_times(t_end, h)
    assert len(out["t"]) == len(times), (
        f"expected {len(times)} rows (t = 0 and every communication step), got {len(out['t'])}")
    np.testing.assert_allclose(out["t"], times, rtol=0, atol=1e-12 * max(1.0, t_end),
                               err_msg="communication times")
    return out


def normalized_errors(rust: dict, refo: dict, names) -> dict:
    errs = {}
    for name in names:
        peak = float(np.max(np.abs(refo[name])))
        diff = float(np.max(np.abs(rust[name] - refo[name])))
        errs[name] = diff / peak if peak > 0 else diff
    return errs


def assert_matches(rust: dict, refo: dict, names, tol: float, label: str):
    errs = normalized_errors(rust, refo, names)
    bad = {k: v for k, v in errs.items() if not (v <= tol)}
    detail = ", ".join(f"{k}: {v:.3e}" for k, v in errs.items())
    worst = {}
    for k in bad:
        i = int(np.argmax(np.abs(rust[k] - refo[k])))
        worst[k] = (float(refo["t"][i]), float(rust[k][i]), float(refo[k][i]))
    assert not bad, (f"{label}: max|rust - ref| / peak|ref| above {tol:g}: {detail}; "
                     f"worst (t, rust, ref): {worst}")


# ----------------------------------------------------------------------------------------------
# (a) the exact solver against solve_ivp
# ----------------------------------------------------------------------------------------------
K_F = 4348.983075287496
C_F = 29.187805874412724

CASES = {
    # the thesis run: initial conditions only (Figures 14, 15), 2 s
    "thesis_initial_conditions": dict(**THESIS, **THESIS_IC),
    # inputs held constant from t = 0 (initial rates are the physical rates whatever the inputs)
    "held_constant_inputs": dict(**THESIS, **THESIS_IC, z_rl="const:0.01", z_fr="const:-0.006",
                                 F_y="const:15.0", M_x="const:-2.0", M_z="const:3.0"),
    # ramped inputs given with their derivatives (first-order hold, exact)
    "ramped_inputs": dict(**THESIS, y_dot_0=0.05, theta_x_dot_0=-0.1, z_rl="ramp:0.01",
                          z_rr="ramp:-0.005", z_fl="ramp:0.008", F_y="ramp:4.0",
                          M_z="ramp:-1.5"),
    # an ideal step on the rear pair at t0 = 0.5 s
    "rear_pair_step": dict(**THESIS, z_rl="step:0.5:0.01", z_rr="step:0.5:0.008"),
    # the consistent four-wheel geometry
    "full_coupling": dict(**FULL_BILATERAL, **THESIS_IC, z_rl="step:0.5:0.01",
                          z_rr="step:0.5:0.008", z_fl="step:1.0:-0.005", M_x="ramp:1.0"),
    # Appendix C: stiffer rear wheels
    "appendix_c_kr_2kf": dict(**THESIS, k_r=2 * K_F, **THESIS_IC, z_rl="step:0.5:0.01",
                              z_rr="step:0.5:0.008"),
    "appendix_c_kr_2kf_cr_2cf_full": dict(**FULL_BILATERAL, k_r=2 * K_F, c_r=2 * C_F,
                                          theta_x_0=0.016, z_fr="step:0.5:0.01",
                                          z_rl="ramp:0.004"),
    # Appendix B: compliant front mount, with a front step (the pin jumps)
    "appendix_b_compliant": dict(**THESIS, front_mount="compliant", k_2=2.0e4, c_2=200.0,
                                 **THESIS_IC, z_fl="step:0.5:0.01", z_fr="step:0.5:0.004",
                                 z_rr="ramp:0.003"),
    # Appendix B with inputs held from t = 0 (the pin starts at the static balance)
    "appendix_b_compliant_held_full": dict(**FULL_BILATERAL, front_mount="compliant", k_2=2.0e4,
                                           c_2=200.0, theta_z_0=0.0293, z_fl="const:0.01",
                                           z_fr="const:0.006", z_rl="step:1.0:-0.004"),
}


def _case_ids(cases):
    return list(cases)


@pytest.mark.parametrize("name", _case_ids(CASES))
def test_exact_solver_states_match_solve_ivp(name):
    case = CASES[name]
    t_end, h = 2.0, 0.001
    rust = rust_run(case, t_end, h)
    refo = reference_run(case, ref.communication_times(t_end, h))
    assert_matches(rust, refo, STATES, 1e-9, name)


@pytest.mark.parametrize("name", _case_ids(CASES))
def test_exact_solver_further_outputs_match_solve_ivp(name):
    """Accelerations, pin displacement, wheel forces and loads (docs/rover.md, "Outputs")."""
    case = CASES[name]
    t_end, h = 2.0, 0.001
    rust = rust_run(case, t_end, h)
    refo = reference_run(case, ref.communication_times(t_end, h))
    assert_matches(rust, refo, FURTHER, 1e-9, name)


def test_variable_communication_step_lands_on_t_end():
    """h = 0.0137 does not divide 2 s: the last step is shortened; still exact."""
    case = dict(**FULL_BILATERAL, **THESIS_IC, y_dot_0=-0.02, z_rl="ramp:0.01",
                z_fr="ramp:-0.004", M_z="ramp:2.0")
    t_end, h = 2.0, 0.0137
    rust = rust_run(case, t_end, h)
    refo = reference_run(case, ref.communication_times(t_end, h))
    assert_matches(rust, refo, STATES + FURTHER, 1e-9, "h=0.0137")


@pytest.mark.parametrize("kind", ["sine", "sined"])
@pytest.mark.parametrize("h", [0.001, 0.0137])
def test_sampled_road_is_integrated_exactly(kind, h):
    """A sine sampled at the communication points and held (or extrapolated with its
    derivative) is, for the model, a piecewise constant (linear) input with steps: the exact
    solver must reproduce that piecewise answer, impulses included."""
    case = dict(**THESIS, z_fl=f"{kind}:0.005:3", z_fr=f"{kind}:0.005:3",
                z_rl=f"{kind}:0.002:5")
    t_end = 2.0
    rust = rust_run(case, t_end, h)
    refo = reference_run(case, ref.communication_times(t_end, h))
    assert_matches(rust, refo, STATES + FURTHER, 1e-9, f"{kind} h={h}")


@pytest.mark.parametrize("kind", ["sine", "sined"])
def test_sampled_road_compliant_mount_is_integrated_exactly(kind):
    case = dict(**THESIS, front_mount="compliant", k_2=2.0e4, c_2=200.0,
                z_fl=f"{kind}:0.005:3", z_fr=f"{kind}:0.004:3")
    t_end, h = 2.0, 0.002
    rust = rust_run(case, t_end, h)
    refo = reference_run(case, ref.communication_times(t_end, h))
    assert_matches(rust, refo, STATES + FURTHER, 1e-9, f"compliant {kind}")


# ----------------------------------------------------------------------------------------------
# (b) a sampled smooth road converges to the smooth answer: O(h) held, O(h^2) with derivatives
# ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kind,lo,hi", [("sine", 1.7, 2.3), ("sined", 3.4, 4.6)])
def test_sampled_road_converges_to_smooth_answer(kind, lo, hi):
    case = dict(**THESIS, z_fl=f"{kind}:0.005:3", z_fr=f"{kind}:0.005:3")
    t_end = 2.0
    common = ref.communication_times(t_end, 0.002)
    smooth = reference_run(case, common, smooth=True)
    errs = []
    for h in (0.002, 0.001):
        rust = rust_run(case, t_end, h)
        stride = int(round(0.002 / h))
        y = rust["y"][::stride]
        np.testing.assert_allclose(rust["t"][::stride], common, atol=1e-12)
        errs.append(float(np.max(np.abs(y - smooth["y"]))))
    ratio = errs[0] / errs[1]
    assert lo <= ratio <= hi, (
        f"{kind}: error in y vs the smooth solution {errs[0]:.4e} (h=0.002), {errs[1]:.4e} "
        f"(h=0.001): ratio {ratio:.4f}, expected in [{lo}, {hi}]")


# ----------------------------------------------------------------------------------------------
# (c) Appendix B tends to the pinned model as k_2, c_2 = k_2/1000 grow
# ----------------------------------------------------------------------------------------------
def test_compliant_mount_tends_to_pinned():
    base = dict(**THESIS, **THESIS_IC, z_fl="step:0.5:0.01", z_fr="step:0.5:0.01")
    t_end, h = 2.0, 0.01
    pinned = rust_run(dict(base, front_mount="pinned"), t_end, h, solver="exact")
    names = STATES
    peaks = {n: float(np.max(np.abs(pinned[n]))) for n in names}
    diffs = {}
    for k2 in (1e6, 1e8, 1e10, 1e12):
        comp = rust_run(dict(base, front_mount="compliant", k_2=k2, c_2=k2 / 1000.0), t_end, h,
                        solver="exact")
        for n in HEADER:
            assert np.all(np.isfinite(comp[n])), f"k_2={k2:g}: {n} not finite"
        assert np.max(np.abs(comp["y"])) <= 2 * peaks["y"], f"k_2={k2:g}: unstable"
        diffs[k2] = {n: float(np.max(np.abs(comp[n] - pinned[n]))) / peaks[n] for n in names}
    table = "; ".join(f"k_2={k:g}: " + ", ".join(f"{n} {v:.2e}" for n, v in d.items())
                      for k, d in diffs.items())
    for n in names:
        assert diffs[1e12][n] < 1e-7, f"{n}: difference to pinned at k_2=1e12 too large: {table}"
        for k_lo, k_hi in ((1e6, 1e8), (1e8, 1e10)):
            ratio = diffs[k_lo][n] / diffs[k_hi][n]
            # ~ 1/k_2: a factor 100 in k_2 gives a factor ~100 (allow 50..200)
            assert 50.0 <= ratio <= 200.0, (
                f"{n}: difference falls by {ratio:.1f} from k_2={k_lo:g} to {k_hi:g}: {table}")


# ----------------------------------------------------------------------------------------------
# The euler solver is the DYNAMO listing (inputs zero)
# ----------------------------------------------------------------------------------------------
def _dynamo_euler(p, x0, times, dt):
    """Appendix A: every level updated from the rates of the previous instant, with the
    listing's coefficients; a communication step not a multiple of dt ends with a shorter step."""
    L = ref.listing_coefficients(p)
    A = np.zeros((6, 6))
    A[0, 3] = A[1, 4] = A[2, 5] = 1.0
    A[3] = [L["A12"], L["B12"], L["C12"], L["A11"], L["B11"], L["C11"]]
    A[4] = [L["A22"], L["B22"], 0.0, L["A21"], L["B21"], 0.0]
    A[5] = [L["A32"], 0.0, L["C32"], L["A31"], 0.0, L["C31"]]
    x = np.array(x0, float)
    out = [x.copy()]
    for t_a, t_b in zip(times[:-1], times[1:]):
        H = t_b - t_a
        n = int(math.floor(H / dt + 1e-9))
        steps = [dt] * n
        rest = H - n * dt
        if rest > 1e-9 * dt:
            steps.append(rest)
        for s in steps:
            x = x + s * (A @ x)
        out.append(x.copy())
    return np.array(out)


@pytest.mark.parametrize("h", [0.02, 0.0137])
def test_euler_solver_is_the_dynamo_listing(h):
    t_end = 1.0
    rust = rust_run(dict(THESIS, **THESIS_IC), t_end, h, solver="euler", solver_step=0.001)
    times = ref.communication_times(t_end, h)
    x0 = [THESIS_IC["y_0"], THESIS_IC["theta_x_0"], THESIS_IC["theta_z_0"], 0.0, 0.0, 0.0]
    X = _dynamo_euler(ref.thesis_params(), x0, times, 0.001)
    refo = {n: X[:, j] for j, n in enumerate(STATES)}
    refo["t"] = times
    assert_matches(rust, refo, STATES, 1e-10, f"euler h={h}")
