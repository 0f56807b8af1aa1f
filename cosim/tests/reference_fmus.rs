//! The engine's own loop on FMUs no one here wrote: the Modelica
//! Association's Reference FMUs (built by `scripts/setup.sh test` from
//! `../shared/reference-fmus` into the cache). Co-Simulation results equal
//! the references the archives carry (made by the standard's fmusim);
//! Model Exchange runs with events match exact solutions; every variable
//! type crosses a connection exactly; arrays take their sizes from
//! structural parameters; what the engine cannot run is refused by name.

use cosim::fmu::{Cell, EVENT_TIME_TOLERANCE};
use cosim::record::Trace;
use cosim::system::System;
use std::path::{Path, PathBuf};

/// The built Reference FMUs: `fmi2/` and `fmi3/`.
fn reference_fmus() -> PathBuf {
    let dir = std::env::var_os("GANNET_REFERENCE_FMUS").map(PathBuf::from).unwrap_or_else(|| {
        let cache = std::env::var_os("GANNET_CACHE").map(PathBuf::from).unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_default()).join(".cache/gannet-mrac-fmu")
        });
        cache.join("reference-fmus")
    });
    assert!(
        dir.join("fmi3/BouncingBall.fmu").exists(),
        "{}: no Reference FMUs; `bash scripts/setup.sh test` builds them",
        dir.display()
    );
    dir
}

/// A system file of one instance `m` of `fmu` in a fresh folder, with
/// `extra` lines for its instance and `experiment` for the run.
fn one(fmu: &Path, experiment: &str, extra: &str) -> (System, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("system.toml");
    let text = format!("[experiment]\n{experiment}\n[instances.m]\nfmu = {:?}\n{extra}\n", fmu.display().to_string());
    std::fs::write(&path, text).unwrap();
    let sys = System::load(&path).unwrap_or_else(|e| panic!("{e}"));
    (sys, dir)
}

/// The reference result an archive carries: its header and text rows.
fn reference_of(fmu: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let name = zip
        .file_names()
        .find(|n| n.starts_with("extra/org.fmi-standard.fmi-ls-ref/") && n.ends_with("_out.csv"))
        .unwrap()
        .to_string();
    let mut text = String::new();
    std::io::Read::read_to_string(&mut zip.by_name(&name).unwrap(), &mut text).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    (header, lines.map(|l| l.split(',').map(str::to_string).collect()).collect())
}

/// The default experiment of an FMU's reference, as a system file's lines.
fn experiment_of(model: &str) -> &'static str {
    match model {
        "BouncingBall" => "stop_time = 3.0\nstep = 0.01",
        "Dahlquist" => "stop_time = 10.0\nstep = 0.1",
        "Feedthrough" => "stop_time = 2.0\nstep = 0.1",
        "Resource" => "stop_time = 1.0\nstep = 1.0",
        "Stair" => "stop_time = 10.0\nstep = 0.2",
        "VanDerPol" => "stop_time = 20.0\nstep = 0.01",
        "StateSpace" => "stop_time = 10.0\nstep = 1.0",
        other => panic!("no experiment for {other}"),
    }
}

/// Our trace's cell `col` of `row` as fmusim writes it.
fn text(t: &Trace, row: usize, col: usize, cell_cols: &[usize]) -> String {
    if let Some(k) = cell_cols.iter().position(|&c| c == col) {
        return match &t.cells[row][k] {
            Cell::I64(n) => n.to_string(),
            Cell::U64(n) => n.to_string(),
            Cell::Text(s) => s.clone(),
            Cell::Bytes(b) => cosim::fmu::hex(b),
        };
    }
    t.rows[row][col].to_string()
}

#[test]
fn every_co_simulation_reference_fmu_reproduces_its_reference_result() {
    let dir = reference_fmus();
    for (version, models) in [
        ("fmi2", &["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"][..]),
        ("fmi3", &["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol", "StateSpace"][..]),
    ] {
        for model in models {
            let fmu = dir.join(version).join(format!("{model}.fmu"));
            let (mut sys, _d) = one(&fmu, experiment_of(model), "");
            let kinds = cosim::exchange::kinds(&sys);
            let cell_cols: Vec<usize> = (0..kinds.len()).filter(|c| kinds[*c].needs_cell()).collect();
            let started = cosim::start(&mut sys).unwrap();
            let mut trace = Trace::new(started.columns()).with_cells();
            let ended = started.run(&mut trace, None).unwrap();
            assert!(ended.error.is_none(), "{version}/{model}: {:?}", ended.error);
            let (header, rows) = reference_of(&fmu);
            assert_eq!(trace.rows.len(), rows.len(), "{version}/{model}: rows");
            if *model == "Stair" {
                let by = ended.ended_by.as_ref().expect("Stair ends the simulation");
                assert_eq!((by.instance.as_str(), by.t), ("m", 9.0), "{version}/Stair");
            }
            for (rc, name) in header.iter().enumerate().skip(1) {
                let cols: Vec<usize> = (0..trace.columns.len())
                    .filter(|&c| {
                        trace.columns[c] == format!("m.{name}") || trace.columns[c].starts_with(&format!("m.{name}["))
                    })
                    .collect();
                if cols.is_empty() {
                    // the FMI 2.0 Feedthrough ships the FMI 3.0 model's result
                    assert_eq!((version, *model), ("fmi2", "Feedthrough"), "no column {name}");
                    continue;
                }
                for (k, row) in rows.iter().enumerate() {
                    let theirs: Vec<&str> = if cols.len() > 1 { row[rc].split(' ').collect() } else { vec![&row[rc]] };
                    for (&c, their) in cols.iter().zip(theirs) {
                        let ours = text(&trace, k, c, &cell_cols);
                        let same = match (their.parse::<f64>(), ours.parse::<f64>()) {
                            (Ok(a), Ok(b)) => a == b,
                            _ => {
                                their == ours || (their == "true") == (ours == "1") && matches!(their, "true" | "false")
                            }
                        };
                        assert!(same, "{version}/{model}: {name} at row {k}: ours {ours}, the reference {their}");
                    }
                }
            }
        }
    }
}

/// The bouncing ball: h(0) = h0, v(0) = 0, gravity g < 0, restitution e;
/// at rest on the ground once it bounces slower than v_min.
fn bouncing_ball(h0: f64, g: f64, e: f64, t: f64) -> f64 {
    let (mut h, mut v, mut t0) = (h0, 0.0f64, 0.0);
    loop {
        let s = (v + (v * v - 2.0 * g * h).sqrt()) / -g;
        if t0 + s >= t {
            let dt = t - t0;
            return h + v * dt + g * dt * dt / 2.0;
        }
        t0 += s;
        v = -e * (v + g * s);
        h = 0.0;
        if v < 0.1 {
            return 0.0;
        }
    }
}

#[test]
fn the_bouncing_ball_in_model_exchange_follows_its_closed_form_and_never_falls_through() {
    let dir = reference_fmus();
    for version in ["fmi2", "fmi3"] {
        let fmu = dir.join(version).join("BouncingBall.fmu");
        for solver in ["rk4", "dopri5"] {
            // the model's own parameters, and others
            for (h0, g, e) in [(1.0, -9.81, 0.7), (2.5, -3.71, 0.5), (0.3, -9.81, 0.9)] {
                let params = format!(
                    "interface = \"model-exchange\"\nsolver = \"{solver}\"\ntolerance = 1e-10\nparameters = {{ h = {h0}, g = {g}, e = {e} }}"
                );
                let (mut sys, _d) = one(&fmu, "stop_time = 4.0\nstep = 0.01", &params);
                let o = cosim::run(&mut sys, None, None).unwrap();
                assert!(o.error.is_none(), "{version} {solver}: {:?}", o.error);
                let h = o.trace.column("m.h").unwrap();
                let mut worst = 0.0f64;
                for r in &o.trace.rows {
                    assert!(r[h] >= 0.0, "{version} {solver} (h0 {h0}, g {g}, e {e}): h = {} at t = {}", r[h], r[0]);
                    worst = worst.max((r[h] - bouncing_ball(h0, g, e, r[0])).abs());
                }
                // RK4 is exact on a parabola; what is left is the event's time, found
                // to 1e-10 s, and dopri5's own tolerance
                assert!(worst < 1e-6, "{version} {solver} (h0 {h0}, g {g}, e {e}): |h − exact| up to {worst}");
            }
        }
    }
}

#[test]
fn time_events_and_termination_in_model_exchange_stair() {
    let dir = reference_fmus();
    for version in ["fmi2", "fmi3"] {
        let fmu = dir.join(version).join("Stair.fmu");
        for solver in ["rk4", "dopri5"] {
            let (mut sys, _d) = one(
                &fmu,
                "stop_time = 10.0\nstep = 0.3",
                &format!("interface = \"model-exchange\"\nsolver = \"{solver}\""),
            );
            let o = cosim::run(&mut sys, None, None).unwrap();
            assert!(o.error.is_none(), "{version} {solver}: {:?}", o.error);
            let c = o.trace.column("m.counter").unwrap();
            // the time events at 1, 2, …, 9 s fall between communication points
            for r in &o.trace.rows {
                let expected = (r[0] + 1e-9).floor() + 1.0;
                assert_eq!(r[c], expected.min(10.0), "{version} {solver}: counter at t = {}", r[0]);
            }
            let by = o.ended_by.expect("the counter reaches 10 and Stair ends the simulation");
            assert!((by.t - 9.0).abs() <= EVENT_TIME_TOLERANCE, "{version} {solver}: ended at {}", by.t);
            assert!(o.trace.rows.last().unwrap()[0] <= 9.0 + 1e-9, "no row after the end");
        }
    }
}

#[test]
fn dahlquist_and_van_der_pol_in_model_exchange_follow_their_solutions() {
    let dir = reference_fmus();
    for version in ["fmi2", "fmi3"] {
        let fmu = dir.join(version).join("Dahlquist.fmu");
        let (mut sys, _d) = one(
            &fmu,
            "stop_time = 10.0\nstep = 0.1",
            "interface = \"model-exchange\"\nsolver = \"dopri5\"\ntolerance = 1e-12",
        );
        let o = cosim::run(&mut sys, None, None).unwrap();
        let x = o.trace.column("m.x").unwrap();
        for r in &o.trace.rows {
            assert!((r[x] - (-r[0]).exp()).abs() < 1e-9, "{version} Dahlquist: x({}) = {}", r[0], r[x]);
        }
        // van der Pol has no closed form: against the test's own RK4 at a
        // hundredth of the step (x0' = x1, x1' = mu (1 − x0²) x1 − x0, mu = 1)
        let fmu = dir.join(version).join("VanDerPol.fmu");
        let (mut sys, _d) = one(
            &fmu,
            "stop_time = 20.0\nstep = 0.01",
            "interface = \"model-exchange\"\nsolver = \"dopri5\"\ntolerance = 1e-10",
        );
        let o = cosim::run(&mut sys, None, None).unwrap();
        let (x0, x1) = (o.trace.column("m.x0").unwrap(), o.trace.column("m.x1").unwrap());
        let f = |x: [f64; 2]| [x[1], (1.0 - x[0] * x[0]) * x[1] - x[0]];
        let (mut x, h) = ([2.0f64, 0.0], 1e-4);
        let mut worst = 0.0f64;
        for (k, r) in o.trace.rows.iter().enumerate() {
            worst = worst.max((r[x0] - x[0]).abs()).max((r[x1] - x[1]).abs());
            if k + 1 < o.trace.rows.len() {
                for _ in 0..100 {
                    let k1 = f(x);
                    let k2 = f([x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]]);
                    let k3 = f([x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]]);
                    let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
                    for i in 0..2 {
                        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                    }
                }
            }
        }
        assert!(worst < 1e-6, "{version} VanDerPol ME, dopri5: up to {worst} from the fine RK4");
    }
}

#[test]
fn every_type_crosses_a_connection_exactly() {
    let fmu = reference_fmus().join("fmi3/Feedthrough.fmu");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("system.toml");
    let types = [
        "Float32_continuous",
        "Float64_continuous",
        "Int8",
        "UInt8",
        "Int16",
        "UInt16",
        "Int32",
        "UInt32",
        "Int64",
        "UInt64",
        "Boolean",
        "String",
        "Binary",
        "Enumeration",
    ];
    let mut text = format!(
        "[experiment]\nstop_time = 0.2\nstep = 0.1\n[instances.a]\nfmu = {f:?}\n[instances.b]\nfmu = {f:?}\n",
        f = fmu.display().to_string()
    );
    text.push_str("[instances.a.parameters]\nFloat32_continuous_input = 1.5\nFloat64_continuous_input = 0.1\nInt8_input = -128\nUInt8_input = 255\nInt16_input = -32768\nUInt16_input = 65535\nInt32_input = -2147483648\nUInt32_input = 4294967295\nInt64_input = -9223372036854775808\nUInt64_input = \"18446744073709551615\"\nBoolean_input = true\nString_input = \"a, \\\"quoted\\\" text\"\nBinary_input = \"00ff10\"\nEnumeration_input = 2\n");
    for t in types {
        let (from, to) =
            (t.replace("_continuous", "_continuous_output"), t.replace("_continuous", "_continuous_input"));
        let (from, to) =
            if t.contains("continuous") { (from, to) } else { (format!("{t}_output"), format!("{t}_input")) };
        text.push_str(&format!("[[connection]]\nfrom = \"a.{from}\"\nto = \"b.{to}\"\n"));
    }
    std::fs::write(&path, &text).unwrap();
    let mut sys = System::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let kinds = cosim::exchange::kinds(&sys);
    let cell_cols: Vec<usize> = (0..kinds.len()).filter(|c| kinds[*c].needs_cell()).collect();
    let started = cosim::start(&mut sys).unwrap();
    let mut trace = Trace::new(started.columns()).with_cells();
    assert!(started.run(&mut trace, None).unwrap().error.is_none());
    let last = trace.rows.len() - 1;
    let value = |name: &str| text_of(&trace, last, name, &cell_cols);
    for (name, want) in [
        ("b.Float32_continuous_output", "1.5"),
        ("b.Float64_continuous_output", "0.1"),
        ("b.Int8_output", "-128"),
        ("b.UInt8_output", "255"),
        ("b.Int16_output", "-32768"),
        ("b.UInt16_output", "65535"),
        ("b.Int32_output", "-2147483648"),
        ("b.UInt32_output", "4294967295"),
        ("b.Int64_output", "-9223372036854775808"),
        ("b.UInt64_output", "18446744073709551615"),
        ("b.Boolean_output", "1"),
        ("b.String_output", "a, \"quoted\" text"),
        ("b.Binary_output", "00ff10"),
        ("b.Enumeration_output", "2"),
    ] {
        assert_eq!(value(name), want, "{name}");
    }
    // and results.csv writes them so: exact, quoted where CSV needs it, hex
    let csv = dir.path().join("results.csv");
    let mut sys = System::load(&path).unwrap();
    let started = cosim::start(&mut sys).unwrap();
    let mut sink = cosim::record::CsvSink::create(&csv, &started.columns()).unwrap().kinds(started.kinds());
    started.run(&mut sink, None).unwrap();
    drop(sink);
    let written = std::fs::read_to_string(&csv).unwrap();
    let row = written.lines().last().unwrap();
    for cell in ["-9223372036854775808", "18446744073709551615", "true", "\"a, \"\"quoted\"\" text\"", "00ff10", "1.5"]
    {
        assert!(row.contains(cell), "`{cell}` in {row}");
    }
}

fn text_of(t: &Trace, row: usize, name: &str, cell_cols: &[usize]) -> String {
    let c = t.column(name).unwrap_or_else(|| panic!("no column {name}"));
    text(t, row, c, cell_cols)
}

#[test]
fn a_connection_of_two_types_is_refused_at_its_line_and_column() {
    let fmu = reference_fmus().join("fmi3/Feedthrough.fmu");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("system.toml");
    let text = format!(
        "[experiment]\nstop_time = 1.0\nstep = 0.1\n[instances.a]\nfmu = {f:?}\n[instances.b]\nfmu = {f:?}\n[[connection]]\nfrom = \"a.Int32_output\"\nto = \"b.Float64_continuous_input\"\n",
        f = fmu.display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    let e = System::load(&path).err().expect("refused").to_string();
    assert!(e.contains("system.toml:10:6:") && e.contains("(Int32) cannot feed") && e.contains("(Float64)"), "{e}");
    // a value that does not fit its type, at its place
    let text = format!(
        "[experiment]\nstop_time = 1.0\nstep = 0.1\n[instances.a]\nfmu = {:?}\nparameters = {{ UInt8_input = 256 }}\n",
        fmu.display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    let e = System::load(&path).err().expect("refused").to_string();
    assert!(e.contains("system.toml:6:30:") && e.contains("is UInt8; 256 does not fit"), "{e}");
}

#[test]
fn arrays_are_set_and_read_whole_and_structural_parameters_in_configuration_mode() {
    let fmu = reference_fmus().join("fmi3/StateSpace.fmu");
    // three inputs, states and outputs (the structural parameters' starts):
    // x' = A x + B u, y = C x + D u with A = D = 0, B = C = I: y = u t
    let zero = "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]";
    let unit = "[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]";
    let params = format!(
        "parameters = {{ A = {zero}, B = {unit}, C = {unit}, D = {zero}, x0 = [0.0, 0.0, 0.0], u = [1.0, 2.0, 3.0] }}"
    );
    let (mut sys, _d) = one(&fmu, "stop_time = 2.0\nstep = 1.0", &params);
    let o = cosim::run(&mut sys, None, None).unwrap_or_else(|e| panic!("{e}"));
    assert!(o.error.is_none(), "{:?}", o.error);
    assert_eq!(o.trace.columns, ["time", "m.y[1]", "m.y[2]", "m.y[3]"], "one column per element");
    let last = o.trace.rows.last().unwrap();
    for (i, want) in [2.0, 4.0, 6.0].iter().enumerate() {
        assert!((last[i + 1] - want).abs() < 1e-9, "y[{}] = {} at t = 2 s", i + 1, last[i + 1]);
    }
    // an array of the wrong size is refused where the file gives it (its
    // size known once the structural parameters are set: before the run)
    let (mut sys, _d) = one(&fmu, "stop_time = 2.0\nstep = 1.0", "parameters = { u = [1.0, 2.0] }");
    let e = cosim::start(&mut sys).err().expect("two values for three elements");
    let elements = |e: &cosim::Error| {
        matches!(e, cosim::Error::Value { fault: cosim::ValueFault::Elements { elements: 3, given: 2 }, .. })
    };
    assert!(matches!(&e, cosim::Error::Given { error, .. } if elements(error)), "{e:?}");
    let e = e.to_string();
    assert!(e.contains("system.toml:6:20") && e.contains("m.u has 3 elements; 2 values were given"), "{e}");
    // a structural parameter is set in configuration mode, and the FMU's own
    // verdict reported with where the file gave it: this Reference FMU refuses
    // every single value (its setUInt64 checks nValues after counting the
    // value it reads: "Expected nValues >= 2 but was 1"), whoever imports it
    let (mut sys, _d) = one(&fmu, "stop_time = 2.0\nstep = 1.0", "parameters = { m = 2 }");
    let e = cosim::start(&mut sys).err().expect("refused by the FMU").to_string();
    assert!(e.contains("system.toml:6:20") && e.contains("fmi3SetUInt64 (setting m = 2)"), "{e}");
}

#[test]
fn what_the_engine_cannot_run_is_refused_by_name() {
    let dir = reference_fmus();
    // Clocks has Scheduled Execution only, which the master does not run
    let clocks = dir.join("fmi3/Clocks.fmu");
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("system.toml");
    std::fs::write(
        &path,
        format!("[experiment]\nstop_time = 1.0\nstep = 0.1\n[instances.m]\nfmu = {:?}\n", clocks.display().to_string()),
    )
    .unwrap();
    let e = System::load(&path).err().expect("refused").to_string();
    assert!(e.contains("Clocks.fmu: the FMU has no Co-Simulation interface (it has Scheduled Execution"), "{e}");
}
