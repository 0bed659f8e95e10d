"""Pack the rover-on-terrain system as an SSP 1.0 archive.

    python examples/make_ssp.py [--out FILE] [--rover MarsRover.fmu] [--terrain Terrain.fmu]

writes FILE (default target/system/MarsRoverOnTerrain.ssp): a zip with system/SystemStructure.ssd
as SystemStructure.ssd, the two built FMUs as resources/Terrain.fmu and resources/MarsRover.fmu
(the Component sources of the SSD) and the reusable parameter sets system/*.ssv (Earth, Mars) as
resources/<set>.ssv.  For each set it adds a variant of the SSD, <set>.ssd, that binds that set
where SystemStructure.ssd binds Mars.  The archive carries the FMUs' binaries, so it is a build
product (under target/), not a checked-in file.

Simulate it with fmpy (which ignores the SSD's ParameterBindings unless they are passed as its
`parameter_set`; `parameter_set()` below gathers them, with another set in place of a bound one):

    from fmpy.ssp.simulation import simulate_ssp
    simulate_ssp(FILE, stop_time=2.5, step_size=0.001,
                 parameter_set=parameter_set(FILE, {"rover": "Earth"}))

or with libcosim: libcosimpy's CosimExecution.from_ssp_file(FILE, step_size=...) applies
SystemStructure.ssd's bindings; from_ssp_file(DIR / "Earth.ssd") on the unpacked archive those of
a variant.
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rover_cosim as rc  # noqa: E402

SYSTEM = rc.REPO / "system"
SSD = SYSTEM / "SystemStructure.ssd"
DEFAULT_OUT = rc.REPO / "target" / "system" / "MarsRoverOnTerrain.ssp"
# The SSD's reference to the set it binds by default
DEFAULT_BINDING = 'source="resources/Mars.ssv"'


def parameter_sets(system=SYSTEM):
    """The reusable parameter sets beside the SSD: {name: path of its .ssv}."""
    return {p.stem: p for p in sorted(Path(system).glob("*.ssv"))}


def make_ssp(out=DEFAULT_OUT, rover=None, terrain=None, ssd=SSD) -> Path:
    """Write the SSP archive and return its path."""
    rover = Path(rover or rc.rover_fmu_path())
    terrain = Path(terrain or rc.terrain_fmu_path())
    rc.check_fmus(rover, terrain)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    ssd_text = Path(ssd).read_text()
    assert ssd_text.count(DEFAULT_BINDING) == 1, f"{ssd} binds no {DEFAULT_BINDING}"
    sets = parameter_sets(Path(ssd).parent)
    entries = [("SystemStructure.ssd", ssd_text.encode())]
    for name in sets:
        entries.append((f"{name}.ssd", ssd_text.replace(
            DEFAULT_BINDING, f'source="resources/{name}.ssv"').encode()))
    entries += [(f"resources/{name}.ssv", path.read_bytes()) for name, path in sets.items()]
    entries += [("resources/Terrain.fmu", terrain.read_bytes()),
                ("resources/MarsRover.fmu", rover.read_bytes())]
    # fixed order and timestamps: the same inputs give the same archive
    stamp = (1980, 1, 1, 0, 0, 0)
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for name, data in entries:
            info = zipfile.ZipInfo(name, date_time=stamp)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, data)
    return out


def parameter_set(ssp_file, choose=None):
    """The SSD's component ParameterBindings as one fmpy ParameterSet with the names fmpy's
    simulate_ssp expects ('<component>.<variable>').  `choose` ({component: set name}) puts the
    archive's resources/<set name>.ssv in place of that component's bindings."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, find_components, read_ssd, read_ssv

    choose = dict(choose or {})
    ssd = read_ssd(str(ssp_file))
    merged = ParameterSet(name="+".join(choose.values()) or "bindings")
    for component in find_components(ssd.system):
        if component.name in choose:
            psets = [read_ssv(str(ssp_file),
                              resource=f"resources/{choose.pop(component.name)}.ssv")]
        else:
            psets = [ps for b in component.parameterBindings for ps in b.parameterValues]
        for pset in psets:
            for p in pset.parameters:
                merged.parameters.append(Parameter(name=f"{component.name}.{p.name}",
                                                   type=p.type, value=p.value))
    if choose:
        raise KeyError(f"no component named {', '.join(choose)} in {ssp_file}")
    return merged


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="the .ssp file to write")
    ap.add_argument("--rover", default=None, help="MarsRover.fmu (default: the built one)")
    ap.add_argument("--terrain", default=None, help="Terrain.fmu (default: the built one)")
    args = ap.parse_args(argv)
    path = make_ssp(args.out, args.rover, args.terrain)
    with zipfile.ZipFile(path) as z:
        names = z.namelist()
    print(f"wrote {path}: {', '.join(names)}")
    return path


if __name__ == "__main__":
    main()
