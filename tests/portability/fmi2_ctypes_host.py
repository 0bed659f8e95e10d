"""A minimal FMI 2.0 co-simulation host on the Python standard library alone (ctypes, json,
xml.etree), so it runs with an old system's own python3: loads each unpacked FMU's library, runs
the full instantiate / set up / initialise / step / get / terminate / free cycle and prints the
outputs at a few times as JSON.

    python3 fmi2_ctypes_host.py ROVER_DIR TERRAIN_DIR  > outputs.json

The rover starts from the thesis run's initial state (y = 0.041 ft, theta_x = 0.016 rad,
theta_z = 0.0293 rad) on Earth gravity, stepped at 1 ms; the terrain rolls its default bump.
"""

import ctypes
import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

H = 0.001
N_STEPS = 1000
SAMPLES = (1, 10, 100, 250, 500, 1000)

LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_char_p)
ALLOCATE = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)
FREE = ctypes.CFUNCTYPE(None, ctypes.c_void_p)
STEP_FINISHED = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ALLOCATE), ("freeMemory", FREE),
                ("stepFinished", STEP_FINISHED), ("componentEnvironment", ctypes.c_void_p)]


libc = ctypes.CDLL(None)
libc.calloc.restype = ctypes.c_void_p
libc.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
libc.free.argtypes = [ctypes.c_void_p]
messages = []


@LOGGER
def logger(env, name, status, category, message):
    messages.append((status, (category or b"").decode(), (message or b"").decode()))


@ALLOCATE
def allocate(n, size):
    return libc.calloc(n, size)


@FREE
def free(p):
    libc.free(p)


def check(status, what):
    if status != 0:
        raise RuntimeError(f"{what} returned status {status}: {messages[-3:]}")


def run(fmu_dir, start_values, outputs):
    fmu_dir = Path(fmu_dir)
    md = ET.parse(fmu_dir / "modelDescription.xml").getroot()
    ident = md.find("CoSimulation").get("modelIdentifier")
    vrs = {v.get("name"): int(v.get("valueReference")) for v in md.iter("ScalarVariable")}
    lib = ctypes.CDLL(str(fmu_dir / "binaries" / "linux64" / f"{ident}.so"))
    lib.fmi2Instantiate.restype = ctypes.c_void_p
    lib.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                    ctypes.c_char_p, ctypes.POINTER(Callbacks), ctypes.c_int,
                                    ctypes.c_int]
    c = ctypes.c_void_p
    lib.fmi2SetupExperiment.argtypes = [c, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                        ctypes.c_int, ctypes.c_double]
    for f in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate"):
        getattr(lib, f).argtypes = [c]
    lib.fmi2FreeInstance.argtypes = [c]
    lib.fmi2FreeInstance.restype = None
    real_array = ctypes.POINTER(ctypes.c_double)
    vr_array = ctypes.POINTER(ctypes.c_uint)
    lib.fmi2SetReal.argtypes = [c, vr_array, ctypes.c_size_t, real_array]
    lib.fmi2GetReal.argtypes = [c, vr_array, ctypes.c_size_t, real_array]
    lib.fmi2DoStep.argtypes = [c, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    callbacks = Callbacks(logger, allocate, free, STEP_FINISHED(), None)
    inst = lib.fmi2Instantiate(ident.encode(), 1, md.get("guid").encode(),
                               (fmu_dir.resolve().as_uri() + "/resources").encode(),
                               ctypes.byref(callbacks), 0, 0)
    if not inst:
        raise RuntimeError(f"fmi2Instantiate of {ident} failed: {messages}")
    check(lib.fmi2SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment")
    names = list(start_values)
    n = len(names)
    check(lib.fmi2SetReal(inst, (ctypes.c_uint * n)(*[vrs[k] for k in names]), n,
                          (ctypes.c_double * n)(*[start_values[k] for k in names])),
          "fmi2SetReal")
    check(lib.fmi2EnterInitializationMode(inst), "fmi2EnterInitializationMode")
    check(lib.fmi2ExitInitializationMode(inst), "fmi2ExitInitializationMode")
    m = len(outputs)
    out_vrs = (ctypes.c_uint * m)(*[vrs[k] for k in outputs])
    values = (ctypes.c_double * m)()
    rows = {}
    for k in range(1, N_STEPS + 1):
        check(lib.fmi2DoStep(inst, (k - 1) * H, H, 1), f"fmi2DoStep at step {k}")
        if k in SAMPLES:
            check(lib.fmi2GetReal(inst, out_vrs, m, values), "fmi2GetReal")
            rows[str(k)] = dict(zip(outputs, list(values)))
    check(lib.fmi2Terminate(inst), "fmi2Terminate")
    lib.fmi2FreeInstance(inst)
    return {"guid": md.get("guid"), "samples": rows}


# The runs (start values, outputs), shared with fmi3_ctypes_host.py.
FT = 0.3048
ROVER_RUN = ({"y_0": 0.041 * FT, "theta_x_0": 0.016, "theta_z_0": 0.0293, "g": 9.80665},
             ["y", "theta_x", "theta_z", "y_dot", "y_ddot", "N_rl", "N_rr", "N_fl", "N_fr"])
TERRAIN_RUN = ({}, ["x", "z_rl", "z_rr", "z_fl", "z_fr"])


def main():
    rover_dir, terrain_dir = sys.argv[1:3]
    result = {
        "rover": run(rover_dir, *ROVER_RUN),
        "terrain": run(terrain_dir, *TERRAIN_RUN),
        "python": sys.version.split()[0],
    }
    json.dump(result, sys.stdout, indent=1, sort_keys=True)
    print()


if __name__ == "__main__":
    main()
