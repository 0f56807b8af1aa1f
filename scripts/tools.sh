#!/usr/bin/env bash
# Third-party tools the tests run that come from crates.io: fmi-sim (the
# rust-fmi project's simulator). Installed once into ~/.cargo/bin.
set -euo pipefail
if ! command -v fmi-sim >/dev/null 2>&1; then
  cargo install fmi-sim --version 0.7.0 --locked
fi
