"""The study runner's throughput against a plain fmpy FMU2Slave master on the README's bump
study: Terrain.fmu -> MarsRover.fmu as system/OspSystemStructure.xml connects them (Mars
g = 3.72076), contact = 2 (unilateral), coupling = 2 (full), 3 s at 1 ms, the 100 x 100 grid of
k_f (2000..8000 N/m) by c_f (10..120 N s/m); metrics peak |y''|, least front-left load, time in
the air.

    .venv/bin/python tests/python/bench_study.py [--fmpy-runs N] [--runner-runs N] [--quick]

The fmpy side (study_reference.py: the runner's calls in the runner's order, through fmpy's
FMU2Slave, metrics folded in Python) runs the first --fmpy-runs points of the grid (200) and is
extrapolated to the 10,000; the runner's side is `target/release/study-bench` (cargo build
--release -p fmi_study) on 1 and 2 threads over --runner-runs points (10,000). The first points
of both are checked to agree bit for bit. Prints runs/s (wall clock) and runs per second of the
process's CPU time (less disturbed by other loads of a shared machine), and the ratios.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
import study_reference as ref  # noqa: E402

METRICS = [("rover.y_ddot", "max_abs"), ("rover.N_fl", "min"), ("rover.lift_off", "time_true")]


def grid(n_points):
    pts = []
    for i in range(100):
        for j in range(100):
            if len(pts) == n_points:
                return pts
            pts.append((2000.0 + 6000.0 * i / 99, 10.0 + 110.0 * j / 99))
    return pts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmpy-runs", type=int, default=200)
    ap.add_argument("--runner-runs", type=int, default=10_000)
    ap.add_argument("--quick", action="store_true", help="20 fmpy runs and 500 runner runs only")
    args = ap.parse_args(argv)
    if args.quick:
        args.fmpy_runs, args.runner_runs = 20, 500
    import fmpy

    fmus = REPO / "target" / "fmu"
    bench = REPO / "target" / "release" / "study-bench"
    dirs = []
    try:
        for name in ("Terrain", "MarsRover"):
            d = tempfile.mkdtemp(prefix=f"bench_study_{name}_")
            fmpy.extract(str(fmus / f"{name}.fmu"), d)
            dirs.append(d)
        system = ref.System([("terrain", dirs[0]), ("rover", dirs[1])], ref.OSP_CONNECTIONS)
        common = dict(ref.OSP_START, **{"rover.contact": 2, "rover.coupling": 2})
        pts = grid(args.fmpy_runs)
        t0 = time.perf_counter()
        c0 = time.process_time()
        first = None
        for k, c in pts:
            m = ref.run(system, dict(common, **{"rover.k_f": k, "rover.c_f": c}), METRICS,
                        0.0, 0.001, 3000)
            first = first or m
        fmpy_secs = time.perf_counter() - t0
        fmpy_cpu = time.process_time() - c0
        system.free()
    finally:
        for d in dirs:
            shutil.rmtree(d, ignore_errors=True)
    fmpy_rate = len(pts) / fmpy_secs
    fmpy_cpu_rate = len(pts) / fmpy_cpu
    print(f"fmpy FMU2Slave loop: {len(pts)} runs in {fmpy_secs:.1f} s: {fmpy_rate:.2f} runs/s "
          f"(10,000 runs: {10_000 / fmpy_rate / 60:.0f} min, extrapolated); {fmpy_cpu:.1f} CPU s: "
          f"{fmpy_cpu_rate:.2f} runs per CPU second")
    out = subprocess.run([str(bench), "--runs", str(args.runner_runs), "--threads", "1,2"],
                         capture_output=True, text=True, check=True).stdout
    print(out.rstrip())
    rates = [float(r) for r in re.findall(r"([0-9.]+) runs/s", out)]
    cpu_rates = [float(r) for r in re.findall(r"([0-9.]+) runs per CPU second", out)]
    for t, r, c in zip((1, 2), rates, cpu_rates):
        print(f"runner on {t} thread(s): {r / fmpy_rate:.0f}x the fmpy loop's runs/s, "
              f"{c / fmpy_cpu_rate:.0f}x its runs per CPU second")
    # the first point through the runner's own command line: the same bits as fmpy's
    study = tempfile.mkdtemp(prefix="bench_study_")
    try:
        toml = Path(study) / "study.toml"
        toml.write_text(
            f'system = "{REPO / "system" / "OspSystemStructure.xml"}"\nstop_time = 3.0\n'
            '[start]\n"rover.contact" = 2\n"rover.coupling" = 2\n'
            + "".join(f'[[metric]]\nvariable = "{v}"\nkind = "{k}"\n' for v, k in METRICS))
        runs = Path(study) / "runs.csv"
        runs.write_text(f"rover.k_f,rover.c_f\n{pts[0][0]!r},{pts[0][1]!r}\n")
        res = subprocess.run([str(REPO / "target" / "release" / "study"), str(toml), "--runs",
                              str(runs), "--quiet"], capture_output=True, text=True, check=True,
                             cwd=str(REPO / "system"))
        row = res.stdout.splitlines()[1].split(",")
        got = [float(x) for x in row[4:4 + len(METRICS)]]
        assert [x.hex() for x in got] == [x.hex() for x in first], (got, first)
        print("the first point: the same bits through the runner and the fmpy loop")
    finally:
        shutil.rmtree(study, ignore_errors=True)
    return {"fmpy": fmpy_rate, "fmpy_cpu": fmpy_cpu_rate, "runner": rates, "runner_cpu": cpu_rates}


if __name__ == "__main__":
    main()
