//! `simulate --plot FILE.svg` (fmusim's `--show-plot`, as files): the
//! first [`MAX_PANELS`] recorded outputs that are numbers (Booleans as 0
//! and 1; Strings and Binaries are left out), one panel each over the
//! run's time, drawn as the mission figures are ([`super::style`]), in
//! FILE.svg and a PNG beside it. A continuous variable is drawn as a line
//! through its rows; a discrete one (an integer, a Boolean, a discrete
//! Real) as steps, each value held until the next row. Each panel's axis
//! names the column and its unit.

use super::style::{self, canvas, e, finish, solid, Entry, VEHICLE};
use crate::fmu::{Fmu, VarInfo};
use crate::record::{Kind, Trace};
use anyhow::{bail, Context, Result};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// At most this many panels, as fmusim's plot.
pub const MAX_PANELS: usize = 8;

/// At most this many points of a continuous curve.
const MAX_POINTS: usize = 4000;

/// One column to draw.
pub struct Series {
    pub column: usize,
    pub label: String,
    /// Drawn as steps (a discrete variable).
    pub steps: bool,
}

/// Refuse a plot file that is not `.svg` (its PNG goes beside it).
pub fn check(path: &Path) -> Result<()> {
    if !path.extension().is_some_and(|x| x.eq_ignore_ascii_case("svg")) {
        bail!("--plot {}: must name an .svg file (its PNG is written beside it)", path.display());
    }
    if path.is_dir() {
        bail!("--plot {}: is a folder", path.display());
    }
    Ok(())
}

/// The variable of a recorded column (`y`, or `y[2]` of the array `y`).
fn variable<'a>(fmu: &'a Fmu, column: &str) -> Option<&'a VarInfo> {
    fmu.var(column).or_else(|| fmu.var(column.split_once('[')?.0))
}

/// The columns to draw: the first [`MAX_PANELS`] numeric columns after
/// `time`, with their units; how many numeric columns there were.
pub fn choose(fmu: &Fmu, columns: &[String], kinds: &[Kind]) -> (Vec<Series>, usize) {
    let numeric: Vec<usize> =
        (1..columns.len()).filter(|&c| !matches!(kinds.get(c), Some(Kind::Text | Kind::Bytes))).collect();
    let series = numeric
        .iter()
        .take(MAX_PANELS)
        .map(|&c| {
            let var = variable(fmu, &columns[c]);
            let unit = var
                .and_then(|v| fmu.description.variables.iter().find(|d| d.name == v.name).and_then(|d| d.unit.clone()));
            let label = match unit {
                Some(u) if !u.is_empty() => format!("{} ({u})", columns[c]),
                _ => columns[c].clone(),
            };
            let steps = matches!(kinds.get(c), Some(Kind::Integer | Kind::Wide | Kind::Boolean))
                || var.is_some_and(VarInfo::is_discrete);
            Series { column: c, label, steps }
        })
        .collect();
    (series, numeric.len())
}

/// What `--plot` draws: the series chosen, out of how many numeric
/// columns, and the model's name for the title.
pub struct Plotted {
    series: Vec<Series>,
    of: usize,
    model_name: String,
}

impl Plotted {
    /// The series of `fmu`'s recorded `columns` ([`choose`]).
    pub fn choose(fmu: &Fmu, columns: &[String], kinds: &[Kind]) -> Plotted {
        let (series, of) = choose(fmu, columns, kinds);
        Plotted { series, of, model_name: fmu.model_name.clone() }
    }

    /// Draw them from the rows of `t` ([`draw`]), the title saying how
    /// many outputs are left out; returns the SVG's path.
    pub fn draw(&self, path: &Path, t: &Trace) -> Result<PathBuf> {
        let (name, shown, of) = (&self.model_name, self.series.len(), self.of);
        let title = match of {
            n if n > shown => format!("{name}: the first {shown} of its {n} outputs"),
            _ => format!("{name}: its outputs"),
        };
        draw(path, &title, t, &self.series)
    }
}

/// The range of the finite values, padded as the mission figures' are.
fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return -1.0..1.0;
    }
    let pad = ((hi - lo) * 0.06).max(1e-3 * hi.abs().max(1.0));
    (lo - pad)..(hi + pad)
}

/// The points of one series: a continuous one every k-th row (and the
/// last), a discrete one as steps at each change; rows whose value is not
/// finite are left out.
fn points(t: &Trace, s: &Series) -> Vec<(f64, f64)> {
    let rows = &t.rows;
    let mut out = Vec::new();
    if s.steps {
        for (i, r) in rows.iter().enumerate() {
            let v = r[s.column];
            if let Some(prev) = i.checked_sub(1).map(|p| rows[p][s.column]) {
                if prev != v && prev.is_finite() {
                    out.push((r[0], prev));
                }
            }
            if i == 0 || i + 1 == rows.len() || rows[i - 1][s.column] != v {
                out.push((r[0], v));
            }
        }
    } else {
        let k = (rows.len() / MAX_POINTS).max(1);
        let last = rows.len().saturating_sub(1);
        out.extend(rows.iter().enumerate().filter(|(i, _)| i % k == 0 || *i == last).map(|(_, r)| (r[0], r[s.column])));
    }
    out.retain(|p| p.1.is_finite());
    out
}

/// Draw `series` of `t` into `path` (an .svg) and the PNG beside it, each
/// written aside and moved into place; returns the SVG's path.
pub fn draw(path: &Path, title: &str, t: &Trace, series: &[Series]) -> Result<PathBuf> {
    if series.is_empty() {
        bail!("--plot {}: the FMU records no output that is a number: nothing to draw", path.display());
    }
    let size = (900, 70 + 180 * series.len() as u32);
    let mut svg = String::new();
    {
        let body = canvas(&mut svg, size, title, &[Entry::line("output", VEHICLE)])?;
        let first = t.rows.first().map_or(0.0, |r| r[0]);
        let last = t.rows.last().map_or(1.0, |r| r[0]);
        let time = if last > first { first..last } else { first..first + 1.0 };
        for (i, (area, s)) in body.split_evenly((series.len(), 1)).iter().zip(series).enumerate() {
            let yr = range(t.series(s.column));
            let mut chart = style::panel(area).build_cartesian_2d(time.clone(), yr).map_err(e)?;
            let mut mesh = chart.configure_mesh();
            style::time_mesh(&mut mesh, &s.label, i + 1 == series.len());
            mesh.draw().map_err(e)?;
            chart.draw_series(LineSeries::new(points(t, s), solid(VEHICLE))).map_err(e)?;
        }
        body.present().map_err(e)?;
    }
    // drawn beside the target under a name of this process, then renamed
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let partial = path.with_file_name(format!(".{name}.partial-{}.svg", std::process::id()));
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(|| format!("{}: cannot create", parent.display()))?;
    }
    let drawn = finish(svg, &partial, size).and_then(|()| {
        std::fs::rename(partial.with_extension("png"), path.with_extension("png"))
            .with_context(|| format!("{}: cannot write", path.with_extension("png").display()))?;
        std::fs::rename(&partial, path).with_context(|| format!("{}: cannot write", path.display()))
    });
    if drawn.is_err() {
        let _ = std::fs::remove_file(&partial);
        let _ = std::fs::remove_file(partial.with_extension("png"));
    }
    drawn.map(|()| path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(values: &[(f64, f64)]) -> Trace {
        let mut t = Trace::new(vec!["time".into(), "y".into()]);
        t.rows = values.iter().map(|&(a, b)| vec![a, b]).collect();
        t
    }

    #[test]
    fn a_discrete_series_is_drawn_as_steps_at_its_changes() {
        let t = trace(&[(0.0, 1.0), (1.0, 1.0), (2.0, 3.0), (3.0, 3.0)]);
        let s = Series { column: 1, label: "y".into(), steps: true };
        assert_eq!(points(&t, &s), vec![(0.0, 1.0), (2.0, 1.0), (2.0, 3.0), (3.0, 3.0)]);
        let line = Series { steps: false, ..s };
        assert_eq!(points(&t, &line).len(), 4);
    }

    #[test]
    fn values_that_are_not_finite_are_left_out_of_the_points_and_the_range() {
        let t = trace(&[(0.0, 1.0), (1.0, f64::NAN), (2.0, f64::INFINITY), (3.0, 2.0)]);
        let s = Series { column: 1, label: "y".into(), steps: false };
        assert_eq!(points(&t, &s), vec![(0.0, 1.0), (3.0, 2.0)]);
        let r = range(t.series(1));
        assert!(r.start < 1.0 && r.end > 2.0 && r.end < 3.0, "{r:?}");
        assert_eq!(range([f64::NAN].into_iter()), -1.0..1.0);
    }

    #[test]
    fn a_plot_file_must_be_an_svg() {
        assert!(check(Path::new("out/plot.svg")).is_ok());
        let e = check(Path::new("out/plot.png")).unwrap_err().to_string();
        assert!(e.contains("must name an .svg file"), "{e}");
    }
}
