//! The mission's figures, SVG and PNG, after the paper's: Fig. 5 (3-D path
//! against the reference), Fig. 6 (x, y, z, ψ against time), Fig. 7
//! (τ_X, τ_Z, τ_N), Fig. 8 (the six estimates against the true values), and
//! the tracking error (|p − p_d| and the heading error, way-point arrivals
//! and the scenario's events marked), which the paper states in words, and the estimation figures
//! ([`estimation`]: Fig. 11, each estimate's relative error, and Fig. 12,
//! the information matrices). NED throughout: depth z is positive down,
//! and every figure draws it growing down the page, as the paper's figures
//! (z up, depth negative) do. Variable names come from the model crates'
//! tables, written as the paper's symbols in the units' print notation
//! ([`notation`]).

pub mod estimation;
pub mod notation;
pub mod simulate;
pub mod style;

use crate::record::Trace;
use anyhow::{anyhow, Result};
use cosim::Outcome;
use fmu_autopilot::fmu::{ESTIMATED_PLANT_PARAMETERS, ESTIMATES};
// the names of the reference r_d = [x_d y_d z_d ψ_d] (REFERENCE is the colour)
use fmu_autopilot::names::{COMMANDS, MISSION_COMPLETE, REFERENCE as R_D, WAYPOINT_INDEX};
use fmu_plant::names::ETA;
use fmu_thrusters::fmu::THRUSTS;
use fmu_thrusters::names::T_MAX;
use notation::{symbol, unit, unit_of, with_unit};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::{Path, PathBuf};
pub use style::png;
use style::{canvas, e, finish, font, legend, px, solid, thin, titled, Entry, DEPTH, EVENT, MARK, REFERENCE, VEHICLE};

/// At most this many points per curve (the files stay small).
const MAX_POINTS: usize = 4000;

fn stride(t: &Trace) -> usize {
    (t.rows.len() / MAX_POINTS).max(1)
}

fn col(t: &Trace, suffix: &str) -> Result<usize> {
    t.column_ending(suffix).ok_or_else(|| anyhow!("no `*.{suffix}` column recorded"))
}

fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let pad = ((hi - lo) * 0.06).max(1e-3);
    (lo - pad)..(hi + pad)
}

fn mid(r: &std::ops::Range<f64>) -> f64 {
    (r.start + r.end) / 2.0
}

/// One panel of a time figure.
struct Panel {
    y_desc: String,
    /// (column, colour, dashed), drawn in order: the vehicle first, the
    /// reference dashed over it.
    curves: Vec<(usize, RGBColor, bool)>,
    /// Constant lines with their labels (the true values of Fig. 8).
    levels: Vec<(f64, String)>,
    /// Vertical marks with their labels (way-point arrivals).
    marks: Vec<(f64, String)>,
    /// The times of the scenario's events, marked (the legend names them).
    events: Vec<f64>,
    /// The quantity is drawn growing down the page (the depth z).
    down: bool,
}

impl Panel {
    fn new(y_desc: impl Into<String>, curves: Vec<(usize, RGBColor, bool)>) -> Self {
        Panel { y_desc: y_desc.into(), curves, levels: Vec::new(), marks: Vec::new(), events: Vec::new(), down: false }
    }
}

/// The legend's label of the events at `times` (`event at 200 s`).
fn events_label(times: &[f64]) -> String {
    let at: Vec<String> = times.iter().map(|t| format!("{} s", notation::tick(t))).collect();
    format!("{} at {}", if times.len() > 1 { "events" } else { "event" }, at.join(", "))
}

/// Panels stacked over a shared time axis, the legend above them.
fn time_figure(path: &Path, title: &str, entries: &[Entry<'_>], t: &Trace, panels: &[Panel]) -> Result<()> {
    let size = (900, 70 + 210 * panels.len() as u32);
    let mut svg = String::new();
    {
        let body = canvas(&mut svg, size, title, entries)?;
        let k = stride(t);
        let time = range(t.series(0)).start.max(0.0)..t.series(0).last().unwrap_or(1.0);
        for (i, (area, panel)) in body.split_evenly((panels.len(), 1)).iter().zip(panels).enumerate() {
            // a quantity drawn down the page is drawn as its negative,
            // its ticks labelled with the quantity
            let sign = if panel.down { -1.0 } else { 1.0 };
            let values = panel.curves.iter().flat_map(|(c, _, _)| t.series(*c)).chain(panel.levels.iter().map(|l| l.0));
            let yr = range(values.map(|v| sign * v));
            let mut chart = style::panel(area).build_cartesian_2d(time.clone(), yr.clone()).map_err(e)?;
            let mut mesh = chart.configure_mesh();
            style::time_mesh(&mut mesh, &panel.y_desc, i + 1 == panels.len());
            if panel.down {
                mesh.y_label_formatter(&notation::depth_tick);
            }
            mesh.draw().map_err(e)?;
            for &tm in &panel.events {
                let line = [(tm, yr.start), (tm, yr.end)];
                chart.draw_series(DashedLineSeries::new(line, px(7), px(4), solid(EVENT))).map_err(e)?;
            }
            for &(tm, ref label) in &panel.marks {
                let line = [(tm, yr.start), (tm, yr.end)];
                chart.draw_series(DashedLineSeries::new(line, px(3), px(3), thin(MARK))).map_err(e)?;
                let style = font(10).color(&MARK).pos(Pos::new(HPos::Center, VPos::Bottom));
                chart.draw_series(std::iter::once(Text::new(label.clone(), (tm, yr.end), style))).map_err(e)?;
            }
            for &(c, colour, dashed) in &panel.curves {
                let points = t.rows.iter().step_by(k).map(|r| (r[0], sign * r[c]));
                if dashed {
                    chart.draw_series(DashedLineSeries::new(points, px(7), px(4), solid(colour))).map_err(e)?;
                } else {
                    chart.draw_series(LineSeries::new(points, solid(colour))).map_err(e)?;
                }
            }
            for (v, label) in &panel.levels {
                let line = [(time.start, *v), (time.end, *v)];
                chart.draw_series(DashedLineSeries::new(line, px(7), px(4), solid(REFERENCE))).map_err(e)?;
                let style = font(11).color(&REFERENCE).pos(Pos::new(HPos::Right, VPos::Bottom));
                let at = (time.end - (time.end - time.start) * 0.01, *v + (yr.end - yr.start) * 0.02);
                chart.draw_series(std::iter::once(Text::new(label.clone(), at, style))).map_err(e)?;
            }
        }
        body.present().map_err(e)?;
    }
    finish(svg, path, size)
}

fn path_3d(path: &Path, t: &Trace) -> Result<()> {
    let [x, y, z, xd, yd, zd] =
        [col(t, ETA[0])?, col(t, ETA[1])?, col(t, ETA[2])?, col(t, R_D[0])?, col(t, R_D[1])?, col(t, R_D[2])?];
    let size = (900, 800);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (px(size.0), px(size.1))).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let root = titled(&root, "Fig. 5: the vehicle's path against the reference, in 3-D (NED)")?;
        let (top, body) = root.split_vertically(px(28));
        legend(&top, &[Entry::line("vehicle", VEHICLE), Entry::dashed("reference", REFERENCE)])?;
        // east across, north into the page, and up the height −z, whose
        // ticks are labelled with the depth z (positive down)
        let (er, nr) = (range(t.series(y).chain(t.series(yd))), range(t.series(x).chain(t.series(xd))));
        let hr = range(t.series(z).chain(t.series(zd)).map(|v| -v));
        let mut chart =
            ChartBuilder::on(&body).margin(px(24)).build_cartesian_3d(er.clone(), hr.clone(), nr.clone()).map_err(e)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.3;
            p.scale = 0.8;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style(font(11))
            .x_formatter(&notation::tick)
            .y_formatter(&notation::depth_tick)
            .z_formatter(&notation::tick)
            .light_grid_style(BLACK.mix(0.05))
            .bold_grid_style(BLACK.mix(0.12))
            .max_light_lines(2)
            .draw()
            .map_err(e)?;
        // each axis title beyond its tick labels: the east axis runs along
        // the front at north = max, the north axis at east = max, the
        // depth axis up the back corner, its title along it
        let out = |r: &std::ops::Range<f64>, k: f64| r.end + (r.end - r.start) * k;
        let style = font(13).pos(Pos::new(HPos::Center, VPos::Center));
        let titles = [
            ("east y (m)", (mid(&er), hr.start, out(&nr, 0.22)), style.clone()),
            ("north x (m)", (out(&er, 0.2), hr.start, mid(&nr)), style.clone()),
            (
                DEPTH,
                (er.start - (er.end - er.start) * 0.14, mid(&hr), nr.end),
                style.transform(FontTransform::Rotate270),
            ),
        ];
        chart
            .draw_series(titles.iter().map(|(s, at, style)| Text::new(s.to_string(), *at, style.clone())))
            .map_err(e)?;
        let k = stride(t);
        chart
            .draw_series(LineSeries::new(t.rows.iter().step_by(k).map(|r| (r[y], -r[z], r[x])), solid(VEHICLE)))
            .map_err(e)?;
        let reference = t.rows.iter().step_by(k).map(|r| (r[yd], -r[zd], r[xd]));
        chart.draw_series(DashedLineSeries::new(reference, px(7), px(4), solid(REFERENCE))).map_err(e)?;
        root.present().map_err(e)?;
    }
    finish(svg, path, size)
}

/// `t` with columns added (derived series, constants).
fn extended(t: &Trace, added: Vec<(String, Vec<f64>)>) -> Trace {
    let mut out = Trace::new(t.columns.clone());
    out.rows = t.rows.clone();
    for (name, values) in added {
        out.columns.push(name);
        for (r, v) in out.rows.iter_mut().zip(values) {
            r.push(v);
        }
    }
    out
}

/// Way-point arrivals: the times `waypoint_index` moves on, labelled with
/// the index of the way-point reached (in `waypoints`, the start 0).
fn arrivals(t: &Trace) -> Result<Vec<(f64, String)>> {
    let c = col(t, WAYPOINT_INDEX)?;
    let done = col(t, MISSION_COMPLETE)?;
    let mut out = Vec::new();
    for w in t.rows.windows(2) {
        if w[1][c] > w[0][c] || (w[1][done] != 0.0 && w[0][done] == 0.0) {
            out.push((w[1][0], format!("{}", w[0][c] as i64)));
        }
    }
    Ok(out)
}

type Figure<'a> = Box<dyn FnOnce() -> Result<PathBuf> + Send + 'a>;

/// Fig. 10, for a run with thrusters: each thruster's thrust against its
/// limits (±T_max_i), the events marked.
fn thrust_figure<'a>(dir: &'a Path, o: &'a Outcome) -> Result<Option<Figure<'a>>> {
    let t = &o.trace;
    if t.column_ending(THRUSTS[0]).is_none() {
        return Ok(None);
    }
    let mut panels = Vec::new();
    for (i, name) in THRUSTS.iter().enumerate() {
        let mut panel = Panel::new(format!("{name} (N)"), vec![(col(t, name)?, VEHICLE, false)]);
        let limit = T_MAX[i];
        if let Some((_, v)) = o.parameters.iter().find(|(k, _)| k.rsplit('.').next() == Some(limit)) {
            panel.levels.push((*v, format!("±{limit} = {v} N")));
            panel.levels.push((-*v, String::new()));
        }
        panel.events.clone_from(&o.event_times);
        panels.push(panel);
    }
    Ok(Some(Box::new(move || {
        let p = dir.join("fig10_thrust.svg");
        let events = events_label(&o.event_times);
        let mut entries = vec![Entry::line("thrust", VEHICLE), Entry::dashed("limit", REFERENCE)];
        if !o.event_times.is_empty() {
            entries.push(Entry::dashed(&events, EVENT));
        }
        time_figure(&p, "Fig. 10 (not in the paper): each thruster's thrust within its limits", &entries, t, &panels)?;
        Ok(p)
    })))
}

/// Write the five figures (six with thrusters) into `dir`, each as SVG and
/// PNG; returns the SVG paths (each PNG sits beside its SVG).
pub fn write_all(dir: &Path, o: &Outcome) -> Result<Vec<PathBuf>> {
    let t = &o.trace;
    // each figure is drawn on a thread of its own: rendering the PNGs is
    // most of a run's time, and the figures share nothing but the trace
    let mut figures: Vec<Figure<'_>> = vec![
        Box::new(|| {
            let p = dir.join("fig5_path_3d.svg");
            path_3d(&p, t)?;
            Ok(p)
        }),
        position_figure(dir, t)?,
        commands_figure(dir, t)?,
        estimates_figure(dir, o)?,
        tracking_error_figure(dir, o)?,
    ];
    if let Some(f) = thrust_figure(dir, o)? {
        figures.push(f);
    }
    if t.column_ending(ESTIMATES[0]).is_some() {
        figures.push(Box::new(move || {
            let p = dir.join("fig11_estimation_error.svg");
            estimation::error_figure(&p, t, &o.parameters)?;
            Ok(p)
        }));
        let info = crate::information::information(t, &o.parameters).unwrap_or_default();
        if !info.is_empty() {
            figures.push(Box::new(move || {
                let p = dir.join("fig12_information.svg");
                estimation::information_figure(&p, &info)?;
                Ok(p)
            }));
        }
    }
    std::thread::scope(|scope| {
        let handles: Vec<_> = figures.into_iter().map(|f| scope.spawn(f)).collect();
        handles.into_iter().map(|h| h.join().map_err(|_| anyhow!("drawing a figure panicked"))?).collect()
    })
}

/// Fig. 6: x, y, z and ψ against their references.
fn position_figure<'a>(dir: &'a Path, t: &'a Trace) -> Result<Figure<'a>> {
    let pair = |name: &str, reference: &str, desc: &str| -> Result<Panel> {
        Ok(Panel::new(desc, vec![(col(t, name)?, VEHICLE, false), (col(t, reference)?, REFERENCE, true)]))
    };
    let mut depth = pair(ETA[2], R_D[2], DEPTH)?;
    depth.down = true;
    let panels = [
        pair(ETA[0], R_D[0], "north x (m)")?,
        pair(ETA[1], R_D[1], "east y (m)")?,
        depth,
        pair(ETA[5], R_D[3], "heading ψ (rad)")?,
    ];
    Ok(Box::new(move || {
        let p = dir.join("fig6_position_heading.svg");
        let both = [Entry::line("vehicle", VEHICLE), Entry::dashed("reference", REFERENCE)];
        time_figure(&p, "Fig. 6: position and heading against the reference", &both, t, &panels)?;
        Ok(p)
    }))
}

/// Fig. 7: the autopilot's τ_X, τ_Z, τ_N.
fn commands_figure<'a>(dir: &'a Path, t: &'a Trace) -> Result<Figure<'a>> {
    let panels = [
        Panel::new("surge force τ_X (N)", vec![(col(t, COMMANDS[0])?, VEHICLE, false)]),
        Panel::new("heave force τ_Z (N)", vec![(col(t, COMMANDS[1])?, VEHICLE, false)]),
        Panel::new("yaw moment τ_N (N·m)", vec![(col(t, COMMANDS[2])?, VEHICLE, false)]),
    ];
    Ok(Box::new(move || {
        let p = dir.join("fig7_commands.svg");
        time_figure(&p, "Fig. 7: the autopilot's commands", &[Entry::line("command", VEHICLE)], t, &panels)?;
        Ok(p)
    }))
}

/// Fig. 8: each estimate the law adapts, with the plant's true value.
fn estimates_figure<'a>(dir: &'a Path, o: &'a Outcome) -> Result<Figure<'a>> {
    let t = &o.trace;
    let truth = |p: &str| o.parameters.iter().find(|(k, _)| k.rsplit('.').next() == Some(p)).map(|(_, v)| *v);
    let mut panels = Vec::new();
    for i in estimation::estimated(t) {
        let (est, param) = (ESTIMATES[i], ESTIMATED_PLANT_PARAMETERS[i]);
        let u = unit_of(param);
        let mut panel = Panel::new(with_unit(&symbol(est), u), vec![(col(t, est)?, VEHICLE, false)]);
        if let Some(v) = truth(param) {
            let value = format!("{} {}", notation::tick(&v), u.map(unit).unwrap_or_default());
            // named as the estimate (d_x for d̂_x), with the plant's own name where it differs
            let named = est.strip_suffix("_hat").unwrap_or(est);
            let plant = if named == param { String::new() } else { format!(" (plant parameter {param})") };
            panel.levels.push((v, format!("true {} = {}{plant}", symbol(named), value.trim_end())));
        }
        panels.push(panel);
    }
    Ok(Box::new(move || {
        let p = dir.join("fig8_estimates.svg");
        let entries = [Entry::line("estimate", VEHICLE), Entry::dashed("true value (the plant's)", REFERENCE)];
        time_figure(&p, "Fig. 8: parameter estimates against the plant's true values", &entries, t, &panels)?;
        Ok(p)
    }))
}

/// Fig. 9: |p − p_d| and ψ − ψ_d, with the way-point arrivals and events.
fn tracking_error_figure<'a>(dir: &'a Path, o: &'a Outcome) -> Result<Figure<'a>> {
    let t = &o.trace;
    let [x, y, z, xd, yd, zd, psi, psid] = [
        col(t, ETA[0])?,
        col(t, ETA[1])?,
        col(t, ETA[2])?,
        col(t, R_D[0])?,
        col(t, R_D[1])?,
        col(t, R_D[2])?,
        col(t, ETA[5])?,
        col(t, R_D[3])?,
    ];
    let distance: Vec<f64> = t
        .rows
        .iter()
        .map(|r| ((r[x] - r[xd]).powi(2) + (r[y] - r[yd]).powi(2) + (r[z] - r[zd]).powi(2)).sqrt())
        .collect();
    let wrap = |a: f64| (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let heading: Vec<f64> = t.rows.iter().map(|r| wrap(r[psi] - r[psid])).collect();
    let te = extended(t, vec![("error.position".into(), distance), ("error.heading".into(), heading)]);
    let marks = arrivals(t)?;
    let mut panels = [
        Panel::new("|p − p_d| (m)", vec![(col(&te, "position")?, VEHICLE, false)]),
        Panel::new("ψ − ψ_d (rad)", vec![(col(&te, "heading")?, VEHICLE, false)]),
    ];
    for panel in &mut panels {
        panel.marks = marks.clone();
        panel.events.clone_from(&o.event_times);
    }
    Ok(Box::new(move || {
        let p = dir.join("fig9_tracking_error.svg");
        let events = events_label(&o.event_times);
        let mut entries =
            vec![Entry::line("error", VEHICLE), Entry::dashed("arrival at way-point k (the start is 0)", MARK)];
        if !o.event_times.is_empty() {
            entries.push(Entry::dashed(&events, EVENT));
        }
        let title = "Fig. 9 (not in the paper): the tracking error, way-point arrivals marked";
        time_figure(&p, title, &entries, &te, &panels)?;
        Ok(p)
    }))
}
