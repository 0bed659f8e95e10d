"""Where the thesis's coupling fails: the figures of docs/rover.md, "Coupling".

    python examples/thesis_coupling.py [--quick] [--out DIR]

The thesis derived its roll and pitch equations from two separate virtual displacements and so
dropped the rear pair's roll-pitch cross terms (coupling = 1); the FMU's default is the full
four-wheel geometry (coupling = 2).  Two cases show what the dropped terms do:

1. A rolled body.  Terrain.fmu's class E random road (profile 5, road_class 5, seed 1) on
   independent left and right tracks (tracks 4) at 0.5 m/s on Mars, through the direct master
   loop of rover_cosim.py (1 ms, input derivatives): the thesis's model (coupling = 1,
   contact = 1) against the physical one (coupling = 2, contact = 2); every wheel stays on the
   ground, where the two contact laws agree.  Prints the front wheels' mean load over the first
   20 s and, for 120 s, over 10 s windows beside the mean roll angle (the thesis's pitch equation
   misses the moment of the rear wheels' roll forces, so a rolled body moves load between the
   axles).
2. A wheel off the ground.  The eigenvalues of the equations with only the rear-right wheel on
   the ground on Mars (the reaction moment of that contact state, W_rr h theta), from the model's
   mass, damping and stiffness matrices written out here: the thesis's equations gain energy.
   (The FMU refuses coupling = 1 with contact = 2 for this reason.)

Writes DIR/thesis_coupling.png (the front wheel's load and the roll angle against time).
--quick runs only the first 20 s of the road instead of 120 s.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rover_cosim as rc  # noqa: E402

ROAD = {"profile": 5, "road_class": 5, "seed": 1, "tracks": 4, "speed": 0.5}
MODELS = {"thesis": rc.THESIS_MODEL, "full": {"coupling": 2, "contact": 2}}
WINDOW = 10.0
FIRST = 20.0
H = 0.001
OUTPUTS = ("N_fl", "N_fr", "N_rl", "N_rr", "theta_x")


def rough_road(t_end, rover_fmu=None, terrain_fmu=None):
    """The two models over the road; {model: run}."""
    return {name: rc.run_pair(rover_fmu or rc.rover_fmu_path(),
                              terrain_fmu or rc.terrain_fmu_path(),
                              rover=dict(model, g=rc.G_MARS), terrain=ROAD, t_end=t_end, h=H,
                              derivatives=True, outputs=OUTPUTS, booleans=("lift_off",))
            for name, model in MODELS.items()}


def one_wheel_eigenvalues(g=rc.G_MARS):
    """{coupling: eigenvalues} with only the rear-right wheel on the ground: M q'' + C q' + K q = 0
    with q = (y, theta_x, theta_z), the rear-right wheel's generalized force vector
    P = (1, -l_1, -a) and, for the thesis, its roll row without theta_z and its pitch row without
    theta_x; the destabilising moment W_rr h theta, W_rr the wheel's static load."""
    sys.path.insert(0, str(rc.REPO / "tests" / "python"))
    import reference as ref

    p = ref.default_params(g=g)
    m, ixx, izz, a, l1, h = p["m_r"], p["I_xx"], p["I_zz"], p["a"], p["l_1"], p["h"]
    k, c = p["k_r"], p["c_r"]
    w_rr = ref.static_loads(p)["N_rr"]
    P = np.array([1.0, -l1, -a])
    rows = {"full": np.outer(P, P),
            "thesis": np.array([[1.0, -l1, -a], [-l1, l1 * l1, 0.0], [-a, 0.0, a * a]])}
    out = {}
    for name, G in rows.items():
        K = k * G - np.diag([0.0, w_rr * h, w_rr * h])
        M_inv = np.diag([1.0 / m, 1.0 / ixx, 1.0 / izz])
        A = np.block([[np.zeros((3, 3)), np.eye(3)], [-M_inv @ K, -M_inv @ (c * G)]])
        out[name] = np.linalg.eigvals(A)
    return out


def plot(runs, out: Path, dpi: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, run in runs.items():
        axes[0].plot(run["t"], run["N_fl"], lw=0.6, label=f"N_fl, coupling = "
                     f"{MODELS[name]['coupling']} ({name})")
    axes[0].axhline(runs["full"]["N_fl"][0], color="k", lw=0.8, label="static load")
    axes[0].set_ylabel("front-left load [N]")
    axes[0].set_title("Class E road, independent tracks, 0.5 m/s on Mars")
    axes[0].legend(fontsize=8)
    axes[1].plot(runs["full"]["t"], runs["full"]["theta_x"], lw=0.6, color="C2")
    axes[1].set_ylabel("roll theta_x [rad]")
    axes[1].set_xlabel("time [s]")
    return rc.save_figure(fig, out, "thesis_coupling.png", dpi)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="only the first 20 s of the road instead of 120 s, and a "
                         "lower-resolution figure")
    ap.add_argument("--out", default=None, help="directory for the PNG (target/examples)")
    args = ap.parse_args(argv)
    out = rc.out_dir(args.out)
    rc.check_fmus(rc.rover_fmu_path(), rc.terrain_fmu_path())
    t_end = FIRST if args.quick else 120.0
    runs = rough_road(t_end)
    n_first = int(round(FIRST / H))
    res = {"static": float(runs["full"]["N_fl"][0]), "first": {}, "windows": [],
           "least_load": {}, "lift_off": {}, "peak_roll": {}}
    print("1. Class E road (profile 5, road_class 5, seed 1, tracks 4) at 0.5 m/s on Mars:")
    print("   thesis = coupling 1, contact 1; full = coupling 2, contact 2")
    for name, run in runs.items():
        loads = np.array([run[w] for w in ("N_rl", "N_rr", "N_fl", "N_fr")])
        res["first"][name] = float(run["N_fl"][:n_first].mean())
        res["least_load"][name] = float(loads.min())
        res["lift_off"][name] = bool(run["lift_off"].any())
        res["peak_roll"][name] = float(np.abs(run["theta_x"]).max())
        print(f"   {name:6s}: front wheels' mean load over the first {FIRST:g} s "
              f"{res['first'][name]:.2f} N ({100 * (res['first'][name] / res['static'] - 1):+.1f} "
              f"% of the static {res['static']:.2f} N); least load {res['least_load'][name]:.1f} N, "
              f"lift-off {res['lift_off'][name]}, peak |theta_x| {res['peak_roll'][name]:.3f} rad")
    if not args.quick:
        print("   10 s windows: mean roll [rad], mean front load [N], thesis and full")
        n = int(round(WINDOW / H))
        for k in range(int(round(t_end / WINDOW))):
            s = slice(k * n, (k + 1) * n)
            w = {"from": k * WINDOW, "roll": float(runs["full"]["theta_x"][s].mean()),
                 **{name: float(run["N_fl"][s].mean()) for name, run in runs.items()}}
            res["windows"].append(w)
            print(f"   {w['from']:5.0f} s  {w['roll']:+.3f}  {w['thesis']:6.2f}  {w['full']:6.2f}")
        res["whole"] = {name: float(run["N_fl"].mean()) for name, run in runs.items()}
        print("   over the whole " + ", ".join(
            f"{name} {v:.3f} N ({100 * (v / res['static'] - 1):+.2f} %)"
            for name, v in res["whole"].items()))
    eig = one_wheel_eigenvalues()
    res["eigenvalue"] = {name: float(ev.real.max()) for name, ev in eig.items()}
    print("2. Only the rear-right wheel on the ground, on Mars: the largest real part of an "
          "eigenvalue")
    for name, v in res["eigenvalue"].items():
        print(f"   {name:6s}: {v:+.2f} 1/s")
    p = plot(runs, out, dpi=70 if args.quick else 130)
    print(f"wrote {p}")
    return {"results": res, "runs": runs, "png": str(p)}


if __name__ == "__main__":
    main()
