"""`packaging --merge DIR`: binaries built on other machines go into the
archives beside the ones built here, each checked from its own headers
first, as packaging checks its own cross builds (packaging/tests/platforms.rs
checks those).

The foreign binaries here are small C libraries built for Windows (PE, by
MinGW-w64 and by zig), macOS (Mach-O, by zig) and Linux aarch64 (ELF, by
zig), exporting the FMI functions of the official headers as empty stubs:
real files of each format, enough to test the format, architecture, export
and floor checks; they are not FMUs. Each merge packs the Linux x86-64
folders only (`--platforms`), so that the merged folders are not built."""

import pathlib
import shutil
import subprocess
import sys
import tempfile
import zipfile

import pytest
from conftest import DIST, MODELS, require
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from helpers import ROOT
from test_validators import FMI2_FUNCTIONS, fmi3_functions

# the compiler of each platform's stub: macOS at the floors of
# packaging/src/binaries (zig's default, 15.0, is too new)
COMPILER = {
    "win64": "mingw",
    "darwin64": "x86_64-macos.10.12",
    "aarch64-linux": "aarch64-linux-gnu.2.17",
    "x86_64-windows": "mingw",
    "x86_64-darwin": "x86_64-macos.10.12",
    "aarch64-darwin": "aarch64-macos.11.0",
}
EXTENSION = {
    "win64": "dll",
    "darwin64": "dylib",
    "aarch64-linux": "so",
    "x86_64-windows": "dll",
    "x86_64-darwin": "dylib",
    "aarch64-darwin": "dylib",
}


def stub_library(path, platform, functions, compiler=None):
    """A shared library for `platform` at `path` that exports `functions`
    (empty), by MinGW-w64 (`mingw`) or zig for a target; built in a folder
    of its own, since zig also writes an import library and a PDB beside a
    DLL."""
    with tempfile.TemporaryDirectory() as build:
        src = pathlib.Path(build) / "stub.c"
        lines = [
            "#ifdef _WIN32\n#define EXPORT __declspec(dllexport)\n#else\n"
            '#define EXPORT __attribute__((visibility("default")))\n#endif'
        ]
        lines += [f"EXPORT int {f}(void) {{ return 0; }}" for f in functions]
        src.write_text("\n".join(lines) + "\n")
        lib = pathlib.Path(build) / path.name
        compiler = compiler or COMPILER[platform]
        if compiler == "mingw":
            cmd = ["x86_64-w64-mingw32-gcc", "-shared"]
        else:
            cmd = [sys.executable, "-m", "ziglang", "cc", "-target", compiler, "-shared"]
            if "macos" in compiler:
                cmd.append(f"-Wl,-install_name,@rpath/{path.name}")
        subprocess.run(cmd + ["-o", str(lib), str(src)], check=True, capture_output=True)
        path.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(lib, path)
    return path


def functions_of(platform):
    return FMI2_FUNCTIONS if platform in ("win64", "darwin64") else fmi3_functions()


def pack(merge, out):
    return subprocess.run(
        [
            "cargo",
            "run",
            "--release",
            "--locked",
            "-q",
            "-p",
            "packaging",
            "--",
            "--platforms",
            "linux64,x86_64-linux",
            "--merge",
            str(merge),
            "--out",
            str(out),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )


def assert_refused(tmp_path, message):
    """Packing the merge folder fails, saying `message`."""
    r = pack(tmp_path / "merge", tmp_path / "out")
    assert r.returncode != 0
    assert message in r.stderr, r.stderr


def test_a_linux_binary_declared_as_windows_is_refused(tmp_path):
    so = zipfile.ZipFile(require(DIST / "GannetPlant.fmu")).read("binaries/linux64/GannetPlant.so")
    (tmp_path / "merge/win64").mkdir(parents=True)
    (tmp_path / "merge/win64/GannetPlant.dll").write_bytes(so)
    assert_refused(
        tmp_path,
        "win64/GannetPlant.dll refused: ELF x86-64 binary, but binaries/win64 holds PE (Windows DLL) x86-64 libraries",
    )


def test_an_aarch64_binary_declared_as_x86_64_windows_is_refused(tmp_path):
    stub_library(
        tmp_path / "merge/x86_64-windows/MracAutopilot.dll",
        "x86_64-windows",
        fmi3_functions(),
        compiler="aarch64-linux-gnu.2.17",
    )
    assert_refused(tmp_path, "ELF aarch64 binary, but binaries/x86_64-windows holds PE (Windows DLL) x86-64")


def test_a_binary_lacking_an_fmi_function_is_refused(tmp_path):
    stub_library(tmp_path / "merge/win64/GannetPlant.dll", "win64", [f for f in FMI2_FUNCTIONS if f != "fmi2DoStep"])
    assert_refused(
        tmp_path, "win64/GannetPlant.dll refused: lacks 1 of the FMI functions the archive's standard needs: fmi2DoStep"
    )


@pytest.mark.parametrize(
    "compiler,platform,reason",
    [
        # zig links the Universal CRT of Windows 10
        # (the first time zig builds its MinGW C runtime: about 2.5 minutes)
        pytest.param(
            "x86_64-windows-gnu", "win64", "imports api-ms-win-crt-", marks=pytest.mark.slow(seconds=3, first=150)
        ),
        # (the first time zig builds its macOS stubs: 20 s each)
        pytest.param(
            "aarch64-macos",
            "aarch64-darwin",
            "aarch64: needs macOS 15.0, newer than the floor 11.0",
            marks=pytest.mark.slow(seconds=3, first=20),
        ),
        pytest.param(
            "x86_64-macos",
            "x86_64-darwin",
            "x86-64: needs macOS 15.0, newer than the floor 10.12",
            marks=pytest.mark.slow(seconds=3, first=20),
        ),
    ],
)
def test_a_binary_below_its_platforms_floor_is_refused(tmp_path, compiler, platform, reason):
    ext = EXTENSION[platform]
    stub_library(tmp_path / f"merge/{platform}/GannetPlant.{ext}", platform, functions_of(platform), compiler=compiler)
    r = pack(tmp_path / "merge", tmp_path / "out")
    assert r.returncode != 0
    assert f"{platform}/GannetPlant.{ext} refused: " in r.stderr and reason in r.stderr, r.stderr


@pytest.mark.parametrize("bad", ["linux32/GannetPlant.so", "linux64/GannetPlant.so", "win64/Gannet.dll"])
def test_unknown_folders_our_own_folder_and_unknown_models_are_refused(tmp_path, bad):
    path = tmp_path / "merge" / bad
    path.parent.mkdir(parents=True)
    path.write_bytes(b"\0")
    r = pack(tmp_path / "merge", tmp_path / "out")
    assert r.returncode != 0
    expected = {"linux32": "is not a platform folder", "linux64": "is built here", "win64": "expected <Model>.dll"}
    assert expected[bad.split("/")[0]] in r.stderr, r.stderr


def test_valid_binaries_are_merged_under_one_model_description(tmp_path):
    merge = tmp_path / "merge"
    for platform in COMPILER:
        for model in MODELS:
            stub_library(merge / platform / f"{model}.{EXTENSION[platform]}", platform, functions_of(platform))
    out = tmp_path / "out"
    r = pack(merge, out)
    assert r.returncode == 0, r.stderr
    for model in MODELS:
        for suffix, platforms in [
            ("", ["linux64", "win64", "darwin64"]),
            ("-fmi3", ["x86_64-linux", "aarch64-linux", "x86_64-windows", "x86_64-darwin", "aarch64-darwin"]),
        ]:
            fmu = out / f"{model}{suffix}.fmu"
            z = zipfile.ZipFile(fmu)
            binaries = sorted(n for n in z.namelist() if n.startswith("binaries/"))
            ext = {"linux64": "so", "x86_64-linux": "so", **EXTENSION}
            assert binaries == sorted(f"binaries/{p}/{model}.{ext[p]}" for p in platforms)
            # one model description, one GUID: the one packed without the merge
            assert z.read("modelDescription.xml") == zipfile.ZipFile(DIST / fmu.name).read("modelDescription.xml")
            page = z.read("documentation/index.html").decode()
            assert all(f"binaries/{p}/" in page for p in platforms) and "merged" in page
            assert validate_fmu(str(fmu)) == [], fmu
    # the Linux binary still runs here
    md = read_model_description(str(out / "GannetPlant.fmu"))
    result = simulate_fmu(str(out / "GannetPlant.fmu"), stop_time=1.0, output_interval=0.1)
    assert len(result) == 11 and md.coSimulation.modelIdentifier == "GannetPlant"
