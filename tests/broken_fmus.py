"""Broken copies of a good FMU archive, each with one rule of the standard
broken in its modelDescription.xml (the rest of the archive copied as it
is): what a validator must refuse. tests/test_checkers.py runs fmpy,
fmusim and `gannet-master validate` on them.

Each case edits the parsed model description (lxml keeps the rest of the
document as it was) and names the rule it breaks; a case that does not
apply to an archive (no parameter with a start, no output, ...) gives no
copy of it."""

import pathlib
import zipfile

from lxml import etree

# FMI 3.0's variable elements; FMI 2.0 has ScalarVariable with a type child
FMI3_TYPES = (
    "Float32 Float64 Int8 UInt8 Int16 UInt16 Int32 UInt32 Int64 UInt64 Boolean String Binary Enumeration Clock"
).split()


def is_fmi3(root) -> bool:
    return root.get("fmiVersion", "").startswith("3")


def variables(root):
    """Every model variable element (FMI 2.0: the ScalarVariable)."""
    mv = root.find("ModelVariables")
    return [v for v in mv if isinstance(v.tag, str)] if mv is not None else []


def typed(root, v):
    """The element that carries start, min, max and unit: FMI 3.0's
    variable itself, FMI 2.0's type child (Real, Integer, ...)."""
    if is_fmi3(root):
        return v
    return next(
        c for c in v if isinstance(c.tag, str) and c.tag in ("Real", "Integer", "Boolean", "String", "Enumeration")
    )


def is_real(root, v) -> bool:
    return typed(root, v).tag in ("Real", "Float64", "Float32")


def structure(root, kind):
    """ModelStructure's entries of `kind` ("Outputs", "Derivatives", ...):
    FMI 2.0 nests Unknown elements, FMI 3.0 lists Output, ContinuousStateDerivative, ..."""
    ms = root.find("ModelStructure")
    if ms is None:
        return []
    if is_fmi3(root):
        tag = {"Outputs": "Output", "Derivatives": "ContinuousStateDerivative", "InitialUnknowns": "InitialUnknown"}
        return ms.findall(tag[kind])
    group = ms.find(kind)
    return group.findall("Unknown") if group is not None else []


def first(items):
    return items[0] if items else None


def _identifier_escapes(root):
    """modelIdentifier is a C name; `../` would load a library from outside the unpacked folder."""
    kinds = [k for k in root if isinstance(k.tag, str) and k.get("modelIdentifier")]
    for k in kinds:
        k.set("modelIdentifier", "../" + k.get("modelIdentifier"))
    return bool(kinds)


def _start_above_max(root):
    """A start value above the variable's max."""
    for v in variables(root):
        t = typed(root, v)
        if is_real(root, v) and t.get("start") is not None and " " not in t.get("start").strip():
            start = float(t.get("start"))
            t.set("max", repr(start - 1.0))
            if t.get("min") is not None:
                t.set("min", repr(start - 2.0))
            return True
    return False


def _min_above_max(root):
    """min above max."""
    for v in variables(root):
        t = typed(root, v)
        if is_real(root, v) and t.get("start") is None and v.get("causality") != "independent":
            t.set("min", "2")
            t.set("max", "1")
            return True
    return False


def _duplicate_value_reference(root):
    """Two variables with one value reference: FMI 3.0 only (it declares
    aliases with <Alias>); FMI 2.0 lets variables share one as aliases."""
    vs = variables(root)
    if is_fmi3(root):
        if len(vs) < 2:
            return False
        vs[1].set("valueReference", vs[0].get("valueReference"))
        return True
    return False


def _duplicate_name(root):
    """Two variables with one name."""
    vs = variables(root)
    if len(vs) < 2:
        return False
    vs[1].set("name", vs[0].get("name"))
    return True


def _undeclared_unit(root):
    """A unit that UnitDefinitions does not declare."""
    for v in variables(root):
        if is_real(root, v) and v.get("causality") != "independent":
            typed(root, v).set("unit", "furlong_per_fortnight")
            return True
    return False


def _undeclared_type(root):
    """A declaredType that TypeDefinitions does not declare."""
    for v in variables(root):
        if is_real(root, v):
            typed(root, v).set("declaredType", "NoSuchType")
            return True
    return False


def _undeclared_display_unit(root):
    """A displayUnit that the variable's unit (its own or its declared
    type's) does not declare."""
    for v in variables(root):
        t = typed(root, v)
        if is_real(root, v) and (t.get("unit") or t.get("declaredType")):
            t.set("displayUnit", "furlong")
            return True
    return False


def _nominal_not_positive(root):
    """A nominal that is not above 0."""
    for v in variables(root):
        if is_real(root, v) and v.get("causality") != "independent":
            typed(root, v).set("nominal", "-1")
            return True
    return False


def _parameter_continuous(root):
    """causality="parameter" with variability="continuous" (not in the table)."""
    for v in variables(root):
        if v.get("causality") == "parameter" and is_real(root, v):
            v.set("variability", "continuous")
            return True
    return False


def _parameter_calculated(root):
    """A parameter with initial="calculated" (a parameter's initial is exact)."""
    for v in variables(root):
        if v.get("causality") == "parameter":
            v.set("initial", "calculated")
            typed(root, v).attrib.pop("start", None)
            return True
    return False


def _unknown_causality(root):
    """A causality that the standard does not have."""
    vs = variables(root)
    if not vs:
        return False
    vs[-1].set("causality", "sideways")
    return True


def _output_missing(root):
    """An output that ModelStructure does not list."""
    unknown = first(structure(root, "Outputs"))
    if unknown is None:
        return False
    unknown.getparent().remove(unknown)
    return True


def _output_twice(root):
    """An output listed twice in ModelStructure."""
    unknown = first(structure(root, "Outputs"))
    if unknown is None:
        return False
    unknown.addnext(etree.fromstring(etree.tostring(unknown)))
    return True


def _index_out_of_range(root):
    """A ModelStructure entry that names no variable (FMI 2.0: an index past
    the last variable; FMI 3.0: an unused value reference)."""
    unknown = first(structure(root, "Outputs"))
    if unknown is None:
        return False
    if is_fmi3(root):
        unknown.set("valueReference", str(max(int(v.get("valueReference")) for v in variables(root)) + 1000))
    else:
        unknown.set("index", str(len(variables(root)) + 1000))
    return True


def _dependency_out_of_range(root):
    """A dependency that names no variable."""
    unknown = first(structure(root, "Outputs"))
    if unknown is None:
        return False
    far = len(variables(root)) + 1000
    if is_fmi3(root):
        far = max(int(v.get("valueReference")) for v in variables(root)) + 1000
    unknown.set("dependencies", str(far))
    unknown.set("dependenciesKind", "dependent")
    return True


def _dependencies_kind_length(root):
    """dependenciesKind longer than dependencies."""
    for unknown in structure(root, "Outputs") + structure(root, "Derivatives"):
        if unknown.get("dependencies"):
            n = len(unknown.get("dependencies").split())
            unknown.set("dependenciesKind", " ".join(["dependent"] * (n + 1)))
            return True
    return False


def _derivative_of_nothing(root):
    """A `derivative` attribute that names no variable."""
    for v in variables(root):
        t = typed(root, v)
        if t.get("derivative") is not None:
            far = len(variables(root)) + 1000
            if is_fmi3(root):
                far = max(int(x.get("valueReference")) for x in variables(root)) + 1000
            t.set("derivative", str(far))
            return True
    return False


def _structured_name(root):
    """variableNamingConvention="structured" and a name its grammar refuses."""
    vs = [v for v in variables(root) if v.get("causality") != "independent"]
    if not vs:
        return False
    root.set("variableNamingConvention", "structured")
    vs[0].set("name", "1st value")
    return True


CASES = {
    "modelIdentifier with ../": _identifier_escapes,
    "start above max": _start_above_max,
    "min above max": _min_above_max,
    "duplicate value reference": _duplicate_value_reference,
    "duplicate name": _duplicate_name,
    "undeclared unit": _undeclared_unit,
    "undeclared declaredType": _undeclared_type,
    "undeclared displayUnit": _undeclared_display_unit,
    "nominal not positive": _nominal_not_positive,
    "parameter continuous": _parameter_continuous,
    "parameter calculated": _parameter_calculated,
    "unknown causality": _unknown_causality,
    "output missing from ModelStructure": _output_missing,
    "output listed twice": _output_twice,
    "ModelStructure index out of range": _index_out_of_range,
    "dependency out of range": _dependency_out_of_range,
    "dependenciesKind length": _dependencies_kind_length,
    "derivative of nothing": _derivative_of_nothing,
    "structured name": _structured_name,
}


def broken_copy(good: pathlib.Path, case: str, out: pathlib.Path) -> pathlib.Path | None:
    """`good` with the rule `case` broken, written to `out`; None where the
    case does not apply to this archive."""
    with zipfile.ZipFile(good) as z:
        text = z.read("modelDescription.xml")
        root = etree.fromstring(text)
        if not CASES[case](root):
            return None
        edited = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
        assert edited != text, case
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as copy:
            for info in z.infolist():
                data = edited if info.filename == "modelDescription.xml" else z.read(info)
                copy.writestr(info, data)
    return out
