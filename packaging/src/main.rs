//! `cargo run --release -p packaging [-- --platforms LIST] [--native] [--merge DIR] [--out DIR]`:
//! build every FMU's shared library and the masters for every platform, and
//! write `DIR/<Model>.fmu`, `DIR/<Model>-fmi3.fmu`, `DIR/gannet-master*`
//! and the system files (default `dist/`).

use packaging::{Build, Options};
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut out = packaging::workspace_root().join("dist");
    let mut options = Options::default();
    let mut args = std::env::args().skip(1);
    let mut chose = false;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => return usage("--out needs a directory"),
            },
            "--merge" => match args.next() {
                Some(d) => options.merge = Some(PathBuf::from(d)),
                None => return usage("--merge needs a directory"),
            },
            "--platforms" => match args.next().map(|l| packaging::platforms::parse(&l)) {
                Some(Ok(p)) => {
                    options.platforms = p;
                    chose = true;
                }
                Some(Err(e)) => return usage(&e.to_string()),
                None => return usage("--platforms needs a list"),
            },
            "--native" => options.build = Build::Native,
            "-h" | "--help" => {
                println!("{}", HELP);
                return ExitCode::SUCCESS;
            }
            other => return usage(&format!("unknown argument `{other}`")),
        }
    }
    if options.build == Build::Native && !chose {
        // a native build is for this machine: its own platform only
        options.platforms = packaging::build::host().folders.to_vec();
    }
    match packaging::build_all(&out, &options) {
        Ok(written) => {
            for w in written {
                println!("wrote {} ({} bytes)", w.path.display(), w.bytes);
                for entry in w.entries {
                    println!("    {entry}");
                }
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("packaging: {e}");
            ExitCode::FAILURE
        }
    }
}

const HELP: &str = "packaging: build the FMUs' shared libraries and the master (release), pack dist/

usage: cargo run --release -p packaging [-- --platforms LIST] [--native] [--merge DIR] [--out DIR]

  --out DIR        where to write the archives, the masters and the system files
                   (default: <workspace>/dist)
  --platforms LIST the platform folders to fill, comma-separated (default: all):
                   linux64 win64 darwin64 (FMI 2.0), x86_64-linux aarch64-linux
                   x86_64-windows x86_64-darwin aarch64-darwin (FMI 3.0). The Linux
                   x86-64 ones are always built; the others need the cross toolchain
                   of `bash scripts/setup.sh release` (docs/releasing.md)
  --native         build the Linux x86-64 binaries for this machine's glibc with plain
                   cargo (fast, for development), and only those unless --platforms
                   says more; the default portable build links against glibc 2.17
                   with cargo-zigbuild and zig from .venv (bash scripts/setup.sh mission)
  --merge DIR      add binaries built on other machines: DIR/<platform>/<Model>.<ext>,
                   e.g. DIR/win64/GannetPlant.dll, for platforms left out of --platforms
                   (see docs/releasing.md); each is checked before it is packed";

fn usage(msg: &str) -> ExitCode {
    eprintln!("packaging: {msg}\n\n{HELP}");
    ExitCode::from(2)
}
