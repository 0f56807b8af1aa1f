//! Building the shared libraries and the master binary that go into `dist/`.
//!
//! The default build is portable: `cargo zigbuild` links against glibc 2.17
//! through zig (the `ziglang` wheel in the project's `.venv`), with zig's
//! libunwind in place of libgcc_s, so the binaries load on every x86-64
//! Linux since 2014. `--native` builds for this machine's glibc with plain
//! `cargo build`: faster, for development only.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The Rust target of the portable build: x86-64 Linux, glibc 2.17.
pub const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// glibc 2.17 through cargo-zigbuild (the default).
    Portable,
    /// This machine's toolchain and glibc.
    Native,
}

impl Build {
    /// What the archive's documentation page says of its Linux binary.
    pub fn description(self) -> &'static str {
        match self {
            Build::Portable => "portable build: cargo-zigbuild for x86_64-unknown-linux-gnu with glibc 2.17",
            Build::Native => "native build (--native): linked against the build machine's glibc, for development",
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("cannot run {program}: {source}")]
    Spawn { program: String, source: std::io::Error },
    #[error("{0} failed")]
    Failed(String),
    #[error(
        "the portable build needs cargo-zigbuild and zig: {0}.\n  \
         Install them with `bash scripts/setup.sh mission` (cargo-zigbuild from crates.io, ziglang from PyPI \
         into .venv), or pass --native for a build that runs only on machines with this glibc"
    )]
    Toolchain(String),
}

/// Build the `cdylib` packages and the `master` binary; return the folder
/// that holds `lib<Model>.so` and `gannet-master`.
pub fn build(build: Build, packages: &[&str], root: &Path, target_dir: &Path) -> Result<PathBuf, BuildError> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(root);
    match build {
        Build::Native => {
            cmd.args(["build", "--release", "--locked"]);
        }
        Build::Portable => {
            let python = zig_python(root)?;
            let lib = zig_lib_dir(&python)?;
            cmd.args(["zigbuild", "--release", "--locked", "--target", PORTABLE_TARGET]);
            cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", &python);
            // bindgen (fmi-sys, under the master) runs libclang on the FMI
            // headers. cargo-zigbuild hands it zig's C include folders as
            // `-Xclang -c-isystem`, which Debian 12's libclang 14 ignores
            // ("'stddef.h' file not found"); plain `-isystem` for the same
            // folders works. cargo-zigbuild appends its own flags to a value
            // already set under this name, so ours come first.
            let dirs = ["include", "libc/include/x86-linux-gnu", "libc/include/generic-glibc", "libc/include/x86-linux-any", "libc/include/any-linux-any"];
            let args: Vec<String> = dirs.iter().map(|d| format!("-isystem {}", lib.join(d).display())).collect();
            cmd.env("BINDGEN_EXTRA_CLANG_ARGS_x86_64-unknown-linux-gnu", args.join(" "));
        }
    }
    for p in packages {
        cmd.args(["-p", p]);
    }
    let what = format!("`{}`", render(&cmd));
    let status = cmd.status().map_err(|source| BuildError::Spawn { program: cargo.clone(), source })?;
    if !status.success() {
        return Err(if build == Build::Portable && !zigbuild_installed(&cargo) {
            BuildError::Toolchain("`cargo zigbuild` is not installed".into())
        } else {
            BuildError::Failed(what)
        });
    }
    Ok(match build {
        Build::Native => target_dir.join("release"),
        Build::Portable => target_dir.join("x86_64-unknown-linux-gnu").join("release"),
    })
}

fn render(cmd: &Command) -> String {
    std::iter::once(cmd.get_program()).chain(cmd.get_args()).map(|s| s.to_string_lossy()).collect::<Vec<_>>().join(" ")
}

fn zigbuild_installed(cargo: &str) -> bool {
    Command::new(cargo).args(["zigbuild", "--version"]).output().map(|o| o.status.success()).unwrap_or(false)
}

/// The Python that has the `ziglang` package: `CARGO_ZIGBUILD_PYTHON_PATH`,
/// else the project's `.venv`.
fn zig_python(root: &Path) -> Result<PathBuf, BuildError> {
    let python = std::env::var_os("CARGO_ZIGBUILD_PYTHON_PATH")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join(".venv/bin/python"));
    if !python.exists() {
        return Err(BuildError::Toolchain(format!("{} does not exist", python.display())));
    }
    Ok(python)
}

/// zig's `lib/` folder inside the `ziglang` package.
fn zig_lib_dir(python: &Path) -> Result<PathBuf, BuildError> {
    let out = Command::new(python)
        .args(["-c", "import os, ziglang; print(os.path.join(os.path.dirname(ziglang.__file__), 'lib'))"])
        .output()
        .map_err(|source| BuildError::Spawn { program: python.display().to_string(), source })?;
    if !out.status.success() {
        return Err(BuildError::Toolchain(format!("{} cannot import ziglang", python.display())));
    }
    Ok(PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}
