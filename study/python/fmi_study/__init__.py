"""fmi_study: many runs of a system of FMI 2.0 co-simulation FMUs, in parallel, at the speed of
the FMUs (the Rust study runner of the project's study/ crate).

    import fmi_study
    df = fmi_study.run("system/OspSystemStructure.xml", runs=pandas.DataFrame({...}),
                       metrics={"peak": ("rover.y_ddot", "max_abs")}, stop_time=3.0,
                       start={"rover.contact": 2, "rover.coupling": 2})

`run` checks the whole study against the FMUs' model descriptions before any run (a bad name,
type or range raises StudyError naming the variable, the FMU and where it came from), then runs
it on the runner's threads and returns one row per run: the run's columns, `status` (ok,
refused, timeout, cancelled), `message`, and the metrics. Ctrl-C stops the runs under way and
returns the finished ones (the others marked cancelled, with a warning). `run_distributed`
spreads chunks of the runs over a Dask cluster, one task per chunk.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ._native import StudyError
from ._native import run as _run

__all__ = ["run", "run_distributed", "study_toml", "StudyError", "STATUS", "METRIC_KINDS"]

STATUS = ("ok", "refused", "timeout", "cancelled")
METRIC_KINDS = ("max", "min", "max_abs", "rms", "mean", "final", "time_true", "time_false")


def _q(s) -> str:
    """A TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(str(s))


def _value(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if x != x:
            return "nan"
        if x in (float("inf"), float("-inf")):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    return _q(v)


def _metrics(metrics):
    """(name, variable, kind) triples from a dict name -> (variable, kind) or a list of
    (name, variable, kind) or (variable, kind)."""
    if isinstance(metrics, dict):
        return [(n, v, k) for n, (v, k) in metrics.items()]
    out = []
    for m in metrics:
        if len(m) == 3:
            out.append(tuple(m))
        else:
            v, k = m
            out.append((f"{v}:{k}", v, k))
    return out


def study_toml(system=None, metrics=(), *, stop_time, step=None, start_time=None, start=None,
               fmus=None, connections=(), inputs=None, series=None, series_every=1,
               time_limit=None, threads=None, debug_logging=False) -> str:
    """The text of a study file (study/README.md describes the format) from keyword arguments:
    `system` an OspSystemStructure.xml (or None), `fmus` {name: path} (added, or replacing a
    system simulator's source), `connections` [("a.out", "b.in")], `start` {"fmu.var": value}
    for every run, `inputs` {"fmu.var": (times, values[, "linear" | "hold"])}, `metrics`,
    `series` ["fmu.var"] recorded every `series_every` points."""
    lines = []
    if system is not None:
        lines.append(f"system = {_q(Path(system).resolve())}")
    lines.append(f"stop_time = {_value(float(stop_time))}")
    if step is not None:
        lines.append(f"step = {_value(float(step))}")
    if start_time is not None:
        lines.append(f"start_time = {_value(float(start_time))}")
    if time_limit is not None:
        lines.append(f"time_limit = {_value(float(time_limit))}")
    if threads is not None:
        lines.append(f"threads = {int(threads)}")
    if debug_logging:
        lines.append("debug_logging = true")
    for name, path in (fmus or {}).items():
        lines += ["", "[[fmu]]", f"name = {_q(name)}", f"path = {_q(Path(path).resolve())}"]
    for a, b in connections:
        lines += ["", "[[connection]]", f"from = {_q(a)}", f"to = {_q(b)}"]
    for var, table in (inputs or {}).items():
        t, v = table[0], table[1]
        lines += ["", "[[input]]", f"variable = {_q(var)}",
                  "time = [" + ", ".join(_value(float(x)) for x in t) + "]",
                  "value = [" + ", ".join(_value(float(x)) for x in v) + "]"]
        if len(table) > 2:
            lines.append(f"interpolation = {_q(table[2])}")
    for name, var, kind in _metrics(metrics):
        lines += ["", "[[metric]]", f"name = {_q(name)}", f"variable = {_q(var)}",
                  f"kind = {_q(kind)}"]
    if series:
        lines += ["", "[series]", "variables = [" + ", ".join(_q(s) for s in series) + "]",
                  f"every = {int(series_every)}"]
    if start:
        lines += ["", "[start]"] + [f"{_q(k)} = {_value(v)}" for k, v in start.items()]
    return "\n".join(lines) + "\n"


def _columns(runs):
    """(names, values runs x columns float64 with NaN for not set, labels, frame or None)."""
    if runs is None:
        return [], np.zeros((1, 0)), ["0"], None
    if hasattr(runs, "columns") and hasattr(runs, "index"):  # a pandas DataFrame
        names = [str(c) for c in runs.columns]
        values = np.column_stack([np.asarray(runs[c], dtype=np.float64) for c in runs.columns]
                                 ) if names else np.zeros((len(runs), 0))
        return names, values, [str(i) for i in runs.index], runs
    names = [str(c) for c in runs]
    cols = [np.asarray(runs[c], dtype=np.float64).reshape(-1) for c in runs]
    n = len(cols[0]) if cols else 1
    if any(len(c) != n for c in cols):
        raise ValueError("the runs' columns differ in length")
    values = np.column_stack(cols) if cols else np.zeros((n, 0))
    return names, values, [str(i) for i in range(n)], None


def _table(names, values, labels, frame, res):
    metric_names = list(res["metric_names"])
    status = np.asarray(res["status"])
    out = {}
    for j, c in enumerate(names):
        out[c] = values[:, j]
    out["status"] = np.array([STATUS[s] for s in status], dtype=object)
    out["message"] = np.array(res["messages"], dtype=object)
    m = np.asarray(res["metrics"])
    for j, name in enumerate(metric_names):
        out[name] = m[:, j]
    try:
        import pandas as pd
    except ImportError:
        out["series"] = res["series"]
        out["times"] = res["times"]
        out["series_names"] = list(res["series_names"])
        return out
    index = frame.index if frame is not None else pd.RangeIndex(len(status))
    df = pd.DataFrame(out, index=index)
    if frame is not None:
        for c in frame.columns:  # the runs' columns as given (their dtypes)
            df[str(c)] = frame[c].to_numpy()
    if res["series"] is not None:
        df.attrs["series"] = res["series"]
        df.attrs["times"] = res["times"]
        df.attrs["series_names"] = list(res["series_names"])
    return df


def run(system=None, runs=None, metrics=(), *, study=None, progress=None, threads=None,
        **kwargs):
    """Runs a study; returns a pandas DataFrame (a dict of numpy arrays without pandas), one
    row per run: its columns, status, message, the metrics; with `series`, the time series in
    df.attrs["series"] (runs x points x variables) and df.attrs["times"].

    system    an OspSystemStructure.xml (its FMUs, connections, initial values, step), or None
    runs      a DataFrame or {"fmu.variable": array}: one run per row (NaN: the study's value);
              None: one run
    metrics   {name: ("fmu.variable", kind)} or [(name, "fmu.variable", kind)]; kinds:
              max, min, max_abs, rms, mean, final, time_true, time_false
    study     a study file (.toml) instead of system, metrics and the keyword arguments
    progress  a tqdm bar: True, False, or None (when there are more than 1,000 runs)
    threads   worker threads (default: every core)
    kwargs    stop_time, step, start_time, start, fmus, connections, inputs, series,
              series_every, time_limit, debug_logging (see study_toml)
    """
    if study is not None:
        if system is not None or metrics or kwargs:
            raise TypeError("study= replaces system, metrics and the study's keyword arguments")
        path = Path(study).resolve()
        text = path.read_text()
    else:
        text = study_toml(system, metrics, **kwargs)
        path = Path.cwd() / "study.toml"
    names, values, labels, frame = _columns(runs)
    n = values.shape[0]
    bar = None
    if progress or (progress is None and n > 1000):
        try:
            from tqdm import tqdm

            bar = tqdm(total=n, unit="run", file=sys.stderr)
        except ImportError:
            bar = None
    last = [0]

    def update(done):
        if bar is not None:
            bar.update(done - last[0])
            last[0] = done

    try:
        res = _run(text, str(path), names, np.ascontiguousarray(values, dtype=np.float64),
                   labels, threads, update if bar is not None else None)
    finally:
        if bar is not None:
            bar.close()
    if res["interrupted"]:
        ok = int(np.sum(np.asarray(res["status"]) != 3))
        warnings.warn(f"interrupted: {ok} of {n} runs finished; the others are marked cancelled",
                      RuntimeWarning, stacklevel=2)
    return _table(names, values, labels, frame, res)


# ---------------------------------------------------------------------------------------------
# Dask: one task per chunk of runs.

def _cached(name: str, data: bytes) -> str:
    """A file of these bytes in this machine's temporary directory, named by their hash."""
    key = hashlib.sha256(data).hexdigest()[:24]
    d = Path(tempfile.gettempdir()) / f"fmi_study_cache_{key}"
    p = d / name
    if not p.is_file():
        d.mkdir(parents=True, exist_ok=True)
        tmp = d / f".{name}.{os.getpid()}"
        tmp.write_bytes(data)
        os.replace(tmp, p)
    return str(p)


def _chunk(text: str, files: dict, names, values, labels):
    """A Dask task: one chunk of runs on one thread. `files` maps a study path to the bytes
    of the file to put there (FMUs, the system file), sent with the task."""
    for old, (base, data) in files.items():
        text = text.replace(_q(old), _q(_cached(base, data)))
    res = _run(text, str(Path.cwd() / "study.toml"), names, values, labels, 1, None)
    out = {k: res[k] for k in ("status", "metrics", "metric_names", "messages")}
    out["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    return out


def run_distributed(client, system=None, runs=None, metrics=(), *, chunk_size=500,
                    progress=None, **kwargs):
    """Like run, on a Dask cluster: the runs go in chunks of `chunk_size`, one task each (one
    thread per task: a worker runs as many tasks at once as it has threads). The FMUs and the
    system file travel with the tasks (no shared file system is needed); each worker machine
    keeps one copy of each, named by its hash. Returns the same table as run (no series)."""
    from dask.distributed import as_completed

    if kwargs.get("series"):
        raise ValueError("run_distributed returns metrics only (no series)")
    fmus = dict(kwargs.pop("fmus", None) or {})
    # The system's simulators by name, so that each FMU can be shipped as a file of its own.
    if system is not None:
        import xml.etree.ElementTree as ET

        root = ET.parse(system).getroot()
        for sim in root.iter():
            if sim.tag.endswith("Simulator") and sim.get("source") and sim.get("name") not in fmus:
                fmus[sim.get("name")] = Path(system).resolve().parent / sim.get("source")
    text = study_toml(system, metrics, fmus=fmus, **kwargs)
    files = {}
    for p in [system] + list(fmus.values()) if system is not None else list(fmus.values()):
        rp = str(Path(p).resolve())
        files[rp] = (Path(rp).name, Path(rp).read_bytes())
    [files_f] = client.scatter([files], broadcast=True)
    names, values, labels, frame = _columns(runs)
    n = values.shape[0]
    futures = {}
    for a in range(0, n, chunk_size):
        b = min(a + chunk_size, n)
        f = client.submit(_chunk, text, files_f, names, values[a:b], labels[a:b], pure=False)
        futures[f] = (a, b)
    status = np.full(n, 3, dtype=np.int32)
    workers = []
    metric_rows = None
    messages = [""] * n
    metric_names = None
    bar = None
    if progress or (progress is None and n > 1000):
        try:
            from tqdm import tqdm

            bar = tqdm(total=n, unit="run", file=sys.stderr)
        except ImportError:
            bar = None
    for f in as_completed(futures):
        a, b = futures[f]
        r = f.result()
        if metric_rows is None:
            metric_names = list(r["metric_names"])
            metric_rows = np.full((n, len(metric_names)), np.nan)
        status[a:b] = r["status"]
        metric_rows[a:b] = r["metrics"]
        messages[a:b] = r["messages"]
        workers.append(r["worker"])
        if bar is not None:
            bar.update(b - a)
    if bar is not None:
        bar.close()
    res = {"status": status, "metrics": metric_rows if metric_rows is not None else
           np.zeros((n, 0)), "metric_names": metric_names or [], "messages": messages,
           "series": None, "times": None, "series_names": []}
    table = _table(names, values, labels, frame, res)
    if hasattr(table, "attrs"):
        table.attrs["chunk_workers"] = workers
    else:
        table["chunk_workers"] = workers
    return table
