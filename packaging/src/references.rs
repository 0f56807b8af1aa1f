//! Reference results that travel with each FMU, computed by our own master
//! (`gannet-master simulate` on the archive just packed):
//!
//! * in every archive, FMI-LS-REF (the layered standard of
//!   modelica/fmi-ls-ref, draft 1.0.0-rc.1, which lists experiments in the
//!   manifest): `extra/org.fmi-standard.fmi-ls-ref/fmi-ls-manifest.xml`
//!   with one experiment, its stimuli and its references as CSV files
//!   beside the manifest;
//! * the same experiment as an FMI cross-check vendor tree,
//!   `cross-check/fmus/<2.0|3.0>/<cs|me>/<platform>/gannet-mrac-fmu/<version>/<Model>/`
//!   (`<Model>.fmu`, `_in.csv`, `_ref.csv`, `_ref.opt`, `ReadMe.md`), for
//!   the importers' results that `scripts/cross_check.py` adds.
//!
//! Neither format says how a result is compared with a reference; the CSV
//! files follow the cross-check rules (time first, names quoted as in the
//! model description, comma-separated, a row at every communication point)
//! and docs/interop.md says how we compare.

use crate::error::{io, Error};
use crate::{FmuTarget, Packed, Standard, Written, MASTER_BINARY};
use serde::Serialize;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder of the layered standard inside an archive.
pub const LS_REF_DIR: &str = "extra/org.fmi-standard.fmi-ls-ref";
/// The tool name and version under which the vendor tree files the FMUs.
pub const TOOL: &str = "gannet-mrac-fmu";

/// One model's experiment.
struct Experiment {
    model: &'static str,
    description: &'static str,
    stop_time: f64,
    step: f64,
    /// For Model Exchange replays: the solver's relative tolerance.
    tolerance: f64,
    /// The recorded outputs (the cross-check rules ask for ten at most).
    references: &'static [&'static str],
}

const EXPERIMENTS: [Experiment; 5] = [
    Experiment {
        model: "GannetPlant",
        description: "60 s of steps in surge force, heave force, yaw moment and the current, \
                      from rest at 5 m depth (packaging/references/GannetPlant_in.csv)",
        stop_time: 60.0,
        step: 0.1,
        tolerance: 1e-10,
        references: &["x", "y", "z", "psi", "u", "v", "w", "r"],
    },
    Experiment {
        model: "MracAutopilot",
        description: "the measurements of the first 120 s of the paper mission (the Rust master, H = 0.01 s, \
                      sampled every 0.1 s), fed to the autopilot alone at a 0.1 s step",
        stop_time: 120.0,
        step: 0.1,
        tolerance: 1e-10,
        references: &["tau_X", "tau_Z", "tau_N", "x_d", "y_d", "z_d", "psi_d", "m_x_hat", "m_z_hat", "m_N_hat"],
    },
    Experiment {
        model: "GannetThrusters",
        description: "15 s of steps in the commanded forces and moments and in the healths: a failed stern \
                      thruster, reduced limits, a command beyond the limits (packaging/references/GannetThrusters_in.csv)",
        stop_time: 15.0,
        step: 0.01,
        tolerance: 1e-10,
        references: &["tau_X", "tau_Z", "tau_M", "tau_N", "thrust_1", "thrust_2", "thrust_3", "thrust_4", "thrust_5"],
    },
    Experiment {
        model: "GannetSensors",
        description: "30 s of a vehicle going straight, then turning, with 1 s where the DVL is 1 cm above the \
                      seabed (no bottom lock), measured with the default grade and seed \
                      (packaging/references/GannetSensors_in.csv)",
        stop_time: 30.0,
        step: 0.01,
        tolerance: 1e-10,
        references: &["z", "phi", "psi", "r", "u", "w", "x", "y", "usbl_time"],
    },
    Experiment {
        model: "GannetNavigation",
        description: "the sensors' outputs of the first 60 s of missions/sensors.toml (the Rust master, \
                      H = 0.01 s), every 0.1 s, fed to the navigation alone at that step; the Boolean \
                      `*_valid` inputs left at their start (true), as some importers read no Boolean input",
        stop_time: 60.0,
        step: 0.1,
        tolerance: 1e-9,
        references: &["x", "y", "z", "psi", "u", "w", "r", "sigma_x", "sigma_psi", "sigma_position"],
    },
];

/// One archive's reference files.
pub struct References {
    pub model: &'static str,
    pub standard: Standard,
    pub stimuli: String,
    pub references: String,
    pub opt: String,
    manifest: String,
}

impl References {
    /// The archive entries: the manifest and the two CSV files beside it.
    pub fn archive_entries(&self) -> Vec<(String, Vec<u8>)> {
        vec![
            (format!("{LS_REF_DIR}/fmi-ls-manifest.xml"), self.manifest.clone().into_bytes()),
            (format!("{LS_REF_DIR}/{}_in.csv", self.model), self.stimuli.clone().into_bytes()),
            (format!("{LS_REF_DIR}/{}_ref.csv", self.model), self.references.clone().into_bytes()),
        ]
    }
}

fn failed(what: impl Into<String>, reason: impl std::fmt::Display) -> Error {
    Error::Reference { what: what.into(), reason: reason.to_string() }
}

/// Run `out/gannet-master` with `args`; its standard error on failure.
fn master(out: &Path, args: &[&str]) -> Result<(), Error> {
    let exe = out.join(MASTER_BINARY);
    let r = Command::new(&exe).args(args).output().map_err(io(&exe, "cannot run"))?;
    if !r.status.success() {
        return Err(failed(format!("{} {}", exe.display(), args.join(" ")), String::from_utf8_lossy(&r.stderr).trim()));
    }
    Ok(())
}

/// A CSV file as (header, rows of fields), as the master writes it.
fn read_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), Error> {
    let text = fs::read_to_string(path).map_err(io(path, "cannot read"))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().split(',').map(|h| h.trim_matches('"').to_string()).collect();
    Ok((header, lines.map(|l| l.split(',').map(str::to_string).collect()).collect()))
}

/// Columns of a table (time first), as a cross-check CSV: each
/// `(column, name)` is a column of the table and the name it gets.
fn select(header: &[String], rows: &[Vec<String>], columns: &[(&str, &str)], path: &Path) -> Result<String, Error> {
    let columns: Vec<(&str, &str)> = std::iter::once(("time", "time")).chain(columns.iter().copied()).collect();
    let index: Vec<usize> = columns
        .iter()
        .map(|(c, _)| {
            header
                .iter()
                .position(|h| h == c)
                .ok_or_else(|| failed(path.display().to_string(), format!("no column `{c}`")))
        })
        .collect::<Result<_, _>>()?;
    let mut out = columns.iter().map(|(_, n)| format!("\"{n}\"")).collect::<Vec<_>>().join(",");
    out.push('\n');
    for row in rows {
        out.push_str(&index.iter().map(|&i| row[i].as_str()).collect::<Vec<_>>().join(","));
        out.push('\n');
    }
    Ok(out)
}

/// The column of missions/sensors.toml's results that feeds the
/// navigation's `input`: the sensors' output of that name, or the one
/// named without `_meas`.
fn navigation_source(input: &str) -> String {
    let output = fmu_navigation::fmu::MEASURED.iter().find(|(i, _)| *i == input).map_or(input, |(_, o)| *o);
    format!("sensors.{output}")
}

/// An FMU's stimuli from a mission: its inputs' sources (`source` names the
/// column of each) over the first `stop_time` seconds of `out/<mission>`,
/// every `step`, named as the FMU's inputs. The autopilot's are the
/// plant's outputs of the paper mission, every 0.1 s.
fn mission_stimuli(
    t: &FmuTarget,
    e: &Experiment,
    out: &Path,
    work: &Path,
    mission: &str,
    source: fn(&str) -> String,
) -> Result<String, Error> {
    let run = work.join(mission.trim_end_matches(".toml"));
    let stop = e.stop_time.to_string();
    master(
        out,
        &[
            "run",
            "--no-plots",
            "--stop-time",
            &stop,
            "--out",
            &run.to_string_lossy(),
            &out.join(mission).to_string_lossy(),
        ],
    )?;
    let (header, rows) = read_csv(&run.join("results.csv"))?;
    // Boolean inputs stay at their start: fmi-sim 0.7 reads none for FMI 3.0
    let inputs: Vec<&str> = (t.ports)()
        .iter()
        .filter(|p| p.causality == system_format::Causality::Input && p.ty != system_format::VarType::Boolean)
        .map(|p| p.name)
        .collect();
    let sources: Vec<String> = inputs.iter().map(|n| source(n)).collect();
    let columns: Vec<(&str, &str)> = sources.iter().map(String::as_str).zip(inputs.iter().copied()).collect();
    let every = (e.step / 0.01).round() as usize; // the mission's step is 0.01 s
    let sampled: Vec<Vec<String>> = rows.iter().step_by(every).cloned().collect();
    select(&header, &sampled, &columns, &run.join("results.csv"))
}

/// Every archive's reference files, from runs of `out/gannet-master` on the
/// archives in `out`.
pub fn compute(targets: &[FmuTarget], out: &Path) -> Result<Vec<References>, Error> {
    let work = out.join(".references");
    let _ = fs::remove_dir_all(&work);
    fs::create_dir_all(&work).map_err(io(&work, "cannot create"))?;
    let mut all = Vec::new();
    for t in targets {
        let e = EXPERIMENTS
            .iter()
            .find(|e| e.model == t.model_identifier)
            .ok_or_else(|| failed(t.model_identifier, "no experiment"))?;
        let stimuli = match e.model {
            "GannetPlant" => include_str!("../references/GannetPlant_in.csv").to_string(),
            "GannetThrusters" => include_str!("../references/GannetThrusters_in.csv").to_string(),
            "GannetSensors" => include_str!("../references/GannetSensors_in.csv").to_string(),
            "GannetNavigation" => mission_stimuli(t, e, out, &work, "sensors.toml", navigation_source)?,
            _ => mission_stimuli(t, e, out, &work, "paper.toml", |input| format!("plant.{input}"))?,
        };
        let stimuli_path = work.join(format!("{}_in.csv", e.model));
        fs::write(&stimuli_path, &stimuli).map_err(io(&stimuli_path, "cannot write"))?;
        for standard in [Standard::Fmi2, Standard::Fmi3] {
            let archive = out.join(standard.file_name(t.model_identifier));
            let result = work.join(format!("{}-{:?}.csv", e.model, standard));
            let (stop, step) = (e.stop_time.to_string(), e.step.to_string());
            master(
                out,
                &[
                    "simulate",
                    &archive.to_string_lossy(),
                    "--input",
                    &stimuli_path.to_string_lossy(),
                    "--stop-time",
                    &stop,
                    "--step",
                    &step,
                    "--out",
                    &result.to_string_lossy(),
                ],
            )?;
            let (header, rows) = read_csv(&result)?;
            let columns: Vec<(&str, &str)> = e.references.iter().map(|n| (*n, *n)).collect();
            let references = select(&header, &rows, &columns, &result)?;
            all.push(References {
                model: e.model,
                standard,
                stimuli: stimuli.clone(),
                opt: format!(
                    "StartTime, 0.0\nStopTime, {:?}\nStepSize, {:?}\nRelTol, {:e}\n",
                    e.stop_time, e.step, e.tolerance
                ),
                manifest: manifest(e)?,
                references,
            });
        }
    }
    let _ = fs::remove_dir_all(&work);
    Ok(all)
}

#[derive(Serialize)]
#[serde(rename = "fmiReferences")]
struct Manifest {
    #[serde(rename = "@xmlns:fmi-ls")]
    ns: &'static str,
    #[serde(rename = "@fmi-ls:fmi-ls-name")]
    name: &'static str,
    #[serde(rename = "@fmi-ls:fmi-ls-version")]
    version: &'static str,
    #[serde(rename = "@fmi-ls:fmi-ls-description")]
    description: &'static str,
    #[serde(rename = "Experiment")]
    experiments: Vec<ExperimentXml>,
}

#[derive(Serialize)]
struct ExperimentXml {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
    #[serde(rename = "@tolerance")]
    tolerance: f64,
    #[serde(rename = "@stepSize")]
    step_size: f64,
    #[serde(rename = "Stimuli")]
    stimuli: Source,
    #[serde(rename = "References")]
    references: Source,
}

#[derive(Serialize)]
struct Source {
    #[serde(rename = "@type")]
    ty: &'static str,
    #[serde(rename = "@source")]
    source: String,
}

fn manifest(e: &Experiment) -> Result<String, Error> {
    let csv = |suffix: &str| Source { ty: "text/csv", source: format!("{}_{suffix}.csv", e.model) };
    model_description::xml_document(&Manifest {
        ns: "http://fmi-standard.org/fmi-ls-manifest",
        name: "org.fmi-standard.fmi-ls-ref",
        version: "1.0.0-rc.1",
        description: "Layered Standard providing reference stimuli and results for an FMU.",
        experiments: vec![ExperimentXml {
            name: format!("{}-reference", e.model),
            description: e.description,
            start_time: 0.0,
            stop_time: e.stop_time,
            tolerance: e.tolerance,
            step_size: e.step,
            stimuli: csv("in"),
            references: csv("ref"),
        }],
    })
    .map_err(|source| Error::Xml { what: format!("{} fmi-ls-manifest.xml", e.model), source })
}

/// `out/cross-check/fmus/…`: each archive with its experiment, once per
/// interface it has, as the FMI cross-check rules lay a vendor's FMUs out.
pub fn cross_check_tree(targets: &[FmuTarget], refs: &[References], out: &Path) -> Result<Vec<Written>, Error> {
    let root = out.join("cross-check");
    let _ = fs::remove_dir_all(root.join("fmus"));
    let mut written = Vec::new();
    for r in refs {
        let t = targets.iter().find(|t| t.model_identifier == r.model).expect("a reference per target");
        let (fmi, platform) = match r.standard {
            Standard::Fmi2 => ("2.0", "linux64"),
            Standard::Fmi3 => ("3.0", "x86_64-linux"),
        };
        let kinds: &[&str] = if t.model_exchange { &["cs", "me"] } else { &["cs"] };
        for kind in kinds {
            let dir: PathBuf =
                [&root, Path::new("fmus"), Path::new(fmi), Path::new(kind), Path::new(platform), Path::new(TOOL)]
                    .iter()
                    .collect::<PathBuf>()
                    .join(env!("CARGO_PKG_VERSION"))
                    .join(r.model);
            fs::create_dir_all(&dir).map_err(io(&dir, "cannot create"))?;
            let fmu = dir.join(format!("{}.fmu", r.model));
            fs::copy(out.join(r.standard.file_name(r.model)), &fmu).map_err(io(&fmu, "cannot copy"))?;
            let readme = format!(
                "# {model}, FMI {fmi} {kind}\n\n{model}.fmu is `{file}` of gannet-mrac-fmu {version}. The experiment \
                 (also in the archive, FMI-LS-REF: `{LS_REF_DIR}/`): {model}_in.csv holds the inputs at every \
                 communication point (a step in an input is a repeated time, the later row applying from that \
                 time on); {model}_ref.csv holds the results of gannet-master {version} at every communication \
                 point; {model}_ref.opt the experiment. Model Exchange replays use the relative tolerance RelTol.\n",
                model = r.model,
                file = r.standard.file_name(r.model),
                version = env!("CARGO_PKG_VERSION"),
            );
            for (name, text) in [
                (format!("{}_in.csv", r.model), r.stimuli.as_str()),
                (format!("{}_ref.csv", r.model), r.references.as_str()),
                (format!("{}_ref.opt", r.model), r.opt.as_str()),
                ("ReadMe.md".to_string(), readme.as_str()),
            ] {
                let path = dir.join(name);
                fs::write(&path, text).map_err(io(&path, "cannot write"))?;
            }
            written.push(Written { path: dir, bytes: 0, entries: Vec::new() });
        }
    }
    Ok(written)
}
