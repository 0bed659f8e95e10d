"""A minimal FMI 3.0 co-simulation host on the Python standard library alone (ctypes, json,
xml.etree), so it runs with an old system's own python3: loads each unpacked FMI 3.0 FMU's
library, runs the full instantiate / initialise / step / get / terminate / free cycle and prints
the outputs at a few times as JSON, as fmi2_ctypes_host.py does for FMI 2.0 (the same runs).

    python3 fmi3_ctypes_host.py ROVER3_DIR TERRAIN3_DIR  > outputs.json
"""

import ctypes
import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from fmi2_ctypes_host import H, N_STEPS, SAMPLES, ROVER_RUN, TERRAIN_RUN

LOG_MESSAGE = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int, ctypes.c_char_p,
                               ctypes.c_char_p)
messages = []


@LOG_MESSAGE
def log_message(env, status, category, message):
    messages.append((status, (category or b"").decode(), (message or b"").decode()))


def check(status, what):
    if status != 0:
        raise RuntimeError(f"{what} returned status {status}: {messages[-3:]}")


def run(fmu_dir, start_values, outputs):
    fmu_dir = Path(fmu_dir)
    md = ET.parse(fmu_dir / "modelDescription.xml").getroot()
    ident = md.find("CoSimulation").get("modelIdentifier")
    vrs = {v.get("name"): int(v.get("valueReference")) for v in md.find("ModelVariables")}
    lib = ctypes.CDLL(str(fmu_dir / "binaries" / "x86_64-linux" / f"{ident}.so"))
    c, b, d, n = ctypes.c_void_p, ctypes.c_bool, ctypes.c_double, ctypes.c_size_t
    lib.fmi3InstantiateCoSimulation.restype = c
    lib.fmi3InstantiateCoSimulation.argtypes = [ctypes.c_char_p, ctypes.c_char_p,
                                                ctypes.c_char_p, b, b, b, b,
                                                ctypes.POINTER(ctypes.c_uint32), n, c,
                                                LOG_MESSAGE, c]
    lib.fmi3EnterInitializationMode.argtypes = [c, b, d, d, b, d]
    for f in ("fmi3ExitInitializationMode", "fmi3Terminate"):
        getattr(lib, f).argtypes = [c]
    lib.fmi3FreeInstance.argtypes = [c]
    lib.fmi3FreeInstance.restype = None
    real_array = ctypes.POINTER(ctypes.c_double)
    vr_array = ctypes.POINTER(ctypes.c_uint32)
    lib.fmi3SetFloat64.argtypes = [c, vr_array, n, real_array, n]
    lib.fmi3GetFloat64.argtypes = [c, vr_array, n, real_array, n]
    bp = ctypes.POINTER(ctypes.c_bool)
    lib.fmi3DoStep.argtypes = [c, d, d, b, bp, bp, bp, ctypes.POINTER(ctypes.c_double)]
    token = md.get("instantiationToken")
    inst = lib.fmi3InstantiateCoSimulation(ident.encode(), token.encode(),
                                           (str(fmu_dir.resolve()) + "/resources/").encode(),
                                           False, False, False, False, None, 0, None,
                                           log_message, None)
    if not inst:
        raise RuntimeError(f"fmi3InstantiateCoSimulation of {ident} failed: {messages}")
    names = list(start_values)
    k = len(names)
    check(lib.fmi3SetFloat64(inst, (ctypes.c_uint32 * k)(*[vrs[x] for x in names]), k,
                             (ctypes.c_double * k)(*[start_values[x] for x in names]), k),
          "fmi3SetFloat64")
    check(lib.fmi3EnterInitializationMode(inst, False, 0.0, 0.0, False, 0.0),
          "fmi3EnterInitializationMode")
    check(lib.fmi3ExitInitializationMode(inst), "fmi3ExitInitializationMode")
    m = len(outputs)
    out_vrs = (ctypes.c_uint32 * m)(*[vrs[x] for x in outputs])
    values = (ctypes.c_double * m)()
    event, terminate, early = ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool()
    last = ctypes.c_double()
    rows = {}
    for step in range(1, N_STEPS + 1):
        check(lib.fmi3DoStep(inst, (step - 1) * H, H, True, ctypes.byref(event),
                             ctypes.byref(terminate), ctypes.byref(early), ctypes.byref(last)),
              f"fmi3DoStep at step {step}")
        if step in SAMPLES:
            check(lib.fmi3GetFloat64(inst, out_vrs, m, values, m), "fmi3GetFloat64")
            rows[str(step)] = dict(zip(outputs, list(values)))
    check(lib.fmi3Terminate(inst), "fmi3Terminate")
    lib.fmi3FreeInstance(inst)
    return {"guid": token, "samples": rows}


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
