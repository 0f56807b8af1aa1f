#!/usr/bin/env bash
# Every test: the Rust suite, then the FMUs packed and checked in fmpy and
# the third-party validators.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/venv.sh
cargo test --workspace --locked
cargo run --release --locked -q -p packaging
.venv/bin/pytest -q tests "$@"
