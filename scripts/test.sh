#!/usr/bin/env bash
# Every test: install the tools if missing, check the formatting and the
# lints (rustfmt, clippy, ruff: a failure comes before any build), pack dist/ for every platform
# (Linux, Windows, macOS), run the Rust suite (the master's and packaging's
# tests read the packed files), then the FMUs in fmpy, the third-party
# masters and validators, on an old Linux (Debian 11, glibc 2.31) made with
# debootstrap, the Windows binaries under Wine and the aarch64 ones under
# qemu-user. Each phase says what it does and how long it usually takes on
# a 2-core machine (first run / later runs). Extra arguments go to pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
phase() { echo "test: $*" >&2; }
bash scripts/setup.sh test
phase "the gate: cargo fmt --check, ruff (seconds), cargo clippy -D warnings (usually 8 min the first time, seconds later)"
cargo fmt --all -- --check
.venv/bin/ruff check .
.venv/bin/ruff format --check .
cargo clippy --workspace --all-targets --locked -q -- -D warnings
# no library or binary function over 80 lines of code (clippy.toml); tests may be longer
cargo clippy --workspace --lib --bins --locked -q -- -D warnings -W clippy::too_many_lines
phase "packing dist/ for every platform: 5 targets, 18 libraries, 3 masters (usually 18 min the first time after mission.sh, 15 s later)"
cargo run --release --locked -q -p packaging >/dev/null
phase "cargo test --workspace (usually 6 min the first time, building the tests; 3 min later)"
cargo test --workspace --locked
phase "mutation testing of the model crates on the last commit's changes (scripts/mutants.sh; seconds when it touches none, about 5 s a mutant)"
bash scripts/mutants.sh
phase "every importer on dist/cross-check: fmpy, gannet-master, fmi-sim, libcosim, ecos (usually 6 s)"
# tests/test_cross_check.py checks the tree
.venv/bin/python scripts/cross_check.py --results >/dev/null
phase "pytest: each test file named as it starts, the slow ones with their usual time (usually 5-7 min; 10 min the first time)"
.venv/bin/pytest tests --durations=15 "$@"
