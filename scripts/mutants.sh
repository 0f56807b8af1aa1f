#!/usr/bin/env bash
# Mutation testing of the model crates on what a change touches: every
# mutant cargo-mutants makes in the lines the diff changed, in
# fmu-plant, fmu-autopilot and fmu-thrusters, must make that crate's tests
# fail (docs/reliability.md, "Mutation testing", lists the ones that cannot
# change a result). scripts/test.sh runs it on the last commit.
#
#   bash scripts/mutants.sh [BASE]     # default BASE: HEAD~1
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-HEAD~1}
crates=(fmu-plant fmu-autopilot fmu-thrusters)
if ! git rev-parse --verify -q "$base" >/dev/null; then
  echo "mutants: no $base to compare with (a shallow clone?): nothing to test" >&2
  exit 0
fi
diff=$(mktemp)
trap 'rm -f "$diff"' EXIT
git diff "$base" -- "${crates[@]/%//src}" >"$diff"
if [ ! -s "$diff" ]; then
  echo "mutants: the change touches no model crate's source since $base" >&2
  exit 0
fi
args=()
for c in "${crates[@]}"; do args+=(-p "$c"); done
# timeouts count as caught: a mutant that makes a loop endless is found
cargo mutants "${args[@]}" --in-diff "$diff" --profile mutants -j 2 --timeout 120 --no-shuffle -o target/mutants
