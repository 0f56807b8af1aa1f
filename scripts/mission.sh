#!/usr/bin/env bash
# The paper mission end to end: install the build tools if missing, build
# and pack the FMUs and the master (portable, glibc 2.17) into dist/, run
# dist/gannet-master on missions/paper.toml and write results/paper/
# (results.csv, summary.json, the SVG figures 5-8 of the paper).
# Extra arguments go to `gannet-master run`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh mission
if [ ! -d "${CARGO_TARGET_DIR:-target}/x86_64-unknown-linux-gnu/release" ]; then
  echo "mission: first build: cargo compiles about 200 crates for the packaging tool and for" >&2
  echo "mission: glibc 2.17 (FMUs and master); usually 5-7 min on 2 cores, seconds afterwards" >&2
fi
cargo run --release --locked -q -p packaging >/dev/null
echo "mission: packed dist/ ($(ls dist/*.fmu | wc -l) FMUs, gannet-master, system files); running the paper mission" >&2
dist/gannet-master run missions/paper.toml --out results/paper "$@"
