"""Every snippet of README.md runs as a user would paste it.

Each ```python block is run as a script from the repository root with this Python (the .venv
of tests/run_all.sh), and each documented `fmpy ...` command of a ```sh block through the fmpy
command line of the same environment.  The snippets name the FMUs as target/fmu/MarsRover.fmu
and target/fmu/Terrain.fmu; when MARS_ROVER_FMU / MARS_ROVER_TERRAIN_FMU point elsewhere, those
paths are replaced by them.  An output file a command writes goes to a temporary directory.

Besides running, the fmpy command line is checked against what the README says of it: the start
values reach the FMU (the first row is the initial state), its rows are the output interval, the
same run through the Python API gives the same numbers, and the caveat holds (a misspelt start
value is ignored silently without --validate and refused with it).
"""

import csv
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text()
PY_BLOCKS = re.findall(r"```python\n(.*?)```", README, re.S)
SH_BLOCKS = re.findall(r"```sh\n(.*?)```", README, re.S)


def fmpy_commands():
    """The `fmpy ...` commands of the README's sh blocks, continuation lines joined."""
    cmds = []
    for block in SH_BLOCKS:
        for cmd in block.replace("\\\n", " ").splitlines():
            if cmd.strip().startswith("fmpy "):
                cmds.append(" ".join(cmd.split()))
    return cmds


def with_fmus(text, fmu_path, terrain_fmu_path):
    return (text.replace("target/fmu/MarsRover.fmu", str(fmu_path))
                .replace("target/fmu/Terrain.fmu", str(terrain_fmu_path)))


def run(args, timeout=300):
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout, env=env,
                          cwd=str(REPO))


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def test_the_readme_has_the_snippets_it_promises():
    assert len(PY_BLOCKS) >= 3  # fmpy API, own master loop, libcosimpy
    assert any("simulate_fmu" in b for b in PY_BLOCKS)
    assert any("setRealInputDerivatives" in b for b in PY_BLOCKS)
    assert any("from_osp_config_file" in b for b in PY_BLOCKS)
    assert len(fmpy_commands()) >= 1


@pytest.mark.parametrize("index", range(len(PY_BLOCKS)))
def test_python_snippet_runs(index, tmp_path, fmu_path, terrain_fmu_path):
    script = tmp_path / f"readme_snippet_{index}.py"
    script.write_text(with_fmus(PY_BLOCKS[index], fmu_path, terrain_fmu_path))
    res = run([sys.executable, str(script)])
    assert res.returncode == 0, f"README python block {index} failed:\n{res.stdout}\n{res.stderr}"
    # Every snippet shows how to read its result: it prints it.
    assert res.stdout.strip(), f"README python block {index} printed nothing"


def split_output_file(cmd, tmp_path):
    args = shlex.split(cmd)
    out = None
    if "--output-file" in args:
        i = args.index("--output-file")
        out = tmp_path / Path(args[i + 1]).name
        args[i + 1] = str(out)
    return args, out


def start_values(args):
    """The --start-values pairs of a command."""
    i = args.index("--start-values") + 1
    vals = {}
    while i + 1 < len(args) and not args[i].startswith("--"):
        vals[args[i]] = float(args[i + 1])
        i += 2
    return vals


@pytest.mark.parametrize("cmd", fmpy_commands())
def test_fmpy_command_runs_and_means_what_the_readme_says(cmd, tmp_path, fmu_path,
                                                          terrain_fmu_path):
    from fmpy import simulate_fmu

    args, out = split_output_file(with_fmus(cmd, fmu_path, terrain_fmu_path), tmp_path)
    res = run(args)
    assert res.returncode == 0, f"{cmd}:\n{res.stdout}\n{res.stderr}"
    assert out is not None and out.is_file(), cmd
    got = read_csv(out)
    names = args[args.index("--output-variables") + 1:]
    names = names[:next((i for i, a in enumerate(names) if a.startswith("--")), len(names))]
    assert set(got) == {"time", *names}
    starts = start_values(args)
    # The first row is the initial state: the start values reached the FMU.
    for name, value in starts.items():
        out_name = name[:-2] if name.endswith("_0") else None
        if out_name in got:
            assert got[out_name][0] == pytest.approx(value, rel=1e-12), name
    # Rows at the output interval up to the stop time.
    stop = float(args[args.index("--stop-time") + 1])
    dt = float(args[args.index("--output-interval") + 1])
    np.testing.assert_allclose(got["time"], np.arange(0.0, stop + dt / 2, dt), atol=1e-12)
    # The same run through fmpy's Python API.
    api = simulate_fmu(args[2], stop_time=stop, output_interval=dt, start_values=starts,
                       output=names)
    for name in names:
        np.testing.assert_allclose(got[name], api[name], rtol=1e-12, atol=1e-15)


def test_the_documented_fmpy_caveat_holds(tmp_path, fmu_path):
    """Without --validate a misspelt start value (y0) is ignored: exit 0 and y stays 0; with
    --validate fmpy refuses it with the message the README quotes."""
    base = ["fmpy", "simulate", str(fmu_path), "--stop-time", "0.01", "--start-values", "y0",
            "0.0125", "--output-variables", "y", "--output-file"]
    res = run(base + [str(tmp_path / "a.csv")])
    assert res.returncode == 0, res.stderr
    assert np.all(read_csv(tmp_path / "a.csv")["y"] == 0.0)
    res = run(base[:2] + ["--validate"] + base[2:] + [str(tmp_path / "b.csv")])
    assert res.returncode != 0
    quoted = "The start values for the following variables could not be set: y0"
    assert quoted in res.stderr and quoted in README


def test_the_documented_input_derivative_caveat_holds(fmu_path):
    """fmpy 0.3.32's simulate_fmu(set_input_derivatives=True) fails on an input signal of fewer
    than nine of MarsRover.fmu's continuous Real inputs with the error the README quotes (when
    fmpy fixes it, the README must change)."""
    from fmpy import simulate_fmu

    signal = np.array([(0.0, 0.0), (1.0, 0.01)], dtype=[("time", float), ("z_fl", float)])
    with pytest.raises(ValueError) as err:
        simulate_fmu(str(fmu_path), stop_time=0.1, output_interval=0.01, input=signal,
                     output=["y"], set_input_derivatives=True)
    assert str(err.value) == "Can only assign sequence of same size"
    assert f"ValueError: {err.value}" in " ".join(README.split())
