#!/usr/bin/env bash
# Every test: pack the FMUs, run the Rust suite (the master's tests load the
# packed FMUs), then the FMUs in fmpy and the third-party validators.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/venv.sh
bash scripts/tools.sh
cargo run --release --locked -q -p packaging
cargo test --workspace --locked
.venv/bin/pytest -q tests "$@"
