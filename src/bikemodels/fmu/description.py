"""modelDescription.xml (FMI 3.0 and 2.0 co-simulation) and sources/buildDescription.xml."""
from __future__ import annotations

import xml.etree.ElementTree as ET

from .. import __version__
from . import units
from .plant import PlantExport

LOG_CATEGORY = ("logStatusError", "errors: a refused value, step or call, naming the variable")


def _number(value) -> str:
    return repr(float(value)) if isinstance(value, float) else str(value)


def _attributes(element, **values):
    for key, value in values.items():
        if value is not None:
            element.set(key, value if isinstance(value, str) else _number(value))


def _text(root) -> bytes:
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _unit_definitions(root, variables):
    defs = ET.SubElement(root, "UnitDefinitions")
    for name, exponents in units.definitions(v.unit for v in variables):
        unit = ET.SubElement(defs, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in exponents.items()})


def _log_categories(root):
    cats = ET.SubElement(root, "LogCategories")
    ET.SubElement(cats, "Category", name=LOG_CATEGORY[0], description=LOG_CATEGORY[1])


def _default_experiment(root, export):
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=_number(export.stop_time),
                  stepSize=_number(export.step_size))


def _causality(v):
    return {"time": "independent", "control": "parameter"}.get(v.kind, v.kind)


def fmi3(export: PlantExport, token: str) -> bytes:
    """The FMI 3.0 co-simulation ``modelDescription.xml`` of an export: its
    units, variables (SI units), outputs with their initial unknowns.

    Parameters
    ----------
    export : PlantExport
        What the FMU carries.
    token : str
        The instantiation token (FMI 3) or GUID (FMI 2).

    Returns
    -------
    bytes
        The XML, UTF-8 with its declaration.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For a unit with no FMI definition (bikemodels.fmu.units).
    """
    variables = export.variables()
    root = ET.Element("fmiModelDescription", fmiVersion="3.0", modelName=export.title,
                      description=export.description, instantiationToken=token,
                      generationTool=f"bikemodels {__version__}",
                      variableNamingConvention="flat")
    ET.SubElement(root, "CoSimulation", modelIdentifier=export.model,
                  canHandleVariableCommunicationStepSize="true",
                  canGetAndSetFMUState="false", canSerializeFMUState="false",
                  providesDirectionalDerivatives="false", providesAdjointDerivatives="false",
                  hasEventMode="false", providesIntermediateUpdate="false",
                  canReturnEarlyAfterIntermediateUpdate="false")
    _unit_definitions(root, variables)
    _log_categories(root)
    _default_experiment(root, export)
    model_variables = ET.SubElement(root, "ModelVariables")
    for v in variables:
        e = ET.SubElement(model_variables, v.type, name=v.name,
                          valueReference=str(v.value_reference), causality=_causality(v),
                          variability=v.variability, description=v.description)
        _attributes(e, initial="calculated" if v.kind == "output" else None,
                    start=v.start, min=v.min, max=v.max, unit=units.fmi_unit(v.unit))
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [v for v in variables if v.kind == "output"]
    for v in outputs:  # no direct feedthrough: an output is the state's, after doStep
        ET.SubElement(structure, "Output", valueReference=str(v.value_reference),
                      dependencies="")
    for v in outputs:
        ET.SubElement(structure, "InitialUnknown", valueReference=str(v.value_reference))
    return _text(root)


def fmi2(export: PlantExport, token: str, source_files) -> bytes:
    """The FMI 2.0 co-simulation ``modelDescription.xml`` of an export (FMI 2
    lists the C sources here; FMI 3 in buildDescription.xml).

    Parameters
    ----------
    export : PlantExport
        What the FMU carries.
    token : str
        The instantiation token (FMI 3) or GUID (FMI 2).
    source_files : iterable of str
        The C files under ``sources/`` to compile.

    Returns
    -------
    bytes
        The XML, UTF-8 with its declaration.

    Raises
    ------
    ~bikemodels.errors.BikemodelsError
        For a unit with no FMI definition (bikemodels.fmu.units).
    """
    variables = export.variables()
    root = ET.Element("fmiModelDescription", fmiVersion="2.0", modelName=export.title,
                      guid=token, description=export.description,
                      generationTool=f"bikemodels {__version__}",
                      variableNamingConvention="flat")
    cs = ET.SubElement(root, "CoSimulation", modelIdentifier=export.model,
                       canHandleVariableCommunicationStepSize="true",
                       canNotUseMemoryManagementFunctions="true",
                       canGetAndSetFMUstate="false", canSerializeFMUstate="false",
                       providesDirectionalDerivative="false")
    files = ET.SubElement(cs, "SourceFiles")
    for name in source_files:
        ET.SubElement(files, "File", name=name)
    _unit_definitions(root, variables)
    _log_categories(root)
    _default_experiment(root, export)
    model_variables = ET.SubElement(root, "ModelVariables")
    index = {}
    for position, v in enumerate(variables, start=1):
        index[v.name] = position
        e = ET.SubElement(model_variables, "ScalarVariable", name=v.name,
                          valueReference=str(v.value_reference), description=v.description,
                          causality=_causality(v), variability=v.variability)
        if v.kind == "output":
            e.set("initial", "calculated")
        typed = ET.SubElement(e, "Real" if v.type == "Float64" else "Integer")
        _attributes(typed, start=v.start, min=v.min, max=v.max,
                    unit=units.fmi_unit(v.unit) if v.type == "Float64" else None)
    structure = ET.SubElement(root, "ModelStructure")
    outputs = [v for v in variables if v.kind == "output"]
    listed = ET.SubElement(structure, "Outputs")
    for v in outputs:
        ET.SubElement(listed, "Unknown", index=str(index[v.name]), dependencies="")
    initial = ET.SubElement(structure, "InitialUnknowns")
    for v in outputs:
        ET.SubElement(initial, "Unknown", index=str(index[v.name]))
    return _text(root)


def build_description(model: str, source_files, definitions: dict) -> bytes:
    """FMI 3's sources/buildDescription.xml: the C files to compile (C99, libm).

    Parameters
    ----------
    model : str
        The model identifier.
    source_files : iterable of str
        The C files under ``sources/``.
    definitions : dict
        Preprocessor macro -> value (the solver's sizes).

    Returns
    -------
    bytes
        The XML, UTF-8 with its declaration.
    """
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    config = ET.SubElement(root, "BuildConfiguration", modelIdentifier=model,
                           description="the FMU wrapper, the fixed-step machinery, the "
                                       "instruments and the generated model: link with -lm")
    files = ET.SubElement(config, "SourceFileSet", language="C99",
                          compilerOptions="-O3 -fno-math-errno")
    for name in source_files:
        ET.SubElement(files, "SourceFile", name=name)
    for name, value in definitions.items():
        ET.SubElement(files, "PreprocessorDefinition", name=name, value=str(value))
    ET.SubElement(config, "Library", name="m")
    return _text(root)
