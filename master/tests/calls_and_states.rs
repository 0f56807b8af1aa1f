//! What `simulate` and `run` do beyond running, after fmusim 0.8: the log
//! of every FMI call (`--log-fmi-calls`), a run started from and ended in
//! a serialized FMU state (`--initial-fmu-state-file`,
//! `--final-fmu-state-file`), and the figure of the outputs (`--plot`). On
//! the Modelica Association's Reference FMUs and on ours.

mod common;

use common::master;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// The built Reference FMUs (`fmi2/`, `fmi3/`), as `cosim`'s tests find them.
fn reference_fmus() -> PathBuf {
    let dir = std::env::var_os("GANNET_REFERENCE_FMUS").map(PathBuf::from).unwrap_or_else(|| {
        let cache = std::env::var_os("GANNET_CACHE").map(PathBuf::from).unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default()).join(".cache/gannet-mrac-fmu")
        });
        cache.join("reference-fmus")
    });
    assert!(dir.join("fmi3/BouncingBall.fmu").exists(), "{}: no Reference FMUs", dir.display());
    dir
}

fn ok(r: &std::process::Output) -> String {
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    String::from_utf8_lossy(&r.stdout).into_owned()
}

fn text(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn the_call_log_of_a_reference_fmu_names_every_call_its_arguments_and_status() {
    let dir = common::scratch("calls", "ref");
    std::fs::create_dir_all(&*dir).unwrap();
    let (log, out) = (dir.join("calls.txt"), dir.join("out.csv"));
    let fmu = reference_fmus().join("fmi2/Dahlquist.fmu");
    let flag = format!("--log-fmi-calls={}", log.display());
    ok(&master(&["simulate", &flag, "--stop-time", "0.2", "--step", "0.1", "--out", s(&out), s(&fmu)]));
    let calls = text(&log);
    let lines: Vec<&str> = calls.lines().collect();
    assert!(
        lines[0].starts_with(r#"[instance] fmi2Instantiate(instanceName="instance", fmuType=fmi2CoSimulation, fmuGUID="{221063D2-EF4A-45FE-B954-B5BFEEA9A59B}", fmuResourceLocation="file:"#)
            && lines[0].ends_with(", visible=false, loggingOn=false) -> OK"),
        "{}",
        lines[0]
    );
    assert_eq!(
        lines[1],
        "[instance] fmi2SetupExperiment(toleranceDefined=false, tolerance=0.0, startTime=0.0, \
         stopTimeDefined=true, stopTime=0.2) -> OK"
    );
    assert_eq!(
        lines[2..4],
        ["[instance] fmi2EnterInitializationMode() -> OK", "[instance] fmi2ExitInitializationMode() -> OK"]
    );
    let steps: Vec<&str> = lines.iter().copied().filter(|l| l.contains("fmi2DoStep")).collect();
    assert_eq!(
        steps,
        [
            "[instance] fmi2DoStep(currentCommunicationPoint=0.0, communicationStepSize=0.1, noSetFMUStatePriorToCurrentPoint=true) -> OK",
            "[instance] fmi2DoStep(currentCommunicationPoint=0.1, communicationStepSize=0.1, noSetFMUStatePriorToCurrentPoint=true) -> OK",
        ]
    );
    // each row's x is the value its fmi2GetReal returned
    let gets: Vec<&str> = lines.iter().copied().filter(|l| l.contains("fmi2GetReal(vr=[1]")).collect();
    let rows: Vec<String> = text(&out).lines().skip(1).map(|l| l.split(',').nth(1).unwrap().to_string()).collect();
    assert_eq!(gets.len(), rows.len());
    for (get, x) in gets.iter().zip(&rows) {
        let shown = get.split("value=[").nth(1).unwrap().split(']').next().unwrap();
        assert_eq!(shown.parse::<f64>().unwrap(), x.parse::<f64>().unwrap(), "{get}");
    }
    assert_eq!(lines[lines.len() - 2..], ["[instance] fmi2Terminate() -> OK", "[instance] fmi2FreeInstance()"]);
    assert_eq!(std::fs::read_dir(&*dir).unwrap().count(), 2, "the log and the CSV, no partial file left");
}

#[test]
fn model_exchange_and_fmi3_calls_are_logged_to_standard_error() {
    let fmu = reference_fmus().join("fmi3/Dahlquist.fmu");
    let r = master(&[
        "simulate",
        "--log-fmi-calls",
        "--interface",
        "model-exchange",
        "--stop-time",
        "0.1",
        "--step",
        "0.1",
        s(&fmu),
    ]);
    ok(&r);
    let err = String::from_utf8_lossy(&r.stderr);
    let first = err.lines().next().unwrap();
    assert!(
        first.starts_with(r#"[instance] fmi3InstantiateModelExchange(instanceName="instance", instantiationToken="#)
            && first.ends_with("loggingOn=false) -> OK"),
        "{first}"
    );
    for call in [
        "fmi3EnterInitializationMode(toleranceDefined=false, tolerance=0.0, startTime=0.0, stopTimeDefined=true, stopTime=0.1) -> OK",
        "fmi3UpdateDiscreteStates(discreteStatesNeedUpdate=false, terminateSimulation=false, ",
        "fmi3EnterContinuousTimeMode() -> OK",
        "fmi3GetContinuousStates(continuousStates=[1.0]) -> OK",
        "fmi3SetTime(time=0.1) -> OK",
        "fmi3CompletedIntegratorStep(noSetFMUStatePriorToCurrentPoint=true, enterEventMode=false, terminateSimulation=false) -> OK",
        "fmi3Terminate() -> OK",
    ] {
        assert!(err.contains(&format!("[instance] {call}")), "no `{call}` in:\n{err}");
    }
    assert!(err.lines().any(|l| l.starts_with("[instance] fmi3GetContinuousStateDerivatives(derivatives=[-")), "{err}");
    assert_eq!(err.lines().last(), Some("[instance] fmi3FreeInstance()"));
}

#[test]
fn the_call_log_of_our_plant_shows_the_values_set_and_of_a_run_every_instance() {
    let dir = common::scratch("calls", "ours");
    std::fs::create_dir_all(&*dir).unwrap();
    let log = dir.join("plant.txt");
    let fmu = common::dist().join("GannetPlant.fmu");
    let flag = format!("--log-fmi-calls={}", log.display());
    ok(&master(&["simulate", &flag, "--stop-time", "0.03", "--step", "0.01", "--set", "m_x=60", s(&fmu)]));
    let calls = text(&log);
    assert!(
        calls.lines().any(|l| l.starts_with("[instance] fmi2SetReal(vr=[") && l.ends_with("], value=[60.0]) -> OK")),
        "{calls}"
    );
    assert_eq!(calls.lines().filter(|l| l.contains("fmi2DoStep(")).count(), 3);

    let (system, sys_dir) = common::system_file("calls-run", common::SMALL_SYSTEM);
    let (run_log, out) = (sys_dir.join("run-calls.txt"), sys_dir.join("out"));
    let flag = format!("--log-fmi-calls={}", run_log.display());
    ok(&master(&["run", "--no-plots", &flag, "--stop-time", "0.02", "--out", s(&out), s(&system)]));
    let calls = text(&run_log);
    for instance in ["plant", "autopilot"] {
        let mine: Vec<&str> = calls.lines().filter(|l| l.starts_with(&format!("[{instance}] "))).collect();
        assert!(
            mine[0].starts_with(&format!("[{instance}] fmi2Instantiate(instanceName=\"{instance}\"")),
            "{}",
            mine[0]
        );
        assert_eq!(mine.iter().filter(|l| l.contains("fmi2DoStep(")).count(), 2, "{instance}");
        assert_eq!(mine.last(), Some(&format!("[{instance}] fmi2FreeInstance()").as_str()));
    }
    // the values that cross a connection: the plant's outputs got, set on the autopilot
    assert!(calls.contains("[plant] fmi2GetReal(vr=[") && calls.contains("[autopilot] fmi2SetReal(vr=["), "{calls}");
    assert!(out.join("results.csv").exists());
    // a log inside the output folder, which the run replaces whole: refused
    let inside = format!("--log-fmi-calls={}", out.join("calls.txt").display());
    let r = master(&["run", "--no-plots", &inside, "--stop-time", "0.02", "--out", s(&out), s(&system)]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("is inside the output folder") && !out.join("calls.txt").exists(), "{err}");
}

#[test]
fn a_refused_command_leaves_an_earlier_call_log_as_it_was() {
    let dir = common::scratch("calls", "refused");
    std::fs::create_dir_all(&*dir).unwrap();
    let log = dir.join("calls.txt");
    std::fs::write(&log, "earlier\n").unwrap();
    let fmu = common::dist().join("GannetPlant.fmu");
    let flag = format!("--log-fmi-calls={}", log.display());
    let r = master(&["simulate", &flag, "--stop-time", "-1", s(&fmu)]);
    assert_eq!(r.status.code(), Some(1));
    assert_eq!(text(&log), "earlier\n");
    // a fault after loading: the calls up to it are the log
    let r = master(&["simulate", &flag, "--stop-time", "0.1", "--set", "m_x=nonsense", s(&fmu)]);
    assert_eq!(r.status.code(), Some(1));
    let calls = text(&log);
    assert!(
        calls.starts_with("[instance] fmi2Instantiate(") && calls.ends_with("[instance] fmi2FreeInstance()\n"),
        "{calls}"
    );
    assert_eq!(std::fs::read_dir(&*dir).unwrap().count(), 1, "no partial file left");
}

/// The rows of `csv` from time `from` on.
fn rows_from(csv: &str, from: f64) -> Vec<String> {
    csv.lines()
        .skip(1)
        .filter(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() >= from - 1e-9)
        .map(String::from)
        .collect()
}

/// 0..30 s writing the final state, 30..60 s from it, and 0..60 s at once:
/// the rows from 30 s on are the same, digit for digit.
fn round_trip(fmu: &Path, extra: &[&str], step: &str) {
    let dir = common::scratch("states", "trip");
    std::fs::create_dir_all(&*dir).unwrap();
    let input = dir.join("in.csv");
    std::fs::write(&input, "time,tau_X,tau_N\n0,40,0\n10,40,2\n").unwrap();
    let (state, first, second, whole) =
        (dir.join("at30.bin"), dir.join("first.csv"), dir.join("second.csv"), dir.join("whole.csv"));
    let common_args = |stop: &str, out: &Path| -> Vec<String> {
        let mut a: Vec<String> =
            ["simulate", "--step", step, "--stop-time", stop, "--input", s(&input), "--out", s(out)]
                .iter()
                .map(|x| x.to_string())
                .collect();
        a.extend(extra.iter().map(|x| x.to_string()));
        a
    };
    let run = |mut a: Vec<String>, more: &[&str]| {
        a.extend(more.iter().map(|x| x.to_string()));
        a.push(s(fmu).to_string());
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        ok(&master(&a))
    };
    let said = run(common_args("30", &first), &["--final-fmu-state-file", s(&state)]);
    assert!(said.contains(&format!("wrote {} (the FMU's state at t = 30 s)", state.display())), "{said}");
    assert!(std::fs::metadata(&state).unwrap().len() > 0);
    run(common_args("60", &second), &["--initial-fmu-state-file", s(&state), "--start-time", "30"]);
    run(common_args("60", &whole), &[]);
    let (second, whole) = (rows_from(&text(&second), 30.0), rows_from(&text(&whole), 30.0));
    assert_eq!(second.len(), whole.len());
    assert!(second.len() > 100);
    for (a, b) in second.iter().zip(&whole) {
        assert_eq!(a, b, "{}", fmu.display());
    }
    // the first run's last row is the second's first
    assert_eq!(text(&first).lines().last().unwrap(), second[0]);
}

#[test]
fn a_run_from_a_saved_state_goes_on_as_the_run_it_was_saved_from() {
    let dist = common::dist();
    round_trip(&dist.join("GannetPlant.fmu"), &[], "0.05");
    round_trip(&dist.join("GannetPlant-fmi3.fmu"), &[], "0.05");
    round_trip(&dist.join("GannetPlant.fmu"), &["--interface", "model-exchange"], "0.05");
}

#[test]
fn the_state_calls_are_logged_and_a_reference_fmu_state_goes_back_in() {
    let dir = common::scratch("states", "ref");
    std::fs::create_dir_all(&*dir).unwrap();
    for standard in ["fmi2", "fmi3"] {
        let fmu = reference_fmus().join(standard).join("BouncingBall.fmu");
        let (state, log, second) = (dir.join("ball.bin"), dir.join("calls.txt"), dir.join("second.csv"));
        let flag = format!("--log-fmi-calls={}", log.display());
        let a = ["simulate", "--step", "0.01", "--stop-time", "1", "--final-fmu-state-file", s(&state), &flag, s(&fmu)];
        ok(&master(&a));
        let prefix = if standard == "fmi2" { "fmi2" } else { "fmi3" };
        let calls = text(&log);
        let state_word = if standard == "fmi2" { "FMUstate" } else { "FMUState" };
        let names: Vec<&str> =
            calls.lines().map(|l| l.split('(').next().unwrap()).filter(|name| name.contains(state_word)).collect();
        assert_eq!(
            names,
            [
                format!("[instance] {prefix}Get{state_word}"),
                format!("[instance] {prefix}Serialized{state_word}Size"),
                format!("[instance] {prefix}Serialize{state_word}"),
                format!("[instance] {prefix}Free{state_word}"),
            ]
        );
        let size = std::fs::metadata(&state).unwrap().len();
        assert!(calls.contains(&format!("size={size}) -> OK")), "{calls}");
        let a = ["simulate", "--step", "0.01", "--start-time", "1", "--stop-time", "1.5", "--initial-fmu-state-file"];
        ok(&master(&[&a[..], &[s(&state), &flag, "--out", s(&second), s(&fmu)]].concat()));
        let calls = text(&log);
        assert!(!calls.contains("EnterInitializationMode"), "restored in place of the initialization:\n{calls}");
        let restore = if standard == "fmi2" { "DeSerialize" } else { "Deserialize" };
        assert!(calls.contains(&format!("{prefix}{restore}{state_word}(size={size}, ")), "{calls}");
        // the ball goes on from where it was at 1 s: its height is not the start's 1 m
        let first_row = text(&second).lines().nth(1).unwrap().to_string();
        assert!(first_row.starts_with("1,") || first_row.starts_with("1.0,"), "{first_row}");
        let h: f64 = first_row.split(',').nth(1).unwrap().parse().unwrap();
        assert!(h < 0.9, "{standard}: h = {h} at 1 s");
    }
}

/// A copy of `src` whose model description says `canSerializeFMUstate="false"`.
fn without_serialization(src: &Path, dst: &Path) {
    let mut zin = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut zout = zip::ZipWriter::new(std::fs::File::create(dst).unwrap());
    for i in 0..zin.len() {
        let mut f = zin.by_index(i).unwrap();
        let name = f.name().to_string();
        let mut data = Vec::new();
        f.read_to_end(&mut data).unwrap();
        if name == "modelDescription.xml" {
            let t = String::from_utf8(data).unwrap();
            assert!(t.contains(r#"canSerializeFMUstate="true""#));
            data = t.replace(r#"canSerializeFMUstate="true""#, r#"canSerializeFMUstate="false""#).into_bytes();
        }
        zout.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
        zout.write_all(&data).unwrap();
    }
    zout.finish().unwrap();
}

#[test]
fn a_state_file_is_refused_by_name_for_an_fmu_that_cannot_serialize_its_state() {
    let dir = common::scratch("states", "refused");
    std::fs::create_dir_all(&*dir).unwrap();
    let fmu = dir.join("NoSerialize.fmu");
    without_serialization(&common::dist().join("GannetPlant.fmu"), &fmu);
    let state = dir.join("state.bin");
    for flag in ["--final-fmu-state-file", "--initial-fmu-state-file"] {
        std::fs::write(&state, b"old").unwrap();
        let r = master(&["simulate", "--stop-time", "0.1", flag, s(&state), s(&fmu)]);
        assert_eq!(r.status.code(), Some(1));
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains(&format!("{flag}: {}: ", fmu.display()))
                && err.contains(r#"Co-Simulation interface does not declare canSerializeFMUstate="true""#),
            "{err}"
        );
        assert_eq!(std::fs::read(&state).unwrap(), b"old");
    }
    // a state of another FMU: the FMU's own refusal, named
    let other = dir.join("ball.bin");
    let ball = reference_fmus().join("fmi2/BouncingBall.fmu");
    ok(&master(&["simulate", "--stop-time", "0.1", "--final-fmu-state-file", s(&other), s(&ball)]));
    let plant = common::dist().join("GannetPlant.fmu");
    let r = master(&[
        "simulate",
        "--stop-time",
        "0.2",
        "--start-time",
        "0.1",
        "--initial-fmu-state-file",
        s(&other),
        s(&plant),
    ]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("--initial-fmu-state-file") && err.contains("fmi2DeSerializeFMUstate"), "{err}");
}

#[test]
fn the_plot_draws_up_to_eight_outputs_in_an_svg_and_a_png() {
    let dir = common::scratch("plot", "figures");
    let svg = dir.join("ball.svg");
    let ball = reference_fmus().join("fmi3/BouncingBall.fmu");
    let said = ok(&master(&["simulate", "--stop-time", "3", "--plot", s(&svg), s(&ball)]));
    assert!(said.contains(&format!("wrote {} and its .png", svg.display())), "{said}");
    let drawn = text(&svg);
    // valid SVG: it renders, and its PNG is a PNG of the size it says
    let png = master::plots::png(&drawn, 1.0).unwrap();
    assert!(!png.is_empty());
    let file = std::fs::read(svg.with_extension("png")).unwrap();
    assert_eq!(&file[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(png_size(&file), (1800, 2 * (70 + 180 * 3)), "three panels (h, v, h_ft) at twice the shown size");
    assert!(drawn.contains("h (m)") && drawn.contains("v (m/s)"), "each panel names its output and unit");
    assert!(drawn.contains("h_ft (m)"), "the alias, an output of its own, in its variable's unit");

    // ours: 12 outputs, the first 8 drawn
    let plant = common::dist().join("GannetPlant.fmu");
    let svg = dir.join("plant.svg");
    ok(&master(&["simulate", "--stop-time", "1", "--step", "0.1", "--plot", s(&svg), s(&plant)]));
    let drawn = text(&svg);
    assert!(drawn.contains("the first 8 of its 12 outputs"), "the title says how many are left out");
    let labels: Vec<&str> = drawn.lines().map(str::trim).filter(|l| l.ends_with(')') && !l.starts_with('<')).collect();
    assert_eq!(
        labels,
        ["x (m)", "y (m)", "z (m)", "phi (rad)", "theta (rad)", "psi (rad)", "u (m/s)", "v (m/s)", "time t (s)"],
        "the first 8 of x, y, z, phi, theta, psi, u, v, w, p, q, r; the time axis once, under the lowest"
    );
    let r = master(&["simulate", "--stop-time", "1", "--plot", s(&dir.join("plot.png")), s(&plant)]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("must name an .svg file"));
}

/// The width and height of a PNG, from its IHDR chunk.
fn png_size(file: &[u8]) -> (u32, u32) {
    assert_eq!(&file[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&file[16..20]), be(&file[20..24]))
}
