//! SVG figures that reproduce the paper's Fig. 5 (3-D path against the
//! reference), Fig. 6 (x, y, z, ψ against time), Fig. 7 (τ_X, τ_Z, τ_N) and
//! Fig. 8 (the six estimates against the true values). NED: depth is drawn
//! positive down, as "depth".

use cosim::Outcome;
use fmu_autopilot::fmu::{ESTIMATES, ESTIMATED_PLANT_PARAMETERS};
use crate::record::Trace;
use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// At most this many points per curve (the SVG stays small).
const MAX_POINTS: usize = 3000;

fn stride(t: &Trace) -> usize {
    (t.rows.len() / MAX_POINTS).max(1)
}

fn col(t: &Trace, suffix: &str) -> Result<usize> {
    t.column_ending(suffix).ok_or_else(|| anyhow!("no `*.{suffix}` column recorded"))
}

fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad)..(hi + pad)
}

fn e<E: std::fmt::Debug>(err: E) -> anyhow::Error {
    anyhow!("plotting: {err:?}")
}

/// One panel per (title, [(column, label, colour)]), stacked.
fn panels(path: &Path, caption: &str, t: &Trace, panels: &[(&str, Vec<(usize, String, RGBColor)>)]) -> Result<()> {
    let height = 220 * panels.len() as u32 + 40;
    let root = SVGBackend::new(path, (900, height)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(caption, ("sans-serif", 20)).map_err(e)?;
    let areas = root.split_evenly((panels.len(), 1));
    let k = stride(t);
    let time = range(t.series(0));
    for (area, (title, curves)) in areas.iter().zip(panels) {
        let yr = range(curves.iter().flat_map(|(c, _, _)| t.series(*c)));
        let mut chart = ChartBuilder::on(area)
            .caption(*title, ("sans-serif", 14))
            .margin(8)
            .x_label_area_size(28)
            .y_label_area_size(60)
            .build_cartesian_2d(time.clone(), yr)
            .map_err(e)?;
        chart.configure_mesh().x_desc("time (s)").draw().map_err(e)?;
        for (c, label, colour) in curves {
            let colour = *colour;
            chart
                .draw_series(LineSeries::new(t.rows.iter().step_by(k).map(|r| (r[0], r[*c])), colour.stroke_width(2)))
                .map_err(e)?
                .label(label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
        chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

fn path_3d(path: &Path, t: &Trace) -> Result<()> {
    let [x, y, z, xd, yd, zd] = [col(t, "x")?, col(t, "y")?, col(t, "z")?, col(t, "x_d")?, col(t, "y_d")?, col(t, "z_d")?];
    let root = SVGBackend::new(path, (900, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let xr = range(t.series(x).chain(t.series(xd)));
    let yr = range(t.series(y).chain(t.series(yd)));
    let zr = range(t.series(z).chain(t.series(zd)).map(|v| -v));
    // 3-D axes: east across, height (= −depth) up, north into the page
    let mut chart = ChartBuilder::on(&root)
        .caption("Fig. 5: path (blue) and reference (red); NED, drawn with height = -depth", ("sans-serif", 18))
        .margin(20)
        .build_cartesian_3d(yr, zr, xr)
        .map_err(e)?;
    chart.with_projection(|mut p| {
        p.yaw = 0.6;
        p.pitch = 0.35;
        p.scale = 0.85;
        p.into_matrix()
    });
    chart.configure_axes().draw().map_err(e)?;
    let k = stride(t);
    chart
        .draw_series(LineSeries::new(t.rows.iter().step_by(k).map(|r| (r[yd], -r[zd], r[xd])), RED.stroke_width(2)))
        .map_err(e)?
        .label("reference")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 18, b)], RED));
    chart
        .draw_series(LineSeries::new(t.rows.iter().step_by(k).map(|r| (r[y], -r[z], r[x])), BLUE.stroke_width(2)))
        .map_err(e)?
        .label("vehicle")
        .legend(|(a, b)| PathElement::new(vec![(a, b), (a + 18, b)], BLUE));
    chart.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Write the four figures into `dir`; returns their paths.
pub fn write_all(dir: &Path, o: &Outcome) -> Result<Vec<PathBuf>> {
    let t = &o.trace;
    let mut written = Vec::new();
    let p = dir.join("fig5_path_3d.svg");
    path_3d(&p, t)?;
    written.push(p);

    let pair = |name: &str, reference: &str, unit: &str| -> Result<(String, Vec<(usize, String, RGBColor)>)> {
        Ok((
            format!("{name} ({unit})"),
            vec![(col(t, name)?, name.to_string(), BLUE), (col(t, reference)?, reference.to_string(), RED)],
        ))
    };
    let p = dir.join("fig6_position_heading.svg");
    let rows = vec![pair("x", "x_d", "m")?, pair("y", "y_d", "m")?, pair("z", "z_d", "m, depth")?, pair("psi", "psi_d", "rad")?];
    let rows: Vec<(&str, Vec<_>)> = rows.iter().map(|(a, b)| (a.as_str(), b.clone())).collect();
    panels(&p, "Fig. 6: position and heading against the reference", t, &rows)?;
    written.push(p);

    let p = dir.join("fig7_commands.svg");
    let rows: Vec<(&str, Vec<_>)> = vec![
        ("tau_X (N)", vec![(col(t, "tau_X")?, "tau_X".into(), BLUE)]),
        ("tau_Z (N)", vec![(col(t, "tau_Z")?, "tau_Z".into(), BLUE)]),
        ("tau_N (N.m)", vec![(col(t, "tau_N")?, "tau_N".into(), BLUE)]),
    ];
    panels(&p, "Fig. 7: commands", t, &rows)?;
    written.push(p);

    // Fig. 8: estimates with the true value as a constant column
    let mut t8 = Trace::new(t.columns.clone());
    t8.rows = t.rows.clone();
    let truth = |p: &str| o.parameters.iter().find(|(k, _)| k.rsplit('.').next() == Some(p)).map(|(_, v)| *v);
    let mut rows8 = Vec::new();
    for (est, param) in ESTIMATES.into_iter().zip(ESTIMATED_PLANT_PARAMETERS) {
        let c = col(t, est)?;
        let mut curves = vec![(c, est.to_string(), BLUE)];
        if let Some(v) = truth(param) {
            t8.columns.push(format!("true.{param}"));
            let idx = t8.columns.len() - 1;
            for r in &mut t8.rows {
                r.push(v);
            }
            curves.push((idx, format!("true {param} = {v}"), RED));
        }
        rows8.push((est, curves));
    }
    let p = dir.join("fig8_estimates.svg");
    panels(&p, "Fig. 8: parameter estimates against the true values", &t8, &rows8)?;
    written.push(p);
    Ok(written)
}
