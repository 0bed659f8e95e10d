"""The thesis's Figure 13 through MarsRover.fmu: vertical frequency response of the c.g.

    python examples/frequency_response.py [--quick] [--out DIR]

Ryder (1973) drove one wheel pair at a time, front or rear, with a sinusoidal ground motion of
0.2 in peak to peak from an electromagnetic shaker and measured the c.g.'s vertical displacement:
two peaks, at about 4.0 cps (largest on the rear-pair curve) and 6.5 cps (largest on the
front-pair curve).  Here the FMU is driven the same way, z = A sin(2 pi f t) under both wheels of
one pair (A = 0.1 in), for each frequency f: a time simulation at a communication step of 1 ms
with the ground's exact slope set as the input derivative (fmi2SetRealInputDerivatives), run
until the free vibration has died out (the slowest mode decays as exp(-1.8 t)), after which the
steady-state amplitude of y is fitted over a whole number of periods.  The peak of each curve
is refined on a finer set of frequencies around the largest sample.  The model is the thesis's
own, set explicitly: coupling = 1 (its equations) and contact = 1 (bilateral wheels).

Prints the peak frequencies beside the thesis's and the analytic transfer function's
|C (jwI - A)^-1 (B0 + jw B1)| from the model's matrices (tests/python/reference.py, an
independent implementation), and writes DIR/fig13_frequency_response.png with the peaks marked.
--quick: fewer frequencies (0.5 cps apart instead of 0.1) and a shorter settling time.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rover_cosim as rc  # noqa: E402

AMPLITUDE = 0.1 * rc.IN  # 0.2 in peak to peak
PAIRS = {"front": ("z_fl", "z_fr"), "rear": ("z_rl", "z_rr")}
THESIS_PEAKS = {"rear": 4.0, "front": 6.5}
H = 0.001


def steady_amplitude(f, pair, settle=5.0, window=2.0, h=H, fmu=None, params=None):
    """Steady-state amplitude of y (m) for z = AMPLITUDE sin(2 pi f t) under `pair`."""
    w = 2.0 * math.pi * f
    n_cycles = max(1, int(math.ceil(window * f)))
    n_settle = int(math.ceil(settle / h))
    n_window = int(round(n_cycles / f / h))
    names = list(PAIRS[pair])
    s = rc.Slave(fmu or rc.rover_fmu_path(), f"shaker_{pair}")
    try:
        s.initialize(params=dict(rc.THESIS_MODEL, **(params or {})))
        vr = s.vr(names)
        vr_y = s.vr(["y"])
        fmu_ = s.fmu
        ys = np.empty(n_window)
        ts = np.empty(n_window)
        n = n_settle + n_window
        for k in range(n):
            t = k * h
            z = AMPLITUDE * math.sin(w * t)
            dz = AMPLITUDE * w * math.cos(w * t)
            fmu_.setReal(vr, [z, z])
            fmu_.setRealInputDerivatives(vr, [1, 1], [dz, dz])
            fmu_.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if k >= n_settle:
                ys[k - n_settle] = fmu_.getReal(vr_y)[0]
                ts[k - n_settle] = t + h
    finally:
        s.free()
    # least squares y ~ a sin(wt) + b cos(wt) + c over the window
    M = np.column_stack([np.sin(w * ts), np.cos(w * ts), np.ones_like(ts)])
    (a, b, _), *_ = np.linalg.lstsq(M, ys, rcond=None)
    return math.hypot(a, b)


def sweep(pair, freqs, **kw):
    return np.array([steady_amplitude(f, pair, **kw) for f in freqs])


def refine_peak(pair, freqs, amps, i, step, **kw):
    """Refine the local maximum at sample i: 4 extra frequencies step/4 apart around it and a
    parabola through the best three.  Returns (peak frequency, extra freqs, their amplitudes)."""
    f0 = freqs[i]
    fine = f0 + step / 4.0 * np.array([-2.0, -1.0, 1.0, 2.0])
    fine_amps = sweep(pair, fine, **kw)
    fa = np.concatenate([[f0], fine])
    aa = np.concatenate([[amps[i]], fine_amps])
    order = np.argsort(fa)
    fa, aa = fa[order], aa[order]
    j = int(np.clip(np.argmax(aa), 1, len(fa) - 2))
    x, y = fa[j - 1:j + 2], aa[j - 1:j + 2]
    c2, c1, _ = np.polyfit(x, y, 2)
    fp = -c1 / (2.0 * c2) if c2 < 0 else fa[j]
    return float(fp), fine, fine_amps


def local_maxima(amps):
    return [i for i in range(1, len(amps) - 1) if amps[i] > amps[i - 1] and amps[i] >= amps[i + 1]]


def analytic(pair, freqs, p=None):
    """|y / z| of the model's linear system for the pair's inputs moving together, from
    reference.py's state matrices (x' = A x + B0 u + B1 u', y = x[0]); p defaults to the thesis's
    model (coupling 'thesis', the bilateral linear system), the one the FMU is run with."""
    sys.path.insert(0, str(rc.REPO / "tests" / "python"))
    import reference as ref

    A, B0, B1 = ref.state_matrices(ref.thesis_params() if p is None else p)
    idx = [ref.INPUTS.index(n) for n in PAIRS[pair]]
    b0 = B0[:, idx].sum(axis=1)
    b1 = B1[:, idx].sum(axis=1)
    n = A.shape[0]
    out = []
    for f in np.atleast_1d(freqs):
        jw = 2j * math.pi * f
        out.append(abs(np.linalg.solve(jw * np.eye(n) - A, b0 + jw * b1)[0]))
    return np.array(out)


def analytic_peaks(pair, lo=0.5, hi=12.0, p=None):
    """Local maxima (f, |H|) of the analytic curve, refined to 1e-4 cps."""
    f = np.arange(lo, hi, 0.01)
    a = analytic(pair, f, p)
    found = []
    for i in range(1, len(f) - 1):
        if a[i] > a[i - 1] and a[i] >= a[i + 1]:
            x0, x1 = f[i - 1], f[i + 1]
            for _ in range(60):  # golden section on [x0, x1]
                g = (math.sqrt(5) - 1) / 2
                c, d = x1 - g * (x1 - x0), x0 + g * (x1 - x0)
                if analytic(pair, c, p)[0] > analytic(pair, d, p)[0]:
                    x1 = d
                else:
                    x0 = c
            fp = 0.5 * (x0 + x1)
            found.append((float(fp), float(analytic(pair, fp, p)[0])))
    return found


def plot(curves, out: Path, dpi: int):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    fa = np.linspace(0.8, 10.2, 400)
    for pair, color in (("front", "C0"), ("rear", "C3")):
        c = curves[pair]
        ax.plot(fa, 2 * analytic(pair, fa) * AMPLITUDE / rc.IN, "-", color=color, lw=0.8,
                alpha=0.6, label=f"{pair} pair: analytic |H|")
        ax.plot(c["freqs"], 2 * c["amps"] / rc.IN, "o", color=color, ms=3.5,
                label=f"{pair} pair: FMU, time simulation")
        for fp, amp in zip(c["peaks"], c["peak_amps"]):
            ax.plot([fp], [2 * amp / rc.IN], "v", color=color, ms=7)
            ax.annotate(f"{fp:.2f} cps", (fp, 2 * amp / rc.IN), textcoords="offset points",
                        xytext=(6, 5), color=color)
        ax.axvline(THESIS_PEAKS[pair], color=color, ls=":", lw=1,
                   label=f"thesis's measured {pair}-pair peak ({THESIS_PEAKS[pair]} cps)")
    ax.set_xlabel("frequency [cps]")
    ax.set_ylabel("c.g. vertical displacement, peak to peak [in]")
    ax.set_title("Figure 13: 0.4 scale MRV frequency response (input 0.2 in peak to peak)")
    ax.set_xlim(0.8, 10.2)
    ax.legend(fontsize=8)
    return rc.save_figure(fig, out, "fig13_frequency_response.png", dpi)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="shorter: frequencies 0.5 cps apart, 3.5 s settling, 1 s window "
                         "(instead of 0.1 cps, 5 s, 2 s) and a lower-resolution figure")
    ap.add_argument("--out", default=None, help="directory for the PNG (target/examples)")
    args = ap.parse_args(argv)
    out = rc.out_dir(args.out)
    rc.check_fmus(rc.rover_fmu_path())
    step = 0.5 if args.quick else 0.1
    kw = {"settle": 3.5 if args.quick else 5.0, "window": 1.0 if args.quick else 2.0}
    freqs = np.round(np.arange(1.0, 10.0 + 1e-9, step), 6)
    curves = {}
    for pair in ("front", "rear"):
        amps = sweep(pair, freqs, **kw)
        allf, alla, found = [freqs], [amps], []
        for i in local_maxima(amps):
            fp, fine, fine_amps = refine_peak(pair, freqs, amps, i, step, **kw)
            allf.append(fine)
            alla.append(fine_amps)
            found.append(fp)
        allf = np.concatenate(allf)
        alla = np.concatenate(alla)
        order = np.argsort(allf)
        allf, alla = allf[order], alla[order]
        # the peaks, highest first, each with the largest amplitude computed near it
        near = [float(np.max(alla[np.abs(allf - fp) <= step])) for fp in found]
        ranked = sorted(zip(found, near), key=lambda x: -x[1])
        curves[pair] = {"freqs": allf, "amps": alla,
                        "peaks": [f for f, _ in ranked], "peak_amps": [a for _, a in ranked],
                        "peak": ranked[0][0], "peak_amp": ranked[0][1],
                        "analytic_peaks": analytic_peaks(pair)}
    print("Vertical frequency response of the c.g. (input 0.2 in peak to peak on one wheel pair),")
    print("the thesis's own model: coupling = 1 (thesis), contact = 1 (bilateral)")
    print("\n  pair    FMU peaks [cps], highest first   analytic peaks [cps] (|y/z|)"
          "       thesis's measured highest peak")
    for pair in ("front", "rear"):
        c = curves[pair]
        fp_ = ", ".join(f"{f:.3f}" for f in c["peaks"])
        ap_ = ", ".join(f"{f:.3f} ({a:.2f})" for f, a in c["analytic_peaks"])
        print(f"  {pair:6s}  {fp_:32s} {ap_:34s} {THESIS_PEAKS[pair]} cps")
    print("\n  f [cps]   front y p-p [in]   rear y p-p [in]")
    for f in freqs[:: max(1, int(round(1.0 / step)))]:
        i = int(np.argmin(np.abs(curves["front"]["freqs"] - f)))
        j = int(np.argmin(np.abs(curves["rear"]["freqs"] - f)))
        print(f"  {f:6.2f}    {2 * curves['front']['amps'][i] / rc.IN:12.4f}"
              f"      {2 * curves['rear']['amps'][j] / rc.IN:12.4f}")
    p = plot(curves, out, dpi=70 if args.quick else 130)
    print(f"wrote {p}")
    return {"curves": curves, "thesis": dict(THESIS_PEAKS), "png": str(p),
            "amplitude": AMPLITUDE}


if __name__ == "__main__":
    main()
