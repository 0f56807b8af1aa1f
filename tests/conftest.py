"""Shared fixtures: the packed FMUs in dist/, and small helpers over fmpy."""

import os
import pathlib
import sys

import pytest
from fmpy import extract
from helpers import ROOT, Log

# the readable fmpy loop lives with the examples, which users run too
sys.path.insert(0, str(ROOT / "examples"))

DIST = pathlib.Path(os.environ.get("GANNET_DIST", ROOT / "dist"))
PLANT_FMU = DIST / "GannetPlant.fmu"
AUTOPILOT_FMU = DIST / "MracAutopilot.fmu"
THRUSTERS_FMU = DIST / "GannetThrusters.fmu"
# Every model packaging ships (test_validators checks dist/ against it):
# the suites that run over every FMU take their list from here.
MODELS = ["GannetPlant", "MracAutopilot", "GannetThrusters", "GannetSensors", "GannetNavigation"]
# What scripts/setup.sh test builds outside the tree: the Modelica
# Association's Reference FMUs and the field's checkers (fmuCheck, fmusim)
CACHE = pathlib.Path(os.environ.get("GANNET_CACHE", pathlib.Path.home() / ".cache" / "gannet-mrac-fmu"))
REFERENCE = pathlib.Path(os.environ.get("GANNET_REFERENCE_FMUS", CACHE / "reference-fmus"))


def require(path: pathlib.Path) -> pathlib.Path:
    if not path.exists():
        pytest.fail(f"{path} is missing: run `cargo run --release -p packaging` first (scripts/test.sh does)")
    return path


@pytest.fixture(scope="session")
def plant_fmu() -> pathlib.Path:
    return require(PLANT_FMU)


@pytest.fixture(scope="session")
def plant_dir(plant_fmu, tmp_path_factory) -> pathlib.Path:
    return pathlib.Path(extract(str(plant_fmu), str(tmp_path_factory.mktemp("plant"))))


@pytest.fixture
def log():
    return Log()


@pytest.fixture(scope="session")
def autopilot_fmu() -> pathlib.Path:
    return require(AUTOPILOT_FMU)


@pytest.fixture(scope="session")
def autopilot_dir(autopilot_fmu, tmp_path_factory) -> pathlib.Path:
    return pathlib.Path(extract(str(autopilot_fmu), str(tmp_path_factory.mktemp("autopilot"))))


@pytest.fixture(scope="session")
def thrusters_dir(tmp_path_factory) -> pathlib.Path:
    return pathlib.Path(extract(str(require(THRUSTERS_FMU)), str(tmp_path_factory.mktemp("thrusters"))))


@pytest.fixture(scope="session")
def model_dirs(plant_dir, autopilot_dir, thrusters_dir, tmp_path_factory):
    """Each model's FMI 2.0 archive, unzipped, by model name."""
    dirs = {"GannetPlant": plant_dir, "MracAutopilot": autopilot_dir, "GannetThrusters": thrusters_dir}
    for name in ("GannetSensors", "GannetNavigation"):
        archive = str(require(DIST / f"{name}.fmu"))
        dirs[name] = pathlib.Path(extract(archive, str(tmp_path_factory.mktemp(name.lower()))))
    return dirs


SLOW = {}  # nodeid: the `slow` mark's arguments


def pytest_collection_modifyitems(config, items):
    for item in items:
        mark = item.get_closest_marker("slow")
        if mark:
            SLOW[item.nodeid] = mark.kwargs


def pytest_runtest_logstart(nodeid, location):
    """Name a slow test as it starts, with its usual time (scripts/test.sh
    runs pytest without -q, so every file is named as it starts too). This
    hook runs outside the output capture that a test's setup runs in."""
    reporter = CONFIG[0].pluginmanager.get_plugin("terminalreporter") if CONFIG else None
    kw = SLOW.get(nodeid)
    if kw is not None and reporter:
        first = f"; {kw['first']} s the first time" if kw.get("first") else ""
        reporter.write_line(f"  slow: {nodeid} (usually about {kw.get('seconds', '?')} s{first})")


CONFIG = []


def pytest_configure(config):
    CONFIG.append(config)
    config.addinivalue_line(
        "markers",
        "slow(seconds, first): a test that takes long; named with its usual time "
        "(and its first time, when a cache is cold) as it starts",
    )
    # fmpy 0.3.32's cross-check band imports scipy.ndimage.filters, which
    # SciPy deprecates: a warning per call, about fmpy, not about our FMUs
    config.addinivalue_line("filterwarnings", "ignore:Please import:DeprecationWarning")
