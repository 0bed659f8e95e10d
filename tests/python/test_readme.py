"""Every snippet of README.md runs as a user would paste it.

Each ```python block is run as a script from the repository root with this Python (the .venv
of tests/run_all.sh), and each documented `fmpy ...` command of a ```sh block through the fmpy
command line of the same environment.  The snippets name the FMUs as target/fmu/MarsRover.fmu,
target/fmu/MarsRover-fmi3.fmu and target/fmu/Terrain.fmu; when MARS_ROVER_FMU, MARS_ROVER_FMU3 or
MARS_ROVER_TERRAIN_FMU point elsewhere, those paths are replaced by them.  An output file a command writes goes to a temporary directory.

Every python block is followed by "prints" and a ```text block: what the snippet prints, which is
checked line by line (the words exactly, each number to the last digit shown, give or take one
unit of it, so that a result on a rounding boundary does not decide).  Besides running, the fmpy
command line is checked against what the README says of it: the start values reach the FMU (the
first row is the initial state), its rows are the output interval, the same run through the
Python API gives the same numbers, and the caveat holds (a misspelt start value is ignored
silently without --validate and refused with it).  The README prints no byte size (they change
with every commit), one value of Mars gravity, and no negative wheel load.
"""

import csv
import os
import re
import shlex
import subprocess
import sys
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text()
BLOCKS = [(m.group(1), m.group(2), m.start(), m.end())
          for m in re.finditer(r"```(\w*)\n(.*?)```", README, re.S)]
PY_BLOCKS = [code for lang, code, _, _ in BLOCKS if lang == "python"]
SH_BLOCKS = [code for lang, code, _, _ in BLOCKS if lang == "sh"]
NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def printed_outputs():
    """For each python block, in order, the ```text block after it (None when the README does not
    follow the block with "prints" and a text block)."""
    out = []
    for i, (lang, _, _, end) in enumerate(BLOCKS):
        if lang != "python":
            continue
        nxt = BLOCKS[i + 1] if i + 1 < len(BLOCKS) else None
        if nxt is None or nxt[0] != "text" or README[end:nxt[2]].strip() != "prints":
            out.append(None)
        else:
            out.append(nxt[1])
    return out


PRINTED = printed_outputs()


def assert_prints(got, want, what):
    """got (a snippet's stdout) says what the README shows: the same lines, the same words, and
    each number equal to the README's to one unit of its last digit."""
    # (fmpy's own warnings of inputs not in an input array, which the README mentions, aside)
    got_lines = [ln for ln in got.strip().splitlines()
                 if not ln.startswith('Warning: missing input for variable "')]
    want_lines = want.strip().splitlines()
    assert len(got_lines) == len(want_lines), f"{what} printed\n{got}\nthe README shows\n{want}"
    for g, w in zip(got_lines, want_lines):
        assert NUMBER.sub("#", g) == NUMBER.sub("#", w), f"{what}: {g!r}, the README: {w!r}"
        for a, b in zip(NUMBER.findall(g), NUMBER.findall(w)):
            # the same last digit shown, and the values within one unit of it
            last = Decimal(b).as_tuple().exponent
            assert Decimal(a).as_tuple().exponent == last, f"{what}: {g!r}, the README: {w!r}"
            assert abs(Decimal(a) - Decimal(b)) <= Decimal(1).scaleb(last), \
                f"{what}: {g!r}, the README: {w!r}"


def fmpy_commands():
    """The `fmpy ...` commands of the README's sh blocks, continuation lines joined."""
    cmds = []
    for block in SH_BLOCKS:
        for cmd in block.replace("\\\n", " ").splitlines():
            if cmd.strip().startswith("fmpy "):
                cmds.append(" ".join(cmd.split()))
    return cmds


def with_fmus(text, fmu_path, terrain_fmu_path):
    text = (text.replace("target/fmu/MarsRover.fmu", str(fmu_path))
                .replace("target/fmu/Terrain.fmu", str(terrain_fmu_path)))
    if os.environ.get("MARS_ROVER_FMU3"):
        text = text.replace("target/fmu/MarsRover-fmi3.fmu", os.environ["MARS_ROVER_FMU3"])
    return text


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
    # fmpy's API (FMI 2.0 and 3.0), a master loop, model exchange, libcosimpy, SSP
    assert len(PY_BLOCKS) >= 5
    for call in ("simulate_fmu", "setRealInputDerivatives", 'fmi_type="ModelExchange"',
                 "MarsRover-fmi3.fmu", "from_osp_config_file", "simulate_ssp"):
        assert any(call in b for b in PY_BLOCKS), call
    assert len(fmpy_commands()) >= 1
    # exactly two commands: one builds and demonstrates, one runs every test
    assert SH_BLOCKS[:2] == ["cargo run --release -p fmu_build -- --demo\n",
                             "bash tests/run_all.sh\n"]
    assert all(p is not None for p in PRINTED), "a python block without its printed output"
    assert len(README.splitlines()) <= 270  # for users first: the rest is in docs/


@pytest.mark.parametrize("index", range(len(PY_BLOCKS)))
def test_python_snippet_prints_what_the_readme_shows(index, tmp_path, fmu_path,
                                                     terrain_fmu_path):
    script = tmp_path / f"readme_snippet_{index}.py"
    script.write_text(with_fmus(PY_BLOCKS[index], fmu_path, terrain_fmu_path))
    res = run([sys.executable, str(script)])
    assert res.returncode == 0, f"README python block {index} failed:\n{res.stdout}\n{res.stderr}"
    assert PRINTED[index] is not None, f"README python block {index}: no printed output shown"
    assert_prints(res.stdout, PRINTED[index], f"README python block {index}")


def test_the_printed_comparison_can_fail():
    assert_prints("load 16.11 N, air: True", "load 16.11 N, air: True", "same")
    assert_prints("load 16.12 N", "load 16.11 N", "one unit of the last digit")
    for got in ("load 16.13 N", "load 16.11 N, air: True", "Load 16.11 N", "load 16.1 N"):
        with pytest.raises(AssertionError):
            assert_prints(got, "load 16.11 N", "differs")


def test_the_readme_prints_no_byte_size_one_mars_gravity_and_no_negative_load():
    # Archive sizes change with every commit: BENCHMARKS.md has them, dated.
    assert not re.search(r"\d bytes", README), re.search(r".{40}\d bytes", README).group(0)
    gravities = set(re.findall(r"\b3\.7[0-2]\d*", README))
    assert gravities == {"3.72076"}, gravities
    for text in filter(None, PRINTED):
        for value in re.findall(r"(-?\d+(?:\.\d+)?) N\b", text):
            assert float(value) >= 0.0, f"a wheel load below zero printed: {text}"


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
    # The README: from the thesis's initial displacement the front pair starts in the air.
    if "N_fl" in got and "theta_z_0" in starts:
        assert got["N_fl"][0] == 0.0 and got["N_fl"].max() > 0.0  # and lands
        assert "the front pair starts in the air (`N_fl` is 0)" in " ".join(README.split())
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
    assert quoted in res.stderr and quoted in " ".join(README.split())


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
