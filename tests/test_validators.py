"""Every packed FMU against fmpy's validator, fmutool, the FMI 2.0 XSD, and
the rules of a self-contained archive."""

import ctypes
import pathlib
import subprocess
import sys
import zipfile

import pytest
from fmpy import extract, read_model_description
from fmpy.validation import validate_fmu

from conftest import DIST, require

FMUS = ["GannetPlant", "MracAutopilot"]
FMI2_FUNCTIONS = """fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate
fmi2FreeInstance fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode
fmi2Terminate fmi2Reset fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal
fmi2SetInteger fmi2SetBoolean fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate
fmi2SerializedFMUstateSize fmi2SerializeFMUstate fmi2DeSerializeFMUstate
fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
fmi2GetBooleanStatus fmi2GetStringStatus""".split()


@pytest.fixture(params=FMUS)
def fmu(request):
    return require(DIST / f"{request.param}.fmu")


def test_fmpy_validate_reports_no_problem(fmu):
    assert validate_fmu(str(fmu)) == []


def test_fmutool_check_passes(fmu):
    fmutool = pathlib.Path(sys.executable).parent / "fmutool"
    r = subprocess.run([str(fmutool), "-input", str(fmu), "-check"], capture_output=True, text=True)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out
    assert "No semantic error" in out, out


def test_model_description_validates_against_the_fmi2_xsd(fmu, tmp_path):
    import fmpy
    xsd = pathlib.Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"
    md = tmp_path / "modelDescription.xml"
    md.write_bytes(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    r = subprocess.run(["xmllint", "--noout", "--schema", str(xsd), str(md)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "validates" in r.stderr


def test_archive_is_self_contained_and_exports_every_function(fmu, tmp_path):
    ident = fmu.stem
    names = set(zipfile.ZipFile(fmu).namelist())
    assert {"modelDescription.xml", f"binaries/linux64/{ident}.so", "documentation/index.html"} <= names
    unzipped = pathlib.Path(extract(str(fmu), str(tmp_path / "x")))
    so = unzipped / "binaries" / "linux64" / f"{ident}.so"
    lib = ctypes.CDLL(str(so))
    assert [f for f in FMI2_FUNCTIONS if not hasattr(lib, f)] == []
    needed = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    libs = {line.split("[")[1].split("]")[0] for line in needed.splitlines() if "(NEEDED)" in line}
    assert libs <= {"libc.so.6", "libm.so.6", "libgcc_s.so.1", "ld-linux-x86-64.so.2",
                    "libpthread.so.0", "libdl.so.2"}, libs


def test_documentation_lists_every_variable(fmu):
    html = zipfile.ZipFile(fmu).read("documentation/index.html").decode()
    for v in read_model_description(str(fmu)).modelVariables:
        assert f"<code>{v.name}</code>" in html


def test_guids_differ():
    guids = {read_model_description(str(require(DIST / f"{n}.fmu"))).guid for n in FMUS}
    assert len(guids) == len(FMUS)
