"""The paper mission in three masters, side by side in one run: libcosim
(the Open Simulation Platform's engine, from dist/OspSystemStructure.xml),
fmpy's FMU2Slave loop (tests/fmpy_master.py) and the Rust master
(dist/gannet-master). The ways run in turn, --repeats times; medians.
Each timing starts before the FMUs are loaded and ends when the mission is
complete (48 383 steps of 0.01 s), every way on the FMI 2.0 archives of
dist/:

  libcosim, simulate_until    load, then simulate_until(483.83 s): the engine
                              alone, no observer, no stop check (the end step
                              is known from the Rust master's run)
  libcosim, ... one core      the same, the process pinned to one core
                              (os.sched_setaffinity) while libcosim runs:
                              its fixedStep algorithm hands each step to a
                              worker thread, and across two cores that
                              handoff costs more than the FMUs' work
  libcosim, stepped           load, then step(1) from Python with a
                              last-value observer, stopping on
                              mission_complete, as a user stops a run
  fmpy loop                   load, then get/set/doStep from Python, stopping
                              on mission_complete
  gannet-master run           the process: load, run, stop on
                              mission_complete, write results.csv (28 columns)
                              and summary.json (--no-plots)

    bash scripts/setup.sh test && cargo run --release -p packaging
    .venv/bin/python scripts/bench_masters.py [--repeats 5]
"""

import argparse
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
DIST = ROOT / "dist"
sys.path.insert(0, str(ROOT / "tests"))
import fmpy_master  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402

H_NS = 10_000_000  # 0.01 s in libcosim's nanoseconds


def rust(out):
    start = time.perf_counter()
    r = subprocess.run(
        [str(DIST / "gannet-master"), "run", "--no-plots", "--out", str(out), str(DIST / "paper.toml")],
        check=True,
        capture_output=True,
        text=True,
    )
    seconds = time.perf_counter() - start
    steps = int(r.stdout.split("(")[1].split(" steps")[0])
    return seconds, steps


def libcosim_until(folder, steps):
    start = time.perf_counter()
    execution = CosimExecution.from_osp_config_file(str(folder / "OspSystemStructure.xml"))
    assert execution.simulate_until(steps * H_NS)
    return time.perf_counter() - start


def one_core(run, *args):
    """`run` with this process (and the threads it starts) on one core."""
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})
    try:
        return run(*args)
    finally:
        os.sched_setaffinity(0, cores)


def libcosim_stepped(folder):
    start = time.perf_counter()
    execution = CosimExecution.from_osp_config_file(str(folder / "OspSystemStructure.xml"))
    ap = {s.name.decode(): s.index for s in execution.slave_infos()}["autopilot"]
    done = next(v.reference for v in execution.slave_variables(ap) if v.name.decode() == "mission_complete")
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    k = 0
    while not observer.last_boolean_values(ap, [done])[0]:
        execution.step(1)
        k += 1
    return time.perf_counter() - start, k


def fmpy_loop():
    start = time.perf_counter()
    done, t = fmpy_master.run(str(DIST / "GannetPlant.fmu"), str(DIST / "MracAutopilot.fmu"))
    assert done
    return time.perf_counter() - start, round(t / 0.01)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument(
        "--json",
        action="store_true",
        help="print the medians (seconds) as JSON only, for `gannet-master bench --others`",
    )
    args = p.parse_args()
    log_output_level(CosimLogLevel.ERROR)
    work = pathlib.Path(tempfile.mkdtemp(prefix="bench-masters-"))
    models = ["GannetPlant", "MracAutopilot"]
    for f in ["OspSystemStructure.xml"] + [f"{m}{end}" for end in (".fmu", "_OspModelDescription.xml") for m in models]:
        shutil.copy(DIST / f, work / f)
    times = {
        "libcosim, simulate_until": [],
        "libcosim, simulate_until, one core": [],
        "libcosim, stepped": [],
        "libcosim, stepped, one core": [],
        "fmpy loop": [],
        "gannet-master run": [],
    }
    steps = None
    for i in range(args.repeats):
        seconds, steps = rust(work / f"rust{i}")
        times["gannet-master run"].append(seconds)
        times["libcosim, simulate_until"].append(libcosim_until(work, steps))
        times["libcosim, simulate_until, one core"].append(one_core(libcosim_until, work, steps))
        for name, run in [
            ("libcosim, stepped", libcosim_stepped),
            ("libcosim, stepped, one core", lambda w: one_core(libcosim_stepped, w)),
        ]:
            seconds, k = run(work)
            assert k == steps, (k, steps)
            times[name].append(seconds)
        seconds, k = fmpy_loop()
        assert k == steps, (k, steps)
        times["fmpy loop"].append(seconds)
    if args.json:
        import json

        print(json.dumps({name: statistics.median(ts) for name, ts in times.items()}))
        shutil.rmtree(work, ignore_errors=True)
        return
    base = statistics.median(times["gannet-master run"])
    print(f"paper mission, {steps} steps, medians of {args.repeats} repeats ({time.strftime('%Y-%m-%d')})")
    print("| master | seconds (median) | min–max | µs per step | × gannet-master |")
    print("|---|---|---|---|---|")
    for name, ts in times.items():
        m = statistics.median(ts)
        print(f"| {name} | {m:.3f} | {min(ts):.3f}–{max(ts):.3f} | {m / steps * 1e6:.1f} | {m / base:.1f} |")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
