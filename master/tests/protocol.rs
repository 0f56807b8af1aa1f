//! The protocol, exactly, on an FMU that misbehaves on purpose
//! (`tests/misbehave/misbehave.c`, built here with gcc against the
//! standard's headers in the `fmi-sys` crate's source): no call at all to
//! an instance after it returned Fatal, only FreeInstance after Error,
//! every healthy instance terminated once on every way out (a fault, an
//! FMU's early return, Ctrl-C, the stop time), and Terminate's own status
//! reported. The FMU writes every call it takes into a file, counted here.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder of the FMI headers of one standard (`2` or `3`), in the
/// `fmi-sys` crate's source that cargo unpacked.
fn headers(standard: u8) -> PathBuf {
    let home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(std::env::var_os("HOME").unwrap()).join(".cargo"));
    for index in std::fs::read_dir(home.join("registry/src")).unwrap() {
        for krate in std::fs::read_dir(index.unwrap().path()).unwrap() {
            let p = krate.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let dir = p.join(format!("fmi-standard{standard}/headers"));
            if name.starts_with("fmi-sys-") && dir.exists() {
                return dir;
            }
        }
    }
    panic!("no fmi-sys source with the FMI {standard} headers under {}", home.display());
}

fn model_description(standard: u8) -> String {
    let params = ["fatal_at", "error_at", "early_at", "sleep_ms", "terminate_status"];
    if standard == 2 {
        let vars: String = params
            .iter()
            .enumerate()
            .map(|(i, p)| {
                format!(
                    "<ScalarVariable name=\"{p}\" valueReference=\"{}\" causality=\"parameter\" variability=\"fixed\" \
                     initial=\"exact\"><Integer start=\"0\"/></ScalarVariable>\n",
                    i + 1
                )
            })
            .collect();
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"misbehave\" \
             guid=\"{{misbehave}}\" numberOfEventIndicators=\"0\">\n<CoSimulation modelIdentifier=\"misbehave\"/>\n\
             <ModelVariables>\n<ScalarVariable name=\"y\" valueReference=\"0\" causality=\"output\" \
             variability=\"continuous\"><Real/></ScalarVariable>\n{vars}</ModelVariables>\n<ModelStructure><Outputs>\
             <Unknown index=\"1\" dependencies=\"\"/></Outputs></ModelStructure>\n</fmiModelDescription>\n"
        )
    } else {
        let vars: String = params
            .iter()
            .enumerate()
            .map(|(i, p)| {
                format!(
                    "<Int32 name=\"{p}\" valueReference=\"{}\" causality=\"parameter\" variability=\"fixed\" start=\"0\"/>\n",
                    i + 1
                )
            })
            .collect();
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"3.0\" modelName=\"misbehave\" \
             instantiationToken=\"{{misbehave}}\">\n<CoSimulation modelIdentifier=\"misbehave\"/>\n<ModelVariables>\n\
             <Float64 name=\"y\" valueReference=\"0\" causality=\"output\" variability=\"continuous\"/>\n{vars}\
             </ModelVariables>\n<ModelStructure><Output valueReference=\"0\" dependencies=\"\"/></ModelStructure>\n\
             </fmiModelDescription>\n"
        )
    }
}

/// Build the misbehaving FMU of a standard into `dir`.
fn build(standard: u8, dir: &Path) -> PathBuf {
    let so = dir.join(format!("misbehave{standard}.so"));
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/misbehave/misbehave.c");
    let mut gcc = Command::new("gcc");
    gcc.args(["-shared", "-fPIC", "-O1", "-o"]).arg(&so).arg("-I").arg(headers(standard)).arg(&source);
    if standard == 3 {
        gcc.arg("-DFMI3");
    }
    let out = gcc.output().expect("gcc");
    assert!(out.status.success(), "gcc: {}", String::from_utf8_lossy(&out.stderr));
    let fmu = dir.join(format!("misbehave{standard}.fmu"));
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&fmu).unwrap());
    let options = zip::write::SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    std::io::Write::write_all(&mut zip, model_description(standard).as_bytes()).unwrap();
    let platform = if standard == 2 { "linux64" } else { "x86_64-linux" };
    zip.start_file(format!("binaries/{platform}/misbehave.so"), options).unwrap();
    std::io::Write::write_all(&mut zip, &std::fs::read(&so).unwrap()).unwrap();
    zip.finish().unwrap();
    fmu
}

/// A system of two instances of the FMU, `a` with `a_params` and `b`
/// with `b_params` (TOML lines), and the file the FMU logs its calls to.
struct Setup {
    dir: common::Scratch,
    system: PathBuf,
    log: PathBuf,
}

fn setup(standard: u8, stop_time: f64, a_params: &str, b_params: &str) -> Setup {
    let dir = common::scratch("protocol", "case");
    std::fs::create_dir_all(&*dir).unwrap();
    let fmu = build(standard, &dir);
    let system = dir.join("system.toml");
    let text = format!(
        "[experiment]\nstop_time = {stop_time:?}\nstep = 0.5\n\n[instances.a]\nfmu = {fmu:?}\n\n\
         [instances.a.parameters]\n{a_params}\n\n[instances.b]\nfmu = {fmu:?}\n\n[instances.b.parameters]\n{b_params}\n"
    );
    std::fs::write(&system, text).unwrap();
    let log = dir.join("calls.log");
    Setup { dir, system, log }
}

impl Setup {
    fn command(&self) -> Command {
        let mut c = Command::new(env!("CARGO_BIN_EXE_gannet-master"));
        c.arg("run").arg(&self.system).arg("--out").arg(self.dir.join("out")).arg("--no-plots");
        c.env("MISBEHAVE_LOG", &self.log);
        c
    }

    fn run(&self) -> std::process::Output {
        self.command().output().unwrap()
    }

    /// The calls instance `who` took, in order.
    fn calls(&self, who: &str) -> Vec<String> {
        let text = std::fs::read_to_string(&self.log).unwrap_or_default();
        text.lines().filter_map(|l| l.strip_prefix(&format!("{who} "))).map(str::to_string).collect()
    }
}

fn count(calls: &[String], name: &str) -> usize {
    calls.iter().filter(|c| c.as_str() == name).count()
}

#[test]
fn no_call_at_all_after_fatal_and_the_healthy_instance_is_terminated_once() {
    for standard in [2, 3] {
        let s = setup(standard, 10.0, "fatal_at = 3", "");
        let out = s.run();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "FMI {standard}: {stderr}");
        assert!(stderr.contains("Fatal") && stderr.contains("a ("), "FMI {standard}: {stderr}");
        let a = s.calls("a");
        assert_eq!(a.last().map(String::as_str), Some("DoStep"), "FMI {standard}: a's calls: {a:?}");
        assert_eq!(count(&a, "DoStep"), 3, "FMI {standard}: {a:?}");
        assert_eq!(count(&a, "FreeInstance"), 0, "FMI {standard}: no FreeInstance after Fatal");
        let b = s.calls("b");
        assert_eq!(count(&b, "Terminate"), 1, "FMI {standard}: b's calls: {b:?}");
        assert_eq!(b[b.len() - 2..], ["Terminate".to_string(), "FreeInstance".to_string()], "FMI {standard}");
    }
}

#[test]
fn after_error_only_free_instance_and_no_terminate() {
    for standard in [2, 3] {
        let s = setup(standard, 10.0, "", "error_at = 2");
        let out = s.run();
        assert_eq!(out.status.code(), Some(1), "FMI {standard}: {}", String::from_utf8_lossy(&out.stderr));
        let b = s.calls("b");
        let after: Vec<&String> = b.iter().skip_while(|c| count(std::slice::from_ref(c), "DoStep") == 0).collect();
        assert_eq!(count(&b, "DoStep"), 2, "FMI {standard}: {b:?}");
        assert_eq!(count(&b, "Terminate"), 0, "FMI {standard}: no Terminate after Error: {b:?}");
        assert_eq!(b.last().map(String::as_str), Some("FreeInstance"), "FMI {standard}: {after:?}");
        // `a` stepped 2 times too (a steps before b), and is terminated once
        let a = s.calls("a");
        assert_eq!((count(&a, "DoStep"), count(&a, "Terminate")), (2, 1), "FMI {standard}: {a:?}");
    }
}

#[test]
fn an_early_return_the_master_did_not_allow_is_an_error_naming_the_fmu_and_the_time() {
    let s = setup(3, 10.0, "early_at = 2", "");
    let out = s.run();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("a (") && stderr.contains("fmi3DoStep at t = 0.5 s"), "{stderr}");
    assert!(stderr.contains("returned early") && stderr.contains("earlyReturnAllowed = false"), "{stderr}");
    // the FMU returned OK: it is terminated as the other one is
    for who in ["a", "b"] {
        let calls = s.calls(who);
        assert_eq!(count(&calls, "Terminate"), 1, "{who}: {calls:?}");
    }
}

#[test]
fn every_instance_is_terminated_once_at_the_stop_time() {
    for standard in [2, 3] {
        let s = setup(standard, 2.0, "", "");
        let out = s.run();
        assert!(out.status.success(), "FMI {standard}: {}", String::from_utf8_lossy(&out.stderr));
        for who in ["a", "b"] {
            let calls = s.calls(who);
            assert_eq!(count(&calls, "DoStep"), 4, "FMI {standard} {who}: {calls:?}");
            assert_eq!(count(&calls, "Terminate"), 1, "FMI {standard} {who}: {calls:?}");
            assert_eq!(calls.last().map(String::as_str), Some("FreeInstance"), "FMI {standard} {who}");
        }
    }
}

#[test]
fn a_failed_terminate_is_the_runs_error() {
    for standard in [2, 3] {
        let s = setup(standard, 2.0, "", "terminate_status = 3");
        let out = s.run();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "FMI {standard}: {stderr}");
        assert!(stderr.contains(&format!("fmi{standard}Terminate")) && stderr.contains("b ("), "{stderr}");
        // the rows are kept
        let csv = std::fs::read_to_string(s.dir.join("out/results.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 5, "FMI {standard}: {csv}");
    }
}

#[test]
fn ctrl_c_terminates_every_instance_once() {
    for standard in [2, 3] {
        let s = setup(standard, 1000.0, "sleep_ms = 20", "sleep_ms = 20");
        let child =
            s.command().stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().unwrap();
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while count(&s.calls("b"), "DoStep") < 3 {
            assert!(std::time::Instant::now() < deadline, "the run did not start stepping");
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
        assert!(kill.success());
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "FMI {standard}: {stderr}");
        assert!(stderr.contains("interrupted (Ctrl-C)"), "{stderr}");
        for who in ["a", "b"] {
            let calls = s.calls(who);
            assert_eq!(count(&calls, "Terminate"), 1, "FMI {standard} {who}: {calls:?}");
            assert_eq!(calls.last().map(String::as_str), Some("FreeInstance"), "FMI {standard} {who}");
        }
    }
}

#[test]
fn simulate_terminates_its_fmu_once_and_frees_none_after_fatal() {
    for standard in [2, 3] {
        let s = setup(standard, 2.0, "", "");
        let fmu = s.dir.join(format!("misbehave{standard}.fmu"));
        let out = Command::new(env!("CARGO_BIN_EXE_gannet-master"))
            .arg("simulate")
            .arg(&fmu)
            .args(["--stop-time", "2", "--step", "0.5", "--set", "fatal_at=2"])
            .env("MISBEHAVE_LOG", &s.log)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "FMI {standard}: {stderr}");
        assert!(stderr.contains("Fatal"), "{stderr}");
        let calls = s.calls("instance");
        assert_eq!(calls.last().map(String::as_str), Some("DoStep"), "FMI {standard}: {calls:?}");
        let out = Command::new(env!("CARGO_BIN_EXE_gannet-master"))
            .arg("simulate")
            .arg(&fmu)
            .args(["--stop-time", "2", "--step", "0.5", "--output-variable", "y"])
            .env("MISBEHAVE_LOG", s.dir.join("again.log"))
            .output()
            .unwrap();
        assert!(out.status.success(), "FMI {standard}: {}", String::from_utf8_lossy(&out.stderr));
        let text = std::fs::read_to_string(s.dir.join("again.log")).unwrap();
        let calls: Vec<&str> = text.lines().filter_map(|l| l.strip_prefix("instance ")).collect();
        assert_eq!(calls.iter().filter(|c| **c == "Terminate").count(), 1, "FMI {standard}: {calls:?}");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.starts_with("time,y\n"), "{stdout}");
        assert_eq!(stdout.lines().count(), 1 + 5, "{stdout}");
    }
}
