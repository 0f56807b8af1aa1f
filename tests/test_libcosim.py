"""The Open Simulation Platform's engine, libcosim (the `libcosimpy` wheel,
FMI 1.0 and 2.0), runs the paper mission from `dist/OspSystemStructure.xml`
and from `dist/PaperMission.ssp`, on the FMI 2.0 archives: the Rust
master's way-point schedule to the step, and the final position within
micrometres (libcosim's fixedStep algorithm transfers every output after
all FMUs have stepped, so the autopilot sees the vehicle one step late;
the Rust master orders the transfers by ModelStructure)."""

import csv
import json
import shutil
import subprocess
import time

import pytest
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

from helpers import ROOT, master_binary

DIST = ROOT / "dist"
H = 0.01


@pytest.fixture(scope="module")
def rust(tmp_path_factory):
    """The Rust master's way-point times and final position."""
    out = tmp_path_factory.mktemp("rust")
    subprocess.run([str(master_binary()), "run", "--no-plots", "--out", str(out), str(ROOT / "missions" / "paper.toml")],
                   check=True, capture_output=True)
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "results.csv") as f:
        rows = list(csv.reader(f))
    last = dict(zip(rows[0], rows[-1]))
    position = [float(last[f"plant.{c}"]) for c in "xyz"]
    return [t for _, t in summary["waypoint_times"]], summary["completion_time"], position


def run(execution):
    """Step to mission_complete, reading libcosim's observer: the times
    waypoint_index moves on, the completion time, the final position."""
    slaves = {s.name.decode(): s.index for s in execution.slave_infos()}
    ap, plant = slaves["autopilot"], slaves["plant"]
    vr = {v.name.decode(): v.reference for v in execution.slave_variables(ap)}
    pvr = {v.name.decode(): v.reference for v in execution.slave_variables(plant)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    times, last, k = [], None, 0
    while k < 150_000:
        execution.step(1)
        k += 1
        index = observer.last_integer_values(ap, [vr["waypoint_index"]])[0]
        if last is not None and index != last:
            times.append(round(k * H, 2))
        last = index
        if observer.last_boolean_values(ap, [vr["mission_complete"]])[0]:
            break
    return times, round(k * H, 2), observer.last_real_values(plant, [pvr[c] for c in "xyz"])


@pytest.fixture(scope="module")
def osp_folder(tmp_path_factory):
    """A copy of what libcosim needs: the system structure and the FMUs."""
    log_output_level(CosimLogLevel.ERROR)
    d = tmp_path_factory.mktemp("osp")
    for f in ["OspSystemStructure.xml", "GannetPlant.fmu", "MracAutopilot.fmu", "PaperMission.ssp"]:
        shutil.copy(DIST / f, d / f)
    return d


@pytest.mark.parametrize("source", ["OspSystemStructure.xml", "PaperMission.ssp"])
def test_libcosim_runs_the_mission_on_the_rust_masters_schedule(source, osp_folder, rust):
    start = time.perf_counter()
    if source.endswith(".xml"):
        execution = CosimExecution.from_osp_config_file(str(osp_folder / source))
    else:
        # libcosim counts time in nanoseconds
        execution = CosimExecution.from_ssp_file(str(osp_folder / source), step_size=round(H * 1e9))
    assert execution.num_slaves() == 2
    times, complete, position = run(execution)
    seconds = time.perf_counter() - start
    rust_times, rust_complete, rust_position = rust
    # arrivals: the 7 way-point switches, then completion
    assert len(times) == len(rust_times) - 1, (times, rust_times)
    for a, b in zip(times + [complete], rust_times):
        assert abs(a - b) <= H + 1e-9, (times, rust_times)
    assert abs(complete - rust_complete) <= H + 1e-9
    gap = max(abs(a - b) for a, b in zip(position, rust_position))
    print(f"{source}: libcosim {complete} s in {seconds:.2f} s; final position differs by {gap:.2e} m")
    assert gap < 1e-4, (position, rust_position)
