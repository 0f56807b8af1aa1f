"""scripts/setup.sh installs only what is missing: run again, it installs
nothing and reaches no network. Each tool's "is it there" check is run with
every command that installs or downloads (apt-get, rustup, cargo install,
pip, debootstrap, curl, wget, git, cmake) replaced by a stub on PATH that
records its call and fails, and with the network closed to cargo and pip.

The first test runs the script in a copy of the checkout against tools that
answer as the real ones do (cargo-mutants refuses `cargo-mutants --version`
and answers `cargo mutants --version`; fmi-sim prints its version on stderr
and exits 1), so it runs anywhere; the second runs it on this machine's own
set-up, as scripts/test.sh leaves it."""

import hashlib
import importlib.util
import os
import shutil
import stat
import subprocess
import sys

import pytest
from helpers import ROOT

# every command of setup.sh that installs or downloads
NETWORK = ["apt-get", "rustup", "debootstrap", "chroot", "curl", "wget", "git", "cmake"]
OFFLINE = {
    "CARGO_NET_OFFLINE": "true",
    "PIP_NO_INDEX": "1",
    "PIP_INDEX_URL": "http://127.0.0.1:9/",
    "http_proxy": "http://127.0.0.1:9",
    "https_proxy": "http://127.0.0.1:9",
    "HTTP_PROXY": "http://127.0.0.1:9",
    "HTTPS_PROXY": "http://127.0.0.1:9",
}


def script(path, body):
    path.write_text("#!/bin/sh\n" + body)
    path.chmod(path.stat().st_mode | stat.S_IXUSR)


def stubs(bin_dir, log, names):
    """A stub for each name that records its arguments in `log` and fails."""
    bin_dir.mkdir(parents=True, exist_ok=True)
    for name in names:
        script(bin_dir / name, f'echo "{name} $*" >> "{log}"\nexit 1\n')


def cargo_wrapper(bin_dir, log, real_cargo):
    """`cargo`: `cargo install` recorded and refused, the rest to `real_cargo`."""
    script(
        bin_dir / "cargo",
        f'if [ "$1" = install ]; then echo "cargo $*" >> "{log}"; exit 1; fi\nexec "{real_cargo}" "$@"\n',
    )


def installs(out):
    return [line for line in out.splitlines() if line.startswith("setup: ")]


def run_setup(checkout, path, env):
    return subprocess.run(
        ["bash", str(checkout / "scripts" / "setup.sh"), "test"],
        env={**os.environ, **OFFLINE, **env, "PATH": path},
        capture_output=True,
        text=True,
        timeout=300,
    )


def fake_tools(bin_dir):
    """Installed tools that answer their version as the real ones do."""
    script(bin_dir / "dpkg-query", "echo 'install ok installed'\n")
    # cargo-mutants takes the cargo subcommand's name first, as cargo passes it
    script(
        bin_dir / "cargo-mutants",
        'if [ "$1" = mutants ] && [ "$2" = --version ]; then echo "cargo-mutants 27.1.0"; exit 0; fi\n'
        "echo \"error: unexpected argument '$1' found\" >&2\nexit 2\n",
    )
    script(bin_dir / "fmi-sim", 'echo "Error: fmi-sim 0.7.0" >&2\nexit 1\n')
    script(
        bin_dir / "real-cargo",
        'case "$1 $2" in\n'
        '  "fmt --version") echo "rustfmt 1.8.0" ;;\n'
        '  "clippy --version") echo "clippy 0.1.89" ;;\n'
        '  "mutants --version") exec cargo-mutants mutants --version ;;\n'
        "  *) exit 1 ;;\n"
        "esac\n",
    )


def test_a_second_set_up_installs_nothing_and_needs_no_network(tmp_path):
    checkout = tmp_path / "checkout"
    for f in [
        "scripts/setup.sh",
        "scripts/requirements-build.txt",
        "tests/requirements.txt",
        "tests/old_linux/make_root.py",
        "tests/reference-fmus/build.sh",
    ]:
        if (ROOT / f).exists():
            (checkout / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(ROOT / f, checkout / f)
    # the .venv of an earlier run: its python, and the stamp of what it holds
    venv = checkout / ".venv" / "bin"
    venv.mkdir(parents=True)
    (venv / "python").symlink_to(sys.executable)
    log = tmp_path / "calls.log"
    stubs(venv, log, ["pip"])
    reqs = b"".join((checkout / r).read_bytes() for r in ["scripts/requirements-build.txt", "tests/requirements.txt"])
    (checkout / ".venv" / ".installed-test").write_text(hashlib.sha256(reqs).hexdigest() + "\n")
    # the caches of an earlier run
    cache = tmp_path / "cache"
    for f in [
        "windows/bin/fmi-sim.exe",
        "reference-fmus/fmi3/StateSpace.fmu",
        "fmu-checkers/fmuCheck.linux64",
        "fmu-checkers/fmusim",
    ]:
        (cache / f).parent.mkdir(parents=True, exist_ok=True)
        (cache / f).write_bytes(b"")
        (cache / f).chmod(0o755)
    spec = importlib.util.spec_from_file_location("make_root", ROOT / "tests" / "old_linux" / "make_root.py")
    make_root = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make_root)
    old = tmp_path / "bullseye"
    old.mkdir()
    (old / ".gannet-recipe").write_text(make_root.RECIPE)
    bin_dir = tmp_path / "bin"
    stubs(bin_dir, log, NETWORK)
    fake_tools(bin_dir)
    cargo_wrapper(bin_dir, log, bin_dir / "real-cargo")
    (bin_dir / "python3").symlink_to(sys.executable)
    env = {"GANNET_CACHE": str(cache), "GANNET_OLD_LINUX_ROOT": str(old), "HOME": str(tmp_path)}
    r = run_setup(checkout, f"{bin_dir}:/usr/bin:/bin", env)
    calls = log.read_text() if log.exists() else ""
    assert r.returncode == 0 and not installs(r.stderr) and not calls, f"{r.stderr}\ncalls:\n{calls}"
    # and the check can fail: an older cargo-mutants is installed again
    script(bin_dir / "cargo-mutants", 'echo "cargo-mutants 25.0.0"\n')
    r = run_setup(checkout, f"{bin_dir}:/usr/bin:/bin", env)
    assert "setup: installing cargo-mutants 27.1.0" in r.stderr, r.stderr
    assert "cargo install cargo-mutants --version 27.1.0" in log.read_text()


def test_setup_again_on_this_machine_installs_nothing(tmp_path):
    if not (ROOT / ".venv" / ".installed-test").exists():
        pytest.skip("this checkout has not run `bash scripts/setup.sh test` (scripts/test.sh runs it first)")
    tmp = tmp_path
    log = tmp / "calls.log"
    stubs(tmp / "bin", log, NETWORK)
    cargo_wrapper(tmp / "bin", log, shutil.which("cargo"))
    r = run_setup(ROOT, f"{tmp / 'bin'}:{os.environ['PATH']}", {})
    calls = log.read_text() if log.exists() else ""
    assert r.returncode == 0 and not installs(r.stderr) and not calls, f"{r.stderr}\ncalls:\n{calls}"
