"""The study runner (study/: the `study` command line) against a plain fmpy FMU2Slave master
making the same calls in the same order (study_reference.py), bit for bit, on 1 and 2 threads:
the Terrain -> MarsRover bump study of system/OspSystemStructure.xml, 0.5 s at 1 ms, a few runs
of wheel rates, damping and speeds; and bad input refused before any run, naming the variable,
the FMU, the file and the line.

The runner: $FMI_STUDY_BIN, else target/release/study (`cargo build --release -p fmi_study`).
"""

import csv
import os
import shutil
import subprocess
import tempfile

import pytest

from conftest import REPO
import study_reference as ref

METRICS = [("peak_acc", "rover.y_ddot", "max_abs"), ("least_load", "rover.N_fl", "min"),
           ("most_pitch", "rover.theta_z", "max"), ("rms_y", "rover.y", "rms"),
           ("mean_z", "terrain.z_fl", "mean"), ("end_y", "rover.y", "final"),
           ("air", "rover.lift_off", "time_true"), ("front_air", "rover.contact_f", "time_false")]
RUNS = [{"rover.k_f": 4348.98, "rover.c_f": 29.19, "terrain.speed": 1.2},
        {"rover.k_f": 2500.0, "rover.c_f": 10.0, "terrain.speed": 1.5},
        {"rover.k_f": 8000.0, "rover.c_f": 120.0},
        {"rover.k_f": 3000.5, "rover.c_f": 60.0, "terrain.speed": 0.8}]
COMMON = dict(ref.OSP_START, **{"rover.contact": 2, "rover.coupling": 2})


@pytest.fixture(scope="session")
def study_bin():
    env = os.environ.get("FMI_STUDY_BIN")
    path = env or str(REPO / "target" / "release" / "study")
    if not os.path.isfile(path):
        pytest.fail(f"the study runner is missing: {path} (cargo build --release -p fmi_study, "
                    f"or set FMI_STUDY_BIN)")
    return path


@pytest.fixture(scope="session")
def terrain_dir(terrain_fmu_path):
    import fmpy

    d = tempfile.mkdtemp(prefix="study_terrain_")
    fmpy.extract(terrain_fmu_path, d)
    yield d
    shutil.rmtree(d, ignore_errors=True)


def write_study(tmp_path, fmu_path, terrain_fmu_path, stop=0.5, extra=""):
    metrics = "".join(f'\n[[metric]]\nname = "{n}"\nvariable = "{v}"\nkind = "{k}"\n'
                      for n, v, k in METRICS)
    text = (f'system = "{REPO / "system" / "OspSystemStructure.xml"}"\nstop_time = {stop}\n\n'
            f'[[fmu]]\nname = "terrain"\npath = "{terrain_fmu_path}"\n\n'
            f'[[fmu]]\nname = "rover"\npath = "{fmu_path}"\n\n'
            f'[start]\n"rover.contact" = 2\n"rover.coupling" = 2\n{metrics}{extra}')
    p = tmp_path / "study.toml"
    p.write_text(text)
    return p


def write_runs(tmp_path, runs, name="runs.csv"):
    cols = []
    for r in runs:
        cols += [c for c in r if c not in cols]
    p = tmp_path / name
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in runs:
            w.writerow([repr(r[c]) if c in r else "" for c in cols])
    return p


def run_cli(study_bin, study, runs, *args):
    return subprocess.run([study_bin, str(study), "--runs", str(runs), *args],
                          capture_output=True, text=True, timeout=300)


def read_metrics(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_runner_matches_an_fmpy_loop_bit_for_bit(tmp_path, study_bin, fmu_path, fmu_dir,
                                                 terrain_fmu_path, terrain_dir):
    study = write_study(tmp_path, fmu_path, terrain_fmu_path)
    runs = write_runs(tmp_path, RUNS)
    system = ref.System([("terrain", terrain_dir), ("rover", fmu_dir)], ref.OSP_CONNECTIONS)
    try:
        want = [ref.run(system, dict(COMMON, **r), [(v, k) for _, v, k in METRICS],
                        0.0, 0.001, 500) for r in RUNS]
    finally:
        system.free()
    # the runs differ (the start values reach both FMUs), and some lift a wheel
    assert len({w[0] for w in want}) == len(RUNS)
    assert any(w[6] > 0 for w in want) and any(w[6] == 0 for w in want)
    for threads in ("1", "2"):
        out = tmp_path / f"metrics-{threads}.csv"
        r = run_cli(study_bin, study, runs, "--out", str(out), "--threads", threads)
        assert r.returncode == 0, r.stderr
        rows = read_metrics(out)
        assert [row["run"] for row in rows] == ["2", "3", "4", "5"]
        for row, w in zip(rows, want):
            assert row["status"] == "ok", row["message"]
            got = [float(row[n]) for n, _, _ in METRICS]
            assert [x.hex() for x in got] == [x.hex() for x in w]


def refused(study_bin, study, runs):
    r = run_cli(study_bin, study, runs)
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stdout == ""
    assert "Traceback" not in r.stderr and "panicked" not in r.stderr
    return r.stderr


def test_unknown_variable_refused(tmp_path, study_bin, fmu_path, terrain_fmu_path):
    study = write_study(tmp_path, fmu_path, terrain_fmu_path)
    runs = write_runs(tmp_path, [{"rover.k_f": 4000.0, "rover.kf": 1.0}])
    err = refused(study_bin, study, runs)
    assert f"{runs} line 1: rover.kf: FMU rover ({fmu_path}) has no variable named kf" in err


def test_wrong_type_refused(tmp_path, study_bin, fmu_path, terrain_fmu_path):
    study = write_study(tmp_path, fmu_path, terrain_fmu_path)
    runs = write_runs(tmp_path, [{"rover.k_f": 4000.0}, {"rover.k_f": 4000.0, "rover.contact": 2.5}])
    err = refused(study_bin, study, runs)
    assert (f"{runs} line 3: rover.contact = 2.5: 2.5 is not a whole number, not a value of this "
            f"Integer variable (contact of FMU rover ({fmu_path}))") in err


def test_out_of_range_refused(tmp_path, study_bin, fmu_path, terrain_fmu_path):
    study = write_study(tmp_path, fmu_path, terrain_fmu_path)
    runs = write_runs(tmp_path, [{"terrain.road_class": 9}])
    err = refused(study_bin, study, runs)
    assert (f"{runs} line 2: terrain.road_class = 9: 9 is outside the variable's range [1, 8] "
            f"(road_class of FMU terrain ({terrain_fmu_path}))") in err


def test_not_fmi2_co_simulation_refused(tmp_path, study_bin, fmu_path, fmu3_path,
                                        terrain_fmu_path):
    study = write_study(tmp_path, fmu3_path, terrain_fmu_path)
    runs = write_runs(tmp_path, [{"rover.k_f": 4000.0}])
    err = refused(study_bin, study, runs)
    line = study.read_text().splitlines().index('name = "rover"') + 1
    assert (f"{study} line {line}: FMU rover ({fmu3_path}): fmiVersion is \"3.0\": not an FMI "
            f"2.0 FMU") in err


def test_connection_of_different_types_refused(tmp_path, study_bin, fmu_path, terrain_fmu_path):
    study = write_study(tmp_path, fmu_path, terrain_fmu_path,
                        extra='\n[[connection]]\nfrom = "rover.lift_off"\nto = "rover.M_x"\n')
    runs = write_runs(tmp_path, [{"rover.k_f": 4000.0}])
    err = refused(study_bin, study, runs)
    line = study.read_text().splitlines().index('from = "rover.lift_off"') + 1
    assert (f"{study} line {line}: connection rover.lift_off -> rover.M_x: the types differ: "
            f"lift_off of FMU rover ({fmu_path}) is a Boolean, M_x of FMU rover ({fmu_path}) a "
            f"Real") in err


def test_refused_run_reported_others_go_on(tmp_path, study_bin, fmu_path, terrain_fmu_path):
    study = write_study(tmp_path, fmu_path, terrain_fmu_path, stop=0.1)
    runs = write_runs(tmp_path, [{"rover.m_r": 22.0}, {"rover.m_r": -1.0}, {"rover.m_r": 22.0}])
    out = tmp_path / "m.csv"
    r = run_cli(study_bin, study, runs, "--out", str(out))
    assert r.returncode == 0, r.stderr
    rows = read_metrics(out)
    assert [row["status"] for row in rows] == ["ok", "refused", "ok"]
    assert "m_r" in rows[1]["message"] and rows[1]["message"].startswith("rover: fmi2")
    assert rows[1]["peak_acc"] == "NaN"
    assert rows[0]["peak_acc"] == rows[2]["peak_acc"]
    assert "run 3: refused" in r.stderr
