"""The rover-on-terrain system in FMI 3.0: Terrain-fmi3.fmu driving MarsRover-fmi3.fmu in a
direct master loop on fmpy's FMU3Slave (the terrain's z_* and ground rates zdot_* at t set as the
rover's z_* and zdot_*, both stepped from t to t + h), against the same system in FMI 2.0
(examples/rover_cosim.py's run_pair with the ground rates connected, as test_system.py runs it):
the scenario of system/OspSystemStructure.xml (the Mars bump), bilateral and unilateral.

Both FMUs share one core, so the two systems agree bit for bit; the test requires 1e-12 of
each output's peak, the contact flags and lift_off equal.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "examples"))
import rover_cosim as rc  # noqa: E402
from test_fmi3 import Slave3  # noqa: E402
from test_system import H, N_STEPS, OBSERVED, assert_agree, scenario  # noqa: E402,F401

WHEELS, RATES = list(rc.WHEELS), list(rc.RATES)
BOOLEANS = ["contact_rl", "contact_rr", "contact_f", "lift_off"]


def run_pair3(rover_dir, terrain_dir, rover, terrain, n, h, outputs, booleans, read):
    """run_pair(derivatives='zdot', clock='index') on the FMI 3.0 FMUs: doStep(k h, h) for the
    k-th step; outputs read after the step ('before') or once the inputs are set ('after')."""
    T = Slave3(terrain_dir, "terrain")
    R = Slave3(rover_dir, "rover")
    try:
        T.initialize(params=terrain, stop_time=n * h)
        z = T.get(WHEELS)
        R.initialize(params=rover, inputs=dict(zip(WHEELS, z)), stop_time=n * h)
        t_z, r_z = T.vr(WHEELS), R.vr(WHEELS)
        t_rate, r_rate = T.vr(RATES), R.vr(RATES)
        o_vr, b_vr = R.vr(outputs), R.vr(booleans)
        rec = np.empty((n + 1, len(outputs)))
        brec = np.zeros((n + 1, len(booleans)), dtype=bool)
        zrec = np.empty((n + 1, 4))

        def sample(k):
            rec[k] = R.fmu.getFloat64(o_vr)
            brec[k] = R.fmu.getBoolean(b_vr)

        def transfer(k):
            z = T.fmu.getFloat64(t_z)
            R.fmu.setFloat64(r_z, z)
            R.fmu.setFloat64(r_rate, T.fmu.getFloat64(t_rate))
            zrec[k] = z

        transfer(0)
        sample(0)
        times = np.zeros(n + 1)
        for k in range(1, n + 1):
            t = (k - 1) * h
            times[k] = t + h
            for s in (R, T):
                _, terminate, early, _ = s.fmu.doStep(currentCommunicationPoint=t,
                                                      communicationStepSize=h)
                assert not (terminate or early), (t, terminate, early)
            if read == "before":
                sample(k)
            transfer(k)
            if read == "after":
                sample(k)
        out = {"t": times}
        out.update({name: rec[:, j] for j, name in enumerate(outputs)})
        out.update({name: brec[:, j] for j, name in enumerate(booleans)})
        out.update({name: zrec[:, j] for j, name in enumerate(WHEELS)})
        return out
    finally:
        R.free()
        T.free()


@pytest.mark.parametrize("read", ["before", "after"])
@pytest.mark.parametrize("contact", [1, 2], ids=["bilateral", "unilateral"])
def test_the_fmi3_system_equals_the_fmi2_system(fmu_path, terrain_fmu_path, fmu3_dir,
                                                terrain_fmu3_dir, scenario, contact, read):
    rover, terrain = scenario
    rover = dict(rover, contact=contact)
    two = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain,
                      t_end=N_STEPS * H, h=H, outputs=OBSERVED, booleans=BOOLEANS, read=read,
                      derivatives="zdot")
    three = run_pair3(fmu3_dir, terrain_fmu3_dir, rover, terrain, N_STEPS, H, OBSERVED,
                      BOOLEANS, read)
    np.testing.assert_array_equal(three["t"], two["t"])
    names = OBSERVED + WHEELS
    assert_agree(three, two, names, 1e-12, f"FMI 3.0 system vs FMI 2.0, contact = {contact}")
    worst = max(float(np.max(np.abs(three[n] - two[n])) / np.max(np.abs(two[n]))) for n in names)
    print(f"contact = {contact}, read {read}: max |FMI 3.0 - FMI 2.0| / peak = {worst:.1e}")
    for b in BOOLEANS:
        diff = np.nonzero(three[b] != two[b])[0]
        assert diff.size == 0, f"{b} differs at t = {two['t'][diff][:5]}"
    # the run is the scenario's: the bump passes under both axles; unilateral, the front pair
    # leaves the ground on it (bilateral, its load goes below zero instead)
    assert max(three["z_fl"]) == pytest.approx(0.02, rel=1e-4)
    assert max(three["z_rl"]) == pytest.approx(0.02, rel=1e-4)
    assert np.any(three["lift_off"])
    if contact == 2:
        assert not np.all(three["contact_f"]) and min(three["N_fl"]) >= 0.0
    else:
        assert np.all(three["contact_f"]) and min(three["N_fl"]) < 0.0
