"""The field's own checkers on our archives, built by scripts/setup.sh test
from ../shared/fmu-checkers into the cache: the FMU Compliance Checker
(fmuCheck, FMI 1.0 and 2.0) and the Modelica Association's fmusim 0.8
(FMI 2.0 and 3.0).

- fmuCheck finds 0 warnings and 0 errors in every FMI 2.0 archive, in
  Co-Simulation and, for the plant, Model Exchange, run on the archive's
  LS-REF stimuli (its result within the cross-check's band);
- `fmusim validate` is clean on every archive;
- `fmusim simulate` runs every archive in Co-Simulation on its LS-REF
  stimuli and gives the archive's reference results (made by our master);
  the FMI 2.0 plant in Model Exchange with CVode matches its Co-Simulation
  run (FMI 3.0 Model Exchange: a named skip, fmusim 0.8 cannot run it);
- `gannet-master validate` passes every good archive (the Reference FMUs,
  ours) and refuses every broken copy (tests/broken_fmus.py) that fmpy or
  fmusim refuses, and every other one too: each breaks a rule issue 38
  lists. Until branch `validate` is merged these fail, saying so.

Where ../shared/fmu-checkers is missing, setup.sh builds no checker and
these tests skip, each naming the checker and why."""

import functools
import os
import pathlib
import re
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from broken_fmus import CASES, broken_copy
from conftest import CACHE, DIST, MODELS, REFERENCE, require
from fmpy.cross_check import validate_result
from fmpy.validation import validate_fmu
from helpers import ROOT

CHECKERS = pathlib.Path(os.environ.get("GANNET_CHECKERS", CACHE / "fmu-checkers"))
SHARED = ROOT.parent / "shared" / "fmu-checkers"
ARCHIVES = [f"{m}{s}" for m in MODELS for s in ["", "-fmi3"]]
LS_REF = "extra/org.fmi-standard.fmi-ls-ref"
FMUSIM_FMI3_ME = (
    "fmusim 0.8's FMI 3.0 Model Exchange fails right after fmi3InstantiateModelExchange "
    '("error: FMI call failed"), on the Reference FMUs\' own BouncingBall too, with CVode and with Euler: '
    "a limit of fmusim 0.8 (or of the SUNDIALS 7.1 it is built with here), not of the FMU"
)


def checker(name):
    """The built checker `name`; a named skip where ../shared/fmu-checkers
    is missing (setup.sh then builds none), a failure where it is there."""
    path = CHECKERS / name
    if path.exists():
        return path
    if not (SHARED / "build.sh").exists():
        pytest.skip(f"{name}: {SHARED} is missing, so scripts/setup.sh built none of the field's checkers")
    pytest.fail(f"{path} is missing: `bash scripts/setup.sh test` builds it from {SHARED}")


def run(*cmd, timeout=600):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=timeout)


ANSI = re.compile(r"\x1b\[[0-9;]*m")


def fmusim(*args, timeout=600):
    return run(checker("fmusim"), *args, timeout=timeout)


def fmusim_errors(r):
    """fmusim's problems: its `error:` lines but the closing "Validation
    failed", and its exit status. Its `validate` exits 0 when only the
    schema check or the archive's paths found problems (0.8 counts the
    rules' problems alone in its exit status), so a clean run is exit 0 and
    no such line."""
    lines = [ANSI.sub("", line) for line in r.stderr.splitlines()]
    errors = [line for line in lines if line.startswith("error") and line != "error: Validation failed"]
    return errors if errors or r.returncode == 0 else [f"exit {r.returncode}"]


def experiment(archive, folder):
    """The archive's LS-REF experiment, its files unpacked into `folder`:
    (start, stop, step, tolerance, stimuli path, references path)."""
    with zipfile.ZipFile(archive) as z:
        z.extractall(folder, [n for n in z.namelist() if n.startswith(LS_REF + "/")])
    root = ET.parse(folder / LS_REF / "fmi-ls-manifest.xml").getroot()
    (e,) = root.findall("Experiment")
    times = [float(e.get(a)) for a in ("startTime", "stopTime", "stepSize", "tolerance")]
    return (
        *times,
        folder / LS_REF / e.find("Stimuli").get("source"),
        folder / LS_REF / e.find("References").get("source"),
    )


def read_csv(path):
    """A CSV as a structured array; fmusim writes Booleans as true/false."""
    lines = path.read_text().replace("true", "1").replace("false", "0").splitlines()
    return np.genfromtxt(lines, delimiter=",", names=True, deletechars="")


# ---- fmuCheck ---------------------------------------------------------------

SUMMARY = re.compile(
    r"FMU reported:\s+(\d+) warning\(s\) and error\(s\)\s+Checker reported:\s+(\d+) Warning\(s\)\s+(\d+) Error\(s\)"
)


# only the plant carries Model Exchange (test_validators.py checks that)
@pytest.mark.parametrize("model,kind", [(m, "cs") for m in MODELS] + [("GannetPlant", "me")])
def test_fmucheck_reports_no_warning_and_no_error(model, kind, tmp_path):
    """fmuCheck at log level 3 (warnings) on the archive's LS-REF
    experiment: it checks the model description, loads the binary,
    simulates (CS at the experiment's step; ME with forward Euler at 1 ms)
    on the stimuli, and sums up what it and the FMU reported. Its result
    stays in the FMI cross-check's band around our reference, but no
    closer: fmuCheck keeps time as a running sum of its step (9.99999999999998
    s after 100 steps of 0.1 s), so a step in an input at 10 s reaches the
    FMU one communication step late (docs/interop.md)."""
    fmu = require(DIST / f"{model}.fmu")
    start, stop, step, _, stimuli, references = experiment(fmu, tmp_path)
    log, out = tmp_path / "check.log", tmp_path / "out.csv"
    h = step if kind == "cs" else 1e-3
    points = round((stop - start) / step)
    args = ["-l", "3", "-k", kind, "-e", log, "-o", out, "-t", tmp_path, "-i", stimuli]
    args += ["-s", repr(stop), "-h", repr(h), "-n", "0" if kind == "cs" else str(points)]
    r = run(checker("fmuCheck.linux64"), *args, fmu)
    text = log.read_text()
    assert r.returncode == 0, r.stdout + r.stderr + text
    summary = SUMMARY.search(text)
    assert summary, text
    assert summary.groups() == ("0", "0", "0"), text
    reference = read_csv(references)
    result = read_csv(out)[list(reference.dtype.names)]
    assert len(result) == points + 1, len(result)
    assert validate_result(result, reference, start, stop) is None


# ---- fmusim validate ----------------------------------------------------------


@pytest.mark.parametrize("archive", ARCHIVES)
def test_fmusim_validate_is_clean(archive):
    r = fmusim("validate", require(DIST / f"{archive}.fmu"))
    assert r.returncode == 0 and fmusim_errors(r) == [], r.stderr
    assert "Validating model description" in r.stderr, r.stderr


# ---- fmusim simulate -----------------------------------------------------------


def fmusim_run(archive, kind, tmp_path, *extra):
    """fmusim on the archive's LS-REF experiment (its stimuli, start, stop
    and step), recording the reference's variables: (result, reference)."""
    start, stop, step, _, stimuli, references = experiment(archive, tmp_path)
    reference = read_csv(references)
    names = list(reference.dtype.names[1:])
    out = tmp_path / f"fmusim-{kind}.csv"
    args = ["simulate", "--interface-type", kind, "--input-file", stimuli, "--output-file", out]
    args += ["--start-time", repr(start), "--stop-time", repr(stop), "--output-interval", repr(step)]
    args += [a for n in names for a in ("--output-variable", n)]
    r = fmusim(*args, *extra, archive, timeout=900)
    assert r.returncode == 0 and fmusim_errors(r) == [], r.stderr[-3000:]
    return read_csv(out), reference


def at_times(result, times, name):
    """`name` at each of `times`: the last row of that time (after an event,
    where a Model Exchange run records a time twice), a time matching to 1e-9
    s (fmusim writes t_0 + k h, e.g. 0.30000000000000004)."""
    index = np.searchsorted(result["time"], times + 1e-9, side="right") - 1
    assert np.allclose(result["time"][index], times, rtol=0, atol=1e-9), "a time the result does not hold"
    return result[name][index]


@pytest.mark.parametrize("archive", ARCHIVES)
def test_fmusim_co_simulation_gives_our_reference_results(archive, tmp_path):
    """fmusim steps the archive on its stimuli as our master did when it
    wrote the reference: the same FMU, the same inputs at the same
    communication points. Only the step sizes differ, in the last bit:
    fmusim passes h_k = t_{k+1} - t_k with t_k = t_0 + k h (0.09999999999999998
    for k = 3), the master h itself. The plant's RK4 and the navigation's
    filter carry that ulp on; measured, 1.9e-12 of the range at most
    (GannetNavigation's y; 1e-14 for the plant). 1e-10 is 50 times that,
    and far below an input applied one step late (3e-2 of the range for the
    plant: fmi-sim 0.7's FMI 2.0 run, docs/interop.md)."""
    result, reference = fmusim_run(require(DIST / f"{archive}.fmu"), "cs", tmp_path)
    assert len(result) == len(reference), (len(result), len(reference))
    worst = {}
    for n in reference.dtype.names[1:]:
        scale = max(np.ptp(reference[n]), np.max(np.abs(reference[n])), 1e-300)
        worst[n] = float(np.max(np.abs(at_times(result, reference["time"], n) - reference[n])) / scale)
    name = max(worst, key=worst.get)
    print(f"{archive}: fmusim CS and the reference differ by {worst[name]:.1e} of the range at most ({name})")
    assert worst[name] <= 1e-10, (name, worst[name])
    assert all(np.ptp(reference[n]) > 0 for n in reference.dtype.names[1:]), "every reference signal moves"


@pytest.fixture(scope="session")
def fmusim_fmi3_me_works(tmp_path_factory):
    """Whether fmusim runs an FMI 3.0 Model Exchange FMU at all: the
    Reference FMUs' BouncingBall, which it was written for."""
    bouncing = REFERENCE / "fmi3" / "BouncingBall.fmu"
    if not bouncing.exists():
        pytest.fail(f"{bouncing} is missing: `bash scripts/setup.sh test` builds the Reference FMUs")
    out = tmp_path_factory.mktemp("bb") / "bb.csv"
    r = fmusim("simulate", "--interface-type", "me", "--output-file", out, bouncing)
    return r.returncode == 0 and fmusim_errors(r) == []


@pytest.mark.parametrize("archive", ["GannetPlant", "GannetPlant-fmi3"])
def test_fmusim_model_exchange_with_cvode_matches_the_co_simulation_run(archive, tmp_path, request):
    """The plant's equations integrated by CVode (BDF, rtol 1e-10 and
    atol = 1e-10 * nominal: fmusim's rule) against the plant's own RK4 in
    Co-Simulation, both in fmusim on the same stimuli. The gap is CVode's
    tolerance, not RK4's error: fmpy's CVode lands 4.1e-8 from the CS run
    at rtol 1e-10 and 1.8e-4 at 1e-6 (docs/interop.md), and fmusim's
    measures 4.1e-8 of the range at most (v). 1e-6 of each signal's range,
    what tests/test_ls_ref.py allows fmpy's and the master's ME replays, is
    25 times that, and far below an input applied one step late (3e-2:
    fmi-sim 0.7's FMI 2.0 run, docs/interop.md)."""
    if archive.endswith("-fmi3") and not request.getfixturevalue("fmusim_fmi3_me_works"):
        pytest.skip(FMUSIM_FMI3_ME)
    fmu = require(DIST / f"{archive}.fmu")
    cs, reference = fmusim_run(fmu, "cs", tmp_path / "cs")
    me, _ = fmusim_run(fmu, "me", tmp_path / "me", "--solver", "cvode", "--tolerance", "1e-10")
    worst = {}
    for n in reference.dtype.names[1:]:
        a, b = at_times(me, reference["time"], n), at_times(cs, reference["time"], n)
        worst[n] = float(np.max(np.abs(a - b)) / np.ptp(b))
    name = max(worst, key=worst.get)
    print(f"{archive}: fmusim ME (CVode 1e-10) and CS differ by {worst[name]:.1e} of the range at most ({name})")
    assert worst[name] <= 1e-6, (name, worst[name])
    assert np.ptp(me["x"]) > 1.0, "the vehicle moves"


def test_the_fmi3_model_exchange_skip_names_a_limit_of_fmusim(fmusim_fmi3_me_works, tmp_path):
    """The skip above is fmusim's limit, not ours: on the Reference FMUs'
    FMI 3.0 BouncingBall it fails the same way, and its FMI 2.0 twin runs."""
    if fmusim_fmi3_me_works:
        pytest.fail("fmusim now runs FMI 3.0 Model Exchange: drop FMUSIM_FMI3_ME and its skip")
    r = fmusim("simulate", "--interface-type", "me", REFERENCE / "fmi3" / "BouncingBall.fmu")
    assert "FMI call failed" in ANSI.sub("", r.stderr), r.stderr
    r = fmusim(
        "simulate",
        "--interface-type",
        "me",
        "--output-file",
        tmp_path / "bb.csv",
        REFERENCE / "fmi2" / "BouncingBall.fmu",
    )
    assert r.returncode == 0, r.stderr


# ---- gannet-master validate beside fmpy and fmusim --------------------------------


def master_validate(fmu):
    """`gannet-master validate FMU` (the CLI of branch `validate`): exit 0
    when clean; exit 1 with one line per problem (`modelDescription.xml:L:C:
    ...` or the binary's path), then `N problem(s)`."""
    master = require(DIST / "gannet-master")
    r = run(master, "validate", fmu, timeout=120)
    if r.returncode == 2 and "validate" in r.stderr and "unrecognized subcommand" in r.stderr:
        pytest.fail(
            f"{master} has no `validate` command: branch `validate` adds it (issue 38, item 5); "
            "these tests run once it is merged and dist/ packed again"
        )
    return r


def reference_archives():
    return sorted(REFERENCE.glob("fmi[23]/*.fmu"))


@functools.cache
def verdicts(fmu):
    """(fmpy's problems, fmusim's error lines) for an archive."""
    return tuple(validate_fmu(str(fmu))), tuple(fmusim_errors(fmusim("validate", fmu)))


@pytest.mark.parametrize("group", ["reference", "ours"])
def test_master_validate_passes_every_good_archive(group):
    archives = reference_archives() if group == "reference" else [require(DIST / f"{a}.fmu") for a in ARCHIVES]
    assert len(archives) >= 10, archives
    for fmu in archives:
        r = master_validate(fmu)
        assert r.returncode == 0, f"{fmu}: {r.stdout}{r.stderr}"


BASES = [
    "fmi2/BouncingBall",
    "fmi3/BouncingBall",
    "fmi2/Feedthrough",
    "fmi3/Feedthrough",
    "GannetPlant",
    "GannetPlant-fmi3",
]


def applies(base, case):
    """Whether a case has something to break in its base."""
    if case == "duplicate value reference":
        return "fmi3" in base  # FMI 2.0 lets variables of one type share one (aliases)
    if "Feedthrough" in base:
        return case not in ("derivative of nothing", "undeclared displayUnit")  # no state, no unit
    return True


BROKEN = [(b, c) for b in BASES for c in CASES if applies(b, c)]


def base_archive(base):
    return require(REFERENCE / f"{base}.fmu") if "/" in base else require(DIST / f"{base}.fmu")


@pytest.fixture(scope="module")
def broken_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("broken")


def broken(base, case, folder):
    out = folder / f"{base.replace('/', '-')}-{list(CASES).index(case)}.fmu"
    if not out.exists():
        assert broken_copy(base_archive(base), case, out) is not None, f"{case} does not apply to {base}"
    return out


def problem_lines(r):
    """The master's problem lines, checked against its interface."""
    lines = r.stdout.splitlines() + r.stderr.splitlines()
    problems = [line for line in lines if re.match(r"(modelDescription\.xml:\d+:\d+: |binaries/)", line)]
    count = re.search(r"(\d+) problems?", lines[-1] if lines else "")
    assert count and int(count.group(1)) == len(problems) > 0, lines
    return problems


@pytest.mark.parametrize("base", BASES)
def test_master_validate_refuses_what_fmpy_or_fmusim_refuses(base, broken_dir):
    """Of one archive's broken copies, those that fmpy or fmusim refuses
    (fmpy: a problem listed; fmusim: an `error:` line or exit 1), ours
    refuses too, each with its problem lines and their count."""
    theirs, ours = set(), set()
    for case in [c for b, c in BROKEN if b == base]:
        fmu = broken(base, case, broken_dir)
        fmpy_problems, fmusim_problems = verdicts(fmu)
        r = master_validate(fmu)
        print(f"{base}, {case}: fmpy {len(fmpy_problems)}, fmusim {len(fmusim_problems)}, ours exit {r.returncode}")
        if fmpy_problems or fmusim_problems:
            theirs.add(case)
        if r.returncode == 1 and problem_lines(r):
            ours.add(case)
    assert len(theirs) >= 10, theirs
    assert theirs - ours == set(), f"refused by fmpy or fmusim, not by gannet-master: {sorted(theirs - ours)}"


@pytest.mark.parametrize("base,case", BROKEN)
def test_master_validate_refuses_every_rule_issue_38_lists(base, case, broken_dir):
    """Every case breaks a rule that issue 38 asks `validate` to check, also
    those that neither fmpy nor fmusim 0.8 checks (a `../` in modelIdentifier,
    start above max, min above max, a nominal not above 0, an output listed
    twice)."""
    r = master_validate(broken(base, case, broken_dir))
    assert r.returncode == 1, r.stdout + r.stderr
    assert problem_lines(r)
