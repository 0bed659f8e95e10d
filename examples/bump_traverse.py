"""A bump traverse: Terrain.fmu -> MarsRover.fmu on Earth and on Mars.

    python examples/bump_traverse.py [--quick] [--out DIR] [--speed V] [--height H] [--length L]

The rover drives at V m/s (default 1.0) over a half-sine bump H m high (default 0.02) and L m long
(default 0.3) on both wheel tracks, the rear wheels one wheelbase after the front ones.  The two
FMUs are coupled by a direct master loop (examples/rover_cosim.py) at a 1 ms communication step:
at every communication point the terrain's ground displacements and their exact time derivatives
(fmi2GetRealOutputDerivatives) are set as the rover's inputs and input derivatives.

The rover is the FMU's physical model, set explicitly: wheels that push and never pull
(contact = 2, unilateral: a wheel leaves the ground when its load reaches zero and lands again)
and the full four-wheel geometry (coupling = 2).  The wheel loads N_* are the static share of the
weight m_r g plus the dynamic wheel force; the static loads scale with g, so the same bump that the
rover rides out on Earth (g = 9.80665 m/s^2) lifts its wheels off the ground under Mars gravity
(3.72076 m/s^2): `lift_off` (the FMU's Boolean output) turns true and the loads stay >= 0.

For comparison Mars is also run with the thesis's own model, set explicitly: coupling = 1 (its
equations) and contact = 1 (bilateral: linear wheels that pull at the ground when their load would
fall below zero, which no wheel does).  Prints the peak accelerations, the smallest load of each
wheel, when and which wheels lift off, the time each support spends in the air, and how far the
thesis's model is off once a wheel is in the air; writes DIR/bump_traverse.png (ground, y'',
theta'' and wheel loads on separate axes, the flight phases shaded, the thesis model's loads below
zero marked as not physical).  --quick shortens nothing but the
figure's resolution (70 instead of 130 dpi); the simulations are the same.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rover_cosim as rc  # noqa: E402

LOADS = ("N_rl", "N_rr", "N_fl", "N_fr")
OUTPUTS = ("y", "theta_z", "y_ddot", "theta_x_ddot", "theta_z_ddot") + LOADS
SUPPORTS = ("contact_rl", "contact_rr", "contact_f")
# The runs: gravity and the model. The physical model (the FMU's defaults, set explicitly) on
# Earth and Mars; the thesis's own model on Mars, for comparison.
PHYSICAL = {"coupling": 2, "contact": 2}
THESIS = "Mars (thesis)"
CASES = {"Earth": (rc.G_EARTH, PHYSICAL), "Mars": (rc.G_MARS, PHYSICAL),
         THESIS: (rc.G_MARS, rc.THESIS_MODEL)}


def traverse(g, terrain, h=0.001, rover_fmu=None, terrain_fmu=None, extra=None, model=None):
    """One bump traverse of a model (coupling and contact: PHYSICAL by default); returns the
    recorded run and its figures."""
    t_end = rc.bump_times(terrain)[-1] + 0.75
    run = rc.run_pair(rover_fmu or rc.rover_fmu_path(), terrain_fmu or rc.terrain_fmu_path(),
                      rover=dict(extra or {}, g=g, **(model or PHYSICAL)), terrain=terrain,
                      t_end=t_end, h=h, derivatives=True, outputs=OUTPUTS,
                      booleans=("lift_off",) + SUPPORTS, read="after")
    lift = run["lift_off"]
    # A wheel lifts off: its linear load goes below zero (bilateral) or its support leaves the
    # ground (unilateral).
    flag = {"N_rl": "contact_rl", "N_rr": "contact_rr", "N_fl": "contact_f", "N_fr": "contact_f"}
    off = {w: bool(np.any(run[w] < 0.0) or not np.all(run[flag[w]])) for w in LOADS}
    res = {
        "peak_y_ddot": float(np.max(np.abs(run["y_ddot"]))),
        "peak_theta_z_ddot": float(np.max(np.abs(run["theta_z_ddot"]))),
        "peak_theta_x_ddot": float(np.max(np.abs(run["theta_x_ddot"]))),
        "peak_theta_z": float(np.max(np.abs(run["theta_z"]))),
        "min_load": {w: float(np.min(run[w])) for w in LOADS},
        "lift_off": bool(np.any(lift)),
        "lift_off_wheels": [w for w in LOADS if off[w]],
        "first_lift_off": float(run["t"][np.argmax(lift)]) if np.any(lift) else None,
        "lift_off_time": float(np.sum(lift) * h),
        "static_load": {w: float(run[w][0]) for w in LOADS},
        # time off the ground of each support (unilateral; always 0 under the bilateral law)
        "air_time": {c: float(np.sum(~run[c]) * h) for c in SUPPORTS},
    }
    return run, res


def bilateral_error(bil, uni):
    """How far the thesis's model (bil) is off the physical one (uni) once a wheel is in the air:
    the peaks of |y''| and |theta_z| over the rest of the run under each, and the largest
    difference."""
    (rb, _), (ru, resu) = bil, uni
    if resu["first_lift_off"] is None:
        return None
    k = int(np.argmax(ru["lift_off"]))
    out = {"from": float(ru["t"][k])}
    for n in ("y_ddot", "theta_z"):
        out[n] = {"bilateral": float(np.max(np.abs(rb[n][k:]))),
                  "unilateral": float(np.max(np.abs(ru[n][k:]))),
                  "max_difference": float(np.max(np.abs(rb[n][k:] - ru[n][k:])))}
    return out


def plot(runs, terrain, out: Path, dpi: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(4, 1, figsize=(8, 10.5), sharex=True)
    ax = axes[0]
    any_run = next(iter(runs.values()))[0]
    ax.plot(any_run["t"], any_run["z_fl"] * 100, label="ground under the front wheels")
    ax.plot(any_run["t"], any_run["z_rl"] * 100, label="ground under the rear wheels")
    ax.set_ylabel("z [cm]")
    ax.set_title(f"Bump traverse: {terrain['height'] * 100:g} cm x {terrain['length']:g} m "
                 f"half-sine at {terrain['speed']:g} m/s")
    ax.legend(fontsize=8)
    # Linear and angular accelerations on axes of their own: their units differ.
    styles = {"Earth": (":", 1.0), THESIS: ("--", 1.0), "Mars": ("-", 1.4)}
    ax = axes[1]
    for name, (run, res) in runs.items():
        ls, lw = styles[name]
        ax.plot(run["t"], run["y_ddot"], ls, lw=lw, color="C0",
                label=f"y'' {name} (peak {res['peak_y_ddot']:.2f})")
    ax.set_ylabel("y'' [m/s^2]")
    ax.legend(fontsize=8, ncol=2)
    ax = axes[2]
    for name, (run, res) in runs.items():
        ls, lw = styles[name]
        ax.plot(run["t"], run["theta_z_ddot"], ls, lw=lw, color="C3",
                label=f"theta_z'' {name} (peak {res['peak_theta_z_ddot']:.2f})")
        ax.plot(run["t"], run["theta_x_ddot"], ls, lw=lw, color="C4", alpha=0.7,
                label=f"theta_x'' {name} (peak {res['peak_theta_x_ddot']:.2f})")
    ax.set_ylabel("theta'' [rad/s^2]")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[3]
    colors = {"N_rl": "C0", "N_rr": "C1", "N_fl": "C2", "N_fr": "C3"}
    for name in (THESIS, "Mars"):
        run, res = runs[name]
        ls, lw = styles[name]
        law = "thesis's model" if name == THESIS else "physical"
        for w in ("N_rl", "N_rr", "N_fl"):
            lab = f"{w} Mars {law}" if w != "N_fl" else f"N_fl = N_fr Mars {law}"
            ax.plot(run["t"], run[w], ls, lw=lw, color=colors[w], label=lab)
    # The flight phases of the physical run on Mars: some support off the ground.
    run = runs["Mars"][0]
    for ax_ in axes[1:]:
        ax_.fill_between(run["t"], 0, 1, where=run["lift_off"],
                         transform=ax_.get_xaxis_transform(), color="red", alpha=0.12,
                         label="a wheel in the air (Mars, physical)" if ax_ is axes[3] else None)
    # A load below zero is what the thesis's linear wheels compute, not what a wheel does (it
    # would leave the ground).
    lo = min(min(res["min_load"].values()) for _, res in runs.values())
    if lo < 0.0:
        ax.axhspan(1.15 * lo, 0.0, facecolor="none", edgecolor="0.5", hatch="//", lw=0.0,
                   label="not physical: the wheel would have left the ground")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylabel("wheel load [N]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7, ncol=2)
    labels = [a.get_ylabel() for a in axes]
    legend = [t.get_text() for t in axes[3].get_legend().get_texts()]
    return rc.save_figure(fig, out, "bump_traverse.png", dpi), labels, legend


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="only a lower-resolution figure (70 dpi); the same simulations")
    ap.add_argument("--out", default=None, help="directory for the PNG (target/examples)")
    ap.add_argument("--speed", type=float, default=1.0, help="m/s (1.0)")
    ap.add_argument("--height", type=float, default=0.02, help="bump height, m (0.02)")
    ap.add_argument("--length", type=float, default=0.3, help="bump length, m (0.3)")
    args = ap.parse_args(argv)
    out = rc.out_dir(args.out)
    rc.check_fmus(rc.rover_fmu_path(), rc.terrain_fmu_path())
    terrain = {"speed": args.speed, "height": args.height, "length": args.length,
               "feature_start": 0.5}
    runs = {name: traverse(g, terrain, model=m) for name, (g, m) in CASES.items()}
    print(f"Bump traverse: {args.height * 100:g} cm x {args.length:g} m half-sine bump at "
          f"{args.speed:g} m/s, Terrain.fmu -> MarsRover.fmu (1 ms, input derivatives);")
    print("Earth and Mars: the physical model, coupling = 2 (full), contact = 2 (unilateral); "
          "for comparison the thesis's model on Mars, coupling = 1, contact = 1 (bilateral: its "
          "wheels pull, loads below zero are not physical)")
    print("\n                               " + "".join(f"{n:>16s}" for n in runs))
    rows = [("peak |y''| [m/s^2]", lambda r: f"{r['peak_y_ddot']:16.3f}"),
            ("peak |y''| [g_n]", lambda r: f"{r['peak_y_ddot'] / rc.G_EARTH:16.3f}"),
            ("peak |theta_z''| [rad/s^2]", lambda r: f"{r['peak_theta_z_ddot']:16.3f}"),
            ("peak |theta_x''| [rad/s^2]", lambda r: f"{r['peak_theta_x_ddot']:16.3f}"),
            ("peak |theta_z| [deg]", lambda r: f"{np.degrees(r['peak_theta_z']):16.3f}")]

    def loads(w):
        return lambda r: f"{r['static_load'][w]:9.1f}->{r['min_load'][w]:6.1f}"

    for w in LOADS:
        rows.append((f"{w}: static -> min [N]", loads(w)))
    rows.append(("lift_off", lambda r: f"{'yes' if r['lift_off'] else 'no':>16s}"))
    for c in SUPPORTS:
        rows.append((f"in the air, {c[8:]} [ms]",
                     lambda r, c=c: f"{r['air_time'][c] * 1000:16.0f}"))
    for label, fmt in rows:
        print(f"  {label:28s} " + "".join(fmt(res) for _, res in runs.values()))
    for name, (_, res) in runs.items():
        if res["lift_off"]:
            print(f"  {name}: lift-off from t = {res['first_lift_off']:.3f} s, "
                  f"{res['lift_off_time'] * 1000:.0f} ms in all, wheels "
                  f"{', '.join(res['lift_off_wheels'])}")
        else:
            print(f"  {name}: every wheel stays loaded")
    err = bilateral_error(runs[THESIS], runs["Mars"])
    if err:
        print(f"  Mars, once a wheel is in the air (t >= {err['from']:.3f} s), the thesis's "
              f"model is off by up to {err['y_ddot']['max_difference']:.3f} m/s^2 in y'' (peak "
              f"{err['y_ddot']['bilateral']:.3f} thesis's model, {err['y_ddot']['unilateral']:.3f} "
              f"physical) and {np.degrees(err['theta_z']['max_difference']):.3f} deg in pitch "
              f"(peak {np.degrees(err['theta_z']['bilateral']):.3f} thesis's model, "
              f"{np.degrees(err['theta_z']['unilateral']):.3f} physical)")
    p, labels, legend = plot(runs, terrain, out, dpi=70 if args.quick else 130)
    print(f"wrote {p}")
    return {"results": {n: res for n, (_, res) in runs.items()}, "bilateral_error": err,
            "runs": {n: run for n, (run, _) in runs.items()}, "terrain": terrain, "png": str(p),
            "axes": labels, "load_legend": legend}


if __name__ == "__main__":
    main()
