//! `gannet-master simulate`: one FMU with an input CSV, against the model
//! crate called directly.

mod common;

use fmu_plant::{Plant, Vector3, Vector6};

#[test]
fn simulate_the_plant_with_an_input_table() {
    let dir = tempfile::Builder::new().prefix("gannet-simulate-").tempdir().unwrap();
    let dir = dir.path();
    std::fs::create_dir_all(dir).unwrap();
    let input = dir.join("in.csv");
    // τ_X = 10 N, then 20 N and a yaw moment from t = 1 s (the later row wins)
    std::fs::write(&input, "time,tau_X,tau_N\n0,10,0\n1,10,0\n1,20,0.5\n").unwrap();
    // a folder that does not exist yet is made, as on a fresh clone with `--out results/plant.csv`
    let _ = std::fs::remove_dir_all(dir.join("results"));
    let out = dir.join("results").join("out.csv");
    let bin = env!("CARGO_BIN_EXE_gannet-master");
    let plant_fmu = common::dist().join("GannetPlant.fmu");
    let r = std::process::Command::new(bin)
        .args(["simulate", "--stop-time", "2", "--step", "0.01", "--set", "m_x=60", "--input"])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .arg(&plant_fmu)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let said = String::from_utf8_lossy(&r.stdout);
    assert!(said.starts_with(&format!("wrote {} (201 rows", out.display())), "{said}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[..4], ["time", "x", "y", "z"]);
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(csv.lines().count(), 202);

    let mut p = Plant::default();
    p.params.mass[0] = 60.0;
    for k in 0..200 {
        let t = k as f64 * 0.01;
        let tau = if t < 1.0 - 1e-9 {
            Vector6::new(10.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        } else {
            Vector6::new(20.0, 0.0, 0.0, 0.0, 0.0, 0.5)
        };
        p.step(0.01, &tau, &Vector3::zeros()).unwrap();
    }
    assert_eq!(last[0], 2.0);
    for (i, v) in p.eta.iter().chain(p.nu.iter()).enumerate() {
        assert_eq!(last[i + 1], *v, "column {}", header[i + 1]);
    }
}

#[test]
fn simulate_names_a_bad_input_column() {
    let dir = tempfile::Builder::new().prefix("gannet-simulate-bad-").tempdir().unwrap();
    let dir = dir.path();
    std::fs::create_dir_all(dir).unwrap();
    let input = dir.join("in.csv");
    std::fs::write(&input, "time,tau_Q\n0,1\n").unwrap();
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
        .arg("simulate")
        .arg("--input")
        .arg(&input)
        .arg(common::dist().join("GannetPlant.fmu"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success() && e.contains("in.csv:1") && e.contains("no variable `tau_Q`"), "{e}");
}

/// A step or stop time that `run` would refuse in a system file is refused
/// before the FMU is loaded, whichever way the number is written, and
/// nothing is written: no header, no row.
#[test]
fn a_step_that_is_not_positive_is_refused_before_anything_is_written() {
    let dir = tempfile::Builder::new().prefix("gannet-simulate-bad-step-").tempdir().unwrap();
    let dir = dir.path();
    std::fs::create_dir_all(dir).unwrap();
    let plant_fmu = common::dist().join("GannetPlant.fmu");
    let cases: [(&[&str], &str); 6] = [
        (&["--step=-0.01"], "--step -0.01 must be > 0"),
        (&["--step", "-0.01"], "--step -0.01 must be > 0"),
        (&["--step", "0"], "--step 0 must be > 0"),
        (&["--step", "NaN"], "--step NaN is not a number"),
        (&["--stop-time", "-5"], "--stop-time -5 must be > 0"),
        (&["--stop-time", "1", "--step", "2"], "--step 2 is longer than the run (0 s to 1 s)"),
    ];
    for (i, (args, expected)) in cases.iter().enumerate() {
        let out = dir.join(format!("out{i}.csv"));
        let r = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
            .arg("simulate")
            .args(*args)
            .arg("--out")
            .arg(&out)
            .arg(&plant_fmu)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.starts_with(&format!("error: {expected}")), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: nothing is written for a refused step");
        assert!(r.stdout.is_empty(), "{args:?}");
    }
}

/// The plant stepped directly with τ_X(t) at each communication point.
fn plant_with(tau_x: impl Fn(f64) -> f64, steps: usize, h: f64) -> Plant {
    let mut p = Plant::default();
    for k in 0..steps {
        let t = k as f64 * h;
        p.step(h, &Vector6::new(tau_x(t), 0.0, 0.0, 0.0, 0.0, 0.0), &Vector3::zeros()).unwrap();
    }
    p
}

/// The last row of `simulate --out` with `args`.
fn last_row(fmu: &std::path::Path, input: &std::path::Path, args: &[&str]) -> (Vec<String>, Vec<f64>) {
    let dir = tempfile::Builder::new().prefix("gannet-simulate-in-").tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
        .args(["simulate", "--stop-time", "2", "--step", "0.1", "--input"])
        .arg(input)
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg(fmu)
        .output()
        .unwrap();
    assert!(r.status.success(), "{args:?}: {}", String::from_utf8_lossy(&r.stderr));
    let csv = std::fs::read_to_string(&out).unwrap();
    let header = csv.lines().next().unwrap().split(',').map(str::to_string).collect();
    let last = csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    (header, last)
}

/// A continuous input is interpolated linearly between rows, a time given
/// twice is an input event (the later row for the step from it), and
/// `--hold-inputs` holds each row until the next, as before.
#[test]
fn continuous_inputs_are_interpolated_and_held_with_hold_inputs() {
    let dir = tempfile::Builder::new().prefix("gannet-simulate-ramp-").tempdir().unwrap();
    let input = dir.path().join("in.csv");
    // a ramp from 0 to 30 N over 1.5 s, then a jump to 5 N at 1.5 s
    std::fs::write(&input, "time,tau_X\n0,0\n1.5,30\n1.5,5\n").unwrap();
    let fmu = common::dist().join("GannetPlant.fmu");
    let eps = 1e-9;
    let ramp = |t: f64| if t < 1.5 - eps { 20.0 * t } else { 5.0 };
    let held = |t: f64| if t < 1.5 - eps { 0.0 } else { 5.0 };
    for (args, law) in [(&[][..], &ramp as &dyn Fn(f64) -> f64), (&["--hold-inputs"][..], &held)] {
        let (header, last) = last_row(&fmu, &input, args);
        let p = plant_with(law, 20, 0.1);
        for (i, v) in p.eta.iter().chain(p.nu.iter()).enumerate() {
            let rel = (last[i + 1] - v).abs() / v.abs().max(1e-12);
            assert!(rel < 1e-12, "{args:?}: {} = {}, the plant directly {v}", header[i + 1], last[i + 1]);
        }
    }
}

/// `--output-variable` records the named variables only, in that order; an
/// unknown name is refused with the nearest one.
#[test]
fn output_variable_records_only_the_named_variables() {
    let dir = tempfile::Builder::new().prefix("gannet-simulate-outvar-").tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(&input, "time,tau_X\n0,10\n").unwrap();
    let fmu = common::dist().join("GannetPlant.fmu");
    let (header, last) = last_row(&fmu, &input, &["--output-variable", "u", "--output-variable", "x"]);
    assert_eq!(header, ["time", "u", "x"]);
    let p = plant_with(|_| 10.0, 20, 0.1);
    assert_eq!((last[1], last[2]), (p.nu[0], p.eta[0]));
    let r = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
        .args(["simulate", "--output-variable", "w_minus_b"])
        .arg(&fmu)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(1), "{e}");
    assert!(
        e.contains("--output-variable: the FMU has no variable `w_minus_b`") && e.contains("did you mean `W_minus_B`"),
        "{e}"
    );
    assert!(r.stdout.is_empty(), "nothing written for a refused name");
}

/// The Reference FMUs' Feedthrough (FMI 3.0), whose outputs are its
/// inputs: each row shows the inputs set for the step that ended there.
/// The continuous input is interpolated, the discrete ones held, and a
/// time given twice is an input event: at the start the first row before
/// it, the later row for the step from it (fmusim's t⁺; fmpy holds the
/// first row over the first step instead, its one difference here).
#[test]
fn inputs_reach_the_reference_feedthrough_interpolated_held_and_with_their_events() {
    let dir = std::env::var_os("GANNET_REFERENCE_FMUS").map(std::path::PathBuf::from).unwrap_or_else(|| {
        std::path::PathBuf::from(std::env::var_os("HOME").unwrap()).join(".cache/gannet-mrac-fmu/reference-fmus")
    });
    let fmu = dir.join("fmi3/Feedthrough.fmu");
    assert!(fmu.exists(), "{}: no Reference FMUs; `bash scripts/setup.sh test` builds them", fmu.display());
    let tmp = tempfile::Builder::new().prefix("gannet-simulate-ft-").tempdir().unwrap();
    let input = tmp.path().join("in.csv");
    std::fs::write(
        &input,
        "time,Float64_continuous_input,Float64_discrete_input,Int32_input\n0,0,0,1\n0,5,5,2\n1,10,10,2\n1,10,10,3\n2,20,20,3\n",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let r = std::process::Command::new(env!("CARGO_BIN_EXE_gannet-master"))
            .args(["simulate", "--stop-time", "1.5", "--step", "0.25", "--input"])
            .arg(&input)
            .args(["--output-variable", "Float64_continuous_output", "--output-variable", "Float64_discrete_output"])
            .args(["--output-variable", "Int32_output"])
            .args(extra)
            .arg(&fmu)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        String::from_utf8(r.stdout).unwrap()
    };
    let header = "time,Float64_continuous_output,Float64_discrete_output,Int32_output\n";
    assert_eq!(
        run(&[]),
        format!(
            "{header}0.0,0.0,0.0,1\n0.25,5.0,5.0,2\n0.5,6.25,5.0,2\n0.75,7.5,5.0,2\n1.0,8.75,5.0,2\n1.25,10.0,10.0,3\n\
             1.5,12.5,10.0,3\n"
        )
    );
    assert_eq!(
        run(&["--hold-inputs"]),
        format!(
            "{header}0.0,5.0,5.0,2\n0.25,5.0,5.0,2\n0.5,5.0,5.0,2\n0.75,5.0,5.0,2\n1.0,5.0,5.0,2\n1.25,10.0,10.0,3\n\
             1.5,10.0,10.0,3\n"
        )
    );
}
