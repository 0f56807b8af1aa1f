"""Ctrl-C during a campaign, then --resume, gives the uninterrupted campaign
byte for byte (docs/campaigns.md): a run that Ctrl-C cuts short is never a
row (nor kept by --resume), the message counts the rows on disk, the exit
status is 130 and no summary is written. Ctrl-C comes through a
pseudo-terminal (the terminal turns it into SIGINT for its foreground
process; the progress bar is drawn) and as a plain SIGINT without one (the
progress lines), at several points, on one worker and on two."""

import os
import pty
import re
import signal
import subprocess
import threading
import time

import pytest
from helpers import ROOT, master_binary

RUNS = 60


@pytest.fixture(scope="module")
def master():
    return master_binary()


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    """The paper mission over 30 drawn vehicles, with and without
    adaptation: 60 whole missions, a second or two in all."""
    path = tmp_path_factory.mktemp("campaign") / "interrupt.toml"
    path.write_text(
        f'[campaign]\nsystem = "{ROOT / "missions" / "paper.toml"}"\ndraws = 30\nseed = 41\n\n'
        '[[vary]]\nname = "mass_scale"\ntargets = ["plant.m_x", "plant.m_z", "plant.m_N"]\n'
        "uniform = [0.5, 1.5]\nscale = true\n\n"
        '[[vary]]\nname = "gamma_scale"\ntargets = ["autopilot.Gamma_X", "autopilot.Gamma_Z", "autopilot.Gamma_N"]\n'
        "values = [1.0, 0.0]\nscale = true\n"
    )
    return path


def args(master, campaign, out, workers, *extra):
    return [str(master), "campaign", str(campaign), "--no-plots", "--out", str(out), "--workers", str(workers), *extra]


@pytest.fixture(scope="module")
def whole(master, campaign, tmp_path_factory):
    out = tmp_path_factory.mktemp("whole")
    r = subprocess.run(args(master, campaign, out, 2), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    return out


def rows_on_disk(out):
    csv = out / "runs.csv"
    return csv.read_bytes().count(b"\n") - 1 if csv.exists() else -1


def wait_for_rows(out, at, still_running):
    deadline = time.monotonic() + 300
    while rows_on_disk(out) < at:
        assert still_running() and time.monotonic() < deadline, f"{rows_on_disk(out)} rows, waiting for {at}"
        time.sleep(0.005)


def interrupt_on_a_terminal(command, out, at):
    """Run `command` on a pseudo-terminal, type Ctrl-C once `at` rows are
    on disk; its exit status and what the terminal showed."""
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(command[0], command)
    shown = bytearray()

    def read():
        while True:
            try:
                chunk = os.read(fd, 4096)
            except OSError:  # EIO: the process has gone
                return
            if not chunk:
                return
            shown.extend(chunk)

    reader = threading.Thread(target=read)
    reader.start()
    wait_for_rows(out, at, lambda: os.waitpid(pid, os.WNOHANG) == (0, 0))
    os.write(fd, b"\x03")
    _, status = os.waitpid(pid, 0)
    reader.join(timeout=10)
    os.close(fd)
    return os.waitstatus_to_exitcode(status), shown.decode(errors="replace").replace("\r", "")


def interrupt_with_a_signal(command, out, at):
    """Run `command` with pipes (no terminal), send SIGINT once `at` rows
    are on disk; its exit status and its stderr."""
    p = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_for_rows(out, at, lambda: p.poll() is None)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    return p.returncode, err


@pytest.mark.parametrize(
    "how,workers,at",
    [
        ("terminal", 1, 0),
        ("terminal", 2, 4),
        ("terminal", 1, 10),
        ("signal", 2, 0),
        ("signal", 1, 4),
        ("signal", 2, 10),
    ],
)
def test_ctrl_c_then_resume_gives_the_uninterrupted_campaign(master, campaign, whole, tmp_path, how, workers, at):
    out = tmp_path / "cut"
    interrupt = interrupt_on_a_terminal if how == "terminal" else interrupt_with_a_signal
    code, shown = interrupt(args(master, campaign, out, workers), out, at)
    assert code == 130, f"Ctrl-C exits with 130: {code}\n{shown}"
    kept = rows_on_disk(out)
    assert at <= kept < RUNS, f"{kept} rows after Ctrl-C at {at}"
    table = (out / "runs.csv").read_text()
    assert "interrupted" not in table, "a run cut short is no row"
    assert table.encode() == (whole / "runs.csv").read_bytes()[: len(table.encode())], "the rows are the campaign's"
    message = f"interrupted (Ctrl-C): {kept} of the {RUNS} rows are in {out / 'runs.csv'}; --resume runs the other"
    assert f"{message} {RUNS - kept}\n" in shown, shown
    assert not (out / "summary.json").exists(), "no summary of an interrupted campaign"
    again = args(master, campaign, out, 3 - workers, "--resume")
    r = subprocess.run(again, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    if kept:
        assert f"{kept} runs kept" in r.stdout, r.stdout
    assert re.search(rf"^{RUNS - kept} runs on {3 - workers} worker", r.stdout, re.M), r.stdout
    assert (out / "runs.csv").read_bytes() == (whole / "runs.csv").read_bytes()
    assert (out / "summary.json").read_bytes() == (whole / "summary.json").read_bytes()
    print(f"{how}, {workers} worker(s): Ctrl-C with {kept} of {RUNS} rows on disk; resumed to the uninterrupted table")
