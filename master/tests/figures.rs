//! The figures as a reader meets them: every axis names its quantity and
//! unit in print notation, the legend sits above the data, the lines are
//! drawn at four times the shown resolution, each PNG renders the SVG with
//! the vehicle's and the reference's colours in it, the scenario's events
//! are marked, and the ticks stand at round values, each labelled once, in
//! its shortest form, inside the figure.

mod common;

use master::campaign::RunOptions;
use master::system::Overrides;
use quick_xml::events::Event;
use std::path::Path;

/// A `<text>` of an SVG: where it is, how it is set, what it says.
struct SvgText {
    x: f64,
    y: f64,
    anchor: String,
    size: f64,
    rotated: bool,
    text: String,
}

/// A polyline of an SVG that is not black: its colour and points.
struct SvgLine {
    stroke: String,
    points: Vec<(f64, f64)>,
}

/// The `<text>`s of an SVG, and its coloured polylines.
fn read_svg(path: &Path) -> (String, Vec<SvgText>, Vec<SvgLine>) {
    let svg = std::fs::read_to_string(path).unwrap();
    let mut reader = quick_xml::Reader::from_str(&svg);
    let (mut texts, mut lines) = (Vec::new(), Vec::new());
    let mut open = None;
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let attr = |k: &[u8]| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == k)
                        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                };
                let num = |k: &[u8]| attr(k).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
                match e.name().as_ref() {
                    b"text" => {
                        let (anchor, rotated) =
                            (attr(b"text-anchor").unwrap_or_default(), attr(b"transform").is_some());
                        open = Some(SvgText {
                            x: num(b"x"),
                            y: num(b"y"),
                            anchor,
                            size: num(b"font-size"),
                            rotated,
                            text: String::new(),
                        });
                    }
                    b"polyline" if attr(b"stroke").as_deref() != Some("#000000") => {
                        let points = attr(b"points").unwrap_or_default();
                        let pts = points
                            .split_whitespace()
                            .filter_map(|p| p.split_once(','))
                            .map(|(x, y)| (x.parse().unwrap(), y.parse().unwrap()));
                        lines.push(SvgLine { stroke: attr(b"stroke").unwrap_or_default(), points: pts.collect() });
                    }
                    _ => {}
                }
            }
            Event::Text(t) => {
                if let Some(mut text) = open.take() {
                    text.text = t.unescape().unwrap().trim().to_string();
                    texts.push(text);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (svg, texts, lines)
}

#[test]
fn every_figure_names_its_axes_keeps_its_legend_clear_and_renders() {
    let dir = tempfile::Builder::new().prefix("gannet-figures-").tempdir().unwrap();
    let dir = dir.path();
    let _ = std::fs::remove_dir_all(dir);
    let (system, _sys_dir) = common::system_file("figures", &common::paper());
    let overrides = Overrides { stop_time: Some(150.0), ..Default::default() };
    master::capture::install(false);
    let (_, files) = master::run_system(&system, &overrides, dir, true, false).unwrap();
    let names: Vec<String> =
        files.plots.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(
        names,
        [
            "fig5_path_3d.svg",
            "fig6_position_heading.svg",
            "fig7_commands.svg",
            "fig8_estimates.svg",
            "fig9_tracking_error.svg",
            "fig11_estimation_error.svg",
            "fig12_information.svg"
        ]
    );
    let wanted: [&[&str]; 7] = [
        &["Fig. 5", "east y (m)", "north x (m)", "depth z (m, positive down)", "vehicle", "reference"],
        &[
            "Fig. 6",
            "north x (m)",
            "east y (m)",
            "depth z (m, positive down)",
            "heading ψ (rad)",
            "time t (s)",
            "vehicle",
            "reference",
        ],
        &["Fig. 7", "surge force τ_X (N)", "heave force τ_Z (N)", "yaw moment τ_N (N·m)", "time t (s)"], // one curve a panel: no legend
        &[
            "Fig. 8",
            "m\u{302}_x (kg)",
            "m\u{302}_N (kg·m²)",
            "true m_x = 49.5 kg",
            "true d_N = 10 kg·m² (plant parameter d_quad_N)",
            "estimate",
        ],
        &["Fig. 9", "|p − p_d| (m)", "ψ − ψ_d (rad)", "1", "arrival at way-point k (the start is 0)"],
        &[
            "Fig. 11",
            "surge: |p̂ − p| / |p|",
            "yaw: |p̂ − p| / |p|",
            "m (inertia)",
            "d (quadratic damping)",
            "time t (s)",
        ],
        &["Fig. 12", "surge eigenvalues (N²·s)", "yaw eigenvalues (N²·m²·s)", "largest", "time t (s)"],
    ];
    // the paper's regressor: the extended estimates are not drawn
    let (_, fig8, _) = read_svg(&files.plots[3]);
    assert!(!fig8.iter().any(|t| t.text.starts_with("d\u{302}_lin_x")), "Fig. 8 draws only the law's estimates");
    // the code's names and the FMU tables' units are not what a reader reads
    for t in &fig8 {
        assert!(
            !t.text.contains("_hat") && !t.text.contains("kg.m2") && !t.text.contains("N.m"),
            "Fig. 8: `{}`",
            t.text
        );
    }
    // depth down the page: Fig. 6's depth ticks grow downward
    let (_, fig6, _) = read_svg(&files.plots[1]);
    let depth_axis = fig6.iter().find(|t| t.text.starts_with("depth z")).unwrap().y;
    let mut ticks: Vec<(f64, f64)> = fig6
        .iter()
        .filter(|t| t.anchor == "end" && (t.y - depth_axis).abs() < 500.0)
        .map(|t| (t.y, value(&t.text)))
        .collect();
    ticks.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(ticks.len() > 2 && ticks.windows(2).all(|w| w[1].1 > w[0].1), "Fig. 6: depth ticks from the top {ticks:?}");
    for (svg_path, want) in files.plots.iter().zip(wanted) {
        assert_eq!(degenerate_paths(svg_path), Vec::<String>::new());
        let (svg, texts, lines) = read_svg(svg_path);
        for w in want {
            let found = texts.iter().any(|t| {
                t.text == *w
                    || (w.starts_with("Fig.") && t.text.starts_with(&format!("{w}:"))
                        || t.text.starts_with(&format!("{w} (")))
            });
            assert!(
                found,
                "{}: no text `{w}` in {:?}",
                svg_path.display(),
                texts.iter().map(|t| &t.text).collect::<Vec<_>>()
            );
        }
        // drawn at 4:1, shown at 1:1
        let head = &svg[..svg.find('>').unwrap()];
        let num = |k: &str| -> f64 {
            head.split(&format!("{k}=\"")).nth(1).unwrap().split('"').next().unwrap().parse().unwrap()
        };
        let view: Vec<f64> = head
            .split("viewBox=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .split(' ')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!((view[2], view[3]), (4.0 * num("width"), 4.0 * num("height")), "{head}");
        // the legend (the texts naming the series) is above every data line
        let legend_y = texts
            .iter()
            .filter(|t| {
                ["vehicle", "command", "estimate", "error", "m (inertia)", "largest"].contains(&t.text.as_str())
            })
            .map(|t| t.y)
            .fold(f64::NAN, f64::max);
        // one time axis, named once: under the lowest panel
        let time_labels = texts.iter().filter(|t| t.text == "time t (s)").count();
        assert!(time_labels <= 1, "{}: `time t (s)` said {time_labels} times", svg_path.display());
        if legend_y.is_nan() {
            // a figure of one kind of curve has no legend: a one-entry legend says nothing
            assert!(svg_path.ends_with("fig7_commands.svg"), "{}: no legend", svg_path.display());
            continue;
        }
        // (the legend's own line samples sit at its text's height)
        let data = lines.iter().filter(|l| !l.points.iter().all(|p| p.1 == legend_y));
        let data_top = data.flat_map(|l| &l.points).map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert!(legend_y < data_top, "{}: legend at y = {legend_y}, data from y = {data_top}", svg_path.display());

        let png = resvg::tiny_skia::Pixmap::load_png(svg_path.with_extension("png")).unwrap();
        assert_eq!((png.width() as f64, png.height() as f64), (2.0 * num("width"), 2.0 * num("height")));
        let colour = |r: u8, g: u8, b: u8| {
            png.pixels()
                .iter()
                .filter(|p| p.red().abs_diff(r) < 40 && p.green().abs_diff(g) < 40 && p.blue().abs_diff(b) < 40)
                .count()
        };
        let dark = png.pixels().iter().filter(|p| p.red() < 60 && p.green() < 60 && p.blue() < 60).count();
        assert!(colour(0x1f, 0x5f, 0xbf) > 500, "{}: the blue line is not in the PNG", svg_path.display());
        assert!(dark > 2000, "{}: no text rendered in the PNG ({dark} dark pixels)", svg_path.display());
    }
    // the reference in red where there is one
    for f in ["fig5_path_3d.png", "fig6_position_heading.png", "fig8_estimates.png"] {
        let png = resvg::tiny_skia::Pixmap::load_png(dir.join(f)).unwrap();
        let red = png.pixels().iter().filter(|p| p.red() > 180 && p.green() < 90 && p.blue() < 90).count();
        assert!(red > 500, "{f}: the dashed reference is not in the PNG ({red})");
    }
}

/// The number a tick label stands for: `0.3`, `−0.05`, `10⁻⁴`, `2·10⁻⁶`.
fn value(label: &str) -> f64 {
    let plain = label.replace('−', "-");
    if let Ok(v) = plain.parse() {
        return v;
    }
    let (m, power) = plain.split_once("10").unwrap_or_else(|| panic!("`{label}` is not a number"));
    let exponent: String = power
        .chars()
        .map(|c| match c {
            '⁻' => '-',
            '¹' => '1',
            '²' => '2',
            '³' => '3',
            c => char::from_digit((c as u32).wrapping_sub(0x2070), 10)
                .unwrap_or_else(|| panic!("`{label}` is not a number")),
        })
        .collect();
    let m: f64 = if m.is_empty() { 1.0 } else { m.trim_end_matches('·').parse().unwrap() };
    m * 10f64.powi(exponent.parse().unwrap())
}

/// Check the tick labels of one figure: the numbers of each axis (those
/// right-aligned at one x, the y axis; those centred on one row, the x
/// axis) are each in their shortest round-trip form (`0.3`, not
/// `0.30000000000000004`; `1`, not `1.0`), distinct, inside the figure, and
/// clear of the y axis's title. Returns what is wrong.
/// The polylines of an SVG (of any colour) whose points are all one
/// point: paths the renderer cannot stroke ("path stroking failed").
fn degenerate_paths(path: &Path) -> Vec<String> {
    let svg = std::fs::read_to_string(path).unwrap();
    svg.split("<polyline")
        .skip(1)
        .filter_map(|p| p.split("points=\"").nth(1)?.split('"').next())
        .filter(|pts| {
            let mut it = pts.split_whitespace();
            let first = it.next();
            first.is_some() && it.all(|p| Some(p) == first)
        })
        .map(|pts| format!("{}: a polyline of one point: {pts}", path.display()))
        .collect()
}

fn check_ticks(path: &Path) -> Vec<String> {
    let (svg, texts, _) = read_svg(path);
    let width: f64 = svg.split("viewBox=\"0 0 ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let numeric = |t: &&SvgText| {
        !t.rotated && !t.text.is_empty() && t.text.chars().all(|c| c.is_ascii_digit() || "−-.e·⁻⁰¹²³⁴⁵⁶⁷⁸⁹".contains(c))
    };
    let mut axes: Vec<Vec<&SvgText>> = Vec::new();
    for t in texts.iter().filter(numeric) {
        let same = |a: &SvgText| {
            if t.anchor == "end" {
                a.anchor == "end" && a.x == t.x
            } else {
                a.anchor == t.anchor && a.y == t.y
            }
        };
        match axes.iter_mut().find(|axis| same(axis[0])) {
            Some(axis) => axis.push(t),
            None => axes.push(vec![t]),
        }
    }
    let mut wrong = Vec::new();
    if axes.is_empty() {
        wrong.push(format!(
            "{}: no axis's ticks in {:?}",
            path.display(),
            texts.iter().map(|t| &t.text).collect::<Vec<_>>()
        ));
    }
    let y_title = texts.iter().filter(|t| t.rotated).map(|t| t.x + t.size).fold(0.0, f64::max);
    for axis in &axes {
        let labels: Vec<&str> = axis.iter().map(|t| t.text.as_str()).collect();
        for t in axis {
            let v = value(&t.text);
            let shortest = format!("{}", format!("{v:.11e}").parse::<f64>().unwrap());
            let mut fault = |what: String| wrong.push(format!("{}: tick `{}` {what}", path.display(), t.text));
            if t.text.chars().count() > shortest.chars().count() {
                fault(format!("is longer than {shortest}"));
            }
            if labels.iter().filter(|l| **l == t.text).count() > 1 {
                fault(format!("more than once on an axis: {labels:?}"));
            }
            // (a label's width, at most 0.6 of its font size a character)
            let w = 0.6 * t.size * t.text.chars().count() as f64;
            let (left, right) = if t.anchor == "end" { (t.x - w, t.x) } else { (t.x - w / 2.0, t.x + w / 2.0) };
            if left < 0.0 || right > width {
                fault(format!("clipped ({left}..{right} of {width})"));
            }
            if t.anchor == "end" && left <= y_title {
                fault(format!("over the y axis's title ({left} < {y_title})"));
            }
        }
    }
    wrong
}

#[test]
fn campaign_ticks_are_round_distinct_and_unclipped_and_their_axes_have_units() {
    let (system, dir) = common::system_file("campaign-ticks", &common::paper());
    let path = dir.join("campaign.toml");
    let body = r#"draws = 2
seed = 3

[[vary]]
name = "gamma_scale"
targets = ["autopilot.Gamma_X", "autopilot.Gamma_Z", "autopilot.Gamma_N"]
values = [0.0, 1.0]
scale = true

[[vary_polar]]
name = "current"
north = "plant.current_N"
east = "plant.current_E"
magnitude = { uniform = [0.0, 0.1] }
direction_deg = { uniform = [0.0, 360.0] }
"#;
    std::fs::write(
        &path,
        format!("[campaign]\nsystem = \"{}\"\n{body}", system.file_name().unwrap().to_string_lossy()),
    )
    .unwrap();
    master::capture::install(false);
    let c = master::campaign::spec::Campaign::load(&path).unwrap();
    let out = dir.join("out");
    let w = master::campaign::run_to(
        &c,
        &out,
        0..4,
        RunOptions { workers: 2, plots: true, progress: false, resume: false },
    )
    .unwrap();
    // every vehicle completes on the reference's schedule: one completion time
    let times: Vec<f64> = w.rows.iter().map(|r| r.completion_time.unwrap()).collect();
    assert!(times.iter().all(|t| *t == times[0]), "{times:?}");
    let svgs: Vec<_> = w.files.iter().filter(|f| f.extension().is_some_and(|e| e == "svg")).collect();
    for f in ["hist_tracking_max.svg", "tracking_max_vs_current_magnitude.svg", "relative_error_by_level.svg"] {
        assert!(svgs.iter().any(|p| p.ends_with(f)), "{f} not written: {svgs:?}");
    }
    // one completion time for every run: no histogram of it, the summary says it in words
    assert!(!svgs.iter().any(|p| p.ends_with("hist_completion_time.svg")), "{svgs:?}");
    let words = format!("completion time {:.2} s for every completed run", times[0]);
    assert!(w.summary.text().contains(&words), "{}", w.summary.text());
    let wrong: Vec<String> = svgs.iter().flat_map(|svg| check_ticks(svg)).collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // a campaign whose runs do not spread draws no bar of no length
    let degenerate: Vec<String> = svgs.iter().flat_map(|svg| degenerate_paths(svg)).collect();
    assert!(degenerate.is_empty(), "{}", degenerate.join("\n"));
    let (_, texts, _) = read_svg(&out.join("tracking_max_vs_current_magnitude.svg"));
    for title in ["current_magnitude (m/s)", "max |p − p_d| (m), log scale"] {
        assert!(texts.iter().any(|t| t.text == title), "no axis `{title}`");
    }
    let (_, texts, _) = read_svg(&out.join("tracking_max_vs_current_direction_deg.svg"));
    assert!(texts.iter().any(|t| t.text == "current_direction_deg (°, from north towards east)"));
}

#[test]
fn fig9_marks_the_scenario_events_and_a_run_without_marks_none() {
    let event = "\n[[event]]\ntime = 30.0\nset = { \"plant.current_N\" = 0.1 }\n";
    master::capture::install(false);
    let overrides = Overrides { stop_time: Some(60.0), ..Default::default() };
    let mut events = Vec::new();
    for (name, text) in [("fig9-event", common::paper() + event), ("fig9-none", common::paper())] {
        let (system, dir) = common::system_file(name, &text);
        let (_, files) = master::run_system(&system, &overrides, &dir.join("out"), true, false).unwrap();
        let fig9 = files.plots.iter().find(|p| p.ends_with("fig9_tracking_error.svg")).unwrap();
        let (_, texts, lines) = read_svg(fig9);
        let legend = texts.iter().find(|t| t.text.starts_with("event")).map(|t| t.text.clone());
        // the marks: the event's colour, vertical, below the legend
        let legend_y = texts.iter().find(|t| t.text == "error").unwrap().y;
        let marks: Vec<f64> = lines
            .iter()
            .filter(|l| {
                l.stroke == "#E07B00"
                    && l.points.len() == 2
                    && l.points[0].0 == l.points[1].0
                    && l.points[0].1 > legend_y
            })
            .map(|l| l.points[0].0)
            .collect();
        events.push((legend, marks));
    }
    let (legend, marks) = &events[0];
    assert_eq!(legend.as_deref(), Some("event at 30 s"));
    assert!(!marks.is_empty() && marks.iter().all(|x| *x == marks[0]), "one vertical mark at the event: {marks:?}");
    assert_eq!(events[1], (None, Vec::new()), "no event, no mark");
}
