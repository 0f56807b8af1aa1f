"""The master on FMUs no one here wrote: the Modelica Association's
Reference FMUs (built by scripts/setup.sh test into the cache), the test
set FMI users judge a master by. `simulate --check-reference` reproduces
every Co-Simulation reference result, FMI 2.0 and 3.0; fmpy, on the same
archives, gives what we give; `info` reads all 15; Model Exchange handles
the bounce; what the master cannot run is refused by name; and our own
six archives pass their own reference check."""

import csv
import math
import subprocess

import pytest
from conftest import DIST, REFERENCE, require
from fmpy import read_model_description, simulate_fmu

CS_MODELS = {
    "fmi2": ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"],
    "fmi3": ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "StateSpace", "VanDerPol"],
}
ALL = [(v, m) for v, ms in CS_MODELS.items() for m in ms] + [("fmi3", "Roberts"), ("fmi3", "Clocks")]


def fmu(version, model):
    path = REFERENCE / version / f"{model}.fmu"
    if not path.exists():
        pytest.fail(f"{path} is missing: `bash scripts/setup.sh test` builds the Reference FMUs")
    return path


def master(*args):
    return subprocess.run(
        [str(require(DIST / "gannet-master")), *map(str, args)], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize("version,model", [(v, m) for v, ms in CS_MODELS.items() for m in ms])
def test_simulate_reproduces_every_co_simulation_reference(version, model):
    r = master("simulate", fmu(version, model), "--check-reference")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "BEYOND" not in r.stdout and " ok" in r.stdout, r.stdout


def test_the_archive_whose_reference_is_missing_says_so():
    # the known quirk of the Reference FMUs: Roberts' manifest names BouncingBall's result
    r = master("simulate", fmu("fmi3", "Roberts"), "--check-reference")
    assert r.returncode == 1
    assert "names BouncingBall_out.csv, which the archive does not hold" in r.stderr, r.stderr


def test_clocks_are_refused_by_name():
    r = master("simulate", fmu("fmi3", "Clocks"))
    assert r.returncode == 1
    assert "no Co-Simulation interface (it has Scheduled Execution (which the master does not run))" in r.stderr


@pytest.mark.parametrize("version,model", ALL)
def test_info_reads_every_archive(version, model):
    r = master("info", fmu(version, model))
    assert r.returncode == 0, r.stderr
    md = read_model_description(str(fmu(version, model)))
    for v in md.modelVariables:
        assert any(line.split()[0] == v.name for line in r.stdout.splitlines() if line.strip()), v.name


def rows(text):
    return list(csv.DictReader(text.splitlines()))


@pytest.mark.parametrize("version,model", [(v, m) for v, ms in CS_MODELS.items() for m in ms])
def test_fmpy_gives_what_we_give_on_the_same_archive(version, model, tmp_path):
    """Co-Simulation, the default experiment, outputs at every step: the
    same FMU stepped at the same points gives the same numbers."""
    path = fmu(version, model)
    out = tmp_path / "ours.csv"
    r = master("simulate", path, "--out", out)
    assert r.returncode == 0, r.stderr
    ours = rows(out.read_text())
    step = float(ours[1]["time"]) - float(ours[0]["time"])
    stop = float(ours[-1]["time"])
    md = read_model_description(str(path))
    start = float(md.defaultExperiment.startTime or 0) if md.defaultExperiment else 0.0
    theirs = simulate_fmu(str(path), fmi_type="CoSimulation", start_time=start, stop_time=stop, output_interval=step)
    names = [n for n in theirs.dtype.names if n != "time"]
    compared = 0
    for name in names:
        column = [c for c in ours[0] if c == name or c.startswith(name + "[")]
        if not column:
            continue
        for k, (mine, their) in enumerate(zip(ours, theirs)):
            values = list(their[name].flat) if hasattr(their[name], "flat") else [their[name]]
            for c, v in zip(column, values):
                m = mine[c]
                if isinstance(v, (bytes, str)):
                    v = v.decode() if isinstance(v, bytes) else v
                    assert m in (v, v.encode().hex()), (model, name, k, m, v)
                elif m in ("true", "false"):
                    assert (m == "true") == bool(v), (model, name, k, m, v)
                else:
                    assert float(m) == pytest.approx(float(v), rel=1e-12, abs=1e-300), (model, name, k, m, v)
            compared += 1
    assert compared > 0, f"{model}: no column compared ({names})"


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("solver", ["rk4", "dopri5"])
def test_the_bouncing_ball_in_model_exchange_bounces(version, solver, tmp_path):
    out = tmp_path / "bb.csv"
    r = master(
        "simulate", fmu(version, "BouncingBall"), "--interface", "model-exchange", "--solver", solver, "--out", out
    )
    assert r.returncode == 0, r.stderr
    g, e = -9.81, 0.7
    t_bounce = math.sqrt(2 / -g)
    for row in rows(out.read_text()):
        t, h = float(row["time"]), float(row["h"])
        assert h >= 0.0, row
        if t < t_bounce:
            assert h == pytest.approx(1 + g * t * t / 2, abs=1e-9), row
        elif t < 3 * t_bounce * e + t_bounce:
            v0 = -e * g * t_bounce
            dt = t - t_bounce
            if dt < 2 * v0 / -g:
                assert h == pytest.approx(v0 * dt + g * dt * dt / 2, abs=1e-6), row


@pytest.mark.parametrize("archive", ["GannetPlant", "MracAutopilot", "GannetThrusters"])
@pytest.mark.parametrize("suffix", ["", "-fmi3"])
def test_our_own_archives_pass_their_reference_check(archive, suffix):
    r = master("simulate", require(DIST / f"{archive}{suffix}.fmu"), "--check-reference")
    assert r.returncode == 0, r.stdout + r.stderr
