"""The thesis's predicted step responses, Figures 14 and 15, through MarsRover.fmu.

    python examples/thesis_step_responses.py [--quick] [--out DIR]

Ryder (1973) released the model from initial displacements y = 0.041 ft, theta_x = 0.016 rad,
theta_z = 0.0293 rad (all rates zero) and integrated it with DYNAMO (forward Euler, DT = 0.001 s)
for 1 s, printing every 0.02 s: Figure 14 is the vertical response, Figure 15 roll and pitch.
This script runs the same experiment through the FMU with solver = euler (the thesis's scheme)
and, overlaid, with solver = exact (the exact discrete map), at a communication step of 0.001 s,
and reads the thesis's figures off the 0.02 s printout as the thesis did.  It runs the thesis's own
model, set explicitly: coupling = 1 (the thesis's equations) and contact = 1 (bilateral wheels; the
FMU's default unilateral wheels would start this release with the front pair in the air).
Figures read off:

- the ratio of the first two peaks of the vertical response (thesis: Xn/Xn+1 = 2.1),
- the periods of oscillation (first return to a peak) of the vertical, pitch and roll responses
  (thesis: 0.2 s vertical and pitch, 0.24 s roll; the thesis's own listing does not give the
  0.24 s roll period stated in its prose).

Writes DIR/fig14_vertical_step_response.png and DIR/fig15_roll_pitch_step_response.png (DIR
defaults to target/examples).  --quick changes nothing but the figures' resolution (the run takes
well under a second).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rover_cosim as rc  # noqa: E402

NAMES = ("y", "theta_x", "theta_z")
DT = 0.001  # DYNAMO's DT, also the communication step
PRINT_EVERY = 0.02  # the thesis's print interval
T_END = 1.0
THESIS = {"peak_ratio": 2.1, "vertical_period": 0.2, "pitch_period": 0.2, "roll_period": 0.24}


def release(solver: str, fmu=None, t_end=T_END, h=DT):
    """The FMU released from the thesis's initial displacements; samples every h."""
    s = rc.Slave(fmu or rc.rover_fmu_path(), f"release_{solver}")
    try:
        s.initialize(params=dict(rc.THESIS_IC, **rc.THESIS_MODEL, solver=solver, solver_step=DT),
                     stop_time=t_end)
        n = int(round(t_end / h))
        rows = [s.get(NAMES)]
        for k in range(n):
            s.do_step(k * h, h)
            rows.append(s.get(NAMES))
    finally:
        s.free()
    rows = np.array(rows)
    return {"t": np.arange(n + 1) * h, **{name: rows[:, j] for j, name in enumerate(NAMES)}}


def figures(run, every=PRINT_EVERY):
    """Peak ratio and periods read off the samples at the print interval `every`."""
    stride = int(round(every / (run["t"][1] - run["t"][0])))
    t = run["t"][::stride]
    py = rc.peaks(t, run["y"][::stride])
    px = rc.peaks(t, run["theta_x"][::stride])
    pz = rc.peaks(t, run["theta_z"][::stride])
    return {
        "peak_ratio": py[0][1] / py[1][1],
        "vertical_period": py[1][0] - py[0][0],
        "pitch_period": pz[1][0] - pz[0][0],
        "roll_period": px[1][0] - px[0][0],
        "vertical_peaks": py[:6],
    }


def plot(euler, exact, out: Path, dpi: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(euler["t"], euler["y"] / rc.FT, label="euler (DYNAMO, DT = 0.001 s)")
    ax.plot(exact["t"], exact["y"] / rc.FT, "--", label="exact")
    stride = int(round(PRINT_EVERY / DT))
    ax.plot(euler["t"][::stride], euler["y"][::stride] / rc.FT, ".", color="C0", ms=4,
            label="euler, printed every 0.02 s")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("y [ft]")
    ax.set_title("Figure 14: vertical step response (predicted), MarsRover.fmu")
    ax.legend()
    paths.append(rc.save_figure(fig, out, "fig14_vertical_step_response.png", dpi))

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(euler["t"], euler["theta_x"], color="C0", label="roll theta_x, euler")
    ax.plot(exact["t"], exact["theta_x"], "--", color="C0", alpha=0.7, label="roll, exact")
    ax.plot(euler["t"], euler["theta_z"], color="C3", label="pitch theta_z, euler")
    ax.plot(exact["t"], exact["theta_z"], "--", color="C3", alpha=0.7, label="pitch, exact")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [rad]")
    ax.set_title("Figure 15: roll and pitch step response (predicted), MarsRover.fmu")
    ax.legend()
    paths.append(rc.save_figure(fig, out, "fig15_roll_pitch_step_response.png", dpi))
    return paths


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="only lower-resolution figures (70 dpi); the same simulations")
    ap.add_argument("--out", default=None, help="directory for the PNGs (target/examples)")
    args = ap.parse_args(argv)
    out = rc.out_dir(args.out)
    rc.check_fmus(rc.rover_fmu_path())

    euler = release("euler")
    exact = release("exact")
    fe = figures(euler)
    fx = figures(exact)
    fine = figures(euler, every=DT)

    print("The thesis's release experiment through MarsRover.fmu: y = 0.041 ft, "
          "theta_x = 0.016 rad, theta_z = 0.0293 rad,\n  with the thesis's own model: coupling = 1 "
          "(thesis), contact = 1 (bilateral)")
    print("\n   t [s]   y [ft] euler   exact   theta_x euler  theta_z euler")
    for k in range(0, len(euler["t"]), int(round(0.1 / DT))):
        print(f"  {euler['t'][k]:5.2f}  {euler['y'][k] / rc.FT:9.5f}  {exact['y'][k] / rc.FT:8.5f}"
              f"  {euler['theta_x'][k]:12.5f}  {euler['theta_z'][k]:12.5f}")
    print("\n  read off the 0.02 s printout      euler    exact   thesis")
    rows = [("ratio of first two vertical peaks", "peak_ratio", "2.1"),
            ("vertical period [s]", "vertical_period", "0.2"),
            ("pitch period [s]", "pitch_period", "0.2"),
            ("roll period [s]", "roll_period", "0.24 (prose; not from the listing)")]
    for label, key, thesis in rows:
        print(f"  {label:32s} {fe[key]:7.3f}  {fx[key]:7.3f}   {thesis}")
    print(f"  (from every 0.001 s sample, euler: ratio {fine['peak_ratio']:.3f}, vertical period "
          f"{fine['vertical_period']:.3f} s: the printout misses the crest by up to 0.01 s)")
    paths = plot(euler, exact, out, dpi=70 if args.quick else 130)
    for p in paths:
        print(f"wrote {p}")
    return {"euler": fe, "exact": fx, "euler_fine": fine, "thesis": dict(THESIS),
            "pngs": [str(p) for p in paths], "runs": {"euler": euler, "exact": exact}}


if __name__ == "__main__":
    main()
