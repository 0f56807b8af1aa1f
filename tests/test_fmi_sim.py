"""fmi-sim (the rust-fmi project's simulator, from crates.io) runs each FMU
alone (FMI 2.0 and FMI 3.0 archives) with an input CSV and agrees with fmpy
on the same inputs; it also integrates the plant as Model Exchange."""

import csv
import shutil
import subprocess

import numpy as np
import pytest
from conftest import DIST, require
from fmpy import simulate_fmu

# Continuous piecewise-linear tables (no repeated times): at a repeated time
# fmi-sim 0.7 applies the value before the change for one more step, fmpy the
# one after, so a step table would compare the tools' conventions, not the FMUs.
INPUTS = {
    "GannetPlant": ("time,tau_X,tau_Z,tau_N,current_N\n0,10,3,0.5,0\n20,12,3,0.5,0\n25,25,6,-1,0.1\n50,25,6,-1,0.1\n"),
    # a vehicle that starts 2 m behind and 1 m above the start, then moves
    "MracAutopilot": (
        "time,x,y,z,psi,u,w,r\n"
        "0,-2,0,4,0,0,0,0\n30,-1,0,4.5,0,0.3,0,0\n40,1,0.5,6,0.2,0.8,0.1,0.05\n50,2,0.6,6.5,0.3,0.8,0.1,0.05\n"
    ),
}


def fmi_sim():
    exe = shutil.which("fmi-sim")
    if exe is None:
        pytest.fail(
            "fmi-sim is not installed: `cargo install fmi-sim --version 0.7.0 --locked` (scripts/setup.sh test does)"
        )
    return exe


def table(name):
    rows = list(csv.reader(INPUTS[name].splitlines()))
    return np.array([tuple(float(x) for x in row) for row in rows[1:]], dtype=[(h, float) for h in rows[0]])


def read_sim(out):
    # fmi-sim writes Booleans as true/false
    lines = out.read_text().replace("true", "1").replace("false", "0").splitlines()
    return np.genfromtxt(lines, delimiter=",", names=True)


def run_fmi_sim(fmu, inputs, out, interface, step):
    """fmi-sim over 50 s of `inputs`, every step recorded, into `out`."""
    cmd = [fmi_sim(), "--model", str(fmu), "-i", str(inputs), "-o", str(out), interface]
    r = subprocess.run(cmd + ["--step", step, "-f", "50", "-n", "0"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]


@pytest.mark.parametrize("name", list(INPUTS))
@pytest.mark.parametrize("suffix", ["", "-fmi3"])
def test_fmi_sim_agrees_with_fmpy(name, suffix, tmp_path, plant_fmu):
    fmu = require(DIST / f"{name}{suffix}.fmu")
    table_file = tmp_path / "in.csv"
    table_file.write_text(INPUTS[name])
    out = tmp_path / "out.csv"
    run_fmi_sim(fmu, table_file, out, "co-simulation", "0.01")
    sim = read_sim(out)
    ref = simulate_fmu(str(fmu), stop_time=50.0, output_interval=0.01, input=table(name))
    assert len(sim) == len(ref) == 5001
    compared = [n for n in sim.dtype.names if n != "time" and n in ref.dtype.names]
    assert len(compared) >= 12
    for n in compared:
        diff = np.max(np.abs(sim[n] - ref[n]))
        assert diff <= 1e-9, f"{name}.{n}: fmi-sim and fmpy differ by {diff}"
    assert np.ptp(sim[compared[0]]) > 0.1, "the run moves"


@pytest.mark.parametrize("suffix", ["", "-fmi3"])
def test_fmi_sim_integrates_the_plant_as_model_exchange(suffix, tmp_path):
    """fmi-sim 0.7 has forward Euler only: at 1 ms its trajectory stays
    within Euler's error of fmpy's Co-Simulation run (RK4 inside the FMU)."""
    fmu = require(DIST / f"GannetPlant{suffix}.fmu")
    (tmp_path / "in.csv").write_text(INPUTS["GannetPlant"])
    out = tmp_path / "out.csv"
    run_fmi_sim(fmu, tmp_path / "in.csv", out, "model-exchange", "0.001")
    sim = read_sim(out)
    ref = simulate_fmu(str(fmu), stop_time=50.0, output_interval=0.01, input=table("GannetPlant"))
    for n in ["x", "y", "z", "psi", "u", "w", "r"]:
        diff = np.max(np.abs(np.interp(ref["time"], sim["time"], sim[n]) - ref[n]))
        assert diff < 0.05 * max(1.0, np.ptp(ref[n])), f"{n}: Euler ME and RK4 CS differ by {diff}"
    assert np.ptp(sim["x"]) > 1.0
