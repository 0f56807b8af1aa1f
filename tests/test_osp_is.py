"""The typed interfaces of the OSP Interface Specification: each FMU's
`<modelName>_OspModelDescription.xml` in dist/ validates (xmllint, against
tests/schemas/osp-model-description-subset.xsd) and keeps the rules of
OSP-IS against the FMU's own modelDescription.xml; `OspSystemStructure.xml`
validates against the schema libcosim itself embeds and validates with;
libcosim resolves the group connections through the files, and refuses a
group connection whose two groups differ in size, or a group it cannot
find a description of."""

import pathlib
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import pytest
from conftest import DIST, MODELS, require
from fmpy import read_model_description
from helpers import ROOT
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

SCHEMA = ROOT / "tests" / "schemas" / "osp-model-description-subset.xsd"
NS = "{https://open-simulation-platform.com/OspModelDescription/1.0.1}"
LEAVES = {"Force", "Torque", "LinearVelocity", "AngularVelocity", "LinearDisplacement", "AngularDisplacement"}


def xmllint(schema, path):
    return subprocess.run(["xmllint", "--noout", "--schema", str(schema), str(path)], capture_output=True, text=True)


@pytest.mark.parametrize("model", MODELS)
def test_the_osp_model_description_validates(model):
    r = xmllint(SCHEMA, require(DIST / f"{model}_OspModelDescription.xml"))
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("model", MODELS)
def test_every_group_names_the_fmus_variables_with_their_units(model):
    """OSP-IS rules beyond the schema: each reference is a variable of the
    FMU, with the unit it has there; a leaf's variables share a causality;
    a port's two halves are of opposite causality; names are unique."""
    md = read_model_description(str(DIST / f"{model}.fmu"))
    variables = {v.name: v for v in md.modelVariables}
    root = ET.parse(DIST / f"{model}_OspModelDescription.xml").getroot()
    units = {u.get("name") for u in root.iter(f"{NS}Unit")}
    names = [
        g.get("name")
        for g in root.iter()
        if g.get("name") and g.tag[len(NS) :] in LEAVES | {"LinearMechanicalPort", "AngularMechanicalPort"}
    ]
    assert len(names) == len(set(names)), names

    def causality(group):
        kind = group.tag[len(NS) :]
        if kind in LEAVES:
            seen = set()
            for v in group.findall(f"{NS}Variable"):
                fmu_var = variables[v.get("ref")]
                assert fmu_var.type == "Real"
                assert v.get("unit") == fmu_var.unit, (v.get("ref"), v.get("unit"), fmu_var.unit)
                assert v.get("unit") in units, v.get("unit")
                seen.add(fmu_var.causality)
            assert len(seen) == 1, (group.get("name"), seen)
            return seen.pop()
        halves = list(group)
        assert len(halves) == 2
        a, b = causality(halves[0]), causality(halves[1])
        assert {a, b} == {"input", "output"}, (group.get("name"), a, b)
        return a

    groups = list(root.find(f"{NS}VariableGroups"))
    assert groups
    for g in groups:
        causality(g)


def test_the_schema_refuses_what_osp_is_refuses(tmp_path):
    """The subset schema can fail: four axes, swapped port halves, groups out
    of the schema's order, another version."""
    text = (DIST / "GannetPlant_OspModelDescription.xml").read_text()
    force = re.search(r'<Force name="force">.*?</Force>', text, re.S).group(0)
    velocity = re.search(r'<LinearVelocity name="linear_velocity">.*?</LinearVelocity>', text, re.S).group(0)
    port = re.search(r'<LinearMechanicalPort name="linear_port">.*?</LinearMechanicalPort>', text, re.S).group(0)
    position = re.search(r'<LinearDisplacement name="position">.*?</LinearDisplacement>', text, re.S).group(0)
    broken = {
        "four axes": text.replace(
            '<Variable ref="tau_Z" unit="N" axis="z"/>',
            '<Variable ref="tau_Z" unit="N" axis="z"/><Variable ref="tau_K" unit="N.m" axis="x"/>',
        ),
        "halves swapped": text.replace(force + "\n", "").replace(velocity, velocity + "\n" + force),
        "out of order": text.replace(port, "").replace(position, port + "\n" + position),
        "version": text.replace('version="1.0"', 'version="0.1"'),
        "axis": text.replace('axis="z"', 'axis="down"', 1),
    }
    assert all(b != text for b in broken.values()), [k for k, b in broken.items() if b == text]
    for what, body in broken.items():
        path = tmp_path / f"{what.replace(' ', '_')}.xml"
        path.write_text(body)
        assert xmllint(SCHEMA, path).returncode != 0, what


def libcosim_schema(tmp_path):
    """The OspSystemStructure schema libcosim validates every system
    structure with, as embedded in the libcosimc library of the wheel."""
    import libcosimpy

    lib = next(pathlib.Path(libcosimpy.__file__).parent.glob("libcosimc/libcosimc.so*"))
    data = lib.read_bytes()
    marker = data.find(b'targetNamespace="http://opensimulationplatform.com/MSMI/OSPSystemStructure"')
    assert marker > 0, f"no OspSystemStructure schema in {lib}"
    start = data.rfind(b"<?xml", 0, marker)
    end = data.find(b"</xs:schema>", marker) + len(b"</xs:schema>")
    path = tmp_path / "OspSystemStructure.xsd"
    path.write_bytes(data[start:end])
    return path


def test_the_system_structure_validates_against_libcosims_own_schema(tmp_path):
    schema = libcosim_schema(tmp_path)
    r = xmllint(schema, DIST / "OspSystemStructure.xml")
    assert r.returncode == 0, r.stderr
    bad = tmp_path / "bad.xml"
    bad.write_text((DIST / "OspSystemStructure.xml").read_text().replace("<VariableGroup ", "<VariableGroupe ", 1))
    assert xmllint(schema, bad).returncode != 0


@pytest.fixture
def osp_copy(tmp_path):
    log_output_level(CosimLogLevel.ERROR)
    models = ["GannetPlant", "MracAutopilot"]
    for f in ["OspSystemStructure.xml"] + [f"{m}{end}" for end in (".fmu", "_OspModelDescription.xml") for m in models]:
        shutil.copy(require(DIST / f), tmp_path / f)
    return tmp_path


def command_connections(text):
    """The system structure with the surge and heave commands joined as one
    group connection, autopilot.force (tau_X, tau_Z) to plant.force (tau_X,
    tau_Y, tau_Z): groups of the same kind but not the same size."""
    for tau in ["tau_X", "tau_Z"]:
        text, n = re.subn(
            rf'\s*<VariableConnection>\s*<Variable simulator="autopilot" name="{tau}"/>\s*'
            rf'<Variable simulator="plant" name="{tau}"/>\s*</VariableConnection>',
            "",
            text,
        )
        assert n == 1, tau
    group = (
        '<VariableGroupConnection><VariableGroup simulator="autopilot" name="force"/>'
        '<VariableGroup simulator="plant" name="force"/></VariableGroupConnection>'
    )
    return text.replace("</Connections>", group + "</Connections>")


def test_libcosim_loads_the_group_connections(osp_copy):
    execution = CosimExecution.from_osp_config_file(str(osp_copy))
    assert execution.num_slaves() == 2
    assert execution.simulate_until(round(1e9))


def test_libcosim_refuses_groups_of_different_sizes(osp_copy):
    path = osp_copy / "OspSystemStructure.xml"
    path.write_text(command_connections(path.read_text()))
    with pytest.raises(AssertionError, match=r"different size \[2\].*size \[3\]"):
        CosimExecution.from_osp_config_file(str(path))


def test_libcosim_needs_the_model_descriptions_for_groups(osp_copy):
    (osp_copy / "GannetPlant_OspModelDescription.xml").unlink()
    with pytest.raises(AssertionError, match="Cannot find extended model description for plant"):
        CosimExecution.from_osp_config_file(str(osp_copy / "OspSystemStructure.xml"))
