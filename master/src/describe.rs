//! `gannet-master info FILE.fmu`: every variable of an FMU with causality,
//! variability, type (an array's dimensions too), unit, start and
//! description, read from the archive's model description (checked against
//! the FMI schema), and this machine's binary checked from its headers
//! without loading it: a broken one is an error, as it is for `run`. Both
//! are read from the zip file into memory: nothing is unpacked to disk and
//! no code of the archive is loaded.

use anyhow::{anyhow, Result};
use cosim::fmu::{open, unsupported, Interface, ModelDescription};
use fmi_import::{Archive, ArchiveError, Kind, Standard};
use model_description::read::{Dimension, Variable};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// The FMU archive (FMI 2.0 or 3.0)
    pub fmu: PathBuf,
}

pub fn main(args: Args) -> Result<()> {
    let (listing, binary) = text(&args)?;
    crate::out!("{listing}");
    binary
}

/// A variable's type as its standard names it, with an array's dimensions
/// (`Float64[3]`, `Float64[n, m]`: a structural parameter by name).
fn type_of(md: &ModelDescription, v: &Variable) -> String {
    let name = v.ty.name(md.fmi3);
    if v.dimensions.is_empty() {
        return name.to_string();
    }
    let dims: Vec<String> = v
        .dimensions
        .iter()
        .map(|d| match d {
            Dimension::Fixed(n) => n.to_string(),
            Dimension::Variable(vr) => md
                .variables
                .iter()
                .find(|s| s.value_reference == *vr && s.ty.is_integer())
                .map_or_else(|| vr.to_string(), |s| s.name.clone()),
        })
        .collect();
    format!("{name}[{}]", dims.join(", "))
}

/// The listing as printed, and the verdict on this machine's binary (an
/// error if it is broken; none for an archive without one for this machine).
pub fn text(args: &Args) -> Result<(String, Result<()>)> {
    let (archive, md) = open(&args.fmu)?;
    let interfaces: Vec<&str> = [
        (md.co_simulation.is_some(), "Co-Simulation"),
        (md.model_exchange.is_some(), "Model Exchange"),
        (md.scheduled_execution.is_some(), "Scheduled Execution"),
    ]
    .into_iter()
    .filter_map(|(has, name)| has.then_some(name))
    .collect();
    let mut out =
        format!("{}: {} (FMI {}; {})\n\n", args.fmu.display(), md.model_name, md.fmi_version, interfaces.join(", "));
    out.push_str(&variable_table(&md));
    if md.co_simulation.is_none() && md.model_exchange.is_none() {
        out.push_str("\nnot run by this master: the FMU has neither Co-Simulation nor Model Exchange\n");
    }
    for interface in [Interface::CoSimulation, Interface::ModelExchange] {
        if md.interface(interface == Interface::ModelExchange).is_some() {
            if let Some(why) = unsupported(&md, interface) {
                out.push_str(&format!("\nnot run by this master: {why}\n"));
                break;
            }
        }
    }
    let verdict = binary_verdict(args, &archive, &md, &mut out);
    Ok((out, verdict))
}

/// Every variable, one line each, in aligned columns; a long start value
/// listed in full below the table.
fn variable_table(md: &ModelDescription) -> String {
    let mut out = String::new();
    let header = ["name", "vr", "causality", "variability", "type", "unit", "start", "description"].map(String::from);
    let rows: Vec<[String; 8]> = std::iter::once(header)
        .chain(md.variables.iter().map(|v| {
            [
                v.name.clone(),
                v.value_reference.to_string(),
                v.causality.as_str().to_string(),
                v.variability.as_str().to_string(),
                type_of(md, v),
                v.unit.clone().unwrap_or_default(),
                v.start.join(" "),
                match v.alias_of {
                    Some(of) => format!("alias of {}: {}", md.variables[of].name, v.description),
                    None => v.description.clone(),
                },
            ]
        }))
        .collect();
    // A start longer than this (the way-point list) would widen every line
    // past a terminal's width: it is listed in full below the table.
    const START_WIDTH: usize = 20;
    let long = |r: &[String; 8]| r[6].chars().count() > START_WIDTH;
    let widths: Vec<usize> = (0..7)
        .map(|c| rows.iter().filter(|r| c != 6 || !long(r)).map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    for r in &rows {
        let mut line = String::new();
        for (c, w) in widths.iter().enumerate() {
            let cell = if c == 6 && long(r) { "(below)" } else { r[c].as_str() };
            line.push_str(&format!("{:<w$}  ", cell, w = *w));
        }
        line.push_str(&r[7]);
        out.push_str(line.trim_end());
        out.push('\n');
    }
    for r in rows.iter().filter(|r| long(r)) {
        out.push_str(&format!("\nstart of {}: {}\n", r[0], r[6]));
    }
    out
}

/// This machine's binary checked from its headers (for the first interface
/// the FMU has), the verdict noted in `out`.
fn binary_verdict(args: &Args, archive: &Archive, md: &ModelDescription, out: &mut String) -> Result<()> {
    // this machine's binary, from its headers (for the first interface it has)
    let standard = if md.fmi3 { Standard::Fmi3 } else { Standard::Fmi2 };
    let chosen = [(md.co_simulation.as_ref(), Kind::CoSimulation), (md.model_exchange.as_ref(), Kind::ModelExchange)]
        .into_iter()
        .find_map(|(i, kind)| i.map(|i| (i.model_identifier.clone(), kind)));
    match chosen {
        None => Ok(()),
        Some((identifier, kind)) => match archive.check_binary(standard, kind, &identifier) {
            Ok(binary) => {
                out.push_str(&format!("\nbinary for this machine: {binary}: can be loaded\n"));
                Ok(())
            }
            Err(ArchiveError::NoBinary { binary, found }) => {
                out.push_str(&format!(
                    "\nno binary for this machine: {binary} (the archive has {})\n",
                    found.join(", ")
                ));
                Ok(())
            }
            Err(e) => Err(anyhow!("{}: {e}", args.fmu.display())),
        },
    }
}
