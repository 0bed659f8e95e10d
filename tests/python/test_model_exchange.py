"""MarsRover.fmu as a model-exchange FMU in fmpy (CVode) against reference.py (scipy) and against
the FMU's own exact co-simulation.

CVode runs at a relative tolerance of 1e-10 with an absolute tolerance below the states' scale;
the states then agree with the DOP853 reference (rtol 1e-12) to about 1e-8 of their peak, and the
tests require 1e-6: the error is CVode's, which the tolerance controls (tighter settings approach
the reference further), not the model's, which is the same linear system in both.

fmpy sets the inputs of a model-exchange FMU at its output points and input events (not inside
CVode's right-hand side), so inputs here are piecewise constant: held values with steps at given
times, which fmpy turns into time events and sets in Event Mode (the dampers' impulse).

The FMU's defaults are the full coupling and unilateral contact (since 2026-12-24); the runs
compared with the bilateral reference (ref.simulate) set coupling and contact = bilateral
explicitly (THESIS: coupling = 1, contact = 1, the thesis's model).
"""

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

sys.path.insert(0, str(Path(__file__).resolve().parent))
import reference as ref  # noqa: E402

THESIS_IC = {"y_0": 0.041 * 0.3048, "theta_x_0": 0.016, "theta_z_0": 0.0293}
K_F = 4348.983075287496
STATES = ["y", "theta_x", "theta_z", "y_dot", "theta_x_dot", "theta_z_dot"]
FURTHER = ["y_ddot", "theta_z_ddot", "F_fl", "N_rl", "N_fr"]
ME = dict(fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10)
TOL = 1e-6

SWITCHES = {"coupling": {"thesis": 1, "full": 2}, "front_mount": {"pinned": 1, "compliant": 2},
            "contact": {"bilateral": 1, "unilateral": 2}}
# The thesis's model (coupling = 1, contact = 1), set explicitly: not the FMU's defaults.
THESIS = {"coupling": "thesis", "contact": "bilateral"}
FULL_BILATERAL = {"coupling": "full", "contact": "bilateral"}

# against the bilateral reference: the law and the coupling set explicitly
CASES = {
    "thesis_release": dict(THESIS),
    "full_coupling": dict(FULL_BILATERAL),
    "appendix_b_compliant": dict(THESIS, front_mount="compliant", k_2=2.0e4, c_2=200.0),
    "appendix_c_kr_2kf": dict(THESIS, k_r=2 * K_F),
}


def ref_params(params: dict) -> dict:
    """reference.py's parameters of a case (the contact law is the reference's own choice)."""
    return ref.default_params(**{k: v for k, v in params.items() if k != "contact"})


def fmu_start(params: dict, ic: dict) -> dict:
    out = dict(ic)
    for k, v in params.items():
        out[k] = SWITCHES[k][v] if k in SWITCHES else v
    return out


def peak_errors(got: dict, want: dict, names) -> dict:
    return {n: float(np.max(np.abs(got[n] - want[n])) / max(np.max(np.abs(want[n])), 1e-12))
            for n in names}


def run_me(fmu, start, t_end, dt, output, inputs=None):
    res = simulate_fmu(fmu, start_values=start, stop_time=t_end, output_interval=dt,
                       output=output, input=inputs, **ME)
    # At an event fmpy records the time twice (before and after): keep the rows after it.
    t = res["time"]
    keep = np.r_[t[1:] != t[:-1], True]
    return {n: res[n][keep].astype(float) for n in ["time"] + output}


@pytest.mark.parametrize("name", list(CASES))
def test_cvode_matches_the_scipy_reference(fmu_path, name):
    params = CASES[name]
    q0 = (THESIS_IC["y_0"], THESIS_IC["theta_x_0"], THESIS_IC["theta_z_0"])
    got = run_me(fmu_path, fmu_start(params, THESIS_IC), 2.0, 0.01, STATES + FURTHER)
    want = ref.simulate(ref_params(params), t_eval=got["time"], q0=q0)
    errs = peak_errors(got, want, STATES + FURTHER)
    print(name, {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= TOL, errs


def test_an_input_step_is_an_event_with_the_dampers_impulse(fmu_path):
    """A step under the rear pair at 0.5 s, given as an fmpy input table: fmpy makes it a time
    event and sets the new value in Event Mode; the FMU passes the dampers' impulse, so the rates
    jump as in the reference's ideal step (the thesis's model, set explicitly)."""
    t0, dz = 0.5, (0.01, 0.008)
    table = np.array([(0.0, 0.0, 0.0), (t0, 0.0, 0.0), (t0, *dz), (2.0, *dz)],
                     dtype=[("time", float), ("z_rl", float), ("z_rr", float)])
    got = run_me(fmu_path, fmu_start(THESIS, {}), 2.0, 0.01, STATES + FURTHER, inputs=table)
    before = ref.input_vector()
    after = ref.input_vector(z_rl=dz[0], z_rr=dz[1])
    want = ref.simulate(ref.thesis_params(), t_eval=got["time"],
                        inputs=ref.step_input(t0, before, after))
    errs = peak_errors(got, want, STATES + FURTHER)
    print("rear pair step", {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= TOL, errs
    # the jump itself: right after the step the pitch rate has moved by the impulse
    i = int(np.searchsorted(got["time"], t0 + 0.01))
    assert abs(got["theta_z_dot"][i] - want["theta_z_dot"][i]) <= TOL * np.max(
        np.abs(want["theta_z_dot"]))


def test_model_exchange_agrees_with_co_simulation(fmu_path):
    """The same run in both interfaces of the archive: the exact co-simulation and CVode
    (bilateral, full coupling: the loads compared are continuous)."""
    start = fmu_start(FULL_BILATERAL, THESIS_IC)
    names = STATES + FURTHER
    me = run_me(fmu_path, start, 2.0, 0.005, names)
    cs = simulate_fmu(fmu_path, start_values=start, stop_time=2.0, output_interval=0.005,
                      output=names, fmi_type="CoSimulation")
    errs = peak_errors(me, {n: cs[n] for n in names}, names)
    print("ME vs CS", {k: f"{v:.1e}" for k, v in errs.items()})
    assert max(errs.values()) <= TOL, errs


def test_unilateral_contact_events_match_the_reference(fmu_path):
    """Mars gravity, released from 5 cm up: the supports leave and meet the ground (state
    events located by CVode on the six switching functions); states, loads and contact flags
    against reference.py's event-located solution."""
    g_mars = 3.71
    q0 = (0.05, 0.0, 0.0)
    start = {"y_0": q0[0], "contact": 2, "g": g_mars}
    names = STATES + ["N_rl", "N_fl"]
    flags = ["contact_rl", "contact_f"]
    res = simulate_fmu(fmu_path, start_values=start, stop_time=2.0, output_interval=0.001,
                       output=names + flags, **ME)
    t = res["time"]
    keep = np.r_[t[1:] != t[:-1], True]
    got = {n: res[n][keep].astype(float) for n in ["time"] + names + flags}
    times = ref.communication_times(2.0, 0.001)
    run = ref.simulate_contact(ref.default_params(g=g_mars), times, np.zeros((len(times), 7)),
                               q0=q0)
    want = run.outputs_at(got["time"])
    assert len(run.switches) >= 4
    # The states are continuous; the loads and flags jump at a switch (the damper's force
    # enters or leaves), so they are compared away from the switch instants.
    near = np.zeros(len(got["time"]), bool)
    for ts, _, _ in run.switches:
        near |= np.abs(got["time"] - ts) < 2e-3
    away = {n: got[n][~near] for n in names}
    errs = peak_errors(got, want, STATES)
    errs.update(peak_errors(away, {n: np.asarray(want[n])[~near] for n in names}, names[6:]))
    print("unilateral release", {k: f"{v:.1e}" for k, v in errs.items()},
          "switches", len(run.switches))
    assert max(errs.values()) <= TOL, errs
    for f in flags:
        bad = np.nonzero(~near & (got[f] != np.asarray(want[f], float)))[0]
        assert bad.size == 0, f"{f} differs at t = {got['time'][bad][:5]}"


def test_both_interfaces_validate_and_are_declared(fmu_path, terrain_fmu_path):
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    for path, n_states, n_events in ((fmu_path, 7, 6), (terrain_fmu_path, 0, 0)):
        assert validate_fmu(path) == [], path
        md = read_model_description(path)
        assert md.modelExchange is not None and md.coSimulation is not None
        assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
        assert len(md.derivatives) == n_states
        assert md.numberOfEventIndicators == n_events


def test_the_terrain_in_model_exchange_has_time_events_at_its_step(terrain_fmu_path):
    """The step reaches the front axle at (feature_start - x_start) / speed and the rear one a
    wheelbase later: fmpy stops at each (time events), recording the value before and after."""
    height, start, speed = 0.02, 0.5, 1.0
    res = simulate_fmu(terrain_fmu_path, fmi_type="ModelExchange", stop_time=3.0,
                       output_interval=0.1, output=["z_fl", "z_rl", "wheelbase"],
                       start_values={"profile": 2, "height": height, "feature_start": start,
                                     "speed": speed})
    t = res["time"]
    wheelbase = float(res["wheelbase"][0])
    for name, t_e in (("z_fl", start / speed), ("z_rl", (start + wheelbase) / speed)):
        at = np.nonzero(t == t_e)[0]
        assert len(at) >= 2, f"no event recorded for {name} at {t_e}: {t[:40]}"
        assert res[name][at[0]] == 0.0 and res[name][at[-1]] == height, res[name][at]
        assert np.all(res[name][t < t_e] == 0.0) and np.all(res[name][t > t_e] == height)


def test_the_terrain_bump_in_model_exchange_follows_its_formula(terrain_fmu_path):
    height, length, start = 0.02, 0.3, 0.5
    res = simulate_fmu(terrain_fmu_path, fmi_type="ModelExchange", stop_time=1.5,
                       output_interval=0.01, output=["z_fl"],
                       start_values={"profile": 3, "height": height, "length": length,
                                     "feature_start": start})
    s = res["time"] - start
    want = np.where((s >= 0) & (s <= length), height * np.sin(np.pi * np.clip(s, 0, length)
                                                               / length), 0.0)
    assert np.max(np.abs(res["z_fl"] - want)) <= 1e-15


class _NoInput:
    """CVodeSolver's input hook: the master below sets the inputs itself, in set_time."""

    def apply(self, time, continuous=True, discrete=True, after_event=False):
        pass


def own_cvode_master(fmu_path, start, inputs, u_of_t, t_out, output, rtol=1e-10):
    """A model-exchange master on fmpy's CVode that sets the continuous inputs inside the
    right-hand side (at every time CVode evaluates), which fmpy's simulate_fmu does not."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Model
    from fmpy.sundials import CVodeSolver

    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    fmu = FMU2Model(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.modelExchange.modelIdentifier, instanceName="own")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for name, value in start.items():
        if isinstance(value, int):
            fmu.setInteger([vr[name]], [value])
        else:
            fmu.setReal([vr[name]], [float(value)])
    in_vrs = [vr[n] for n in inputs]
    fmu.setReal(in_vrs, list(u_of_t(0.0)))
    fmu.exitInitializationMode()
    while fmu.newDiscreteStates()[0]:
        pass
    fmu.enterContinuousTimeMode()

    def set_time(t):
        fmu.setTime(t)
        fmu.setReal(in_vrs, list(u_of_t(t)))

    nx, nz = len(md.derivatives), md.numberOfEventIndicators
    solver = CVodeSolver(nx=nx, nz=nz, get_x=fmu.getContinuousStates,
                         set_x=fmu.setContinuousStates, get_dx=fmu.getDerivatives,
                         get_z=fmu.getEventIndicators,
                         get_nominals=fmu.getNominalsOfContinuousStates, set_time=set_time,
                         input=_NoInput(), startTime=0.0, maxStep=0.01, relativeTolerance=rtol,
                         maxNumSteps=100000)
    out = {n: [] for n in output}
    out["events"] = 0
    t = 0.0
    for t_next in t_out:
        while t_next > t:
            event, _, t = solver.step(t, t_next)
            if event:
                # A state event: the contact law switches in Event Mode; the states may change.
                set_time(t)
                fmu.enterEventMode()
                changed = False
                while True:
                    needed, _, _, values_changed, _, _ = fmu.newDiscreteStates()
                    changed |= bool(values_changed)
                    if not needed:
                        break
                fmu.enterContinuousTimeMode()
                solver.reset(t)
                out["events"] += 1
        set_time(t)
        for n in output:
            get = fmu.getBoolean if types[n] == "Boolean" else fmu.getReal
            out[n].append(float(get([vr[n]])[0]))
    fmu.terminate()
    fmu.freeInstance()
    return {n: (np.asarray(v) if n != "events" else v) for n, v in out.items()}


def test_continuous_inputs_inside_the_right_hand_side(fmu_path):
    """A 3 Hz sine road under the front wheels: with the inputs set inside CVode's right-hand
    side (own master) the states match the reference to CVode's tolerance. (fmpy's own
    simulate_fmu, given the sine as an input table, sets the interpolated inputs in its root
    function and at output points, not in the right-hand side: CVode then integrates an input
    that changes between its own evaluations and stops with "mxstep steps taken" at 0.7 ms with
    fmpy 0.3.x. Piecewise-constant inputs with steps work there, see above.)"""
    amp, f = 0.005, 3.0
    w = 2 * math.pi * f

    def u_of_t(t):
        z, zd = amp * math.sin(w * t), amp * w * math.cos(w * t)
        return (z, z, zd, zd)

    def u(t):
        return ref.input_vector(z_fl=amp * math.sin(w * t), z_fr=amp * math.sin(w * t))

    def ud(t):
        return ref.input_vector(z_fl=amp * w * math.cos(w * t), z_fr=amp * w * math.cos(w * t))

    t_out = np.arange(0.0, 2.0 + 1e-9, 0.001)
    want = ref.simulate(ref.thesis_params(), t_eval=t_out, inputs=ref.smooth_input(u, ud))
    # the thesis's model (coupling = 1, contact = 1), set explicitly: not the defaults
    own = own_cvode_master(fmu_path, {"coupling": 1, "contact": 1},
                           ["z_fl", "z_fr", "zdot_fl", "zdot_fr"], u_of_t, t_out,
                           STATES + FURTHER)
    # With the ground rates handed over, the accelerations, forces and loads match too.
    own_err = peak_errors(own, want, STATES + FURTHER)
    print("own master", {k: f"{v:.1e}" for k, v in own_err.items()})
    assert max(own_err.values()) <= TOL, own_err


def test_the_mars_bump_with_unilateral_contact_in_model_exchange(fmu_path):
    """The Mars bump (2 cm, 0.3 m, at 1 m/s; the rear wheels a wheelbase later) under unilateral
    contact, fed as the co-simulation reference's first-order hold of the samples every 5 ms
    (values and their slopes as zdot_*) inside the right-hand side of an own CVode master: the
    supports leave and meet the ground as state events; states, loads and flags against
    reference.py's event-located solution of the same input."""
    g_mars, h = 3.71, 0.005
    wheelbase = (22.25 + 34.75) * 0.0254
    t_end = (0.5 + 0.3 + wheelbase) + 0.75
    times = ref.communication_times(t_end, h)

    def bump(x):
        s = x - 0.5
        if 0.0 <= s <= 0.3:
            return 0.02 * math.sin(math.pi * s / 0.3)
        return 0.0

    values = np.zeros((len(times), 7))
    for k, tk in enumerate(times):
        values[k, 2] = values[k, 3] = bump(tk)
        values[k, 0] = values[k, 1] = bump(tk - wheelbase)
    slopes = np.zeros_like(values)
    slopes[:-1] = np.diff(values, axis=0) / np.diff(times)[:, None]

    def u_of_t(t):
        # At a sample time the piece that ends there (as the reference's outputs read it).
        k = min(max(int(np.searchsorted(times, t, side="left")) - 1, 0), len(times) - 2)
        u = values[k] + slopes[k] * (t - times[k])
        return (*u[:4], *slopes[k][:4])

    names = STATES + ["N_rl", "N_fl"]
    inputs = ["z_rl", "z_rr", "z_fl", "z_fr", "zdot_rl", "zdot_rr", "zdot_fl", "zdot_fr"]
    got = own_cvode_master(fmu_path, {"contact": 2, "g": g_mars}, inputs, u_of_t, times,
                           names + ["contact_rl", "contact_f"])
    run = ref.simulate_contact(ref.default_params(g=g_mars), times, values, slopes)
    want = run.outputs_at(times)
    assert len(run.switches) >= 2 and got["events"] >= len(run.switches) // 2
    near = np.zeros(len(times), bool)
    for ts, _, _ in run.switches:
        near |= np.abs(times - ts) < 2 * h
    errs = peak_errors(got, want, STATES)
    errs.update(peak_errors({n: got[n][~near] for n in names[6:]},
                            {n: np.asarray(want[n])[~near] for n in names[6:]}, names[6:]))
    print("Mars bump, model exchange", {k: f"{v:.1e}" for k, v in errs.items()},
          "reference switches", len(run.switches), "events", got["events"])
    assert max(errs.values()) <= TOL, errs
    # Events where an indicator crosses without changing a support (the spring load of a wheel
    # already off, say) are allowed; the contact state itself is the reference's.
    for f in ("contact_rl", "contact_f"):
        bad = np.nonzero(~near & (got[f] != np.asarray(want[f], float)))[0]
        assert bad.size == 0, f"{f} differs at t = {times[bad][:5]}"
