"""The study runner's Python module (fmi_study, `pip install ./study`): the same bits as a plain
fmpy master making the same calls (study_reference.py) on 1 and 2 threads, DataFrames in and
out, series, errors naming the row and the variable, progress, Ctrl-C returning the finished
runs, and chunks of runs on a two-worker Dask LocalCluster giving the same bits as one process.
"""

import os
import shutil
import signal
import tempfile
import threading
import warnings

import numpy as np
import pytest

from conftest import REPO
import study_reference as ref

import fmi_study  # the binding is part of the suite (tests/run_all.sh installs ./study)
import pandas as pd

SYSTEM = REPO / "system" / "OspSystemStructure.xml"
METRICS = {"peak_acc": ("rover.y_ddot", "max_abs"), "least_load": ("rover.N_fl", "min"),
           "rms_y": ("rover.y", "rms"), "end_y": ("rover.y", "final"),
           "air": ("rover.lift_off", "time_true")}
START = {"rover.contact": 2, "rover.coupling": 2}


def kwargs(fmu_path, terrain_fmu_path, stop=0.5):
    return dict(stop_time=stop, start=START,
                fmus={"terrain": terrain_fmu_path, "rover": fmu_path})


@pytest.fixture(scope="module")
def terrain_dir(terrain_fmu_path):
    import fmpy

    d = tempfile.mkdtemp(prefix="binding_terrain_")
    fmpy.extract(terrain_fmu_path, d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


RUNS = pd.DataFrame({"rover.k_f": [4348.98, 2500.0, 8000.0, 3000.5],
                     "rover.c_f": [29.19, 10.0, 120.0, 60.0],
                     "terrain.speed": [1.2, 1.5, np.nan, 0.8]},
                    index=["a", "b", "c", "d"])


def test_the_module_matches_an_fmpy_loop_bit_for_bit(fmu_path, fmu_dir, terrain_fmu_path,
                                                     terrain_dir):
    system = ref.System([("terrain", terrain_dir), ("rover", fmu_dir)], ref.OSP_CONNECTIONS)
    try:
        want = []
        for _, row in RUNS.iterrows():
            run = {k: v for k, v in row.items() if not np.isnan(v)}
            want.append(ref.run(system, dict(ref.OSP_START, **START, **run),
                                list(METRICS.values()), 0.0, 0.001, 500))
    finally:
        system.free()
    for threads in (1, 2):
        df = fmi_study.run(SYSTEM, runs=RUNS, metrics=METRICS, threads=threads,
                           **kwargs(fmu_path, terrain_fmu_path))
        assert list(df.index) == ["a", "b", "c", "d"]
        assert list(df["status"]) == ["ok"] * 4
        assert list(df.columns[:3]) == list(RUNS.columns)
        for i, w in enumerate(want):
            got = [float(df[name].iloc[i]) for name in METRICS]
            assert [x.hex() for x in got] == [x.hex() for x in w]


def test_series_end_where_the_final_metric_is(fmu_path, terrain_fmu_path):
    df = fmi_study.run(SYSTEM, runs={"rover.k_f": [3000.0, 6000.0]}, metrics=METRICS,
                       series=["rover.y", "rover.lift_off"], series_every=10,
                       **kwargs(fmu_path, terrain_fmu_path))
    s = df.attrs["series"]
    assert s.shape == (2, 51, 2)
    np.testing.assert_array_equal(df.attrs["times"], np.arange(51) * 0.01)
    np.testing.assert_array_equal(s[:, -1, 0], df["end_y"].to_numpy())
    assert set(np.unique(s[:, :, 1])) <= {0.0, 1.0}
    assert df.attrs["series_names"] == ["rover.y", "rover.lift_off"]


def test_bad_input_raises_naming_the_row_and_the_variable(fmu_path, terrain_fmu_path):
    runs = pd.DataFrame({"rover.contact": [2.0, 2.5]}, index=[10, 11])
    with pytest.raises(fmi_study.StudyError) as e:
        fmi_study.run(SYSTEM, runs=runs, metrics=METRICS, **kwargs(fmu_path, terrain_fmu_path))
    assert ("the runs' row 11: rover.contact = 2.5: 2.5 is not a whole number, not a value of "
            f"this Integer variable (contact of FMU rover ({fmu_path}))") in str(e.value)
    with pytest.raises(fmi_study.StudyError) as e:
        fmi_study.run(SYSTEM, runs={"rover.kf": [1.0]}, metrics=METRICS,
                      **kwargs(fmu_path, terrain_fmu_path))
    assert "the runs' column rover.kf: rover.kf: FMU rover" in str(e.value)
    assert "has no variable named kf" in str(e.value)


def test_a_refused_run_is_reported_with_the_fmu_s_message(fmu_path, terrain_fmu_path):
    df = fmi_study.run(SYSTEM, runs={"rover.m_r": [22.0, -1.0]}, metrics=METRICS,
                       **kwargs(fmu_path, terrain_fmu_path, stop=0.1))
    assert list(df["status"]) == ["ok", "refused"]
    assert "m_r = -1 must be > 0" in df["message"].iloc[1]
    assert np.isnan(df["peak_acc"].iloc[1]) and not np.isnan(df["peak_acc"].iloc[0])


def test_progress_is_reported_up_to_the_last_run(fmu_path, terrain_fmu_path):
    from fmi_study import _native

    seen = []
    text = fmi_study.study_toml(SYSTEM, METRICS, **kwargs(fmu_path, terrain_fmu_path, 0.3))
    res = _native.run(text, str(REPO / "study.toml"), ["rover.k_f"],
                      np.linspace(3000.0, 6000.0, 40).reshape(-1, 1),
                      [str(i) for i in range(40)], 2, seen.append)
    assert seen and seen[-1] == 40 and seen == sorted(seen)
    assert not res["interrupted"] and list(res["status"]) == [0] * 40


def test_ctrl_c_stops_the_study_and_returns_the_finished_runs(fmu_path, terrain_fmu_path):
    n = 4000
    runs = {"rover.k_f": np.linspace(3000.0, 6000.0, n)}
    done = []

    def interrupt_when_started(count):
        # the first finished run: Ctrl-C, as a user at the terminal would
        if not done:
            done.append(count)
            threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGINT)).start()

    from fmi_study import _native

    text = fmi_study.study_toml(SYSTEM, METRICS, **kwargs(fmu_path, terrain_fmu_path, 3.0))
    with warnings.catch_warnings():
        res = _native.run(text, str(REPO / "study.toml"), ["rover.k_f"],
                          runs["rover.k_f"].reshape(-1, 1), [str(i) for i in range(n)], 1,
                          interrupt_when_started)
    status = np.asarray(res["status"])
    assert res["interrupted"]
    finished = status == 0
    assert 0 < finished.sum() < n
    assert set(np.unique(status)) <= {0, 3}
    assert np.all(np.isnan(res["metrics"][~finished]))
    assert not np.any(np.isnan(res["metrics"][finished]))
    # through run(): a warning, and the table of the finished runs
    done.clear()
    orig = fmi_study._run

    def run_with_interrupt(*a):
        return orig(*a[:-1], interrupt_when_started)

    fmi_study._run = run_with_interrupt
    try:
        with pytest.warns(RuntimeWarning, match=r"interrupted: \d+ of 4000 runs finished"):
            df = fmi_study.run(SYSTEM, runs=runs, metrics=METRICS, threads=1, progress=True,
                               **kwargs(fmu_path, terrain_fmu_path, 3.0))
    finally:
        fmi_study._run = orig
    assert 0 < (df["status"] == "ok").sum() < n
    assert set(df["status"]) == {"ok", "cancelled"}


def test_chunks_on_a_two_worker_dask_cluster_give_the_same_bits(fmu_path, terrain_fmu_path):
    from dask.distributed import Client, LocalCluster

    runs = pd.DataFrame({"rover.k_f": np.linspace(2500.0, 7500.0, 7),
                         "rover.c_f": np.linspace(15.0, 90.0, 7)})
    local = fmi_study.run(SYSTEM, runs=runs, metrics=METRICS, threads=1,
                          **kwargs(fmu_path, terrain_fmu_path))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        dist = fmi_study.run_distributed(client, SYSTEM, runs=runs, metrics=METRICS,
                                         chunk_size=2, progress=False,
                                         **kwargs(fmu_path, terrain_fmu_path))
    assert len(set(dist.attrs["chunk_workers"])) == 2  # the chunks ran in both workers
    assert list(dist["status"]) == ["ok"] * 7
    for name in METRICS:
        assert [x.hex() for x in dist[name]] == [x.hex() for x in local[name]]
