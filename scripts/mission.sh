#!/usr/bin/env bash
# The paper mission end to end: build and pack both FMUs, run the master on
# missions/paper.toml, write results/paper/ (results.csv, summary.json and
# the SVG figures 5-8 of the paper). Extra arguments go to `gannet-master run`.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --release --locked -q -p packaging
cargo run --release --locked -q -p master -- run missions/paper.toml --out results/paper "$@"
