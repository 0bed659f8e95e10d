"""Shared fixtures of the Python test suite.

`fmu_path` is the built FMU: $MARS_ROVER_FMU, or target/fmu/MarsRover.fmu in the repository.
`terrain_fmu_path` is the built Terrain.fmu: $MARS_ROVER_TERRAIN_FMU, or target/fmu/Terrain.fmu.
`fmu3_path` and `terrain_fmu3_path` are the FMI 3.0 archives: $MARS_ROVER_FMU3 and
$MARS_ROVER_TERRAIN_FMU3, or target/fmu/MarsRover-fmi3.fmu and target/fmu/Terrain-fmi3.fmu.  A
missing FMU fails the tests that need it (it does not skip them): CI always builds it first
(`cargo run -p fmu_build` or the README's build command).
"""

import os
import shutil
import tempfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DEFAULT_FMU = REPO / "target" / "fmu" / "MarsRover.fmu"
DEFAULT_TERRAIN_FMU = REPO / "target" / "fmu" / "Terrain.fmu"
DEFAULT_FMU3 = REPO / "target" / "fmu" / "MarsRover-fmi3.fmu"
DEFAULT_TERRAIN_FMU3 = REPO / "target" / "fmu" / "Terrain-fmi3.fmu"


def _fmu_path() -> Path:
    env = os.environ.get("MARS_ROVER_FMU")
    return Path(env) if env else DEFAULT_FMU


@pytest.fixture(scope="session")
def fmu_path() -> str:
    path = _fmu_path()
    if not path.is_file():
        pytest.fail(f"the FMU is missing: {path} (build it first, or set MARS_ROVER_FMU to the "
                    f"built MarsRover.fmu)")
    return str(path)


@pytest.fixture(scope="session")
def terrain_fmu_path() -> str:
    env = os.environ.get("MARS_ROVER_TERRAIN_FMU")
    path = Path(env) if env else DEFAULT_TERRAIN_FMU
    if not path.is_file():
        pytest.fail(f"the terrain FMU is missing: {path} (build it first, or set "
                    f"MARS_ROVER_TERRAIN_FMU to the built Terrain.fmu)")
    return str(path)


def _archive(variable: str, default: Path, what: str) -> str:
    env = os.environ.get(variable)
    path = Path(env) if env else default
    if not path.is_file():
        pytest.fail(f"the {what} is missing: {path} (build it first, or set {variable} to the "
                    f"built {default.name})")
    return str(path)


@pytest.fixture(scope="session")
def fmu3_path() -> str:
    return _archive("MARS_ROVER_FMU3", DEFAULT_FMU3, "FMI 3.0 FMU")


@pytest.fixture(scope="session")
def terrain_fmu3_path() -> str:
    return _archive("MARS_ROVER_TERRAIN_FMU3", DEFAULT_TERRAIN_FMU3, "FMI 3.0 terrain FMU")


def _extracted(path):
    import fmpy

    tmp = tempfile.mkdtemp(prefix="marsrover_fmu_")
    try:
        fmpy.extract(path, tmp)
        yield str(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@pytest.fixture(scope="session")
def fmu3_dir(fmu3_path):
    """The FMI 3.0 FMU extracted once per session."""
    yield from _extracted(fmu3_path)


@pytest.fixture(scope="session")
def terrain_fmu3_dir(terrain_fmu3_path):
    """The FMI 3.0 terrain FMU extracted once per session."""
    yield from _extracted(terrain_fmu3_path)


@pytest.fixture(scope="session")
def fmu_dir(fmu_path):
    """The FMU extracted once per session (fmpy simulates an extracted directory without
    unpacking it again on every call)."""
    yield from _extracted(fmu_path)
