//! `cargo run --release -p packaging [-- --native] [--merge DIR] [--out DIR]`:
//! build every FMU's shared library and the master, and write
//! `DIR/<Model>.fmu`, `DIR/<Model>-fmi3.fmu`, `DIR/gannet-master` and the
//! system files (default `dist/`).

use packaging::{Build, Options};
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut out = packaging::workspace_root().join("dist");
    let mut options = Options::default();
    let mut args = std::env::args().skip(1);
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
            "--native" => options.build = Build::Native,
            "-h" | "--help" => {
                println!("{}", HELP);
                return ExitCode::SUCCESS;
            }
            other => return usage(&format!("unknown argument `{other}`")),
        }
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

usage: cargo run --release -p packaging [-- --native] [--merge DIR] [--out DIR]

  --out DIR     where to write the archives, gannet-master and the system files
                (default: <workspace>/dist)
  --native      build for this machine's glibc with plain cargo (fast, for
                development); the default portable build links against glibc 2.17
                with cargo-zigbuild and zig from .venv (bash scripts/setup.sh mission)
  --merge DIR   add binaries built on other machines: DIR/<platform>/<Model>.<ext>,
                e.g. DIR/win64/GannetPlant.dll, DIR/aarch64-darwin/MracAutopilot.dylib
                (see docs/releasing.md); each is checked before it is packed";

fn usage(msg: &str) -> ExitCode {
    eprintln!("packaging: {msg}\n\n{HELP}");
    ExitCode::from(2)
}
