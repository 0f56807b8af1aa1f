#!/usr/bin/env bash
# Installs what the README's two commands need on a fresh machine that has
# only Rust, Python 3, gcc and git. Run by scripts/mission.sh and
# scripts/test.sh (and so by .ci/run); installs only what is missing.
#
#   bash scripts/setup.sh mission   # the tools that build the portable FMUs
#   bash scripts/setup.sh test      # those, and everything the tests run
#
# What, and how long it usually takes on a 2-core machine:
#   Debian packages      libclang-dev (bindgen, for the fmi crate the master
#                        loads FMUs with); for the tests also libxml2-utils,
#                        binutils, valgrind, procps, debootstrap     1-2 min
#   .venv (PyPI)         ziglang (the linker for glibc 2.17); for the tests
#                        tests/requirements.txt (fmpy, pytest, ...)  <1 / 2 min
#   ~/.cargo/bin         cargo-zigbuild 0.24.1 (crates.io)           2-3 min
#                        fmi-sim 0.7.0, for the tests               5 min
# Debian packages need root: run as root, apt-get installs them; otherwise
# this script stops at once and prints the command to run.
set -euo pipefail
cd "$(dirname "$0")/.."

level=${1:-mission}
case "$level" in
  mission|test) ;;
  *) echo "usage: bash scripts/setup.sh [mission|test]" >&2; exit 2 ;;
esac
say() { echo "setup: $*" >&2; }

# --- Debian packages -------------------------------------------------------
debs=(libclang-dev)
if [ "$level" = test ]; then
  debs+=(libxml2-utils binutils valgrind procps debootstrap)
fi
missing=()
for p in "${debs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    say "missing Debian packages: ${missing[*]}"
    say "install them, then run this again:"
    echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
  say "installing Debian packages: ${missing[*]} (apt-get, usually 1-2 min)"
  export DEBIAN_FRONTEND=noninteractive DEBCONF_NOWARNINGS=yes
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# --- Python tools in .venv ---------------------------------------------------
reqs=(scripts/requirements-build.txt)
[ "$level" = test ] && reqs+=(tests/requirements.txt)
stamp=.venv/.installed-$level
want=$(cat "${reqs[@]}" | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  say "installing Python tools into .venv: $(cat "${reqs[@]}" | grep -v '^#' | tr '\n' ' ')(pip, usually 1-2 min)"
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
  for r in "${reqs[@]}"; do .venv/bin/pip install --quiet -r "$r"; done
  echo "$want" > "$stamp"
fi

# --- Rust tools from crates.io -------------------------------------------------
install_crate() {  # name version minutes
  # fmi-sim prints its version to stderr and exits 1: read both, any status
  local have
  have=$("$1" --version 2>&1 || true)
  if ! grep -q "$2" <<<"$have"; then
    say "installing $1 $2 from crates.io (cargo install, usually $3 min)"
    cargo install "$1" --version "$2" --locked --quiet
  fi
}
install_crate cargo-zigbuild 0.24.1 2-3
[ "$level" = test ] && install_crate fmi-sim 0.7.0 5
exit 0
