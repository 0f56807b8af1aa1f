//! `gannet-master`: run co-simulation systems of FMUs.

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "gannet-master", version, about = "Co-simulation master for FMI 2.0 and 3.0 FMUs (Co-Simulation, and Model Exchange with its own solver)")]
struct Cli {
    /// Print the FMUs' debug messages too
    #[arg(short, long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a system file (e.g. missions/paper.toml): results.csv, summary.json, plots
    Run {
        /// The system description (TOML)
        system: PathBuf,
        /// Output folder [default: results/<system file name>]
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not write the SVG plots
        #[arg(long)]
        no_plots: bool,
    },
    /// Simulate one FMU alone with inputs from a CSV, like `fmpy simulate`
    Simulate(master::simulate::Args),
    /// Benchmark: the paper mission through FMI against direct calls of the model crates
    Bench(master::bench::Args),
    /// Run a campaign (many missions over drawn parameters) on every core
    Campaign(master::campaign::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    master::capture::install(cli.verbose);
    // Ctrl-C stops the run at the next communication point: the rows so far
    // and the summary are written, and the exit status is non-zero.
    let _ = ctrlc::set_handler(|| cosim::INTERRUPTED.store(true, std::sync::atomic::Ordering::Relaxed));
    let result = match cli.command {
        Command::Run { system, out, no_plots } => {
            let stem = system.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
            let out = out.unwrap_or_else(|| PathBuf::from("results").join(stem));
            let progress = std::io::stdout().is_terminal();
            master::run_system(&system, &out, !no_plots, progress).map(|(summary, files)| {
                print!("{}", summary.text());
                println!("wrote {}", files.csv.display());
                println!("wrote {}", files.summary.display());
                for p in files.plots {
                    println!("wrote {}", p.display());
                }
            })
        }
        Command::Simulate(args) => master::simulate::main(args),
        Command::Bench(args) => master::bench::main(args),
        Command::Campaign(args) => master::campaign::main(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if cosim::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
                ExitCode::from(130)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
