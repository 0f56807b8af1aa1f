//! What a user types: `run --set/--stop-time/--step`, `info`, and messages that
//! say a fault once, where it was given, without Rust's debug formatting.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn master(args: &[&str]) -> Output {
    common::master(args)
}

fn scratch(name: &str) -> common::Scratch {
    common::scratch("cli", name)
}

fn paper_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/paper.toml")
}

/// `run --no-plots --out OUT ARGS… missions/paper.toml`.
fn run_paper(out: &Path, args: &[&str]) -> Output {
    let (out, mission) = (out.to_str().unwrap(), paper_path());
    let head = ["run", "--no-plots", "--out", out];
    master(&[&head[..], args, &[mission.to_str().unwrap()]].concat())
}

#[test]
fn set_and_stop_time_take_the_place_of_the_files_values() {
    let out = scratch("set");
    let r = run_paper(&out, &["--set", "plant.m_x=60", "--set", "autopilot.Gamma_X=0", "--stop-time", "20"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let last = csv.lines().last().unwrap();
    assert!(last.starts_with("20.0,"), "the run ends at --stop-time: {last}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let m_x = &summary["estimates"][0];
    assert_eq!(m_x["name"], "m_x_hat");
    assert_eq!(m_x["true"], 60.0, "the plant's mass is the --set value");
    assert_eq!(m_x["final"], m_x["initial"], "Gamma_X = 0: the estimate does not move");
    assert_eq!(summary["end_time"], 20.0);
}

#[test]
fn step_takes_the_place_of_the_files_step_with_its_checks() {
    let out = scratch("step");
    let mission = paper_path();
    let m = mission.to_str().unwrap();
    let r = master(&["run", "--no-plots", "--out", out.to_str().unwrap(), "--stop-time", "10", "--step", "0.05", m]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let times: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(times.len(), 201, "0 to 10 s in steps of 0.05 s");
    assert_eq!((times[1], times[200]), ("0.05", "10.0"));
    for (step, reason) in [
        ("0", "--step 0: must be > 0"),
        ("-0.01", "--step -0.01: must be > 0"),
        ("20", "--step 20: is longer than the run"),
    ] {
        let r = master(&["run", "--no-plots", "--out", out.to_str().unwrap(), "--stop-time", "10", "--step", step, m]);
        assert!(!r.status.success(), "--step {step} is refused");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(reason), "--step {step}: {err}");
    }
}

#[test]
fn a_reader_that_goes_away_ends_the_master_quietly() {
    // `gannet-master run … | head`: the pipe is closed before the summary is printed
    let out = scratch("pipe");
    let mission = paper_path();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
        .args(["run", "--no-plots", "--stop-time", "5", "--out", out.to_str().unwrap(), mission.to_str().unwrap()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let r = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(r.status.success() && !err.contains("panicked") && !err.contains("Broken pipe"), "{:?}: {err}", r.status);
    assert!(
        std::fs::read_to_string(out.join("results.csv")).unwrap().lines().last().unwrap().starts_with("5.0,"),
        "the rows are kept"
    );
}

#[test]
fn the_time_column_is_the_decimal_of_the_step() {
    let out = scratch("time");
    let r = run_paper(&out, &["--stop-time", "264.1"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let times: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(times[26409], "264.09", "not 264.09000000000003");
    assert!(times.iter().all(|t| t.len() <= 6), "every time has at most the step's two decimals");
}

#[test]
fn a_refused_value_is_said_once_where_it_was_given() {
    let out = scratch("refused");
    let r = run_paper(&out, &["--set", "autopilot.waypoints=0,0,5; 0,8"]);
    assert!(!r.status.success());
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.starts_with("error: --set autopilot.waypoints=0,0,5; 0,8: "), "{err}");
    assert_eq!(err.matches("2 coordinates, expected 3").count(), 1, "said once: {err}");
    assert!(err.contains("way-point 1 (counted from 0, as waypoint_index), character 8 (counted from 1)"), "{err}");
    assert!(!err.contains("String(") && !err.contains("[ERROR"), "{err}");

    // from the file: its line and column
    let text = common::paper().replace(
        "waypoints = \"0,0,5; 0,0,10; 50,0,10; 80,30,10; 80,80,10; 30,80,10; 10,50,10; 10,-10,10; 10,10,15\"",
        "waypoints = \"0,0,5; 0,8\"",
    );
    let line = common::line_of(&text, "waypoints = \"0,0,5; 0,8\"");
    let (system, _dir) = common::system_file("refused-file", &text);
    let r = master(&["run", "--no-plots", "--out", out.to_str().unwrap(), system.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains(&format!("system.toml:{line}:13: autopilot")), "{err}");
    assert_eq!(err.matches("2 coordinates").count(), 1, "{err}");

    let r = run_paper(&out, &["--set", "plant.mass=1"]);
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("--set plant.mass=1: instance `plant` (GannetPlant) has no variable `mass`"), "{err}");
    let r = run_paper(&out, &["--set", "plant.m_x=heavy"]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("`plant.m_x` is Real; `heavy` is not one"));
    let r = run_paper(&out, &["--set", "nonsense"]);
    assert_eq!(r.status.code(), Some(2));
}

#[test]
fn record_every_thins_results_csv_and_keeps_the_last_row_and_the_summary() {
    let (full, thin) = (scratch("every-full"), scratch("every-thin"));
    let mission = paper_path();
    let m = mission.to_str().unwrap();
    assert!(master(&["run", "--no-plots", "--out", full.to_str().unwrap(), m]).status.success());
    let r = master(&["run", "--no-plots", "--record-every", "100", "--out", thin.to_str().unwrap(), m]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let read = |d: &Path| std::fs::read_to_string(d.join("results.csv")).unwrap();
    let (a, b) = (read(&full), read(&thin));
    let (a, b): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    // rows of t = 0, 1, 2, … s (every 100 steps of 0.01 s), then the last, 483.83 s
    let want: Vec<&str> = a[1..].iter().step_by(100).copied().chain(std::iter::once(*a.last().unwrap())).collect();
    assert_eq!(b[0], a[0], "the same columns");
    assert_eq!(&b[1..], &want[..], "every 100th row of the full file, and its last");
    assert!(b.last().unwrap().starts_with("483.83,"));
    let summary = |d: &Path| std::fs::read_to_string(d.join("summary.json")).unwrap();
    assert_eq!(summary(&full), summary(&thin), "the summary reads every step");
    let r = master(&["run", "--no-plots", "--record-every", "0", "--out", thin.to_str().unwrap(), m]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("--record-every 0: must be 1 or more"));
}

#[test]
fn info_lists_every_variable_with_its_unit() {
    use model_description::{Access, Interface};
    for (file, standard) in [("GannetPlant.fmu", "FMI 2.0"), ("GannetPlant-fmi3.fmu", "FMI 3.0")] {
        let fmu = common::dist().join(file);
        let r = master(&["info", fmu.to_str().unwrap()]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        let text = String::from_utf8_lossy(&r.stdout);
        assert!(text.contains(standard) && text.contains("Co-Simulation, Model Exchange"), "{text}");
        for v in fmu_plant::fmu::GannetPlantFmu::VARIABLES {
            let row = text
                .lines()
                .find(|l| l.split_whitespace().next() == Some(v.name))
                .unwrap_or_else(|| panic!("no row for {}", v.name));
            if let Access::Real { unit: Some(unit), .. } = v.access {
                assert!(row.split_whitespace().any(|c| c == unit), "{}: unit {unit} missing in `{row}`", v.name);
            }
            assert!(row.contains(v.description), "{row}");
        }
    }
    // the way-point list would widen every line: it is listed below the table
    let r = master(&["info", common::dist().join("MracAutopilot.fmu").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&r.stdout);
    let row = text.lines().find(|l| l.starts_with("waypoints ")).unwrap();
    assert!(row.contains("(below)"), "{row}");
    let description = row.find("Way-points").unwrap();
    assert!(description < 100, "the description starts at column {description}: `{row}`");
    assert!(text.lines().any(|l| l.starts_with("start of waypoints: ") && l.contains(';')), "{text}");
    let r = master(&["info", "no/such.fmu"]);
    assert!(String::from_utf8_lossy(&r.stderr).contains("no/such.fmu: no such FMU file"));
}

#[test]
fn every_option_of_every_subcommand_has_help_text() {
    for sub in ["run", "info", "simulate", "validate", "bench", "campaign"] {
        let r = master(&[sub, "--help"]);
        let text = String::from_utf8_lossy(&r.stdout);
        let options = text.split("Options:").nth(1).expect("an Options section");
        for line in options.lines().filter(|l| l.trim_start().starts_with('-')) {
            // `  --flag <VALUE>  text`: two spaces part the option from its help
            let help = line.trim().split_once("  ").map_or("", |(_, h)| h).trim();
            assert!(!help.is_empty(), "`{sub}`: `{}` has no help text", line.trim());
        }
    }
    let r = master(&["simulate", "--help"]);
    assert!(String::from_utf8_lossy(&r.stdout).contains("Without it every input keeps its start"));
}

/// `bench` prints each of its measurements, side by side, as numbers (one
/// repeat, the small campaign). Only their presence is checked: timings
/// belong to the benchmark, not to a test on a loaded machine.
#[test]
fn bench_prints_every_measurement() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let smoke = root.join("campaigns/smoke.toml");
    let r = master(&[
        "bench",
        "--repeats",
        "1",
        "--system",
        paper_path().to_str().unwrap(),
        "--campaign",
        smoke.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8_lossy(&r.stdout);
    let value = |label: &str| -> f64 {
        let line = text.lines().find(|l| l.contains(label)).unwrap_or_else(|| panic!("no `{label}` in\n{text}"));
        line.split(label).nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap()
    };
    for label in [
        "ratio FMI / direct:",
        "results.csv every step, summary, figures:",
        "the same without the figures (--no-plots):",
        "scaling efficiency",
    ] {
        assert!(value(label) > 0.0, "{label} in\n{text}");
    }
    assert!(text.contains("campaign ") && text.contains("(6 runs)"), "{text}");
}

#[test]
fn help_is_a_subcommand_that_takes_help_itself() {
    let r = master(&["help", "--help"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(String::from_utf8_lossy(&r.stdout).contains("Usage: gannet-master help"), "{r:?}");
    for (asked, same_as) in [(&["help", "run"][..], &["run", "--help"][..]), (&["help"], &["--help"])] {
        let (a, b) = (master(asked), master(same_as));
        assert!(a.status.success() && b.status.success(), "{asked:?}: {a:?}");
        assert_eq!(a.stdout, b.stdout, "`{}` prints what `{}` prints", asked.join(" "), same_as.join(" "));
    }
    let r = master(&["help", "nope"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("unrecognized subcommand 'nope'"), "{r:?}");
    let r = master(&["campaign", "--help"]);
    let text = String::from_utf8_lossy(&r.stdout).into_owned();
    let line = text.lines().find(|l| l.contains("--no-plots")).unwrap();
    assert!(line.contains("SVG and PNG"), "campaign writes both: {line}");
}

/// Every `<text>` of every SVG in `dir`, by file: (font size, text).
fn svg_texts(dir: &Path) -> Vec<(String, Vec<(f64, String)>)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "svg"))
        .collect();
    files.sort();
    let mut all = Vec::new();
    for f in files {
        let svg = std::fs::read_to_string(&f).unwrap();
        let mut texts = Vec::new();
        for part in svg.split("<text").skip(1) {
            let (head, rest) = part.split_once('>').unwrap();
            let size = head.split("font-size=\"").nth(1).and_then(|s| s.split('"').next()).unwrap();
            texts.push((size.parse().unwrap(), rest.split("</text>").next().unwrap().trim().to_string()));
        }
        all.push((f.file_name().unwrap().to_string_lossy().into_owned(), texts));
    }
    all
}

/// Each figure has one title, its largest text (starting with `prefix`),
/// and `--no-titles` draws the same figure without it: every other text the
/// same.
fn check_titles(command: &[&str], out: &Path, prefix: &str) {
    let (with, without) = (out.join("with"), out.join("without"));
    for (dir, extra) in [(&with, &[][..]), (&without, &["--no-titles"])] {
        let args = [command, &["--out", dir.to_str().unwrap()], extra].concat();
        let r = master(&args);
        assert!(r.status.success(), "{args:?}: {}", String::from_utf8_lossy(&r.stderr));
    }
    let (a, b) = (svg_texts(&with), svg_texts(&without));
    assert!(!a.is_empty() && a.len() == b.len(), "{command:?}: {} and {} figures", a.len(), b.len());
    for ((name, texts), (_, untitled)) in a.iter().zip(&b) {
        let largest = texts.iter().map(|t| t.0).fold(0.0, f64::max);
        let titles: Vec<&(f64, String)> = texts.iter().filter(|t| t.0 == largest).collect();
        assert!(titles.len() == 1 && titles[0].1.starts_with(prefix), "{name}: {titles:?}");
        let others: Vec<&(f64, String)> = texts.iter().filter(|t| t.0 != largest).collect();
        assert_eq!(others, untitled.iter().collect::<Vec<_>>(), "{name}: --no-titles leaves out the title only");
    }
}

#[test]
fn no_titles_draws_every_figure_without_its_title() {
    let out = scratch("titles");
    let paper = paper_path();
    check_titles(&["run", "--stop-time", "8", paper.to_str().unwrap()], &out.join("run"), "Fig. ");
    let (system, dir) = common::system_file("titles", &common::paper());
    let campaign = dir.join("campaign.toml");
    let body = "draws = 2\nseed = 1\nstop_time = 5.0\n\n[[vary]]\ntarget = \"plant.m_x\"\nuniform = [40.0, 60.0]\n";
    std::fs::write(&campaign, format!("[campaign]\nsystem = \"system.toml\"\n{body}")).unwrap();
    check_titles(&["campaign", campaign.to_str().unwrap()], &out.join("campaign"), "");
    let s = system.to_str().unwrap();
    check_titles(&["compare", s, "--laws", "gradient,composite", "--stop-time", "5"], &out.join("compare"), "");
}
