#!/usr/bin/env bash
# Installs what the README's two commands need on a fresh machine that has
# only Rust, Python 3, gcc and git. Run by scripts/mission.sh and
# scripts/test.sh (and so by .ci/run); installs only what is missing.
#
#   bash scripts/setup.sh mission   # the tools that build the Linux x86-64 FMUs
#   bash scripts/setup.sh release   # those, and the cross toolchain of every platform
#   bash scripts/setup.sh test      # those, and everything the tests run
#
# What, and how long it usually takes on a 2-core machine:
#   Debian packages      libclang-dev (bindgen, for the fmi crate the master
#                        loads FMUs with)                            <1 min
#     release            rustc-web, cargo-web, rust-web-src (Rust 1.96 with
#                        the std source, for -Zbuild-std), gcc-mingw-w64-x86-64
#                        (the Windows linker), llvm (llvm-lipo)     1-2 min
#     test               libxml2-utils, binutils, valgrind, procps,
#                        debootstrap, wine, qemu-user-static,
#                        libc6-arm64-cross, libtbb12 (ecos), cmake,
#                        libxml2-dev (fmuCheck, fmusim)              1 min
#   .venv (PyPI)         ziglang (the linker for glibc 2.17, macOS, aarch64),
#                        cargo-zigbuild 0.24.1 (prebuilt) and fmpy; for the
#                        tests tests/requirements.txt                <1 / 2 min
#   ~/.cargo/bin         fmi-sim 0.7.0, for the tests (crates.io)  5-9 min
#   ~/.cache/gannet-mrac-fmu/windows
#                        fmi-sim 0.7.0 built for Windows (run under
#                        Wine by the tests)                          5 min
#   ~/.cache/gannet-mrac-fmu/bullseye
#                        a Debian 11 root (debootstrap; fmpy inside)
#                        for tests/test_old_linux.py                 1-2 min
#   ~/.cache/gannet-mrac-fmu/reference-fmus
#                        the Modelica Association's Reference FMUs,
#                        built with cmake (Debian) from ../shared/reference-fmus,
#                        or tests/reference-fmus/ where that is missing <1 min
#   ~/.cache/gannet-mrac-fmu/fmu-checkers
#                        the field's checkers, fmuCheck (FMU Compliance
#                        Checker) and fmusim 0.8, built from
#                        ../shared/fmu-checkers (cmake, cargo; fmusim's
#                        cargo target kept in target/ beside them); skipped,
#                        with a message, where that is missing.
#                        tests/test_checkers.py runs them: under 1 min
#                        more in pytest                              6-9 min / 0 s
# Debian packages need root: run as root, apt-get installs them; otherwise
# this script stops at once and prints the command to run.
set -euo pipefail
cd "$(dirname "$0")/.."

level=${1:-mission}
case "$level" in
  mission|release|test) ;;
  *) echo "usage: bash scripts/setup.sh [mission|release|test]" >&2; exit 2 ;;
esac
say() { echo "setup: $*" >&2; }
at_least() {  # at_least release: the level asked for includes it
  case "$1:$level" in
    release:release|release:test|test:test) return 0 ;;
    *) return 1 ;;
  esac
}

# --- Debian packages -------------------------------------------------------
debs=(libclang-dev)
# Debian's python3 makes venvs only with python3-venv (ensurepip)
python3 -c 'import ensurepip' 2>/dev/null || debs+=(python3-venv)
at_least release && debs+=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 llvm)
at_least test && debs+=(libxml2-utils binutils valgrind procps debootstrap wine wine64 qemu-user-static
                        libc6-arm64-cross libtbb12 cmake libxml2-dev)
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
  say "installing Debian packages: ${missing[*]} (apt-get, usually 1 min)"
  export DEBIAN_FRONTEND=noninteractive DEBCONF_NOWARNINGS=yes
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# --- Python tools in .venv ---------------------------------------------------
reqs=(scripts/requirements-build.txt)
at_least test && reqs+=(tests/requirements.txt)
stamp=.venv/.installed-$level
want=$(cat "${reqs[@]}" | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  say "installing Python tools into .venv: $(cat "${reqs[@]}" | grep -v '^#' | tr '\n' ' ')(pip, usually under 1 min)"
  [ -x .venv/bin/python ] || python3 -m venv .venv
  .venv/bin/pip install --quiet --upgrade pip
  for r in "${reqs[@]}"; do .venv/bin/pip install --quiet -r "$r"; done
  echo "$want" > "$stamp"
fi

# --- Rust tools from crates.io -------------------------------------------------
# the gate of scripts/test.sh needs rustfmt and clippy beside cargo
if at_least test && ! { cargo fmt --version && cargo clippy --version; } >/dev/null 2>&1; then
  say "installing rustfmt and clippy (rustup component add, usually under 1 min)"
  rustup component add rustfmt clippy
fi
install_crate() {  # name version minutes command-that-prints-its-version...
  local name=$1 version=$2 minutes=$3 have
  shift 3
  # fmi-sim prints its version to stderr and exits 1: read both, any status
  have=$("$@" 2>&1 || true)
  if ! grep -qF "$name $version" <<<"$have"; then
    say "installing $name $version from crates.io (cargo install, usually $minutes min)"
    cargo install "$name" --version "$version" --locked --quiet
  fi
}
if at_least test; then
  install_crate fmi-sim 0.7.0 5-9 fmi-sim --version
  # mutation testing of the model crates (scripts/mutants.sh); it answers
  # --version as `cargo mutants` only (`cargo-mutants --version` is refused)
  install_crate cargo-mutants 27.1.0 3 cargo mutants --version
  # fmi-sim for Windows, a third-party importer for the tests under Wine:
  # built like packaging builds the Windows target (packaging/src/build.rs),
  # std from source by Debian's Rust, linked by MinGW-w64; unoptimized
  # (--debug), a third of the build time, for runs of a few seconds (the
  # numbers are the FMUs': the same bits optimized or not)
  win=${GANNET_CACHE:-$HOME/.cache/gannet-mrac-fmu}/windows
  if [ ! -f "$win/bin/fmi-sim.exe" ]; then
    say "building fmi-sim 0.7.0 for Windows into $win (cargo install, usually 5 min)"
    triple=x86_64-win7-windows-gnu
    RUSTC=/usr/bin/rustc RUSTC_BOOTSTRAP=1 \
    CARGO_TARGET_X86_64_WIN7_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
    CC_x86_64_win7_windows_gnu=x86_64-w64-mingw32-gcc \
    BINDGEN_EXTRA_CLANG_ARGS_x86_64_win7_windows_gnu="-isystem $(x86_64-w64-mingw32-gcc -print-file-name=include)" \
      /usr/bin/cargo install fmi-sim --version 0.7.0 --locked --quiet --debug --target "$triple" \
        -Zbuild-std=std,panic_unwind --root "$win"
  fi
fi
# --- the Debian 11 root of the old-Linux test ---------------------------------
if at_least test; then
  python3 tests/old_linux/make_root.py
fi
# --- the Reference FMUs, the importer's test set --------------------------------
if at_least test; then
  ref=${GANNET_CACHE:-$HOME/.cache/gannet-mrac-fmu}/reference-fmus
  if [ ! -f "$ref/fmi3/StateSpace.fmu" ]; then
    src=../shared/reference-fmus
    if [ ! -x "$src/build.sh" ]; then
      src=$(mktemp -d)
      tar xzf tests/reference-fmus/reference-fmus-1258711.tar.gz -C "$src"
    fi
    say "building the Reference FMUs from $src into $ref (cmake, usually under 1 min)"
    bash "$src/build.sh" "$ref" >/dev/null
  fi
fi
# --- the field's checkers: fmuCheck and fmusim 0.8 (tests/test_checkers.py) -------
if at_least test; then
  chk=${GANNET_CACHE:-$HOME/.cache/gannet-mrac-fmu}/fmu-checkers
  src=../shared/fmu-checkers
  if [ ! -x "$chk/fmuCheck.linux64" ] || [ ! -x "$chk/fmusim" ]; then
    if [ -f "$src/build.sh" ]; then
      say "building fmuCheck and fmusim 0.8 from $src into $chk (cmake, cargo; usually 6-9 min)"
      CARGO_TARGET_DIR="$chk/target" bash "$src/build.sh" "$chk" >/dev/null
    else
      say "$src is missing: the field's checkers are not built (tests/test_checkers.py skips them by name)"
    fi
  fi
fi
exit 0
