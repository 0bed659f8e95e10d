"""A plain fmpy master of a system of FMI 2.0 co-simulation FMUs making the calls the study
runner (study/, fmi_study) documents, in the same order, with the metrics folded the same way:
the reference its tests compare with, bit for bit, and the fmpy side of its benchmark.

The calls of a run (fmi_study's crate documentation): for each FMU in order, fmi2Reset (not on
an instance's first run), fmi2SetupExperiment(t0, stop = t_n), its start values (the common ones
with the run's in their place, one call per type in increasing value reference),
fmi2EnterInitializationMode; the exchange at t0; for each FMU fmi2ExitInitializationMode; the
observation at t0; then for k = 1..n: each FMU's fmi2DoStep(t_{k-1}, h), the exchange at t_k,
the observation at t_k; at the end each FMU's fmi2Terminate. t_k = t0 + k h.
"""

from __future__ import annotations

import math

KINDS = ("Real", "Integer", "Boolean", "String")


def _kind(t):
    return "Integer" if t == "Enumeration" else t


class System:
    """The FMUs of a study (name -> unpacked directory, in order), instantiated once each."""

    def __init__(self, fmus, connections):
        from fmpy import read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.names = [n for n, _ in fmus]
        self.md = {}
        self.slaves = {}
        self.vars = {}
        for name, d in fmus:
            md = read_model_description(d)
            self.md[name] = md
            self.vars[name] = {v.name: v for v in md.modelVariables}
            s = FMU2Slave(guid=md.guid, unzipDirectory=d,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
            s.instantiate()
            self.slaves[name] = s
        self.fresh = {n: True for n in self.names}
        # connection sources per FMU by kind, in the order of their first connection
        self.src = {n: {k: [] for k in KINDS} for n in self.names}
        self.dst = {n: {k: [] for k in KINDS} for n in self.names}
        for (ff, fv), (tf, tv) in connections:
            v = self.vars[ff][fv]
            k = _kind(v.type)
            if v.valueReference not in self.src[ff][k]:
                self.src[ff][k].append(v.valueReference)
            self.dst[tf][k].append((self.vars[tf][tv].valueReference, ff,
                                    self.src[ff][k].index(v.valueReference)))

    def var(self, dotted):
        f, v = dotted.split(".", 1)
        return f, self.vars[f][v]

    def free(self):
        for s in self.slaves.values():
            s.freeInstance()


def _set(slave, kind, vrs, values):
    if not vrs:
        return
    if kind == "Real":
        slave.setReal(vrs, [float(x) for x in values])
    elif kind == "Integer":
        slave.setInteger(vrs, [int(x) for x in values])
    elif kind == "Boolean":
        slave.setBoolean(vrs, [bool(x) for x in values])
    else:
        slave.setString(vrs, [str(x) for x in values])


def _get(slave, kind, vrs):
    if kind == "Real":
        return list(slave.getReal(vrs))
    if kind == "Integer":
        return [float(x) for x in slave.getInteger(vrs)]
    return [1.0 if x else 0.0 for x in slave.getBoolean(vrs)]


def run(system: System, start: dict, metrics, t0: float, h: float, n: int):
    """One run: `start` maps "fmu.variable" to its value (common and run values merged),
    `metrics` is a list of ("fmu.variable", kind). Returns the metrics (a list of floats)."""
    by_fmu = {name: {k: {} for k in KINDS} for name in system.names}
    for dotted, value in start.items():
        f, v = system.var(dotted)
        by_fmu[f][_kind(v.type)][v.valueReference] = value
    # the observed variables, in the order the metrics name them
    observed = []
    obs = {name: {k: [] for k in KINDS} for name in system.names}
    for dotted, _ in metrics:
        f, v = system.var(dotted)
        key = (f, v.valueReference)
        if key not in observed:
            observed.append(key)
            obs[f][_kind(v.type)].append((v.valueReference, len(observed) - 1))
    stop = t0 + n * h
    for name in system.names:
        s = system.slaves[name]
        if not system.fresh[name]:
            s.reset()
        system.fresh[name] = False
        s.setupExperiment(startTime=t0, stopTime=stop)
        for k in KINDS:
            vrs = sorted(by_fmu[name][k])
            _set(s, k, vrs, [by_fmu[name][k][vr] for vr in vrs])
        s.enterInitializationMode()
    values = [0.0] * len(observed)

    def exchange():
        got = {}
        for name in system.names:
            for k in ("Real", "Integer", "Boolean"):
                vrs = system.src[name][k]
                if vrs:
                    got[(name, k)] = _get(system.slaves[name], k, vrs)
        for name in system.names:
            for k in ("Real", "Integer", "Boolean"):
                d = system.dst[name][k]
                if d:
                    _set(system.slaves[name], k, [vr for vr, _, _ in d],
                         [got[(f, k)][i] for _, f, i in d])

    def observe():
        for name in system.names:
            for k in ("Real", "Integer", "Boolean"):
                o = obs[name][k]
                if o:
                    for (vr, slot), x in zip(o, _get(system.slaves[name], k, [vr for vr, _ in o])):
                        values[slot] = x

    acc = [None] * len(metrics)
    counts = [0] * len(metrics)
    sums = [0.0] * len(metrics)
    slots = []
    for dotted, _ in metrics:
        f, v = system.var(dotted)
        slots.append(observed.index((f, v.valueReference)))
    kinds = [kind for _, kind in metrics]

    def fold(k):
        for j, kind in enumerate(kinds):
            x = values[slots[j]]
            if kind == "max":
                acc[j] = x if k == 0 or x > acc[j] else acc[j]
            elif kind == "min":
                acc[j] = x if k == 0 or x < acc[j] else acc[j]
            elif kind == "max_abs":
                acc[j] = abs(x) if k == 0 or abs(x) > acc[j] else acc[j]
            elif kind == "rms":
                sums[j] += x * x
            elif kind == "mean":
                sums[j] += x
            elif kind == "final":
                acc[j] = x
            elif kind == "time_true":
                counts[j] += 1 if (k >= 1 and x != 0.0) else 0
            elif kind == "time_false":
                counts[j] += 1 if (k >= 1 and x == 0.0) else 0

    exchange()
    for name in system.names:
        system.slaves[name].exitInitializationMode()
    observe()
    fold(0)
    for k in range(1, n + 1):
        t = t0 + (k - 1) * h
        for name in system.names:
            system.slaves[name].doStep(currentCommunicationPoint=t, communicationStepSize=h)
        exchange()
        observe()
        fold(k)
    for name in system.names:
        system.slaves[name].terminate()
    out = []
    for j, (_, kind) in enumerate(metrics):
        if kind == "rms":
            out.append(math.sqrt(sums[j] / (n + 1)))
        elif kind == "mean":
            out.append(sums[j] / (n + 1))
        elif kind in ("time_true", "time_false"):
            out.append(counts[j] * h)
        else:
            out.append(acc[j])
    return out


# The Terrain -> MarsRover pair as system/OspSystemStructure.xml connects it.
WHEELS = ("rl", "rr", "fl", "fr")
OSP_CONNECTIONS = ([(("terrain", f"z_{w}"), ("rover", f"z_{w}")) for w in WHEELS]
                   + [(("terrain", f"zdot_{w}"), ("rover", f"zdot_{w}")) for w in WHEELS])
OSP_START = {"terrain.speed": 1.2, "terrain.height": 0.02, "rover.g": 3.72076}
