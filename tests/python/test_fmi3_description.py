"""The checked-in FMI 3.0 descriptions (modelDescription/fmi3/) against fmpy's FMI 3.0 schema and
its checks of the variables and the model structure, and against the FMI 2.0 descriptions of the
same models: the same variables (names, value references, units, start values, causalities,
variabilities) from the one variable table, each with its FMI 3.0 type.

These read the XML files only: no FMU needs to be built.
"""

from pathlib import Path

import pytest
from fmpy.model_description import read_model_description
from fmpy.validation import validate_model_description

REPO = Path(__file__).resolve().parents[2]
MODELS = {
    "MarsRover": ("modelDescription/modelDescription.xml",
                  "modelDescription/fmi3/modelDescription.xml"),
    "Terrain": ("modelDescription/Terrain/modelDescription.xml",
                "modelDescription/fmi3/Terrain/modelDescription.xml"),
}


def read(rel):
    # validate=True checks the XML against the schema of its fmiVersion.
    return read_model_description(str(REPO / rel), validate=True)


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_description_is_valid(model):
    md = read(MODELS[model][1])
    assert md.fmiVersion == "3.0"
    assert md.modelName == model
    assert md.coSimulation.modelIdentifier == model
    assert md.modelExchange.modelIdentifier == model
    problems = validate_model_description(md, validate_variable_names=True,
                                          validate_model_structure=True)
    assert problems == []


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_variables_are_the_fmi2_variables(model):
    v2 = {v.name: v for v in read(MODELS[model][0]).modelVariables}
    md3 = read(MODELS[model][1])
    v3 = {v.name: v for v in md3.modelVariables}
    # FMI 3.0 adds the independent variable, after the table's value references.
    time = v3.pop("time")
    assert time.causality == "independent" and time.type == "Float64"
    assert time.valueReference == max(v.valueReference for v in v2.values()) + 1
    assert list(v3) == list(v2)
    for name, a in v2.items():
        b = v3[name]
        assert b.valueReference == a.valueReference, name
        assert (b.causality, b.variability) == (a.causality, a.variability), name
        assert b.description.startswith(a.description.split(": 1 = ")[0]), name
        if a.type == "Real":
            assert b.type == "Float64", name
            assert b.unit == a.unit and b.displayUnit == a.displayUnit, name
            assert (b.start is None) == (a.start is None), name
            if a.start is not None:
                assert float(b.start) == float(a.start), name
            if a.derivative is not None:
                assert b.derivative.name == a.derivative.name, name
        elif a.type == "Boolean":
            assert b.type == "Boolean" and b.start == a.start, name
        else:
            assert a.type == "Integer", name
            assert int(b.start) == int(a.start), name
            if a.min is None:
                assert b.type == "Int32", name
            else:
                # A switch: FMI 2.0's Integer range is its FMI 3.0 enumeration's items.
                assert b.type == "Enumeration", name
                values = [int(i.value) for i in b.declaredType.items]
                assert (min(values), max(values)) == (int(a.min), int(a.max)), name
                names = ", ".join(f"{i.value} = {i.name}" for i in b.declaredType.items)
                assert a.description.endswith(names), name


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_structure_is_the_fmi2_structure(model):
    md2 = read(MODELS[model][0])
    md3 = read(MODELS[model][1])
    time = next(v for v in md3.modelVariables if v.causality == "independent")
    for u2, u3 in [(md2.outputs, md3.outputs), (md2.derivatives, md3.derivatives)]:
        assert [u.variable.name for u in u3] == [u.variable.name for u in u2]
        for a, b in zip(u2, u3):
            # The same measured dependencies; FMI 3.0 adds the time where the unknown moves
            # with it (the terrain's outputs, not the time-invariant rover's).
            deps3 = [(v.name, k) for v, k in zip(b.dependencies, b.dependenciesKind)]
            deps2 = [(v.name, k) for v, k in zip(a.dependencies, a.dependenciesKind)]
            assert [d for d in deps3 if d[0] != "time"] == deps2, b.variable.name
            assert (("time", "dependent") in deps3) == (model == "Terrain"), b.variable.name
    assert time.name == "time"
    indicators = [u.variable.name for u in md3.eventIndicators]
    assert len(indicators) == md2.numberOfEventIndicators
    if model == "MarsRover":
        supports, functions = ("rl", "rr", "f"), ("spring", "load")
        assert indicators == [f"switch_{f}_{s}" for s in supports for f in functions]
