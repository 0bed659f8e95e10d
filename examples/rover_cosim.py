"""Shared co-simulation helpers of the Python examples (not an example itself).

The examples drive the built FMUs, MarsRover.fmu and Terrain.fmu, through fmpy's low-level FMI 2.0
co-simulation API (fmpy.fmi2.FMU2Slave): a direct master loop that, at every communication point t,
reads the terrain's ground displacements z_rl..z_fr at t (and, with first-order hold, their time
derivatives from fmi2GetRealOutputDerivatives, or the terrain's ground rates zdot_*), sets them as
the rover's inputs (and fmi2SetRealInputDerivatives, or the rover's zdot_*), and steps both FMUs
from t to t + h.

FMU locations: $MARS_ROVER_FMU and $MARS_ROVER_TERRAIN_FMU, else target/fmu/MarsRover.fmu and
target/fmu/Terrain.fmu in the repository (built by `cargo run --release -p fmu_build`).
"""

from __future__ import annotations

import atexit
import hashlib
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
WHEELS = ("z_rl", "z_rr", "z_fl", "z_fr")
# the ground rates under the wheels: outputs of the terrain, inputs of the rover
RATES = ("zdot_rl", "zdot_rr", "zdot_fl", "zdot_fr")
FT = 0.3048
IN = 0.0254
G_EARTH = 9.80665
G_MARS = 3.72076
# the thesis's release experiment (Figures 14, 15): initial displacements, all rates zero
THESIS_IC = {"y_0": 0.041 * FT, "theta_x_0": 0.016, "theta_z_0": 0.0293}
# The thesis's own model, for the examples that compare with its figures: its equations (15)
# (coupling = 1, thesis) and its linear wheels that may pull at the ground (contact = 1,
# bilateral). The FMU's defaults are the physical model: coupling = 2 (full), contact = 2
# (unilateral).
THESIS_MODEL = {"coupling": 1, "contact": 1}


def rover_fmu_path() -> Path:
    env = os.environ.get("MARS_ROVER_FMU")
    return Path(env) if env else REPO / "target" / "fmu" / "MarsRover.fmu"


def terrain_fmu_path() -> Path:
    env = os.environ.get("MARS_ROVER_TERRAIN_FMU")
    return Path(env) if env else REPO / "target" / "fmu" / "Terrain.fmu"


def check_fmus(*paths: Path) -> None:
    missing = [str(p) for p in paths if not Path(p).is_file()]
    if missing:
        raise SystemExit(f"missing FMU(s): {', '.join(missing)} (build them with "
                         f"`cargo run --release -p fmu_build`, or set MARS_ROVER_FMU / "
                         f"MARS_ROVER_TERRAIN_FMU)")


# FMUs extracted once per process.  A path is extracted into a temporary directory removed at
# exit.  Archive bytes (what a Dask worker receives) are extracted into a directory named by their
# content hash, shared by all processes on the machine and kept as a cache: a worker process may
# be ended without running its exit handlers, and the same FMU build needs one copy only.
_EXTRACTED: dict[str, str] = {}
_TEMPORARY: list[str] = []


def _cleanup():
    for d in _TEMPORARY:
        shutil.rmtree(d, ignore_errors=True)


atexit.register(_cleanup)


def extracted(fmu) -> str:
    """Directory of the extracted FMU.  `fmu` is a path to a .fmu archive, an extracted
    directory (returned as is), or the archive's bytes."""
    import fmpy

    if isinstance(fmu, (bytes, bytearray)):
        key = hashlib.sha256(fmu).hexdigest()
        if key not in _EXTRACTED:
            final = os.path.join(tempfile.gettempdir(), f"rover_cosim_fmu_{key[:24]}")
            if not os.path.isfile(os.path.join(final, "modelDescription.xml")):
                work = tempfile.mkdtemp(prefix="rover_cosim_tmp_")
                archive = os.path.join(work, "fmu.zip")
                with open(archive, "wb") as f:
                    f.write(fmu)
                fmpy.extract(archive, os.path.join(work, "x"))
                try:
                    os.rename(os.path.join(work, "x"), final)  # atomic; loses to a faster twin
                except OSError:
                    pass
                shutil.rmtree(work, ignore_errors=True)
            _EXTRACTED[key] = final
        return _EXTRACTED[key]
    fmu = str(fmu)
    if os.path.isdir(fmu):
        return fmu
    st = os.stat(fmu)
    key = f"{os.path.abspath(fmu)}:{st.st_size}:{st.st_mtime_ns}"
    if key not in _EXTRACTED:
        d = tempfile.mkdtemp(prefix="rover_cosim_")
        fmpy.extract(fmu, d)
        _EXTRACTED[key] = d
        _TEMPORARY.append(d)
    return _EXTRACTED[key]


_DESCRIPTIONS: dict[str, object] = {}


def description(fmu_dir: str):
    from fmpy import read_model_description

    if fmu_dir not in _DESCRIPTIONS:
        _DESCRIPTIONS[fmu_dir] = read_model_description(fmu_dir)
    return _DESCRIPTIONS[fmu_dir]


def switch_values(md) -> dict:
    """{switch: {value name: value}} of the Integer switches, whose descriptions end in their
    named values ("Integration scheme: 1 = exact, 2 = euler")."""
    out = {}
    for v in md.modelVariables:
        if v.type != "Integer" or v.min is None or not v.description or ": " not in v.description:
            continue
        named = {}
        for part in v.description.rsplit(": ", 1)[1].split(", "):
            value, _, name = part.partition(" = ")
            if value.strip().lstrip("-").isdigit() and name:
                named[name] = int(value)
        if named:
            out[v.name] = named
    return out


class Slave:
    """One FMU2Slave instance addressed by variable names; switch values may be given by their
    names (solver="euler", profile="bump")."""

    def __init__(self, fmu, name: str):
        from fmpy.fmi2 import FMU2Slave

        fmu_dir = extracted(fmu)
        md = description(fmu_dir)
        self.vars = {v.name: v for v in md.modelVariables}
        self.switches = switch_values(md)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=fmu_dir,
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate()
        self.t = 0.0
        self._vr_cache: dict[tuple, list] = {}

    def vr(self, names) -> list:
        key = tuple(names)
        if key not in self._vr_cache:
            self._vr_cache[key] = [self.vars[n].valueReference for n in names]
        return self._vr_cache[key]

    def set(self, **values) -> None:
        for name, value in values.items():
            v = self.vars[name]
            if v.type in ("Enumeration", "Integer"):
                if isinstance(value, str):
                    value = self.switches[name][value]
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setReal([v.valueReference], [float(value)])

    def set_reals(self, names, values) -> None:
        self.fmu.setReal(self.vr(names), [float(x) for x in values])

    def set_derivatives(self, names, values) -> None:
        self.fmu.setRealInputDerivatives(self.vr(names), [1] * len(names),
                                         [float(x) for x in values])

    def get(self, names) -> np.ndarray:
        return np.array(self.fmu.getReal(self.vr(names)), dtype=float)

    def get_bool(self, name) -> bool:
        return bool(self.fmu.getBoolean(self.vr([name]))[0])

    def output_derivatives(self, names) -> np.ndarray:
        return np.array(self.fmu.getRealOutputDerivatives(self.vr(names), [1] * len(names)),
                        dtype=float)

    def initialize(self, params=None, inputs=None, start_time=0.0, stop_time=None) -> None:
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        if params:
            self.set(**params)
        self.fmu.enterInitializationMode()
        if inputs:
            self.set(**inputs)
        self.fmu.exitInitializationMode()
        self.t = start_time

    def do_step(self, t, h) -> None:
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        self.t = t + h

    def free(self) -> None:
        if self.fmu is not None:
            self.fmu.terminate()
            self.fmu.freeInstance()
            self.fmu = None


def run_pair(rover_fmu, terrain_fmu, rover=None, terrain=None, t_end=2.0, h=0.001,
             derivatives=False, outputs=("y", "theta_z"), booleans=(), read="after",
             clock="index"):
    """The direct master loop of the Terrain -> MarsRover pair.

    rover, terrain   start values (parameters) of the two FMUs
    t_end, h         stop time and communication step; t_k = k h
    derivatives      False: the terrain's z at t_k is set and held over [t_k, t_k + h] (an ideal
                     step at every communication point, which the rover integrates exactly);
                     True: the terrain's output derivatives at t_k are also set as the rover's input
                     derivatives (the input is linear over the step);
                     'zdot': the terrain's ground rates zdot_* at t_k are set as the rover's zdot_*
                     with fmi2SetReal, as a connection in a system structure does (the same
                     first-order hold).
    outputs          rover Real outputs recorded at every t_k (k = 0..n)
    booleans         rover Boolean outputs recorded likewise
    read             'after': outputs read after the inputs of t_k are set (the state of the system
                     at t_k); 'before': after the step to t_k, before the new inputs are set (what a
                     master that transfers after sampling sees; y and theta_z do not depend on the
                     inputs, so they are the same either way)
    clock            'index': the k-th step is doStep(k h, h); 'accumulate': doStep(t, h) with
                     t += h after each step, as fmpy's simulate_ssp counts time (the terrain's
                     outputs depend on the time the master passes, in the last bits)
    Returns a dict of arrays: 't', the outputs, the booleans, z_rl..z_fr at t_k, and 'slopes'
    (n + 1 rows of four: the slopes of z_rl..z_fr set at t_k; zero when held).
    """
    from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2True, fmi2ValueReference

    n = int(round(t_end / h))
    outputs = list(outputs)
    booleans = list(booleans)
    T = Slave(terrain_fmu, "terrain")
    R = Slave(rover_fmu, "rover")
    try:
        T.initialize(params=terrain, stop_time=n * h)
        z = T.get(WHEELS)
        R.initialize(params=rover, inputs=dict(zip(WHEELS, z)), stop_time=n * h)
        # the FMI calls of the loop with buffers made once (fmpy's wrappers still check every
        # status and raise on an error)
        tf, rf = T.fmu, R.fmu
        tc, rcomp = tf.component, rf.component
        t_vr = (fmi2ValueReference * 4)(*T.vr(WHEELS))
        r_vr = (fmi2ValueReference * 4)(*R.vr(WHEELS))
        if derivatives not in (False, True, "zdot"):
            raise ValueError(f"derivatives must be False, True or 'zdot', not {derivatives!r}")
        by_rates = derivatives == "zdot"
        t_rate_vr = (fmi2ValueReference * 4)(*T.vr(RATES)) if by_rates else None
        r_rate_vr = (fmi2ValueReference * 4)(*R.vr(RATES)) if by_rates else None
        order = (fmi2Integer * 4)(1, 1, 1, 1)
        zbuf = (fmi2Real * 4)()
        dbuf = (fmi2Real * 4)()
        no = len(outputs)
        o_vr = (fmi2ValueReference * max(no, 1))(*R.vr(outputs))
        obuf = (fmi2Real * max(no, 1))()
        nb = len(booleans)
        b_vr = (fmi2ValueReference * max(nb, 1))(*R.vr(booleans))
        bbuf = (fmi2Boolean * max(nb, 1))()
        ov = np.ctypeslib.as_array(obuf)[:no]
        zv = np.ctypeslib.as_array(zbuf)
        bv = np.ctypeslib.as_array(bbuf)[:nb]
        rec = np.empty((n + 1, no))
        brec = np.zeros((n + 1, nb), dtype=bool)
        zrec = np.empty((n + 1, 4))
        drec = np.zeros((n + 1, 4))
        dv = np.ctypeslib.as_array(dbuf)

        def sample(k):
            if no:
                rf.fmi2GetReal(rcomp, o_vr, no, obuf)
                rec[k] = ov
            if nb:
                rf.fmi2GetBoolean(rcomp, b_vr, nb, bbuf)
                brec[k] = bv != 0

        def slopes():
            if by_rates:
                tf.fmi2GetReal(tc, t_rate_vr, 4, dbuf)
                rf.fmi2SetReal(rcomp, r_rate_vr, 4, dbuf)
            elif derivatives:
                tf.fmi2GetRealOutputDerivatives(tc, t_vr, 4, order, dbuf)
                rf.fmi2SetRealInputDerivatives(rcomp, r_vr, 4, order, dbuf)

        tf.fmi2GetReal(tc, t_vr, 4, zbuf)
        slopes()
        zrec[0] = zv
        if derivatives:
            drec[0] = dv
        sample(0)
        times = np.empty(n + 1)
        times[0] = 0.0
        t_acc = 0.0
        for k in range(1, n + 1):
            if clock == "accumulate":
                t = t_acc
                t_acc += h
            else:
                t = (k - 1) * h
            times[k] = t + h
            rf.fmi2DoStep(rcomp, t, h, fmi2True)
            tf.fmi2DoStep(tc, t, h, fmi2True)
            if read == "before":
                sample(k)
            tf.fmi2GetReal(tc, t_vr, 4, zbuf)
            rf.fmi2SetReal(rcomp, r_vr, 4, zbuf)
            slopes()
            zrec[k] = zv
            if derivatives:
                drec[k] = dv
            if read == "after":
                sample(k)
        out = {"t": times}
        out.update({name: rec[:, j] for j, name in enumerate(outputs)})
        out.update({name: brec[:, j] for j, name in enumerate(booleans)})
        out.update({name: zrec[:, j] for j, name in enumerate(WHEELS)})
        out["slopes"] = drec
        return out
    finally:
        R.free()
        T.free()


# ---------------------------------------------------------------------------------------------
# The terrain's half-sine bump in closed form (what Terrain.fmu computes; used for the exact
# smooth reference solution and to choose run lengths)
# ---------------------------------------------------------------------------------------------
TERRAIN_DEFAULTS = {"speed": 1.0, "wheelbase": 22.25 * IN + 34.75 * IN, "x_start": 0.0,
                    "height": 0.02, "length": 0.3, "feature_start": 0.5}


def bump_times(terrain: dict) -> list:
    """Times at which a wheel pair enters or leaves the bump (the slope's kinks), ascending."""
    p = dict(TERRAIN_DEFAULTS, **(terrain or {}))
    t_in = (p["feature_start"] - p["x_start"]) / p["speed"]
    dt_len = p["length"] / p["speed"]
    dt_base = p["wheelbase"] / p["speed"]
    return sorted([t_in, t_in + dt_len, t_in + dt_base, t_in + dt_base + dt_len])


def bump_profile(terrain: dict, t: float):
    """(z, z') under [rl, rr, fl, fr] at time t for a half-sine bump on both tracks."""
    p = dict(TERRAIN_DEFAULTS, **(terrain or {}))
    x_front = p["x_start"] + p["speed"] * t
    res = []
    for x in (x_front - p["wheelbase"], x_front - p["wheelbase"], x_front, x_front):
        s = x - p["feature_start"]
        if 0.0 <= s <= p["length"]:
            k = math.pi / p["length"]
            res.append((p["height"] * math.sin(k * s),
                        p["height"] * k * math.cos(k * s) * p["speed"]))
        else:
            res.append((0.0, 0.0))
    return res


def peaks(t, v):
    """Local maxima (t, v) of a sampled signal: the first sample, then each interior sample
    greater than its predecessor and not smaller than its successor, with v > 0."""
    out = [(float(t[0]), float(v[0]))]
    for k in range(1, len(v) - 1):
        if v[k] > v[k - 1] and v[k] >= v[k + 1] and v[k] > 0.0:
            out.append((float(t[k]), float(v[k])))
    return out


def out_dir(arg) -> Path:
    d = Path(arg) if arg else REPO / "target" / "examples"
    d.mkdir(parents=True, exist_ok=True)
    return d


def save_figure(fig, out: Path, name: str, dpi: int) -> Path:
    """Lays out a matplotlib figure, writes it as out/name and closes it; returns the path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    p = out / name
    fig.savefig(p, dpi=dpi)
    plt.close(fig)
    return p


def bump_point(rover_fmu, terrain_fmu, k, c, g=G_MARS, terrain=None, h=0.001, t_end=None,
               contact=2):
    """One design point of a sweep: a bump traverse (input derivatives on) with every wheel's
    rate k and damping c, under the unilateral contact law (contact = 2, wheels that leave the
    ground) or the bilateral one (1).  The FMUs may be paths or archive bytes (a Dask worker
    receives the bytes once and extracts them once per process).  Returns the metrics as plain
    floats: peak |y''|, peak |theta_z|, whether a wheel lifts off, and the time some support
    spends in the air (communication points with lift_off, times h; 0 when bilateral)."""
    terrain = dict(TERRAIN_DEFAULTS, **(terrain or {}))
    if t_end is None:
        t_end = bump_times(terrain)[-1] + 0.75
    rover = {"g": g, "k_r": k, "k_f": k, "c_r": c, "c_f": c, "contact": contact}
    run = run_pair(rover_fmu, terrain_fmu, rover=rover, terrain=terrain, t_end=t_end, h=h,
                   derivatives=True, outputs=("y_ddot", "theta_z"), booleans=("lift_off",),
                   read="after")
    return {"k": float(k), "c": float(c),
            "peak_y_ddot": float(np.max(np.abs(run["y_ddot"]))),
            "peak_theta_z": float(np.max(np.abs(run["theta_z"]))),
            "lift_off": bool(np.any(run["lift_off"])),
            "air_time": float(np.sum(run["lift_off"]) * h) if contact == 2 else 0.0}
