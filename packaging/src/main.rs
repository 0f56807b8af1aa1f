//! `cargo run --release -p packaging [-- --out DIR]`: build every FMU's
//! shared library in release and write `DIR/<Model>.fmu` (default `dist/`).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut out = packaging::workspace_root().join("dist");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(d) => out = PathBuf::from(d),
                None => return usage("--out needs a directory"),
            },
            "-h" | "--help" => {
                println!("{}", HELP);
                return ExitCode::SUCCESS;
            }
            other => return usage(&format!("unknown argument `{other}`")),
        }
    }
    match packaging::build_all(&out) {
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

const HELP: &str = "packaging: build the FMUs' shared libraries (release) and pack dist/*.fmu

usage: cargo run --release -p packaging [-- --out DIR]

  --out DIR   where to write the .fmu files (default: <workspace>/dist)";

fn usage(msg: &str) -> ExitCode {
    eprintln!("packaging: {msg}\n\n{HELP}");
    ExitCode::from(2)
}
