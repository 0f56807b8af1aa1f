//! Building the shared libraries and the master binaries that go into
//! `dist/`, for every platform the archives carry.
//!
//! - **Linux x86-64**, the host: `cargo zigbuild` links against glibc 2.17
//!   through zig (the `ziglang` wheel in `.venv`), with zig's libunwind in
//!   place of libgcc_s, and rustup's prebuilt std. `--native` builds with
//!   plain `cargo build` for this machine's glibc instead (development only).
//! - **Linux aarch64** (glibc 2.17) and **macOS** x86-64 (10.12) and arm64
//!   (11.0): `cargo zigbuild`, zig as the cross linker.
//! - **Windows x86-64**: Rust's `x86_64-win7-windows-gnu` (Windows 7 and
//!   later), linked by MinGW-w64's gcc. Its std is tier 3: built from source.
//!
//! A target whose std rustup has installed (`rustup target add`) uses it;
//! otherwise its std is built from source (`-Zbuild-std`) by a toolchain
//! that carries the library's source: Debian's `rustc-web` with
//! `rust-web-src` on the project's machines, where rustup cannot download
//! targets. `-Z` flags are for nightly compilers; `RUSTC_BOOTSTRAP=1` lets
//! a stable one accept them (docs/releasing.md).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The Rust target of the portable host build: x86-64 Linux, glibc 2.17.
pub const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Build {
    /// glibc 2.17 through cargo-zigbuild (the default).
    Portable,
    /// This machine's toolchain and glibc, for the Linux x86-64 folders.
    Native,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Linker {
    Zig,
    MinGw,
}

/// One Rust target: how it is built and which platform folders it fills.
#[derive(Debug)]
pub struct Target {
    /// `cargo --target` (cargo-zigbuild's `.2.17` suffix names the glibc).
    pub triple: &'static str,
    linker: Linker,
    /// The platform folders its library fills as it is.
    pub folders: &'static [&'static str],
    /// Its library is one slice of FMI 2.0's universal `darwin64` one.
    pub darwin64_slice: bool,
    /// The master's file name in `dist/`, for the targets that ship one.
    pub master: Option<&'static str>,
    /// `MACOSX_DEPLOYMENT_TARGET`: the oldest macOS it loads on.
    macos: Option<&'static str>,
    /// zig's C include folders for bindgen (fmi-sys, under the master).
    zig_includes: &'static [&'static str],
}

/// Every target, the host's first.
pub const TARGETS: &[Target] = &[
    Target {
        triple: PORTABLE_TARGET,
        linker: Linker::Zig,
        folders: &["linux64", "x86_64-linux"],
        darwin64_slice: false,
        master: Some("gannet-master"),
        macos: None,
        zig_includes: &["libc/include/x86-linux-gnu", "libc/include/generic-glibc", "libc/include/x86-linux-any"],
    },
    Target {
        triple: "aarch64-unknown-linux-gnu.2.17",
        linker: Linker::Zig,
        folders: &["aarch64-linux"],
        darwin64_slice: false,
        master: Some("gannet-master-aarch64-linux"),
        macos: None,
        zig_includes: &[
            "libc/include/aarch64-linux-gnu",
            "libc/include/generic-glibc",
            "libc/include/aarch64-linux-any",
        ],
    },
    Target {
        triple: "x86_64-win7-windows-gnu",
        linker: Linker::MinGw,
        folders: &["win64", "x86_64-windows"],
        darwin64_slice: false,
        master: Some("gannet-master.exe"),
        macos: None,
        zig_includes: &[],
    },
    Target {
        triple: "x86_64-apple-darwin",
        linker: Linker::Zig,
        folders: &["x86_64-darwin"],
        darwin64_slice: true,
        master: None,
        macos: Some("10.12"),
        zig_includes: &[],
    },
    Target {
        triple: "aarch64-apple-darwin",
        linker: Linker::Zig,
        folders: &["aarch64-darwin"],
        darwin64_slice: true,
        master: None,
        macos: Some("11.0"),
        zig_includes: &[],
    },
];

/// The host's target: its library is what packaging and its tests run.
pub fn host() -> &'static Target {
    &TARGETS[0]
}

impl Target {
    /// The host's target ([`host`]), by its triple: the table is a `const`,
    /// so two references to one entry need not be the same address (an
    /// address comparison was false here, and `--native` built with zig).
    pub fn is_host(&self) -> bool {
        self.triple == host().triple
    }

    /// The triple without cargo-zigbuild's glibc suffix: the folder under
    /// `target/` and the name rustc knows.
    pub fn rust_triple(&self) -> &'static str {
        self.triple.split_once(".2.").map_or(self.triple, |(t, _)| t)
    }

    /// The file cargo writes for a `cdylib` named `model`.
    pub fn library(&self, model: &str) -> String {
        match (self.linker, self.macos) {
            (Linker::MinGw, _) => format!("{model}.dll"),
            (_, Some(_)) => format!("lib{model}.dylib"),
            _ => format!("lib{model}.so"),
        }
    }

    /// The file cargo writes for the master.
    pub fn master_file(&self) -> &'static str {
        if self.linker == Linker::MinGw {
            "gannet-master.exe"
        } else {
            "gannet-master"
        }
    }

    /// Whether the target is needed for `folder` (darwin64 takes both macOS
    /// slices).
    pub fn fills(&self, folder: &str) -> bool {
        self.folders.contains(&folder) || (folder == "darwin64" && self.darwin64_slice)
    }
}

impl Build {
    /// What the archive's documentation page says of a binary's build.
    pub fn description(self, target: &Target) -> String {
        match (self, target.linker) {
            (Build::Native, _) if target.is_host() => {
                "native build (--native): linked against the build machine's glibc, for development".into()
            }
            (_, Linker::MinGw) => {
                format!("cross build: cargo for {} (Windows 7 and later), linked by MinGW-w64", target.triple)
            }
            (_, Linker::Zig) => format!("portable build: cargo-zigbuild for {}", target.triple),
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
         Install them with `bash scripts/setup.sh mission` (cargo-zigbuild and ziglang from PyPI into .venv), \
         or pass --native for a build that runs only on machines with this glibc"
    )]
    Toolchain(String),
    #[error(
        "{target}: {reason}.\n  Install the cross toolchain with `bash scripts/setup.sh release` (Debian's rustc-web, \
         rust-web-src and gcc-mingw-w64-x86-64), or `rustup target add {target}` where rustup can download it, \
         or leave the platform out with --platforms (docs/releasing.md)"
    )]
    CrossToolchain { target: String, reason: String },
}

/// The compiler that builds a target, and whether it builds its std.
struct Toolchain {
    cargo: PathBuf,
    rustc: Option<PathBuf>,
    build_std: bool,
}

fn sysroot(rustc: &Path) -> Option<PathBuf> {
    let out = Command::new(rustc).args(["--print", "sysroot"]).output().ok()?;
    out.status.success().then(|| PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()))
}

/// rustup's prebuilt std for the target if installed; else a rustc with
/// the library's source (`GANNET_STD_SOURCE_RUSTC`, else Debian's
/// `/usr/bin/rustc`) and the cargo beside it.
fn toolchain(target: &Target, default_cargo: &str) -> Result<Toolchain, BuildError> {
    let triple = target.rust_triple();
    let default_rustc = PathBuf::from(std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into()));
    let prebuilt =
        |rustc: &Path| sysroot(rustc).is_some_and(|s| s.join("lib/rustlib").join(triple).join("lib").is_dir());
    if prebuilt(&default_rustc) {
        return Ok(Toolchain { cargo: default_cargo.into(), rustc: None, build_std: false });
    }
    let source_rustc =
        std::env::var_os("GANNET_STD_SOURCE_RUSTC").map(PathBuf::from).unwrap_or_else(|| "/usr/bin/rustc".into());
    let has_source = |rustc: &Path| sysroot(rustc).is_some_and(|s| s.join("lib/rustlib/src/rust/library/std").is_dir());
    for rustc in [default_rustc.clone(), source_rustc.clone()] {
        if has_source(&rustc) {
            let beside = rustc.parent().map(|d| d.join("cargo")).filter(|c| c.exists());
            let cargo = beside.unwrap_or_else(|| default_cargo.into());
            return Ok(Toolchain { cargo, rustc: Some(rustc), build_std: true });
        }
    }
    Err(BuildError::CrossToolchain {
        target: triple.into(),
        reason: format!(
            "no prebuilt std for it, and neither {} nor {} carries the standard library's source",
            default_rustc.display(),
            source_rustc.display()
        ),
    })
}

/// Build the `cdylib` packages (and the master, where the target ships
/// one) for `target`; return the folder that holds what cargo wrote.
pub fn build(
    build: Build,
    target: &Target,
    packages: &[&str],
    root: &Path,
    target_dir: &Path,
) -> Result<PathBuf, BuildError> {
    let default_cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let native = build == Build::Native && target.is_host();
    let tools = if target.is_host() {
        Toolchain { cargo: default_cargo.clone().into(), rustc: None, build_std: false }
    } else {
        toolchain(target, &default_cargo)?
    };
    let mut cmd = Command::new(&tools.cargo);
    cmd.current_dir(root);
    if let Some(rustc) = &tools.rustc {
        cmd.env("RUSTC", rustc);
        if let Some(rustdoc) = rustc.parent().map(|d| d.join("rustdoc")).filter(|p| p.exists()) {
            cmd.env("RUSTDOC", rustdoc);
        }
    }
    if native {
        cmd.args(["build", "--release", "--locked"]);
    } else {
        let verb = if target.linker == Linker::Zig { "zigbuild" } else { "build" };
        cmd.args([verb, "--release", "--locked", "--target", target.triple]);
    }
    if tools.build_std {
        cmd.env("RUSTC_BOOTSTRAP", "1").arg("-Zbuild-std=std,panic_unwind");
    }
    if !native {
        configure(&mut cmd, target, root)?;
    }
    for p in packages {
        cmd.args(["-p", p]);
    }
    let what = format!("`{}`", render(&cmd));
    eprintln!("packaging: building {}: {what}", target.rust_triple());
    if target.rust_triple().contains("apple") {
        eprintln!(
            "packaging: rustc's warning that `xcrun` failed is expected here: it looks for Xcode's macOS SDK, \
             which no Linux machine has; zig links against its own copy of the macOS libraries instead, and \
             every binary's headers are checked afterwards (docs/releasing.md)"
        );
    }
    let status =
        cmd.status().map_err(|source| BuildError::Spawn { program: tools.cargo.display().to_string(), source })?;
    if !status.success() {
        return Err(if target.linker == Linker::Zig && !zigbuild_installed(root) {
            BuildError::Toolchain("`cargo zigbuild` is not installed".into())
        } else {
            BuildError::Failed(what)
        });
    }
    Ok(if native { target_dir.join("release") } else { target_dir.join(target.rust_triple()).join("release") })
}

/// The linker and the environment of a cross (or portable) build.
fn configure(cmd: &mut Command, target: &Target, root: &Path) -> Result<(), BuildError> {
    let triple = target.rust_triple();
    let bindgen_var = format!("BINDGEN_EXTRA_CLANG_ARGS_{triple}");
    match target.linker {
        Linker::Zig => {
            let python = zig_python(root)?;
            let lib = zig_lib_dir(&python)?;
            cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", &python);
            // cargo finds its `zigbuild` subcommand on PATH: the venv's
            // (the cargo-zigbuild wheel of scripts/requirements-build.txt)
            // first
            if let Some(bin) = python.parent() {
                let path = std::env::var_os("PATH").unwrap_or_default();
                let dirs = std::iter::once(bin.to_path_buf()).chain(std::env::split_paths(&path));
                if let Ok(joined) = std::env::join_paths(dirs) {
                    cmd.env("PATH", joined);
                }
            }
            // bindgen (fmi-sys, under the master) runs libclang on the FMI
            // headers. cargo-zigbuild hands it zig's C include folders as
            // `-Xclang -c-isystem`, which Debian 12's libclang 14 ignores
            // ("'stddef.h' file not found"); plain `-isystem` for the same
            // folders works. cargo-zigbuild appends its own flags to a value
            // already set under this name, so ours come first.
            let dirs = ["include"].iter().chain(target.zig_includes).chain(&["libc/include/any-linux-any"]);
            let args: Vec<String> = dirs.map(|d| format!("-isystem {}", lib.join(d).display())).collect();
            if !target.zig_includes.is_empty() {
                cmd.env(&bindgen_var, args.join(" "));
            }
        }
        Linker::MinGw => {
            let gcc = "x86_64-w64-mingw32-gcc";
            cmd.env(format!("CARGO_TARGET_{}_LINKER", triple.to_uppercase().replace('-', "_")), gcc);
            cmd.env(format!("CC_{}", triple.replace('-', "_")), gcc);
            // bindgen's libclang lacks the compiler's own headers for this
            // target ('mm_malloc.h' file not found): take gcc's
            let out = Command::new(gcc).arg("-print-file-name=include").output().map_err(|e| {
                BuildError::CrossToolchain { target: triple.into(), reason: format!("cannot run {gcc}: {e}") }
            })?;
            let include = String::from_utf8_lossy(&out.stdout).trim().to_string();
            cmd.env(&bindgen_var, format!("-isystem {include}"));
            // the release profile strips debug information only, which
            // leaves the COFF symbol table: a third of a DLL (the export
            // table, which masters read, is no symbol table and stays)
            cmd.env(format!("CARGO_TARGET_{}_RUSTFLAGS", triple.to_uppercase().replace('-', "_")), "-C strip=symbols");
        }
    }
    if let Some(version) = target.macos {
        cmd.env("MACOSX_DEPLOYMENT_TARGET", version);
        // - zig records the build folder as the install name; rustc's
        //   (unstable, hence RUSTC_BOOTSTRAP) flag makes it @rpath/<file>;
        // - the linker leaves out the local symbols (-x: 15 % of a dylib)
        //   before it signs;
        // - rustc would strip the signed file with rust-objcopy, which
        //   Debian's rustc lacks and which would void the signature: keep
        //   what the linker wrote (a target flag, so that the build scripts
        //   and proc macros are those of the other targets)
        cmd.env(
            format!("CARGO_TARGET_{}_RUSTFLAGS", triple.to_uppercase().replace('-', "_")),
            "-Zosx-rpath-install-name -C link-arg=-Wl,-x -C strip=none",
        );
        cmd.env("RUSTC_BOOTSTRAP", "1");
    }
    Ok(())
}

fn render(cmd: &Command) -> String {
    std::iter::once(cmd.get_program()).chain(cmd.get_args()).map(|s| s.to_string_lossy()).collect::<Vec<_>>().join(" ")
}

/// Whether `cargo-zigbuild` is in the venv or on PATH, where cargo looks.
fn zigbuild_installed(root: &Path) -> bool {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::iter::once(root.join(".venv/bin"))
        .chain(std::env::split_paths(&path))
        .any(|d| d.join("cargo-zigbuild").is_file())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_platform_folder_is_filled_by_its_targets() {
        for p in crate::binaries::PLATFORMS {
            let n = TARGETS.iter().filter(|t| t.fills(p.folder)).count();
            assert_eq!(n, if p.folder == "darwin64" { 2 } else { 1 }, "{}", p.folder);
        }
        assert_eq!(host().rust_triple(), "x86_64-unknown-linux-gnu");
        assert_eq!(TARGETS[2].library("GannetPlant"), "GannetPlant.dll");
        assert_eq!(TARGETS[4].library("GannetPlant"), "libGannetPlant.dylib");
        assert_eq!(TARGETS[1].library("GannetPlant"), "libGannetPlant.so");
    }
}
