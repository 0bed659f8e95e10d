"""The two FMUs in real systems: Terrain.fmu driving MarsRover.fmu in libcosim (OSP system
structure and SSP), in fmpy's SSP master, and as one container FMU (fmu-manipulation-toolbox),
each against the direct master loop of examples/rover_cosim.py (fmpy's FMU2Slave for both FMUs,
the terrain's outputs at t set as the rover's inputs at t, both stepped from t to t + h).  The
systems connect the terrain's ground rates zdot_* to the rover's zdot_* besides z_*, so the loop
they equal sets the rates too (run_pair(derivatives="zdot")): the ground is linear over each step.

Tool notes, found here and relied on by the comparisons:
- libcosim (fixed-step algorithm) transfers the terrain's outputs after each step and before the
  next, and samples after the step; libcosimpy 0.0.6 drops the last sample when reading from step
  0, so samples are read from step 1 on.  The switches are Integers (libcosim ignores FMI 2.0
  Enumerations), so an OSP file sets them as Integer InitialValues.
- fmpy's simulate_ssp applies no ParameterBindings of the SSD (it parses them): they are passed
  as its `parameter_set` argument (examples/make_ssp.py: parameter_set()).  It starts connected
  inputs at 0.0 rather than at the terrain's initial outputs (the same here: the bump is ahead),
  counts time by adding the step (t += h), stops when t >= stop_time (2.5 s at 1 ms: 2501 steps)
  and labels each result row with the time at the start of the step whose end values it holds.
- the toolbox's container runs its embedded FMUs in parallel (Jacobi) mode by default: the
  rover steps with the terrain's outputs of the step start, as in the direct loop.

The scenario sets only g: the rover runs its defaults, the full coupling and unilateral contact
(since 2026-12-24).  The comparisons with reference.py's bilateral solution of the smooth bump
set the thesis's model, coupling = 1 and contact = 1, explicitly (THESIS).
"""

import math
import shutil
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(REPO / "examples"))
import reference as ref  # noqa: E402
import rover_cosim as rc  # noqa: E402
import make_ssp  # noqa: E402

OSP = REPO / "system" / "OspSystemStructure.xml"
SSD = REPO / "system" / "SystemStructure.ssd"
H = 0.001
N_STEPS = 2500
OBSERVED = ["y", "theta_z", "y_dot", "y_ddot", "N_rl", "N_fl"]
# The thesis's model as Integer start values (not the defaults).
THESIS = {"coupling": 1, "contact": 1}


def rel_err(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, (a.shape, b.shape)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def assert_agree(got, want, names, tol, label):
    errs = {n: rel_err(got[n], want[n]) for n in names}
    bad = {n: e for n, e in errs.items() if not e <= tol}
    assert not bad, f"{label}: max|diff|/peak above {tol:g}: " + ", ".join(
        f"{n}: {e:.3e}" for n, e in errs.items())


def osp_initial_values(path=OSP):
    ns = {"o": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    root = ET.parse(path).getroot()
    out = {}
    for sim in root.findall("o:Simulators/o:Simulator", ns):
        vals = {}
        for iv in sim.findall("o:InitialValues/o:InitialValue", ns):
            real, integer = iv.find("o:Real", ns), iv.find("o:Integer", ns)
            vals[iv.get("variable")] = (float(real.get("value")) if real is not None
                                        else int(integer.get("value")))
        out[sim.get("name")] = vals
    return out


SSV_NS = {"ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
GRAVITY = {"Earth": 9.80665, "Mars": 3.72076}


def ssv_values(element):
    """{name: value} of the Real (float) and Integer (int) parameters of an SSV element."""
    out = {}
    for p in element.iter(f"{{{SSV_NS['ssv']}}}Parameter"):
        real, integer = p.find("ssv:Real", SSV_NS), p.find("ssv:Integer", SSV_NS)
        out[p.get("name")] = (float(real.get("value")) if real is not None
                              else int(integer.get("value")))
    return out


# The physical model (the FMU's defaults since 2026-12-24), which the system files may also
# set explicitly: full coupling, unilateral contact.
PHYSICAL = {"coupling": 2, "contact": 2}


def rover_switches_are_physical(values: dict) -> bool:
    """The rover's switches in a system file are absent (the defaults) or the physical model."""
    switches = {k: v for k, v in values.items() if k in PHYSICAL}
    return all(PHYSICAL[k] == v for k, v in switches.items())


def ssd_parameters(path=SSD):
    """{component: {parameter: value}} of the SSD's bindings, inline or in a bound .ssv (packed
    as resources/<set>.ssv from system/<set>.ssv)."""
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription", **SSV_NS}
    root = ET.parse(path).getroot()
    out = {}
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", ns):
        vals = {}
        for b in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", ns):
            source = b.get("source")
            if source is not None:
                assert source.startswith("resources/"), source
                vals.update(ssv_values(ET.parse(path.parent / source[len("resources/"):])
                                       .getroot()))
            else:
                vals.update(ssv_values(b))
        out[comp.get("name")] = vals
    return out


@pytest.fixture(scope="module")
def scenario():
    iv = osp_initial_values()
    assert set(iv) == {"terrain", "rover"}
    return iv["rover"], iv["terrain"]


@pytest.fixture(scope="module")
def direct(fmu_path, terrain_fmu_path, scenario):
    """The direct loop of the OSP scenario, the ground rates connected as in the systems:
    {read: run}."""
    rover, terrain = scenario
    return {read: rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain,
                              t_end=N_STEPS * H, h=H, outputs=OBSERVED, read=read,
                              derivatives="zdot")
            for read in ("before", "after")}


def test_scenario_values_act_and_the_ssd_has_the_same(fmu_path, terrain_fmu_path, scenario,
                                                      direct):
    rover, terrain = scenario
    assert {k: v for k, v in rover.items() if k not in PHYSICAL} == {"g": 3.72076}
    assert rover_switches_are_physical(rover), rover
    assert terrain == {"speed": 1.2, "height": 0.02}
    assert ssd_parameters() == {"rover": rover, "terrain": terrain}
    run = direct["before"]
    # the bump passed under both axles at the scenario's speed and height
    assert max(run["z_fl"]) == pytest.approx(0.02, rel=1e-4)
    assert max(run["z_rl"]) == pytest.approx(0.02, rel=1e-4)
    t_front = run["t"][np.argmax(run["z_fl"])]
    assert t_front == pytest.approx((0.5 + 0.15) / 1.2, abs=1.5 * H)
    # Mars gravity: the front wheels' static load is small enough for the bump to lift them off
    # the ground (unilateral contact, the default: their load is then exactly zero, never below)
    assert run["N_fl"][0] == pytest.approx(ref.static_loads(dict(g=3.72076))["N_fl"], rel=1e-12)
    assert min(run["N_fl"]) == 0.0
    plain = rc.run_pair(fmu_path, terrain_fmu_path, t_end=N_STEPS * H, h=H, outputs=OBSERVED)
    assert rel_err(plain["y"], run["y"]) > 0.05


# ---------------------------------------------------------------------------------------------
# libcosim: the OSP system structure, and the SSP
# ---------------------------------------------------------------------------------------------
def run_libcosim(execution, names=OBSERVED, terrain_names=("z_fl", "z_rl"), n=N_STEPS):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimObserver import CosimObserver

    assert execution.num_slaves() == 2
    idx = {s.name.decode(): s.index for s in execution.slave_infos()}
    assert set(idx) == {"terrain", "rover"}
    refs = {k: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
            for k, i in idx.items()}
    observer = CosimObserver.create_time_series()
    assert execution.add_observer(observer)
    series = [("rover", nm) for nm in names] + [("terrain", nm) for nm in terrain_names]
    for sim, nm in series:
        assert observer.start_time_series(idx[sim], refs[sim][nm], CosimVariableType.REAL)
    assert execution.step(n)
    out = {}
    for sim, nm in series:
        t_ns, steps, values = observer.time_series_real_samples(idx[sim], refs[sim][nm],
                                                                from_step=1, sample_count=n)
        assert list(steps) == list(range(1, n + 1)), nm
        assert np.array_equal(np.asarray(t_ns, np.int64), 1_000_000 * np.arange(1, n + 1))
        out[nm] = np.array(values, float)
    del observer
    return out


@pytest.fixture
def osp_dir(tmp_path, fmu_path, terrain_fmu_path):
    """OspSystemStructure.xml with the FMUs at its relative sources (../target/fmu/)."""
    (tmp_path / "system").mkdir()
    (tmp_path / "target" / "fmu").mkdir(parents=True)
    shutil.copy(OSP, tmp_path / "system" / OSP.name)
    shutil.copy(fmu_path, tmp_path / "target" / "fmu" / "MarsRover.fmu")
    shutil.copy(terrain_fmu_path, tmp_path / "target" / "fmu" / "Terrain.fmu")
    return tmp_path


def test_osp_system_structure_in_libcosim_equals_the_direct_loop(osp_dir, direct):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_osp_config_file(str(osp_dir / "system" / OSP.name))
    got = run_libcosim(execution)
    del execution
    want = {k: v[1:] for k, v in direct["before"].items()}
    assert_agree(got, want, ["y", "theta_z"], 1e-12, "libcosim (OSP) vs direct")
    assert_agree(got, want, OBSERVED + ["z_fl", "z_rl"], 1e-12,
                 "libcosim (OSP) vs direct, all observed (read before the inputs are set)")


# The switches are Integer parameters libcosim sees: the random road (class D, seed 7, the
# issue's case) under the euler solver, set as InitialValues of a copy of the OSP file.
SWITCHED_TERRAIN = {"profile": 5, "road_class": 4, "seed": 7}
SWITCHED_ROVER = {"solver": 2}


def osp_with_switches(path):
    """Sets SWITCHED_TERRAIN and SWITCHED_ROVER as Integer InitialValues in the OSP file."""
    set_integer_initial_values(path, "terrain", SWITCHED_TERRAIN)
    set_integer_initial_values(path, "rover", SWITCHED_ROVER)


def test_switches_set_in_the_osp_file_take_effect_in_libcosim(osp_dir, fmu_path,
                                                              terrain_fmu_path, scenario, direct):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    osp = osp_dir / "system" / OSP.name
    osp_with_switches(osp)
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_osp_config_file(str(osp))
    idx = {s.name.decode(): s.index for s in execution.slave_infos()}
    seen = {k: {v.name.decode() for v in execution.slave_variables(i)} for k, i in idx.items()}
    assert set(SWITCHED_TERRAIN) <= seen["terrain"] and set(SWITCHED_ROVER) <= seen["rover"]
    got = run_libcosim(execution)
    del execution
    rover, terrain = scenario
    switched = rc.run_pair(fmu_path, terrain_fmu_path, rover={**rover, **SWITCHED_ROVER},
                           terrain={**terrain, **SWITCHED_TERRAIN}, t_end=N_STEPS * H, h=H,
                           outputs=OBSERVED, read="before", derivatives="zdot")
    want = {k: v[1:] for k, v in switched.items()}
    assert_agree(got, want, OBSERVED + ["z_fl", "z_rl"], 1e-12,
                 "libcosim (OSP with switches) vs direct with the same start values")
    # They took effect: the road is not the bump of the plain OSP file (it starts at zero and
    # fades in), and the euler solver is not the exact one on the same road.
    bump = {k: v[1:] for k, v in direct["before"].items()}
    assert rel_err(got["z_fl"], bump["z_fl"]) > 0.5
    assert switched["z_fl"][0] == 0.0 and np.max(np.abs(got["z_fl"])) > 0.005
    exact = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover,
                        terrain={**terrain, **SWITCHED_TERRAIN}, t_end=N_STEPS * H, h=H,
                        outputs=OBSERVED, read="before", derivatives="zdot")
    euler_vs_exact = rel_err(got["y"], exact["y"][1:])
    print(f"OSP switches: libcosim = direct within 1e-12; z_fl peak {np.max(np.abs(got['z_fl'])):.4f} m;"
          f" euler vs exact solver: max|dy|/peak = {euler_vs_exact:.3e}")
    assert euler_vs_exact > 1e-4


@pytest.fixture
def ssp_file(tmp_path, fmu_path, terrain_fmu_path):
    return make_ssp.make_ssp(tmp_path / "MarsRoverOnTerrain.ssp", fmu_path, terrain_fmu_path)


def test_ssp_archive_layout(ssp_file):
    import zipfile

    from fmpy.ssp.ssd import find_components, read_ssd

    with zipfile.ZipFile(ssp_file) as z:
        assert z.namelist() == ["SystemStructure.ssd", "Earth.ssd", "Mars.ssd",
                                "resources/Earth.ssv", "resources/Mars.ssv",
                                "resources/Terrain.fmu", "resources/MarsRover.fmu"]
        assert z.read("Mars.ssd") == z.read("SystemStructure.ssd") == SSD.read_bytes()
        assert z.read("Earth.ssd") == SSD.read_bytes().replace(
            b'source="resources/Mars.ssv"', b'source="resources/Earth.ssv"')
    ssd = read_ssd(str(ssp_file))  # validates against the SSP 1.0 schema
    assert ssd.version == "1.0"
    comps = {c.name: c.source for c in find_components(ssd.system)}
    assert comps == {"terrain": "resources/Terrain.fmu", "rover": "resources/MarsRover.fmu"}
    conns = sorted((c.startElement, c.startConnector, c.endElement, c.endConnector)
                   for c in ssd.system.connections)
    assert conns == sorted(("terrain", w, "rover", w) for w in rc.WHEELS + rc.RATES)
    # the same archive twice: byte-identical
    again = make_ssp.make_ssp(ssp_file.with_name("again.ssp"))
    assert again.read_bytes() == make_ssp.make_ssp(ssp_file.with_name("again2.ssp")).read_bytes()


def test_ssp_in_fmpy_equals_the_direct_loop(ssp_file, fmu_path, terrain_fmu_path, scenario):
    from fmpy.ssp.simulation import simulate_ssp

    rover, terrain = scenario
    params = make_ssp.parameter_set(ssp_file)
    assert sorted((p.name, float(p.value)) for p in params.parameters) == sorted(
        [(f"rover.{k}", v) for k, v in rover.items()]
        + [(f"terrain.{k}", v) for k, v in terrain.items()])
    res = simulate_ssp(str(ssp_file), stop_time=N_STEPS * H, step_size=H, parameter_set=params)
    n = len(res)
    assert n == N_STEPS + 1  # t += h reaches 2.5 only after 2501 steps
    run = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain, t_end=n * H, h=H,
                      outputs=OBSERVED, read="before", clock="accumulate", derivatives="zdot")
    # row k is labelled with the step's start time and holds the values at its end
    np.testing.assert_array_equal(res["time"] + H, run["t"][1:])
    got = {nm: res[f"rover.{nm}"] for nm in OBSERVED}
    got.update({w: res[f"terrain.{w}"] for w in rc.WHEELS})
    for nm in OBSERVED + list(rc.WHEELS):
        np.testing.assert_array_equal(got[nm], run[nm][1:], err_msg=f"fmpy SSP vs direct: {nm}")
    # unilateral contact (the default): lift_off while a support is off, whose load is then
    # exactly zero; no load below zero
    least = np.min([res[f"rover.{w}"] for w in ("N_rl", "N_rr", "N_fl", "N_fr")], axis=0)
    assert np.all(least >= 0.0)
    np.testing.assert_array_equal(res["rover.lift_off"], least == 0.0)
    assert res["rover.lift_off"].any()
    # and against the direct loop's own clock (k h), as for libcosim
    plain = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain,
                        t_end=N_STEPS * H, h=H, outputs=OBSERVED, read="before",
                        derivatives="zdot")
    assert_agree({k: v[:N_STEPS] for k, v in got.items()},
                 {k: v[1:] for k, v in plain.items()}, ["y", "theta_z"], 1e-11,
                 "fmpy SSP vs direct with t_k = k h")
    # without the parameter set fmpy runs the FMUs' defaults (the SSD's bindings are not applied)
    bare = simulate_ssp(str(ssp_file), stop_time=0.8, step_size=H)
    assert rel_err(bare["rover.N_fl"][:10], got["N_fl"][:10]) > 0.5


@pytest.mark.parametrize("step", [None, 1_000_000])
def test_ssp_in_libcosim_equals_the_direct_loop(ssp_file, direct, step):
    """libcosim applies the SSD's component parameter bindings; the step size comes from the
    DefaultExperiment's OSP annotation (step None) or is given (in nanoseconds)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    if step is None:
        execution = CosimExecution.from_ssp_file(str(ssp_file))
    else:
        execution = CosimExecution.from_ssp_file(str(ssp_file), step_size=step)
    got = run_libcosim(execution)
    del execution
    want = {k: v[1:] for k, v in direct["before"].items()}
    assert_agree(got, want, OBSERVED + ["z_fl", "z_rl"], 1e-12, "libcosim (SSP) vs direct")


def test_the_parameter_sets_beside_the_ssd_are_earth_and_mars():
    from fmpy.ssp.ssd import read_ssv

    sets = make_ssp.parameter_sets()
    assert set(sets) == set(GRAVITY)
    for name, path in sets.items():
        pset = read_ssv(str(path))  # validates against the SSP 1.0 schema
        assert pset.name == name
        values = {p.name: float(p.value) for p in pset.parameters}
        assert values.pop("g") == GRAVITY[name]
        assert set(values) <= set(PHYSICAL) and rover_switches_are_physical(values), values
        assert ssv_values(ET.parse(path).getroot()) == {"g": GRAVITY[name],
                                                        **{k: int(v) for k, v in values.items()}}


@pytest.mark.parametrize("world", sorted(GRAVITY))
def test_each_parameter_set_shows_its_gravity_in_fmpy_and_libcosim(
        ssp_file, tmp_path, fmu_path, terrain_fmu_path, scenario, world):
    """The set runs in fmpy's simulate_ssp (as its parameter_set) and in libcosim's SSP loader
    (the archive's variant <set>.ssd, which binds it); both start from the static wheel loads of
    the set's gravity, and both equal the direct loop with that g."""
    import zipfile

    from fmpy.ssp.simulation import simulate_ssp
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    g = GRAVITY[world]
    _, terrain = scenario
    n = 1000  # 1 s: the bump passes under both axles
    # the set's own values: g, and the switches if it sets them
    rover = ssv_values(ET.parse(make_ssp.parameter_sets()[world]).getroot())
    assert rover["g"] == g and rover_switches_are_physical(rover), rover
    params = make_ssp.parameter_set(ssp_file, {"rover": world})
    assert sorted((p.name, float(p.value)) for p in params.parameters) == sorted(
        [(f"rover.{k}", float(v)) for k, v in rover.items()]
        + [(f"terrain.{k}", v) for k, v in terrain.items()])
    res = simulate_ssp(str(ssp_file), stop_time=n * H, step_size=H, parameter_set=params)
    assert len(res) >= n  # fmpy stops when its sum t += h reaches n h: n or n + 1 rows
    fmpy_run = {nm: res[f"rover.{nm}"][:n] for nm in OBSERVED + ["N_rr", "N_fr"]}
    unpacked = tmp_path / "unpacked"
    with zipfile.ZipFile(ssp_file) as z:
        z.extractall(unpacked)
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(unpacked / f"{world}.ssd"))
    cosim_run = run_libcosim(execution, n=n)
    del execution
    # at rest until the bump arrives: the static loads of this gravity, m_r g in all
    static = ref.static_loads(dict(g=g))
    weight = ref.default_params()["m_r"] * g
    for tool, run in (("fmpy", fmpy_run), ("libcosim", cosim_run)):
        for w in ("N_rl", "N_fl"):
            assert run[w][0] == pytest.approx(static[w], rel=1e-12), (tool, w)
    assert sum(fmpy_run[w][0] for w in ("N_rl", "N_rr", "N_fl", "N_fr")) == pytest.approx(
        weight, rel=1e-12)
    direct = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain,
                         t_end=n * H, h=H, outputs=OBSERVED, read="before", derivatives="zdot")
    want = {k: v[1:] for k, v in direct.items()}
    assert_agree(cosim_run, want, OBSERVED, 1e-12, f"libcosim ({world}.ssd) vs direct")
    assert_agree(fmpy_run, want, OBSERVED, 1e-11, f"fmpy ({world} set) vs direct")
    # the 2 cm bump lifts the front wheels off the ground under Mars gravity only (found: the
    # least front load is 6.2 N on Earth; on Mars zero, off the ground)
    assert bool(res["rover.lift_off"].any()) == (world == "Mars")
    assert (min(fmpy_run["N_fl"]) > 0.1 * static["N_fl"]) == (world == "Earth")


# ---------------------------------------------------------------------------------------------
# fmu-manipulation-toolbox: the pair as one container FMU
# ---------------------------------------------------------------------------------------------
def test_container_fmu_in_fmpy_equals_the_direct_loop(tmp_path, fmu_path, terrain_fmu_path,
                                                      scenario, direct):
    import logging

    from fmpy import read_model_description, simulate_fmu
    from fmu_manipulation_toolbox.assembly import AssemblyNode

    logging.getLogger("fmu_manipulation_toolbox").setLevel(logging.ERROR)
    rover, terrain = scenario
    shutil.copy(fmu_path, tmp_path / "MarsRover.fmu")
    shutil.copy(terrain_fmu_path, tmp_path / "Terrain.fmu")
    node = AssemblyNode("RoverOnTerrain.fmu", step_size=H, auto_link=False, auto_input=False,
                        auto_output=False)
    node.add_fmu("Terrain.fmu")
    node.add_fmu("MarsRover.fmu")
    for w in rc.WHEELS + rc.RATES:
        node.add_link("Terrain.fmu", w, "MarsRover.fmu", w)
    for nm in OBSERVED + ["lift_off"]:
        node.add_output("MarsRover.fmu", nm, nm)
    for k, v in terrain.items():
        node.add_start_value("Terrain.fmu", k, repr(v))
    for k, v in rover.items():
        node.add_start_value("MarsRover.fmu", k, repr(v))
    node.make_fmu(tmp_path)
    container = tmp_path / "RoverOnTerrain.fmu"
    md = read_model_description(str(container))
    assert md.coSimulation.modelIdentifier == "RoverOnTerrain"
    outs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert outs == set(OBSERVED) | {"lift_off"}
    res = simulate_fmu(str(container), stop_time=N_STEPS * H, step_size=H, output_interval=H,
                       output=OBSERVED + ["lift_off"])
    assert len(res) == N_STEPS + 1
    np.testing.assert_allclose(res["time"], direct["before"]["t"], rtol=0, atol=1e-12)
    got = {nm: res[nm] for nm in OBSERVED}
    assert_agree(got, direct["before"], ["y", "theta_z"], 1e-12, "container vs direct")
    assert_agree(got, direct["before"], OBSERVED, 1e-12, "container vs direct, all outputs")
    assert res["lift_off"].any()


# ---------------------------------------------------------------------------------------------
# Output derivatives -> input derivatives, against the exact smooth bump
# ---------------------------------------------------------------------------------------------
def smooth_bump_reference(rover, terrain, t_eval):
    """reference.py (solve_ivp) driven by the half-sine bump itself, piecewise smooth between
    the instants where a wheel pair enters or leaves it (where the slope jumps); the thesis's
    model."""
    def u(t):
        w = rc.bump_profile(terrain, t)
        return np.array([w[0][0], w[1][0], w[2][0], w[3][0], 0.0, 0.0, 0.0])

    def ud(t):
        w = rc.bump_profile(terrain, t)
        return np.array([w[0][1], w[1][1], w[2][1], w[3][1], 0.0, 0.0, 0.0])

    pieces = [ref.Piece(0.0, u, ud)] + [ref.Piece(tk, u, ud) for tk in rc.bump_times(terrain)]
    # the thesis's model (the FMU runs set it: coupling = 1, contact = 1)
    p = ref.thesis_params(**{k: v for k, v in rover.items() if k not in THESIS})
    return ref.simulate(p=p, t_eval=t_eval, inputs=pieces)


@pytest.mark.parametrize("h,min_ratio", [(0.001, 30.0), (0.005, 10.0)])
def test_output_derivatives_as_input_derivatives_beat_sample_and_hold(
        fmu_path, terrain_fmu_path, scenario, h, min_ratio):
    """The master hands the terrain's fmi2GetRealOutputDerivatives to the rover's
    fmi2SetRealInputDerivatives: the ground is linear over each step instead of held, and the run
    is much closer to the rover driven by the smooth bump itself (found: error ratios of about 70
    at h = 1 ms and 25 to 45 at 5 ms; the held run's error is first order in h, about 8.5 h).
    The thesis's model (coupling = 1, contact = 1, set explicitly), as the bilateral reference."""
    rover, terrain = scenario
    fmu_rover = dict(rover, **THESIS)
    t_end = 2.5
    held = rc.run_pair(fmu_path, terrain_fmu_path, rover=fmu_rover, terrain=terrain,
                       t_end=t_end, h=h)
    ramp = rc.run_pair(fmu_path, terrain_fmu_path, rover=fmu_rover, terrain=terrain,
                       t_end=t_end, h=h, derivatives=True)
    exact = smooth_bump_reference(rover, terrain, held["t"])
    errs = {}
    for nm in ("y", "theta_z"):
        e_held = rel_err(held[nm], exact[nm])
        e_ramp = rel_err(ramp[nm], exact[nm])
        errs[nm] = (e_held, e_ramp)
        assert e_ramp * min_ratio < e_held, (
            f"h={h} {nm}: sampled-and-held error {e_held:.3e}, with derivatives {e_ramp:.3e}: "
            f"ratio {e_held / e_ramp:.1f} < {min_ratio}")
    # both converge to the smooth answer: the held one at first order in h
    assert errs["y"][0] < 12.0 * h, errs
    assert errs["y"][1] < 1.5 * h, errs


def test_terrain_output_derivatives_are_the_bump_rates(terrain_fmu_path, scenario):
    _, terrain = scenario
    s = rc.Slave(terrain_fmu_path, "terrain")
    try:
        s.initialize(params=terrain)
        t, h = 0.0, 0.0137
        checked = 0
        while t < 2.4:
            s.do_step(t, h)
            t += h
            want = rc.bump_profile(terrain, t)
            np.testing.assert_allclose(s.get(rc.WHEELS), [w[0] for w in want], rtol=1e-12,
                                       atol=1e-15)
            np.testing.assert_allclose(s.output_derivatives(rc.WHEELS), [w[1] for w in want],
                                       rtol=1e-12, atol=1e-15)
            checked += any(w[1] != 0.0 for w in want)
        assert checked > 20
    finally:
        s.free()
    assert math.isclose(rc.TERRAIN_DEFAULTS["wheelbase"], ref.default_params()["a"]
                        + ref.default_params()["b"], rel_tol=1e-15)


# ---------------------------------------------------------------------------------------------
# The ground rates zdot_*: a first-order hold for libcosim, which never calls
# fmi2SetRealInputDerivatives
# ---------------------------------------------------------------------------------------------
def set_integer_initial_values(path, simulator, integers):
    """Sets Integer InitialValues of a simulator of the OSP file at path (replacing any the file
    has for those variables)."""
    ns = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
    ET.register_namespace("", ns)
    tree = ET.parse(path)
    for sim in tree.getroot().findall(f"{{{ns}}}Simulators/{{{ns}}}Simulator"):
        if sim.get("name") == simulator:
            values = sim.find(f"{{{ns}}}InitialValues")
            for iv in list(values):
                if iv.get("variable") in integers:
                    values.remove(iv)
            for name, value in integers.items():
                iv = ET.SubElement(values, f"{{{ns}}}InitialValue", variable=name)
                ET.SubElement(iv, f"{{{ns}}}Integer", value=str(value))
    tree.write(path, xml_declaration=True, encoding="utf-8")


def osp_with_rover_integers(path, integers):
    """Sets Integer InitialValues of the rover in the OSP file at path."""
    set_integer_initial_values(path, "rover", integers)


def osp_without_rates(path):
    """The OSP file at path with the zdot_* connections removed: the held-input system."""
    ns = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
    ET.register_namespace("", ns)
    tree = ET.parse(path)
    conns = tree.getroot().find(f"{{{ns}}}Connections")
    rates = [c for c in conns if c[0].get("name") in rc.RATES]
    assert len(rates) == 4
    for c in rates:
        conns.remove(c)
    tree.write(path, xml_declaration=True, encoding="utf-8")


GAIN_NAMES = ["y", "theta_z", "y_ddot", "theta_z_ddot", "N_fl"]


def test_connected_ground_rates_give_libcosim_the_first_order_hold(osp_dir, scenario, fmu_path,
                                                                    terrain_fmu_path):
    """The OSP bump in libcosim with the terrain's zdot_* connected to the rover's, and without
    (the rover then holds each z_* over the step), both against the rover driven by the smooth
    bump itself (scipy, reference.py).  Found (1 ms steps, max|error|/peak, held -> connected):
    y 8.5e-3 -> 1.2e-4, theta_z 7.7e-3 -> 1.1e-4 (71x); off the samples just after the bump's
    kinks, y_ddot 1.0e-1 -> 1.1e-3, theta_z_ddot 2.2e-1 -> 2.5e-3, N_fl 1.8e-1 -> 2.1e-3 (89x).
    In fmpy, zdot_* set with fmi2SetReal and the same slopes given by
    fmi2SetRealInputDerivatives give the same run bit for bit.  The rover runs the thesis's model
    (coupling = 1, contact = 1, set explicitly in the OSP file), as the bilateral reference."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    rover, terrain = scenario
    osp = osp_dir / "system" / OSP.name
    osp_with_rover_integers(osp, THESIS)
    rover = dict(rover, **THESIS)
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_osp_config_file(str(osp))
    connected = run_libcosim(execution, names=GAIN_NAMES)
    del execution
    osp_without_rates(osp)
    execution = CosimExecution.from_osp_config_file(str(osp))
    held = run_libcosim(execution, names=GAIN_NAMES)
    del execution
    t = H * np.arange(1, N_STEPS + 1)
    exact = smooth_bump_reference(rover, terrain, t)
    # An acceleration jumps where a wheel pair enters or leaves the bump (the ground's rate
    # does): a sample within a step after such a kink still has the slope of the step before,
    # with any hold, so the accelerations and loads are compared off those samples.
    off = np.all([np.abs(t - tk) > 2 * H for tk in rc.bump_times(terrain)], axis=0)

    def err(run, nm):
        keep = off if nm not in ("y", "theta_z") else np.ones_like(off)
        return float(np.max(np.abs(run[nm] - exact[nm])[keep]) / np.max(np.abs(exact[nm])))

    errs = {nm: (err(held, nm), err(connected, nm)) for nm in GAIN_NAMES}
    print("libcosim, OSP bump, 1 ms, max|error|/peak against the smooth bump (held -> zdot_* "
          "connected): " + ", ".join(f"{nm} {a:.2e} -> {b:.2e} ({a / b:.0f}x)"
                                     for nm, (a, b) in errs.items()))
    # the states: the held error is first order in h (about 8.5 h), the slopes far smaller
    for nm in ("y", "theta_z"):
        e_held, e_conn = errs[nm]
        assert e_conn * 50 < e_held, (nm, errs[nm])
        assert e_held < 12.0 * H and e_conn < 0.3 * H, (nm, errs[nm])
    # the accelerations and loads, which read the ground's rate: the held run reads them as if
    # the ground were momentarily still
    for nm in ("y_ddot", "theta_z_ddot", "N_fl"):
        e_held, e_conn = errs[nm]
        assert e_conn * 50 < e_held, (nm, errs[nm])
    # the rates set as zdot_* are fmi2SetRealInputDerivatives, bit for bit, in the same loop
    names = GAIN_NAMES + ["y_dot", "N_rl", "N_rr", "N_fr", "F_fl", "theta_x_ddot"]
    by_call = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain,
                          t_end=N_STEPS * H, h=H, outputs=names, derivatives=True)
    by_rates = rc.run_pair(fmu_path, terrain_fmu_path, rover=rover, terrain=terrain,
                           t_end=N_STEPS * H, h=H, outputs=names, derivatives="zdot")
    for nm in names:
        np.testing.assert_array_equal(by_rates[nm], by_call[nm], err_msg=nm)
