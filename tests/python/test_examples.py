"""The Python examples (examples/*.py) in quick mode, and the numbers they print and return.

Each example is run in this process through its main(argv) (which returns what it printed, as
numbers), with MARS_ROVER_FMU and MARS_ROVER_TERRAIN_FMU pointing at the FMUs under test; the
command-line contract (`python examples/X.py [--quick] [--out DIR]`, --help) is checked in
subprocesses.

What the model gives against the thesis (found here; the assertions below follow it):
- Figures 14/15: the euler run read off the 0.02 s printout has a first-two-peak ratio of 2.09
  (thesis 2.1) and a vertical period of 0.20 s (thesis 0.2); pitch 0.18 s (thesis 0.2), roll
  0.28 s (the prose's 0.24 s is not produced by the thesis's own listing).
- Figure 13: the rear-pair curve peaks at 4.14 cps (thesis measured 4.0, +3.5 %); the front-pair
  curve has two peaks, 4.05 and 5.39 cps, the higher at 5.39 cps where the thesis measured
  6.5 cps (-17 %).  So the rear peak is checked against the thesis (10 %), and every peak of both
  curves against the analytic transfer function of the model's matrices (reference.py).
"""

import importlib
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
EXAMPLES = REPO / "examples"
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(EXAMPLES))
import reference as ref  # noqa: E402
import rover_cosim as rc  # noqa: E402

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(autouse=True)
def fmus_under_test(monkeypatch, fmu_path, terrain_fmu_path):
    monkeypatch.setenv("MARS_ROVER_FMU", str(fmu_path))
    monkeypatch.setenv("MARS_ROVER_TERRAIN_FMU", str(terrain_fmu_path))


def example(name):
    return importlib.import_module(name)


def assert_png(path):
    data = Path(path).read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 10_000, path


def run_cli(*args, timeout=120):
    env = dict(os.environ)
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env, cwd=str(REPO))


@pytest.mark.parametrize("name", ["thesis_step_responses", "frequency_response",
                                  "bump_traverse", "thesis_coupling", "design_sweep", "make_ssp"])
def test_help(name):
    res = run_cli(EXAMPLES / f"{name}.py", "--help", timeout=60)
    assert res.returncode == 0, res.stderr
    assert "usage:" in res.stdout
    if name != "make_ssp":
        assert "--quick" in res.stdout and "--out" in res.stdout
        # --quick says what it shortens (or that it shortens nothing but the figure)
        quick = res.stdout[res.stdout.index("  --quick"):res.stdout.index("  --out")]
        assert any(w in quick for w in ("instead of", "only")), quick
    if name == "design_sweep":
        # the 10,000-point configuration is documented
        assert "--grid 100x100" in res.stdout and "--scheduler" in res.stdout
        assert "3x3 grid instead of 20x20" in " ".join(res.stdout.split())


@pytest.mark.parametrize("name", ["simulate", "print_description", "native_master", "bench"])
def test_rust_example_help(name):
    """Each Rust example answers --help with its usage and exit status 0 (and does not take
    --help for a file or a scenario)."""
    res = subprocess.run(["cargo", "run", "--release", "-q", "--example", name, "--", "--help"],
                         capture_output=True, text=True, timeout=900, cwd=str(REPO))
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith(f"Usage: {name}"), res.stdout[:200]
    assert "-h, --help" in res.stdout


def test_thesis_step_responses_command_line(tmp_path):
    res = run_cli(EXAMPLES / "thesis_step_responses.py", "--quick", "--out", tmp_path)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    ratio_line = next(ln for ln in lines if "ratio of first two vertical peaks" in ln)
    euler, exact, thesis = (float(v) for v in ratio_line.split()[-3:])
    assert abs(euler - 2.1) <= 0.05 and thesis == 2.1
    for png in ("fig14_vertical_step_response.png", "fig15_roll_pitch_step_response.png"):
        assert_png(tmp_path / png)
        assert f"wrote {tmp_path / png}" in res.stdout


def test_thesis_step_responses(tmp_path, capsys):
    out = example("thesis_step_responses").main(["--quick", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    # the thesis's own model, set explicitly (the defaults are the physical model)
    assert "with the thesis's own model: coupling = 1 (thesis), contact = 1 (bilateral)" in printed
    fe, fx = out["euler"], out["exact"]
    assert abs(fe["peak_ratio"] - 2.1) <= 0.05, fe
    assert f"{fe['peak_ratio']:7.3f}" in printed
    assert fe["vertical_period"] == pytest.approx(0.2, abs=1e-9)  # thesis: 0.2 s
    assert fe["pitch_period"] == pytest.approx(0.18, abs=1e-9)  # thesis: 0.2 s
    assert fe["roll_period"] == pytest.approx(0.28, abs=1e-9)  # prose 0.24 s, not the listing
    # the exact solver damps more than DYNAMO's euler (its ratio is larger), same periods
    assert fx["peak_ratio"] > fe["peak_ratio"] + 0.1
    assert fx["vertical_period"] == fe["vertical_period"]
    # the plotted exact curve is the model's solution (reference.py, independent)
    run = out["runs"]["exact"]
    q0 = tuple(rc.THESIS_IC[k] for k in ("y_0", "theta_x_0", "theta_z_0"))
    want = ref.simulate(p=ref.thesis_params(), t_eval=run["t"], q0=q0)
    for nm in ("y", "theta_x", "theta_z"):
        err = np.max(np.abs(run[nm] - want[nm])) / np.max(np.abs(want[nm]))
        assert err < 1e-9, (nm, err)
    for png in out["pngs"]:
        assert_png(png)


def test_frequency_response(tmp_path, capsys):
    fr = example("frequency_response")
    out = fr.main(["--quick", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert "the thesis's own model: coupling = 1 (thesis), contact = 1 (bilateral)" in printed
    curves = out["curves"]
    A = out["amplitude"]
    assert A == pytest.approx(0.1 * 0.0254)
    for pair in ("front", "rear"):
        c = curves[pair]
        # every computed amplitude against |C (jwI - A)^-1 (B0 + jw B1)| (reference.py)
        want = fr.analytic(pair, c["freqs"]) * A
        err = np.max(np.abs(c["amps"] / want - 1.0))
        assert err < 1e-3, (pair, err)
        # the same peaks as the analytic curve, to 0.02 cps
        analytic = sorted(f for f, _ in c["analytic_peaks"])
        assert len(c["peaks"]) == len(analytic), (pair, c["peaks"], analytic)
        for f_fmu, f_an in zip(sorted(c["peaks"]), analytic):
            assert abs(f_fmu - f_an) < 0.02, (pair, c["peaks"], analytic)
        assert f"{c['peaks'][0]:.3f}" in printed
    # independent check of the analytic peaks with reference.py's matrices at the found peaks
    for pair in ("front", "rear"):
        for f, a in curves[pair]["analytic_peaks"]:
            lo, hi = fr.analytic(pair, [f - 0.01, f + 0.01])
            assert a > lo and a > hi
    # the rear pair's peak is the thesis's 4.0 cps within 10 %
    assert abs(curves["rear"]["peak"] / 4.0 - 1.0) < 0.10, curves["rear"]["peak"]
    # the front pair: two peaks, the higher at 5.39 cps (the thesis measured 6.5 cps)
    front = sorted(curves["front"]["peaks"])
    assert len(front) == 2 and front[0] == pytest.approx(4.05, abs=0.02)
    assert curves["front"]["peak"] == pytest.approx(5.389, abs=0.02)
    assert_png(out["png"])


def test_bump_traverse_lifts_off_on_mars_not_on_earth(tmp_path, capsys):
    bt = example("bump_traverse")
    out = bt.main(["--quick", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    res, runs, thesis = out["results"], out["runs"], bt.THESIS
    # the physical model (coupling 2, contact 2, set explicitly) on Earth and Mars, the thesis's
    # own (coupling 1, contact 1) on Mars for comparison, and the printout says which is which
    assert bt.CASES == {"Earth": (rc.G_EARTH, {"coupling": 2, "contact": 2}),
                        "Mars": (rc.G_MARS, {"coupling": 2, "contact": 2}),
                        thesis: (rc.G_MARS, {"coupling": 1, "contact": 1})}
    assert "coupling = 2 (full), contact = 2 (unilateral)" in printed
    assert "the thesis's model on Mars, coupling = 1, contact = 1" in printed
    assert res["Earth"]["lift_off"] is False and res["Mars"]["lift_off"] is True
    assert res[thesis]["lift_off"] is True
    assert "Earth: every wheel stays loaded" in printed
    assert "Mars: lift-off from t = " in printed
    # the front wheels leave the ground while crossing the bump (0.5 s to 0.8 s at 1 m/s)
    assert 0.5 < res["Mars"]["first_lift_off"] < 0.8
    assert {"N_fl", "N_fr"} <= set(res["Mars"]["lift_off_wheels"])
    assert min(res["Earth"]["min_load"].values()) > 10.0
    supports = (("contact_rl", ["N_rl"]), ("contact_rr", ["N_rr"]),
                ("contact_f", ["N_fl", "N_fr"]))
    for name, g in (("Earth", rc.G_EARTH), ("Mars", rc.G_MARS), (thesis, rc.G_MARS)):
        run = runs[name]
        loads = np.array([run[w] for w in ("N_rl", "N_rr", "N_fl", "N_fr")])
        static = ref.static_loads(dict(g=g))
        for w in ("N_rl", "N_rr", "N_fl", "N_fr"):
            assert run[w][0] == pytest.approx(static[w], rel=1e-12)
        if name == thesis:
            # the thesis's wheels pull: lift_off is its loads' sign, sample by sample
            np.testing.assert_array_equal(run["lift_off"], loads.min(axis=0) < 0.0)
        else:
            # physical loads: never below zero, nothing carried by a support in the air, and
            # lift_off while any support is off the ground
            assert loads.min() >= 0.0
            for flag, wheels in supports:
                for w in wheels:
                    assert np.all(run[w][~run[flag]] == 0.0)
            on = run["contact_rl"] & run["contact_rr"] & run["contact_f"]
            np.testing.assert_array_equal(run["lift_off"], ~on)
    e = res["Earth"]
    assert 0.3 * 9.80665 < e["peak_y_ddot"] < 0.6 * 9.80665
    assert f"{e['peak_y_ddot']:12.3f}" in printed
    # The physical run on Mars, flights and touchdowns included, is reference.py's unilateral
    # law driven by the inputs the master gave (values and slopes at each communication point):
    # independent of the FMU
    mars = runs["Mars"]
    n = len(mars["t"])
    values = np.column_stack([mars[z] for z in rc.WHEELS] + [np.zeros(n)] * 3)
    slopes = np.column_stack([mars["slopes"], np.zeros((n, 3))])
    want = ref.simulate_contact(dict(g=rc.G_MARS), mars["t"], values, slopes).after
    for nm in ("y", "theta_z", "N_fl", "N_rl", "N_rr"):
        err = np.max(np.abs(mars[nm] - want[nm])) / np.max(np.abs(want[nm]))
        assert err < 1e-9, (nm, err)
    for flag, _ in supports:
        np.testing.assert_array_equal(mars[flag], want[flag])
    k = int(np.argmax(mars["lift_off"]))
    air = res["Mars"]["air_time"]
    assert air["contact_f"] > 0.01 and air["contact_rl"] > 0.01
    assert all(v == 0.0 for v in res[thesis]["air_time"].values())
    assert_png(out["png"])
    # m/s^2 and rad/s^2 on axes of their own; the thesis model's loads below zero marked
    assert out["axes"] == ["z [cm]", "y'' [m/s^2]", "theta'' [rad/s^2]", "wheel load [N]"]
    assert min(res[thesis]["min_load"].values()) < 0.0
    assert "not physical: the wheel would have left the ground" in out["load_legend"]
    assert "a wheel in the air (Mars, physical)" in out["load_legend"]
    err = out["bilateral_error"]
    assert err["from"] == pytest.approx(mars["t"][k])
    th = runs[thesis]
    assert err["y_ddot"]["max_difference"] == pytest.approx(
        np.max(np.abs(th["y_ddot"][k:] - mars["y_ddot"][k:])))
    assert err["y_ddot"]["max_difference"] > 0.05 * err["y_ddot"]["bilateral"]
    assert "the thesis's model is off by up to" in printed


def test_thesis_coupling_figures_are_those_of_the_documentation(tmp_path, capsys):
    """examples/thesis_coupling.py --quick: the first 20 s of the class E road under both
    couplings and the one-wheel eigenvalues, each figure as docs/rover.md quotes it."""
    tc = example("thesis_coupling")
    out = tc.main(["--quick", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    res = out["results"]
    doc = " ".join((REPO / "docs" / "rover.md").read_text().split())
    runs = out["runs"]
    for name in ("thesis", "full"):
        # every wheel stays on the ground, so both contact laws describe the same motion
        assert res["lift_off"][name] is False and res["least_load"][name] > 0.0
        assert np.all(runs[name]["N_fl"] == runs[name]["N_fr"])
    static = ref.static_loads(dict(g=rc.G_MARS))["N_fl"]
    assert res["static"] == pytest.approx(static, rel=1e-12)
    # the full coupling keeps the front load at its static value on average, the thesis's not
    assert abs(res["first"]["full"] / static - 1.0) < 0.01
    assert res["first"]["thesis"] / static - 1.0 > 0.2
    for v in (res["first"]["thesis"], res["first"]["full"], static):
        assert f"{v:.2f} N" in doc and f"{v:.2f} N" in printed
    assert f"least load {min(res['least_load'].values()):.1f} N" in printed
    assert f"the least load {min(res['least_load'].values()):.1f} N" in doc
    assert f"up to {res['peak_roll']['full']:.2f} rad" in doc
    # the eigenvalues of the one-wheel systems: the thesis's unstable, both as quoted
    for name, v in res["eigenvalue"].items():
        assert f"{v:+.2f} 1/s" in printed and f"{v:+.2f} 1/s" in doc, (name, v)
    assert res["eigenvalue"]["thesis"] > 5.0
    assert_png(out["png"])


def test_the_mars_systems_are_the_physical_model():
    """system/: the rover on Mars under the unilateral law and the full coupling, set explicitly
    (OSP InitialValues and the SSP parameter sets), at one value of Mars gravity."""
    import xml.etree.ElementTree as ET

    ns = {"osp": "http://opensimulationplatform.com/MSMI/OSPSystemStructure",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    osp = ET.parse(REPO / "system" / "OspSystemStructure.xml").getroot()
    rover = next(s for s in osp.iterfind(".//osp:Simulator", ns) if s.get("name") == "rover")
    values = {iv.get("variable"): next(iter(iv)).get("value")
              for iv in rover.iterfind(".//osp:InitialValue", ns)}
    assert values == {"g": "3.72076", "coupling": "2", "contact": "2"}
    for name, g in (("Mars", "3.72076"), ("Earth", "9.80665")):
        sset = ET.parse(REPO / "system" / f"{name}.ssv").getroot()
        values = {p.get("name"): next(iter(p)).get("value")
                  for p in sset.iterfind(".//ssv:Parameter", ns)}
        assert values == {"g": g, "coupling": "2", "contact": "2"}, name


def test_one_value_of_mars_gravity_everywhere():
    files = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md")),
             *sorted((REPO / "system").iterdir()), *sorted(EXAMPLES.glob("*.py"))]
    for f in files:
        found = set(re.findall(r"\b3\.7[0-2]\d*", f.read_text()))
        assert found <= {"3.72076"}, (f.name, found)
    assert rc.G_MARS == 3.72076


def test_design_sweep_on_a_two_worker_cluster_equals_direct_runs(tmp_path, capsys, fmu_path,
                                                                 terrain_fmu_path):
    """The sweep's chunks of runs on two Dask workers give the same bits as the study runner
    in this process, and its first point the same bits as a plain fmpy master making the
    runner's calls (study_reference.py)."""
    import fmi_study
    import study_reference as sref

    ds = example("design_sweep")
    out = ds.main(["--quick", "--grid", "3x3", "--workers", "2", "--chunk", "2",
                   "--no-progress", "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert out["n_workers"] == 2
    assert out["shape"] == (3, 3)
    table = out["table"]
    assert len(table) == 9 and set(table["status"]) == {"ok"}
    assert len(set(table.attrs["chunk_workers"])) == 2
    assert out["throughput"] > 0 and "simulations/s" in printed
    direct = fmi_study.run(runs=ds.runs_table(out["points"]), threads=1, **out["study"])
    for key in ("peak_y_ddot", "peak_theta_z", "air_time"):
        assert [x.hex() for x in table[key]] == [x.hex() for x in direct[key]], key
    # the first point through fmpy, the same calls in the same order
    k, c = out["points"]["k"][0], out["points"]["c"][0]
    dirs = [rc.extracted(str(terrain_fmu_path)), rc.extracted(str(fmu_path))]
    system = sref.System([("terrain", dirs[0]), ("rover", dirs[1])], sref.OSP_CONNECTIONS)
    try:
        start = dict(sref.OSP_START, **out["study"]["start"])
        start.update({"rover.k_r": k, "rover.k_f": k, "rover.c_r": c, "rover.c_f": c})
        n = int(round(out["study"]["stop_time"] / 0.001))
        want = sref.run(system, start, list(ds.METRICS.values()), 0.0, 0.001, n)
    finally:
        system.free()
    got = [float(table[m].iloc[0]) for m in ds.METRICS]
    assert [x.hex() for x in got] == [x.hex() for x in want]
    lift = out["metrics"]["lift_off"]
    assert lift.any() and not lift.all()  # the grid crosses the lift-off boundary
    # more damping, smaller peak vertical acceleration (each row of the grid)
    acc = out["metrics"]["peak_y_ddot"]
    assert np.all(np.diff(acc, axis=1) < 0)
    assert_png(out["png"])
    assert math.isclose(out["g"], 3.72076)
    # The CSV beside the PNG holds the plotted data: every grid point, in grid order.
    csv_path = Path(out["csv"])
    assert csv_path.parent == Path(out["png"]).parent and csv_path.name == "design_sweep.csv"
    assert f"wrote {csv_path}" in printed
    lines = csv_path.read_text().splitlines()
    assert lines[0] == "k,c,peak_y_ddot,peak_theta_z,lift_off,air_time"
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:]])
    assert rows.shape == (9, 6)
    kk, cc = np.meshgrid(np.unique(out["points"]["k"]), np.unique(out["points"]["c"]),
                         indexing="ij")
    np.testing.assert_array_equal(rows[:, 0], kk.ravel())
    np.testing.assert_array_equal(rows[:, 1], cc.ravel())
    for col, key in ((2, "peak_y_ddot"), (3, "peak_theta_z"), (4, "lift_off"), (5, "air_time")):
        np.testing.assert_array_equal(rows[:, col], out["metrics"][key].astype(float).ravel())
    # Under the unilateral law (the default) the time in the air is a whole number of 1 ms
    # communication points.
    air = out["metrics"]["air_time"]
    np.testing.assert_allclose(air * 1000.0, np.round(air * 1000.0), atol=1e-9)
    assert "time with a wheel in the air from" in printed


def test_design_sweep_designs():
    """A full grid over separate axes, and Sobol and Latin hypercube designs (scipy.stats.qmc)
    within the axes' ranges."""
    ds = example("design_sweep")
    axes = [ds.parse_axis("k_f=2000:8000:3"), ds.parse_axis("c_r=10:30:2"),
            ds.parse_axis("c_f=5:6:2")]
    g = ds.design(axes)
    assert len(g["k_f"]) == 12
    assert list(g["k_f"][:4]) == [2000.0] * 4 and list(g["c_f"][:2]) == [5.0, 6.0]
    runs = ds.runs_table(g)
    assert sorted(runs) == ["rover.c_f", "rover.c_r", "rover.k_f"]
    both = ds.runs_table(ds.design([ds.parse_axis("k=1:2:2")]))
    np.testing.assert_array_equal(both["rover.k_r"], both["rover.k_f"])
    for kind in ("sobol", "lhs"):
        axes = [("k_f", 2000.0, 8000.0, None), ("c_f", 10.0, 120.0, None)]
        pts = ds.design(axes, kind, 16, 3)
        assert len(pts["k_f"]) == 16
        assert pts["k_f"].min() >= 2000.0 and pts["k_f"].max() <= 8000.0
        assert pts["c_f"].min() >= 10.0 and pts["c_f"].max() <= 120.0
        np.testing.assert_array_equal(pts["k_f"], ds.design(axes, kind, 16, 3)["k_f"])
        # space-filling: every quarter of each axis holds some points
        for a, (lo, hi) in (("k_f", (2000.0, 8000.0)), ("c_f", (10.0, 120.0))):
            q = np.floor((pts[a] - lo) / (hi - lo) * 4).clip(0, 3)
            assert set(q) == {0.0, 1.0, 2.0, 3.0}
    with pytest.raises(Exception):
        ds.parse_axis("mass=1:2")
