"""The rover on the terrain on Mars (the OSP scenario: a 2 cm bump at 1.2 m/s) under both contact
laws, through fmpy's FMU2Slave (the direct master loop of examples/rover_cosim.py) and through
libcosim (the OSP system structure with the law set as an Integer start value); the coupling is
the default, full.

Under the bilateral law the rear wheels' loads go below zero behind the bump; under the
unilateral law they never do, a wheel off the ground carries exactly nothing, and the two laws
agree until the first wheel leaves the ground.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "examples"))
import rover_cosim as rc  # noqa: E402
from test_system import (  # noqa: E402,F401
    OSP,
    assert_agree,
    osp_dir,
    run_libcosim,
    set_integer_initial_values,
)

MARS = 3.72076
TERRAIN = {"speed": 1.2, "height": 0.02}
REALS = ["y", "theta_z", "y_dot", "y_ddot", "N_rl", "N_rr", "N_fl", "N_fr"]
FLAGS = ["lift_off", "contact_rl", "contact_rr", "contact_f"]
H = 0.001
N = 2500


def run(fmu_path, terrain_fmu_path, contact, derivatives=True, read="after"):
    return rc.run_pair(fmu_path, terrain_fmu_path, rover={"g": MARS, "contact": contact},
                       terrain=TERRAIN, t_end=N * H, h=H, outputs=REALS, booleans=FLAGS,
                       derivatives=derivatives, read=read)


@pytest.fixture(scope="module")
def laws(fmu_path, terrain_fmu_path):
    return {c: run(fmu_path, terrain_fmu_path, c) for c in (1, 2)}


def test_mars_bump_under_both_laws_in_fmpy(laws):
    bil, uni = laws[1], laws[2]
    loads = ["N_rl", "N_rr", "N_fl", "N_fr"]
    # Bilateral: the linear wheels pull (negative loads), every contact flag stays true.
    assert min(bil[n].min() for n in loads) < -1.0
    assert all(bil[f].all() for f in FLAGS[1:])
    # Unilateral: never a negative load; a support off the ground carries exactly zero.
    assert min(uni[n].min() for n in loads) >= 0.0
    for flag, names in [("contact_rl", ["N_rl"]), ("contact_rr", ["N_rr"]),
                        ("contact_f", ["N_fl", "N_fr"])]:
        off = ~uni[flag]
        for n in names:
            assert np.all(uni[n][off] == 0.0), n
    off_any = ~(uni["contact_rl"] & uni["contact_rr"] & uni["contact_f"])
    assert np.array_equal(off_any, uni["lift_off"])
    assert off_any.sum() > 20, "the bump lifted no wheel"
    # Until the first wheel leaves the ground the laws differ only by the small pulling jumps
    # of the first-order hold at communication points (its extrapolation overshoots a concave
    # road by ~h^2 z''/2), which the unilateral law does not pass on; after it, by far more.
    k0 = int(np.argmax(off_any))
    for n in ("y", "theta_z"):
        scale = np.abs(bil[n]).max()
        before = np.abs(bil[n][:k0] - uni[n][:k0]).max()
        after = np.abs(bil[n][k0:] - uni[n][k0:]).max()
        assert before <= 1e-3 * scale, (n, before / scale)
        assert after > 20 * before, (n, before, after)


def osp_with(osp_dir, integers):
    """The OSP file of osp_dir with the rover's Integer start values set (replacing the file's
    own for those variables)."""
    path = osp_dir / "system" / OSP.name
    set_integer_initial_values(path, "rover", integers)
    return path


@pytest.mark.parametrize("contact", [1, 2])
def test_mars_bump_under_both_laws_in_libcosim(osp_dir, fmu_path, terrain_fmu_path, contact):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    path = osp_with(osp_dir, {"contact": contact})
    execution = CosimExecution.from_osp_config_file(str(path))
    got = run_libcosim(execution, names=REALS, n=N)
    del execution
    # libcosim sets the terrain's z_* and, through the connected zdot_*, their slopes over each
    # step (it never calls fmi2SetRealInputDerivatives), and samples before the new inputs are
    # set: the direct loop that does the same.
    want = run(fmu_path, terrain_fmu_path, contact, derivatives="zdot", read="before")
    want = {k: v[1:] for k, v in want.items()}
    assert_agree(got, want, REALS + ["z_fl", "z_rl"], 1e-12, f"libcosim, contact = {contact}")
    loads = min(got[n].min() for n in ["N_rl", "N_rr", "N_fl", "N_fr"])
    assert (loads >= 0.0) if contact == 2 else (loads < -1.0)


def test_ground_rates_are_the_switching_slopes_under_unilateral_contact(fmu_path,
                                                                        terrain_fmu_path, laws):
    """Under the unilateral law the slopes enter the switching functions (a support's total
    load k p + c p'): the terrain's zdot_* set as the rover's zdot_* give the run of
    fmi2SetRealInputDerivatives bit for bit, switches, flags and loads included."""
    by_rates = run(fmu_path, terrain_fmu_path, 2, derivatives="zdot")
    by_call = laws[2]
    assert (~by_call["lift_off"]).sum() < len(by_call["lift_off"]) - 20  # wheels left the ground
    for n in REALS + FLAGS + list(rc.WHEELS):
        np.testing.assert_array_equal(by_rates[n], by_call[n], err_msg=n)
