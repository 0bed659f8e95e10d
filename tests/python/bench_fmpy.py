"""Timing of the built MarsRover.fmu through fmpy against scipy's solve_ivp on the same problem.

Not a test (no thresholds, not collected by pytest): a benchmark that prints a table.

    .venv/bin/python tests/python/bench_fmpy.py            # full: 7 runs each, Dask 200 points
    .venv/bin/python tests/python/bench_fmpy.py --quick    # CI: 3 runs, 2 s, Dask 20 points
    MARS_ROVER_FMU=path/to/MarsRover.fmu ... (default: target/fmu/MarsRover.fmu)

Problem: the thesis run (free response from y = 0.041 ft, theta_x = 0.016 rad, theta_z =
0.0293 rad, all inputs zero, pinned front axle, the thesis's model: coupling = 1 and
contact = 1, set explicitly) for 10 s (2 s with --quick), sampled on a 1 ms grid.

  * fmpy:   simulate_fmu at step_size = output_interval = 1 ms, exact solver (the FMU's
            default), on the FMU extracted once; the first call, which also unzips, validates
            and loads, is timed separately.
  * scipy:  solve_ivp of x' = A x (A from reference.py's state_matrices, independent of the
            Rust code) with RK45 and LSODA (and DOP853) at rtol = 1e-9, atol = 1e-12, and at
            rtol = 1e-13, atol = 1e-16 (near the FMU's accuracy), dense_output=True, evaluated
            on the same 1 ms grid (the evaluation is timed too).
  * fmpy ME: the same archive as a model-exchange FMU, fmpy's CVode (BDF) at rtol 1e-6 and
            1e-10, the outputs on the same 1 ms grid.
  * exact:  x(t_k) = expm(A t_k) x0 with scipy.linalg.expm on every grid point.

Error: max over the grid and the six states of |x - x_exact| / max_t |x_exact| (per state).

Dask: the throughput of a parameter sweep (k_r, c_r over a grid) of N fmpy simulations (2 s at
1 ms each) on a dask.distributed LocalCluster with 1 and with 2 worker processes (one thread
each). If examples/design_sweep.py exists it is not run here: it has its own command line.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.integrate
import scipy.linalg

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
import reference as ref  # noqa: E402

FT = ref.FT
THESIS_IC = {"y_0": 0.041 * FT, "theta_x_0": 0.016, "theta_z_0": 0.0293}
# The thesis's model (coupling = 1, contact = 1), set explicitly: the defaults are the full
# coupling and unilateral contact since 2026-12-24.
THESIS = {"coupling": 1, "contact": 1}
THESIS_START = {**THESIS, **THESIS_IC}
STATES = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot"]
H = 1e-3


def fmu_path() -> Path:
    env = os.environ.get("MARS_ROVER_FMU")
    return Path(env) if env else REPO / "target" / "fmu" / "MarsRover.fmu"


def shown(path: Path) -> str:
    """The path as printed: relative to the repository when inside it, so that the output does
    not depend on where the repository is."""
    try:
        return str(path.resolve().relative_to(REPO))
    except ValueError:
        return str(path)


def timed(fn, runs: int):
    """Runs fn `runs` times; returns (last result, sorted times in s)."""
    times = []
    out = None
    for _ in range(runs):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return out, sorted(times)


def spread(ts) -> str:
    return f"{min(ts) * 1e3:8.1f} {statistics.median(ts) * 1e3:8.1f} {max(ts) * 1e3:8.1f}"


def exact_solution(A, x0, n: int, block: int = 100):
    """x(k h) = expm(A k h) x0 for k = 0..n-1, with k = j block + i split as
    expm(A i h) expm(A j block h) x0: 2 n / block matrix exponentials (scipy.linalg.expm), each
    grid value the product of two of them (no recursion, so no accumulated rounding)."""
    taus = np.arange(block) * H
    e_tau = scipy.linalg.expm(A[None, :, :] * taus[:, None, None])
    out = np.empty((n, len(x0)))
    for j in range(0, (n + block - 1) // block):
        xj = scipy.linalg.expm(A * (j * block * H)) @ x0
        k0 = j * block
        m = min(block, n - k0)
        out[k0:k0 + m] = e_tau[:m] @ xj
    return out


def rel_error(x, exact) -> float:
    scale = np.max(np.abs(exact), axis=0)
    scale[scale == 0.0] = 1.0
    return float(np.max(np.max(np.abs(x - exact), axis=0) / scale))


# ----------------------------------------------------------------------------------------------
# Dask sweep
# ----------------------------------------------------------------------------------------------
def sweep_point(unzipdir: str, k_r: float, c_r: float, stop: float) -> float:
    """One design point: peak |y| of the thesis run with the given rear wheel rate and damping.
    The model description is read once per worker process."""
    from fmpy import read_model_description, simulate_fmu

    try:
        from distributed import get_worker

        w = get_worker()
        md = getattr(w, "_marsrover_md", None)
        if md is None:
            md = read_model_description(unzipdir)
            w._marsrover_md = md
    except (ImportError, ValueError):
        md = read_model_description(unzipdir)
    r = simulate_fmu(
        unzipdir,
        model_description=md,
        validate=False,
        stop_time=stop,
        step_size=H,
        output_interval=H,
        start_values={**THESIS_START, "k_r": k_r, "c_r": c_r},
        output=["y"],
    )
    return float(np.max(np.abs(r["y"])))


def dask_sweep(unzipdir: str, n_points: int, stop: float, workers_list) -> list[tuple]:
    try:
        import dask
        import distributed
        from distributed import Client, LocalCluster
    except ImportError as e:
        print(f"\nDask sweep skipped: {e} (pip install 'dask[distributed]')")
        return []
    k = np.linspace(0.6, 1.4, int(np.ceil(np.sqrt(n_points)))) * 4348.983075287496
    c = np.linspace(0.5, 2.0, int(np.ceil(n_points / len(k)))) * 29.187805874412724
    points = [(kk, cc) for kk in k for cc in c][:n_points]
    rows = []
    for nw in workers_list:
        t0 = time.perf_counter()
        with LocalCluster(n_workers=nw, threads_per_worker=1, processes=True,
                          dashboard_address=":0", silence_logs=40) as cluster, \
                Client(cluster) as client:
            t_up = time.perf_counter() - t0
            # Warm-up on every worker (imports, model description, library load).
            client.run(sweep_point, unzipdir, k[0], c[0], 0.01)
            t1 = time.perf_counter()
            futs = client.map(sweep_point, [unzipdir] * len(points),
                              [p[0] for p in points], [p[1] for p in points],
                              [stop] * len(points), pure=False)
            peaks = client.gather(futs)
            t_run = time.perf_counter() - t1
        rows.append((nw, len(points), t_up, t_run, len(points) / t_run, max(peaks)))
    print(f"\nDask sweep (dask {dask.__version__}, distributed {distributed.__version__}): "
          f"{len(points)} fmpy simulations of {stop:g} s at 1 ms, k_r x c_r grid")
    print(f"{'workers':>8} {'points':>7} {'cluster up s':>13} {'sweep s':>9} "
          f"{'points/s':>9} {'speedup':>8}")
    base = rows[0][4] if rows else 1.0
    for nw, n, t_up, t_run, thr, _ in rows:
        print(f"{nw:>8} {n:>7} {t_up:>13.2f} {t_run:>9.2f} {thr:>9.1f} {thr / base:>8.2f}")
    return rows


# ----------------------------------------------------------------------------------------------
def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="CI mode: short and few repeats")
    ap.add_argument("--runs", type=int, default=None)
    ap.add_argument("--stop", type=float, default=None, help="simulated time, s")
    ap.add_argument("--sweep-points", type=int, default=None)
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    runs = args.runs or (3 if args.quick else 7)
    stop = args.stop or (2.0 if args.quick else 10.0)
    n_sweep = args.sweep_points or (20 if args.quick else 200)

    import fmpy
    from fmpy import extract, read_model_description, simulate_fmu

    path = fmu_path()
    if not path.is_file():
        print(f"the FMU is missing: {shown(path)} (cargo run --release -p fmu_build)", file=sys.stderr)
        return 2

    print(f"MarsRover FMU through fmpy vs scipy solve_ivp ({'quick' if args.quick else 'full'}):"
          f" thesis run, {stop:g} s on a 1 ms grid, {runs} runs each")
    print(f"python {platform.python_version()}, fmpy {fmpy.__version__}, numpy {np.__version__},"
          f" scipy {scipy.__version__}; {platform.machine()}, {os.cpu_count()} CPUs")
    print(f"FMU: {shown(path)} ({path.stat().st_size} bytes)")

    t = np.round(np.arange(0.0, stop + H / 2, H), 12)
    n = len(t)
    p = ref.thesis_params()
    A, _, _ = ref.state_matrices(p)
    x0 = ref.initial_state(p, q0=(THESIS_IC["y_0"], THESIS_IC["theta_x_0"],
                                  THESIS_IC["theta_z_0"]))
    t0 = time.perf_counter()
    exact = exact_solution(A, x0, n)
    t_exact = time.perf_counter() - t0

    rows = []  # (name, times, error, note)

    # fmpy: the first call (unzip, validate, load) and then on the extracted FMU.
    t0 = time.perf_counter()
    res = simulate_fmu(str(path), stop_time=stop, step_size=H, output_interval=H,
                       start_values=THESIS_START, output=STATES)
    t_cold = time.perf_counter() - t0
    x_cold = np.column_stack([res[s] for s in STATES])
    tmp = tempfile.mkdtemp(prefix="marsrover_bench_")
    try:
        extract(str(path), tmp)
        md = read_model_description(tmp)

        def run_fmpy():
            return simulate_fmu(tmp, model_description=md, validate=False, stop_time=stop,
                                step_size=H, output_interval=H, start_values=THESIS_START,
                                output=STATES)

        res, ts = timed(run_fmpy, runs)
        x = np.column_stack([res[s] for s in STATES])
        if len(res["time"]) != n or np.max(np.abs(res["time"] - t)) > 1e-9:
            print(f"warning: fmpy returned {len(res['time'])} samples, expected {n}")
        rows.append(("fmpy simulate_fmu (exact solver)", ts, rel_error(x[:n], exact),
                     f"{n - 1} DoSteps, {statistics.median(ts) / (n - 1) * 1e6:.1f} us/step"))
        rows.append(("fmpy, first call (unzip+validate+load)", [t_cold],
                     rel_error(x_cold[:n], exact), ""))

        # The same archive as a model-exchange FMU: fmpy's CVode on the FMU's equations.
        for rtol in (1e-6, 1e-10):
            def run_me(rtol=rtol):
                return simulate_fmu(tmp, model_description=md, validate=False, stop_time=stop,
                                    output_interval=H, start_values=THESIS_START, output=STATES,
                                    fmi_type="ModelExchange", solver="CVode",
                                    relative_tolerance=rtol)

            res, ts = timed(run_me, runs)
            keep = np.r_[res["time"][1:] != res["time"][:-1], True]
            xm = np.column_stack([res[s][keep] for s in STATES])
            rows.append((f"fmpy model exchange, CVode rtol {rtol:g}", ts,
                         rel_error(xm[:n], exact), "the importer's solver, outputs every 1 ms"))

        # The floor of stepping from Python: fmpy's FMU2Slave, doStep + getReal(6) per step.
        from fmpy.fmi2 import FMU2Slave

        vr = {v.name: v.valueReference for v in md.modelVariables}
        vr_out = [vr[s] for s in STATES]
        vr_ic = [vr[k] for k in THESIS_IC]
        ic = list(THESIS_IC.values())

        def new_slave():
            # A new FMU2Slave per run: its freeInstance also unloads the library.
            slave = FMU2Slave(guid=md.guid, unzipDirectory=tmp, instanceName="bench",
                              modelIdentifier=md.coSimulation.modelIdentifier)
            slave.instantiate()
            slave.setReal(vr_ic, ic)
            slave.setInteger([vr[k] for k in THESIS], list(THESIS.values()))
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            return slave

        def run_slave():
            slave = new_slave()
            out = np.empty((n, len(STATES)))
            out[0] = slave.getReal(vr_out)
            for k in range(1, n):
                slave.doStep((k - 1) * H, H)
                out[k] = slave.getReal(vr_out)
            slave.terminate()
            slave.freeInstance()
            return out

        xs, ts = timed(run_slave, runs)
        rows.append(("fmpy FMU2Slave loop (doStep+getReal)", ts, rel_error(xs, exact),
                     f"{statistics.median(ts) / (n - 1) * 1e6:.1f} us/step"))

        # The same loop on the library fmpy loaded, calling its C functions directly (the
        # argument types fmpy declared, preallocated arrays): fmpy's own per-call Python
        # (argument conversion, status checks, list building) left out. What remains is
        # ctypes and the FMU.
        import ctypes

        def run_raw():
            slave = new_slave()
            do_step, get_real = slave.dll.fmi2DoStep, slave.dll.fmi2GetReal
            c = slave.component
            vrs = (ctypes.c_uint * len(vr_out))(*vr_out)
            buf = (ctypes.c_double * len(vr_out))()
            view = np.frombuffer(buf, dtype=np.float64)
            m = len(vr_out)
            out = np.empty((n, m))
            get_real(c, vrs, m, buf)
            out[0] = view
            t_k = 0.0
            for k in range(1, n):
                if do_step(c, t_k, H, 1) != 0:
                    raise RuntimeError(f"fmi2DoStep failed at step {k}")
                t_k = k * H
                get_real(c, vrs, m, buf)
                out[k] = view
            slave.terminate()
            slave.freeInstance()
            return out

        xs, ts = timed(run_raw, runs)
        rows.append(("same library, direct ctypes calls", ts, rel_error(xs, exact),
                     f"{statistics.median(ts) / (n - 1) * 1e6:.2f} us/step"))

        def fun(_t, xx):
            return A @ xx

        # At the usual tolerance (rtol 1e-9, atol 1e-12), then at the tightest that scipy
        # accepts without a warning (rtol 1e-13, atol 1e-16): what the same accuracy as the
        # FMU's costs (fewer runs: these are slow).
        for rtol, atol, n_runs in ((1e-9, 1e-12, runs), (1e-13, 1e-16, max(2, runs // 2))):
            for method in ("RK45", "LSODA", "DOP853"):
                # (LSODA in scipy 1.17 needs a callable jac: a constant array fails in its step.)
                kw = {"jac": lambda _t, _x: A} if method == "LSODA" else {}

                def run_ivp(method=method, kw=kw, rtol=rtol, atol=atol):
                    sol = scipy.integrate.solve_ivp(fun, (0.0, stop), x0, method=method,
                                                    rtol=rtol, atol=atol, dense_output=True,
                                                    **kw)
                    assert sol.success, sol.message
                    return sol, sol.sol(t).T

                (sol, xs), ts = timed(run_ivp, n_runs)
                rows.append((f"solve_ivp {method}, rtol {rtol:g}, dense", ts,
                             rel_error(xs, exact),
                             f"{sol.t.size - 1} steps, {sol.nfev} f-evals"))
        rows.append(("exact: scipy expm (two per grid point)", [t_exact], 0.0,
                     f"{2 * ((n + 99) // 100)} expm (reference)"))

        print()
        print(f"{'':42} {'time, ms: min   median      max':>30}  {'rel. error':>10}  note")
        for name, ts, err, note in rows:
            print(f"{name:42} {spread(ts):>30}  {err:10.2e}  {note}")
        def median_of(prefix):
            return statistics.median(next(r[1] for r in rows if r[0].startswith(prefix)))

        f_med = median_of("fmpy simulate_fmu")
        s_med = median_of("fmpy FMU2Slave loop")
        c_med = median_of("same library")
        for name, ts, _, _ in rows:
            if not (name.startswith("solve_ivp") or name.startswith("fmpy model exchange")):
                continue
            r = statistics.median(ts)
            print(f"  {name}: {r / f_med:5.2f}x the time of simulate_fmu, "
                  f"{r / s_med:5.2f}x the FMU2Slave loop, {r / c_med:5.2f}x the direct calls")

        if not args.no_dask:
            dask_sweep(tmp, n_sweep, 2.0, [1, 2])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
