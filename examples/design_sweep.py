"""A design sweep on Dask: wheel rate k and damping c against a bump traverse.

    python examples/design_sweep.py [--quick] [--out DIR] [--grid NKxNC] [--workers N]
                                    [--scheduler ADDRESS] [--k-range LO,HI] [--c-range LO,HI]
                                    [--gravity mars|earth] [--contact unilateral|bilateral]
                                    [--height H] [--no-progress]

Every point of an NK x NC grid of wheel rates k (k_r = k_f) and damping coefficients c
(c_r = c_f) is one co-simulation of Terrain.fmu -> MarsRover.fmu over a half-sine bump (1 cm x
0.3 m at 1 m/s, Mars gravity by default; 1 ms communication step with the terrain's output
derivatives as the rover's input derivatives; examples/rover_cosim.py).  Metrics of each point:
the peak vertical acceleration |y''|, the peak pitch angle |theta_z|, whether any wheel lifts
off, and the time a wheel spends in the air.  The wheels follow the unilateral contact law
(--contact unilateral, the default: they push and never pull, leave the ground and land again);
--contact bilateral runs the thesis's linear wheels (which pull at the ground instead; no time in
the air).  Writes DIR/design_sweep.png (the maps) and DIR/design_sweep.csv (one row per grid
point: k, c and the metrics, the data of the maps) and prints the throughput in simulations per
second.

The points run on a Dask cluster: by default a LocalCluster of --workers processes (default 2)
with one thread each on this machine; --scheduler ADDRESS (e.g. tcp://10.0.0.5:8786) uses an
existing cluster instead, whose workers need Python with numpy and fmpy and a linux64 platform
(the FMUs' bytes and examples/rover_cosim.py are sent to them; no shared file system is needed).

Grids: the default is 20x20 (the picture in the README); --quick shortens the run to a 3x3 grid
(unless --grid is given) and writes the figure at a lower resolution; the 10,000-point sweep is

    python examples/design_sweep.py --grid 100x100 --workers 2

(about 28 simulations/s with two workers on two cores: some 6 minutes; the script prints its
throughput).  --k-range defaults to 2000,8000 N/m and --c-range to 10,120 N s/m around the
thesis's k = 4349 N/m (298 lbf/ft) and c = 29.2 N s/m (2 lbf s/ft).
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

TERRAIN = {"speed": 1.0, "height": 0.01, "length": 0.3, "feature_start": 0.5}
GRAVITY = {"mars": rc.G_MARS, "earth": rc.G_EARTH}


def parse_grid(text):
    nk, nc = (int(v) for v in text.lower().split("x"))
    if nk < 1 or nc < 1:
        raise argparse.ArgumentTypeError("grid sizes must be >= 1")
    return nk, nc


def parse_range(text):
    lo, hi = (float(v) for v in text.split(","))
    return lo, hi


def grid_values(lo, hi, n):
    return np.array([lo]) if n == 1 else np.linspace(lo, hi, n)


def run_sweep(client, ks, cs, g, terrain=TERRAIN, h=0.001, progress=True, contact=2):
    """All points on the Dask client; returns (list of metric dicts in grid order, seconds)."""
    from dask.distributed import as_completed

    # the workers import rover_cosim from their upload directory (load=False: the scheduler of a
    # LocalCluster lives in this process, and loading would re-import the module here)
    client.upload_file(str(Path(rc.__file__).resolve()), load=False)
    rover_bytes = rc.rover_fmu_path().read_bytes()
    terrain_bytes = rc.terrain_fmu_path().read_bytes()
    [rover_f, terrain_f] = client.scatter([rover_bytes, terrain_bytes], broadcast=True)
    t0 = time.perf_counter()
    futures = {}
    for i, k in enumerate(ks):
        for j, c in enumerate(cs):
            fut = client.submit(rc.bump_point, rover_f, terrain_f, float(k), float(c), g,
                                terrain, h, None, contact, pure=False)
            futures[fut] = (i, j)
    results = {}
    iterator = as_completed(futures)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(futures), desc="simulations", unit="sim", file=sys.stderr)
    for fut in iterator:
        results[futures[fut]] = fut.result()
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    elapsed = time.perf_counter() - t0
    ordered = [results[(i, j)] for i in range(len(ks)) for j in range(len(cs))]
    return ordered, elapsed


CSV_COLUMNS = ("k", "c", "peak_y_ddot", "peak_theta_z", "lift_off", "air_time")
CONTACT = {"unilateral": 2, "bilateral": 1}
LIFT_COLOURS = {False: "#4c9be8", True: "#e8554c"}


def write_csv(points, out: Path) -> Path:
    """The sweep's data, one row per grid point (k, c in N/m, N s/m; peak |y''| in m/s^2, peak
    |theta_z| in rad; lift_off 0 or 1; air_time in s), in grid order: the numbers the maps
    show."""
    p = out / "design_sweep.csv"
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for pt in points:
            w.writerow([repr(float(pt["k"])), repr(float(pt["c"])), repr(float(pt["peak_y_ddot"])),
                        repr(float(pt["peak_theta_z"])), int(bool(pt["lift_off"])),
                        repr(float(pt["air_time"]))])
    return p


def plot(ks, cs, metrics, g_name, terrain, out: Path, dpi: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    panels = [("peak_y_ddot", "peak |y''| [m/s^2]"),
              ("peak_theta_z", "peak |theta_z| [deg]"),
              ("lift_off", "lift-off")]
    if metrics["air_time"].any():
        panels.append(("air_time", "time with a wheel in the air [ms]"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 4.2))
    for ax, (key, title) in zip(axes, panels):
        z = metrics[key].astype(float)
        if key == "peak_theta_z":
            z = np.degrees(z)
        if key == "air_time":
            z = 1000.0 * z
        if key == "lift_off":
            # Two categories, two colours and a legend (a 0..1 colour bar would suggest a scale).
            cmap = ListedColormap([LIFT_COLOURS[False], LIFT_COLOURS[True]])
            ax.pcolormesh(cs, ks, z, shading="nearest", cmap=cmap,
                          norm=BoundaryNorm([-0.5, 0.5, 1.5], 2))
        else:
            m = ax.pcolormesh(cs, ks, z, shading="nearest", cmap="viridis")
            fig.colorbar(m, ax=ax)
        ax.plot([29.187805874412724], [4348.983075287496], "w*", ms=10, mec="k",
                label="thesis vehicle")
        ax.set_xlabel("c = c_r = c_f [N s/m]")
        ax.set_ylabel("k = k_r = k_f [N/m]")
        ax.set_title(title, fontsize=10)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[2].legend(handles=[Patch(color=LIFT_COLOURS[False], label="every wheel stays loaded"),
                            Patch(color=LIFT_COLOURS[True], label="a wheel lifts off"),
                            axes[2].lines[0]], fontsize=8, loc="upper right")
    fig.suptitle(f"Design sweep: {terrain['height'] * 100:g} cm x {terrain['length']:g} m bump at "
                 f"{terrain['speed']:g} m/s, {g_name} gravity, "
                 f"{len(ks)} x {len(cs)} co-simulations")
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
    nk, nc = args.grid or ((3, 3) if args.quick else (20, 20))
    ks = grid_values(*args.k_range, nk)
    cs = grid_values(*args.c_range, nc)
    g = GRAVITY[args.gravity]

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
        terrain = dict(TERRAIN, height=args.height)
        points, elapsed = run_sweep(client, ks, cs, g, terrain=terrain,
                                    progress=not args.no_progress,
                                    contact=CONTACT[args.contact])
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    metrics = {key: np.array([p[key] for p in points]).reshape(nk, nc)
               for key in ("peak_y_ddot", "peak_theta_z", "lift_off", "air_time")}
    throughput = len(points) / elapsed
    print(f"Design sweep: {nk} x {nc} = {len(points)} traverses of a {args.height * 100:g} cm bump "
          f"on {where} ({n_workers} workers), {args.gravity} gravity")
    print(f"  cluster start {t_ready - t_start:.1f} s; sweep {elapsed:.2f} s: "
          f"throughput {throughput:.1f} simulations/s")
    print(f"  peak |y''| from {metrics['peak_y_ddot'].min():.3f} to "
          f"{metrics['peak_y_ddot'].max():.3f} m/s^2; peak |theta_z| from "
          f"{np.degrees(metrics['peak_theta_z'].min()):.3f} to "
          f"{np.degrees(metrics['peak_theta_z'].max()):.3f} deg; lift-off at "
          f"{int(metrics['lift_off'].sum())} of {len(points)} points ({args.contact} contact)")
    if args.contact == "unilateral":
        print(f"  time with a wheel in the air from {1000 * metrics['air_time'].min():.0f} to "
              f"{1000 * metrics['air_time'].max():.0f} ms per traverse")
    ok = ~metrics["lift_off"]
    if ok.any():
        i, j = np.unravel_index(np.argmin(np.where(ok, metrics["peak_y_ddot"], np.inf)), ok.shape)
        print(f"  smoothest ride without lift-off: k = {ks[i]:.0f} N/m, c = {cs[j]:.1f} N s/m, "
              f"peak |y''| = {metrics['peak_y_ddot'][i, j]:.3f} m/s^2")
    if nk * nc <= 16:
        print("\n       k [N/m]   c [N s/m]   peak|y''| [m/s^2]  peak|theta_z| [rad]  lift_off"
              "  in the air [ms]")
        for p in points:
            print(f"  {p['k']:12.1f} {p['c']:11.2f} {p['peak_y_ddot']:19.6f} "
                  f"{p['peak_theta_z']:20.6e}  {str(p['lift_off']):8s}  "
                  f"{1000 * p['air_time']:14.0f}")
    p = plot(ks, cs, metrics, args.gravity.capitalize(), terrain, out,
             dpi=70 if args.quick else 130)
    print(f"wrote {p}")
    data = write_csv(points, out)
    print(f"wrote {data}")
    return {"ks": ks, "cs": cs, "g": g, "terrain": terrain, "points": points,
            "metrics": metrics, "throughput": throughput, "elapsed": elapsed,
            "n_workers": n_workers, "png": str(p), "csv": str(data)}


if __name__ == "__main__":
    main()
