//! `gannet-master`: run co-simulation systems of FMUs.

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "gannet-master",
    version,
    // our own `help`, which takes --help as every subcommand does
    disable_help_subcommand = true,
    about = "Co-simulation master for FMI 2.0 and 3.0 FMUs (Co-Simulation, and Model Exchange with its own solver)"
)]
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
        /// Do not write the figures (SVG and PNG)
        #[arg(long)]
        no_plots: bool,
        /// Draw the figures without their "Fig. N" titles, for a paper's own captions
        #[arg(long)]
        no_titles: bool,
        /// Set a parameter or input before the run, in place of the file's
        /// value, with the file's checks (repeatable), e.g. --set plant.m_x=60
        /// or --set "autopilot.waypoints=0,0,5; 20,0,5"
        #[arg(long = "set", value_name = "INSTANCE.VAR=VALUE")]
        sets: Vec<String>,
        /// End the run at this time (s) instead of the file's stop_time
        #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
        stop_time: Option<f64>,
        /// The communication step (s) instead of the file's step
        #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
        step: Option<f64>,
        /// Write every N-th communication point to results.csv (and the
        /// last), in place of the file's `[output] interval`
        #[arg(long, value_name = "N")]
        record_every: Option<usize>,
        /// Log every FMI call of every instance with its arguments and
        /// status, one line each, to standard error, or to FILE
        /// (--log-fmi-calls=FILE, outside the output folder)
        #[arg(long, num_args = 0..=1, require_equals = true, value_name = "FILE")]
        log_fmi_calls: Option<Option<PathBuf>>,
    },
    /// List an FMU's variables: causality, variability, type, unit, start, description
    Info(master::describe::Args),
    /// Simulate one FMU alone with inputs from a CSV, like `fmpy simulate`
    Simulate(master::simulate::Args),
    /// Check an FMU against its standard (schema, rules, binaries), like `fmusim validate`: exit 1 on a problem
    Validate(master::validate::Args),
    /// Benchmark: FMI against direct calls, the whole run, a campaign, other masters
    Bench(master::bench::Args),
    /// Run a campaign (many missions over drawn parameters) on every core
    Campaign(master::campaign::Args),
    /// Run one mission once per adaptation law: a table and the figure of
    /// each estimate's relative error, every law on it
    Compare(master::compare::Args),
    /// Print this message or the help of the given subcommand (`help run`
    /// is `run --help`)
    Help {
        /// The subcommand, e.g. run
        command: Vec<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    master::capture::install(cli.verbose);
    // Ctrl-C stops the run at the next communication point: the rows so far
    // and the summary are written, and the exit status is non-zero. A
    // second Ctrl-C ends the process at once, the unpacked FMUs removed.
    let _ = ctrlc::set_handler(|| {
        if cosim::INTERRUPTED.swap(true, std::sync::atomic::Ordering::Relaxed) {
            master::exit(130);
        }
    });
    let result = match cli.command {
        Command::Help { command } => {
            // `help run` is `run --help`: clap prints it and exits 0 (2 for
            // a subcommand that does not exist)
            let args = ["gannet-master".to_string()].into_iter().chain(command).chain(["--help".to_string()]);
            Cli::try_parse_from(args).map(|_| ()).map_err(|e| e.exit())
        }
        Command::Run { system, out, no_plots, no_titles, sets, stop_time, step, record_every, log_fmi_calls } => {
            master::plots::style::set_titles(!no_titles);
            let stem = system.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
            let out = out.unwrap_or_else(|| PathBuf::from("results").join(stem));
            let progress = std::io::stdout().is_terminal();
            let overrides = match master::parse_sets(&sets) {
                Ok(sets) => master::system::Overrides { sets, stop_time, step, record_every },
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            if let Err(e) = master::calls::outside(&log_fmi_calls, &out) {
                eprintln!("error: {e}");
                return ExitCode::FAILURE;
            }
            master::calls::with_calls(&log_fmi_calls, |calls| {
                master::run_logged(&system, &overrides, &out, !no_plots, progress, calls)
            })
            .map(|(summary, files, _)| {
                master::out!("{}", summary.text());
                master::outln!("wrote {}", files.csv.display());
                master::outln!("wrote {}", files.summary.display());
                for p in files.plots {
                    master::outln!("wrote {} and its .png", p.display());
                }
            })
        }
        Command::Info(args) => master::describe::main(args),
        Command::Simulate(args) => master::simulate::main(args),
        Command::Validate(args) => return master::validate::main(args),
        Command::Bench(args) => master::bench::main(args),
        Command::Campaign(args) => master::campaign::main(args),
        Command::Compare(args) => master::compare::main(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // `simulate` without --out into `| head`: the reader has gone
        Err(e) if master::out::is_broken_pipe(&e) => ExitCode::SUCCESS,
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
