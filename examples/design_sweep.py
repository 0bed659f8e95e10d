"""A design sweep on Dask through the study runner: wheel rates and damping against a bump.

    python examples/design_sweep.py [--quick] [--out DIR] [--grid NKxNC]
                                    [--axis NAME=LO:HI[:N]]... [--design grid|sobol|lhs]
                                    [--samples N] [--seed S] [--chunk N] [--workers N]
                                    [--scheduler ADDRESS] [--k-range LO,HI] [--c-range LO,HI]
                                    [--gravity mars|earth] [--contact unilateral|bilateral]
                                    [--height H] [--no-progress]

Every design point is one co-simulation of Terrain.fmu -> MarsRover.fmu over a half-sine bump
(1 cm x 0.3 m at 1 m/s, Mars gravity by default; 1 ms communication step, the terrain's ground
rates zdot_* driving the rover's zdot_* as system/OspSystemStructure.xml connects them, full
roll-pitch coupling), run by the study runner (study/, `pip install ./study`): the runs go to
the Dask cluster in chunks, one task per chunk (--chunk runs each), and each task runs its chunk
natively.  Metrics of each point: the peak vertical acceleration |y''|, the peak pitch angle
|theta_z|, whether a wheel lifts off, and the time a wheel spends in the air.  The wheels follow
the unilateral contact law (--contact unilateral, the default: they push and never pull, leave
the ground and land again); --contact bilateral runs the thesis's linear wheels.  Writes
DIR/design_sweep.png (maps for a two-axis grid, scatter plots otherwise) and
DIR/design_sweep.csv (one row per point: the design's axes and the metrics) and prints the
throughput in simulations per second.

Designs:
  - a full grid (--design grid, the default): by default k (k_r = k_f) by c (c_r = c_f), 20x20
    (--grid NKxNC; --quick: a 3x3 grid instead of 20x20 unless --grid is given, and a
    lower-resolution figure); with --axis, over any axes, each separately: k_r, k_f, c_r, c_f
    (or k, c for both axles), e.g. --axis k_f=2000:8000:10 --axis c_f=10:120:10;
  - a Sobol or Latin hypercube design (--design sobol|lhs, scipy.stats.qmc) of --samples points
    over the --axis ranges (default: k and c), seeded by --seed.

The cluster: by default a LocalCluster of --workers processes (default 2) with one thread each;
--scheduler ADDRESS (e.g. tcp://10.0.0.5:8786) uses an existing cluster, whose workers need
Python with numpy and fmi_study (the FMUs are sent with the tasks; no shared file system is
needed).  The 10,000-point sweep:

    python examples/design_sweep.py --grid 100x100 --workers 2

--k-range defaults to 2000,8000 N/m and --c-range to 10,120 N s/m around the thesis's
k = 4349 N/m (298 lbf/ft) and c = 29.2 N s/m (2 lbf s/ft).
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rover_cosim as rc  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SYSTEM = REPO / "system" / "OspSystemStructure.xml"
TERRAIN = {"speed": 1.0, "height": 0.01, "length": 0.3, "feature_start": 0.5}
GRAVITY = {"mars": rc.G_MARS, "earth": rc.G_EARTH}
CONTACT = {"unilateral": 2, "bilateral": 1}
STEP = 0.001
# an axis of the design -> the rover's parameters it sets
AXES = {"k": ("k_r", "k_f"), "c": ("c_r", "c_f"), "k_r": ("k_r",), "k_f": ("k_f",),
        "c_r": ("c_r",), "c_f": ("c_f",)}
UNITS = {"k": "N/m", "c": "N s/m"}
METRICS = {"peak_y_ddot": ("rover.y_ddot", "max_abs"),
           "peak_theta_z": ("rover.theta_z", "max_abs"),
           "air_time": ("rover.lift_off", "time_true")}
LIFT_COLOURS = {False: "#4c9be8", True: "#e8554c"}
THESIS = {"k": 4348.983075287496, "c": 29.187805874412724}


def parse_grid(text):
    nk, nc = (int(v) for v in text.lower().split("x"))
    if nk < 1 or nc < 1:
        raise argparse.ArgumentTypeError("grid sizes must be >= 1")
    return nk, nc


def parse_range(text):
    lo, hi = (float(v) for v in text.split(","))
    return lo, hi


def parse_axis(text):
    """NAME=LO:HI[:N] -> (name, lo, hi, n or None)."""
    try:
        name, rng = text.split("=", 1)
        parts = rng.split(":")
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) > 2 else None
    except (ValueError, IndexError):
        raise argparse.ArgumentTypeError(f"{text}: not NAME=LO:HI[:N]") from None
    if name not in AXES:
        raise argparse.ArgumentTypeError(f"{name}: not an axis ({', '.join(AXES)})")
    if n is not None and n < 1:
        raise argparse.ArgumentTypeError(f"{text}: N must be >= 1")
    return name, lo, hi, n


def grid_values(lo, hi, n):
    return np.array([lo]) if n == 1 else np.linspace(lo, hi, n)


def design(axes, kind="grid", samples=64, seed=0):
    """The design's points: {axis: array}, one entry per point; a grid in C order (the last
    axis fastest)."""
    names = [a[0] for a in axes]
    if kind == "grid":
        values = [grid_values(lo, hi, n or 2) for _, lo, hi, n in axes]
        mesh = np.meshgrid(*values, indexing="ij")
        return {name: m.ravel() for name, m in zip(names, mesh)}
    from scipy.stats import qmc

    d = len(axes)
    sampler = qmc.Sobol(d, scramble=True, seed=seed) if kind == "sobol" else \
        qmc.LatinHypercube(d, seed=seed)
    unit = sampler.random(samples)
    pts = qmc.scale(unit, [a[1] for a in axes], [a[2] for a in axes])
    return {name: pts[:, j] for j, name in enumerate(names)}


def stop_time(terrain, h=STEP):
    """The bump's last kink plus 0.75 s, on a communication point."""
    t = rc.bump_times(terrain)[-1] + 0.75
    return round(t / h) * h


def study_kwargs(g, terrain, contact):
    """The study of each point but its design values (fmi_study.run's keyword arguments)."""
    start = {"rover.g": g, "rover.contact": contact, "rover.coupling": 2}
    start.update({f"terrain.{k}": v for k, v in terrain.items()})
    return dict(system=str(SYSTEM), metrics=METRICS, stop_time=stop_time(terrain), step=STEP,
                start=start, fmus={"terrain": str(rc.terrain_fmu_path()),
                                   "rover": str(rc.rover_fmu_path())})


def runs_table(points):
    """The runs: each design axis to the rover's parameters it sets."""
    runs = {}
    for axis, values in points.items():
        for p in AXES[axis]:
            runs[f"rover.{p}"] = np.asarray(values, dtype=float)
    return runs


def run_sweep(client, points, g, terrain, contact=2, chunk=250, progress=True):
    """Every point on the Dask client, one task per chunk of runs; returns (the runner's
    table, seconds)."""
    import fmi_study

    t0 = time.perf_counter()
    table = fmi_study.run_distributed(client, runs=runs_table(points), chunk_size=chunk,
                                      progress=progress, **study_kwargs(g, terrain, contact))
    return table, time.perf_counter() - t0


def write_csv(points, table, out: Path) -> Path:
    """The sweep's data, one row per point: the axes (N/m, N s/m), peak |y''| (m/s^2), peak
    |theta_z| (rad), lift_off (0 or 1), air_time (s)."""
    p = out / "design_sweep.csv"
    names = list(points)
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names + ["peak_y_ddot", "peak_theta_z", "lift_off", "air_time"])
        for i in range(len(table["status"])):
            w.writerow([repr(float(points[a][i])) for a in names]
                       + [repr(float(table["peak_y_ddot"][i])),
                          repr(float(table["peak_theta_z"][i])),
                          int(table["air_time"][i] > 0), repr(float(table["air_time"][i]))])
    return p


def unit(axis):
    return UNITS[axis[0]]


def label(axis):
    """An axis's name on a plot (k and c set both axles)."""
    return {"k": "k = k_r = k_f", "c": "c = c_r = c_f"}.get(axis, axis)


def plot(points, metrics, shape, g_name, terrain, out: Path, dpi: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    names = list(points)
    panels = [("peak_y_ddot", "peak |y''| [m/s^2]"), ("peak_theta_z", "peak |theta_z| [deg]"),
              ("lift_off", "lift-off")]
    if metrics["air_time"].any():
        panels.append(("air_time", "time with a wheel in the air [ms]"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 4.2))
    ya, xa = names[0], names[1] if len(names) > 1 else names[0]
    gridded = shape is not None and len(shape) == 2
    for ax, (key, title) in zip(axes, panels):
        z = metrics[key].astype(float)
        if key == "peak_theta_z":
            z = np.degrees(z)
        if key == "air_time":
            z = 1000.0 * z
        cmap = ListedColormap([LIFT_COLOURS[False], LIFT_COLOURS[True]]) if key == "lift_off" \
            else "viridis"
        norm = BoundaryNorm([-0.5, 0.5, 1.5], 2) if key == "lift_off" else None
        if gridded:
            m = ax.pcolormesh(points[xa].reshape(shape)[0], points[ya].reshape(shape)[:, 0],
                              z.reshape(shape), shading="nearest", cmap=cmap, norm=norm)
        else:
            m = ax.scatter(points[xa], points[ya], c=z, s=14, cmap=cmap, norm=norm)
        if key != "lift_off":
            fig.colorbar(m, ax=ax)
        ax.plot([THESIS[xa[0]]], [THESIS[ya[0]]], "w*", ms=10, mec="k", label="thesis vehicle")
        ax.set_xlabel(f"{label(xa)} [{unit(xa)}]")
        ax.set_ylabel(f"{label(ya)} [{unit(ya)}]")
        ax.set_title(title, fontsize=10)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[2].legend(handles=[Patch(color=LIFT_COLOURS[False], label="every wheel stays loaded"),
                            Patch(color=LIFT_COLOURS[True], label="a wheel lifts off"),
                            axes[2].lines[0]], fontsize=8, loc="upper right")
    what = " x ".join(str(s) for s in shape) if gridded else f"{len(points[ya])}"
    fig.suptitle(f"Design sweep: {terrain['height'] * 100:g} cm x {terrain['length']:g} m bump at "
                 f"{terrain['speed']:g} m/s, {g_name} gravity, {what} co-simulations")
    return rc.save_figure(fig, out, "design_sweep.png", dpi)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="shorter: a 3x3 grid instead of 20x20 (unless --grid is given) and a "
                         "lower-resolution figure")
    ap.add_argument("--out", default=None,
                    help="directory for the PNG and the CSV (target/examples)")
    ap.add_argument("--grid", type=parse_grid, default=None,
                    help="NKxNC points, k by c (default 20x20; 100x100 is 10,000 points)")
    ap.add_argument("--axis", type=parse_axis, action="append", default=None,
                    help="NAME=LO:HI[:N], repeatable: an axis of the design (k_r, k_f, c_r, "
                         "c_f; k, c for both axles), N points on a grid")
    ap.add_argument("--design", choices=("grid", "sobol", "lhs"), default="grid",
                    help="a full grid (default), or a Sobol or Latin hypercube design")
    ap.add_argument("--samples", type=int, default=64, help="points of a Sobol/LHS design (64)")
    ap.add_argument("--seed", type=int, default=0, help="seed of a Sobol/LHS design (0)")
    ap.add_argument("--chunk", type=int, default=250, help="runs per Dask task (250)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes (2)")
    ap.add_argument("--scheduler", default=None,
                    help="address of an existing Dask scheduler instead of a LocalCluster")
    ap.add_argument("--k-range", type=parse_range, default=(2000.0, 8000.0),
                    help="LO,HI of k in N/m (2000,8000)")
    ap.add_argument("--c-range", type=parse_range, default=(10.0, 120.0),
                    help="LO,HI of c in N s/m (10,120)")
    ap.add_argument("--gravity", choices=sorted(GRAVITY), default="mars")
    ap.add_argument("--contact", choices=sorted(CONTACT), default="unilateral",
                    help="the wheels' contact law (unilateral: they may leave the ground)")
    ap.add_argument("--height", type=float, default=TERRAIN["height"],
                    help=f"bump height, m ({TERRAIN['height']})")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = ap.parse_args(argv)
    out = rc.out_dir(args.out)
    rc.check_fmus(rc.rover_fmu_path(), rc.terrain_fmu_path())
    if args.axis:
        axes = args.axis
    else:
        nk, nc = args.grid or ((3, 3) if args.quick else (20, 20))
        axes = [("k", *args.k_range, nk), ("c", *args.c_range, nc)]
    if args.design != "grid":
        axes = [(a[0], a[1], a[2], None) for a in axes]
    points = design(axes, args.design, args.samples, args.seed)
    shape = tuple(len(grid_values(lo, hi, n or 2)) for _, lo, hi, n in axes) \
        if args.design == "grid" else None
    g = GRAVITY[args.gravity]
    terrain = dict(TERRAIN, height=args.height)

    from dask.distributed import Client, LocalCluster

    cluster = None
    t_start = time.perf_counter()
    if args.scheduler:
        client = Client(args.scheduler)
        where = f"the cluster at {args.scheduler}"
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0")
        client = Client(cluster)
        where = f"a LocalCluster of {args.workers} worker processes"
    try:
        n_workers = len(client.scheduler_info()["workers"])
        t_ready = time.perf_counter()
        table, elapsed = run_sweep(client, points, g, terrain, CONTACT[args.contact],
                                   chunk=args.chunk, progress=not args.no_progress)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    bad = [m for s, m in zip(table["status"], table["message"]) if s != "ok"]
    if bad:
        raise SystemExit(f"{len(bad)} runs failed; the first: {bad[0]}")
    n = len(table["status"])
    metrics = {"peak_y_ddot": np.asarray(table["peak_y_ddot"], dtype=float),
               "peak_theta_z": np.asarray(table["peak_theta_z"], dtype=float),
               "air_time": np.asarray(table["air_time"], dtype=float)}
    metrics["lift_off"] = metrics["air_time"] > 0.0
    throughput = n / elapsed
    print(f"Design sweep ({args.design}): {n} traverses of a {args.height * 100:g} cm bump on "
          f"{where} ({n_workers} workers), {args.gravity} gravity, axes "
          f"{', '.join(points)}")
    print(f"  cluster start {t_ready - t_start:.1f} s; sweep {elapsed:.2f} s: "
          f"throughput {throughput:.1f} simulations/s")
    print(f"  peak |y''| from {metrics['peak_y_ddot'].min():.3f} to "
          f"{metrics['peak_y_ddot'].max():.3f} m/s^2; peak |theta_z| from "
          f"{np.degrees(metrics['peak_theta_z'].min()):.3f} to "
          f"{np.degrees(metrics['peak_theta_z'].max()):.3f} deg; lift-off at "
          f"{int(metrics['lift_off'].sum())} of {n} points ({args.contact} contact)")
    if args.contact == "unilateral":
        print(f"  time with a wheel in the air from {1000 * metrics['air_time'].min():.0f} to "
              f"{1000 * metrics['air_time'].max():.0f} ms per traverse")
    ok = ~metrics["lift_off"]
    if ok.any():
        i = int(np.argmin(np.where(ok, metrics["peak_y_ddot"], np.inf)))
        where_best = ", ".join(f"{a} = {points[a][i]:.1f} {unit(a)}" for a in points)
        print(f"  smoothest ride without lift-off: {where_best}, peak |y''| = "
              f"{metrics['peak_y_ddot'][i]:.3f} m/s^2")
    if shape is not None and len(shape) == 2:
        grid_metrics = {k: v.reshape(shape) for k, v in metrics.items()}
    else:
        grid_metrics = metrics
    p = plot(points, metrics, shape, args.gravity.capitalize(), terrain, out,
             dpi=70 if args.quick else 130)
    print(f"wrote {p}")
    data = write_csv(points, table, out)
    print(f"wrote {data}")
    return {"points": points, "shape": shape, "g": g, "terrain": terrain, "table": table,
            "metrics": grid_metrics, "throughput": throughput, "elapsed": elapsed,
            "n_workers": n_workers, "png": str(p), "csv": str(data),
            "study": study_kwargs(g, terrain, CONTACT[args.contact])}


if __name__ == "__main__":
    main()
