//! How every figure is drawn: drawn at four times its size and shown at one
//! (plotters places points on whole pixels, so a line drawn at 1:1 shows
//! steps and spikes; at 4:1 the rounding is a quarter pixel), one legend
//! above the panels (never over the data), the reference dashed over the
//! vehicle's solid line, and a PNG rendered from the SVG with the font the
//! binary carries.

use super::notation;
use anyhow::{anyhow, Context, Result};
use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Drawing scale: the SVG's coordinates are this many times its shown size.
pub const S: u32 = 4;

/// `n` shown pixels in drawing units.
pub const fn px(n: u32) -> u32 {
    n * S
}

pub const VEHICLE: RGBColor = RGBColor(0x1f, 0x5f, 0xbf);
pub const REFERENCE: RGBColor = RGBColor(0xd6, 0x27, 0x28);
pub const MARK: RGBColor = RGBColor(0x70, 0x70, 0x70);
/// The scenario's events (a current stepping on, a thruster failing).
pub const EVENT: RGBColor = RGBColor(0xe0, 0x7b, 0x00);

/// The radius of a scatter plot's points, in drawing units.
pub const DOT: u32 = px(3);

/// The title of every depth axis: NED z, drawn growing down the page.
pub const DEPTH: &str = "depth z (m, positive down)";

pub fn font(size: u32) -> TextStyle<'static> {
    ("sans-serif", px(size)).into_font().into()
}

pub fn solid(c: RGBColor) -> ShapeStyle {
    c.stroke_width(px(2) * 3 / 4)
}

pub fn thin(c: RGBColor) -> ShapeStyle {
    c.stroke_width(px(1))
}

pub fn e<E: std::fmt::Debug>(err: E) -> anyhow::Error {
    anyhow!("plotting: {err:?}")
}

/// How an entry of a legend shows its series.
#[derive(Clone, Copy, PartialEq)]
pub enum Sample {
    Line,
    Dashes,
    /// A point of a scatter plot.
    Dot,
}

/// An entry of a figure's legend.
pub struct Entry<'a> {
    pub label: &'a str,
    pub colour: RGBColor,
    pub sample: Sample,
}

impl<'a> Entry<'a> {
    /// A solid line's entry.
    pub fn line(label: &'a str, colour: RGBColor) -> Self {
        Entry { label, colour, sample: Sample::Line }
    }

    /// A dashed line's entry.
    pub fn dashed(label: &'a str, colour: RGBColor) -> Self {
        Entry { label, colour, sample: Sample::Dashes }
    }

    /// A scatter plot's points' entry.
    pub fn dot(label: &'a str, colour: RGBColor) -> Self {
        Entry { label, colour, sample: Sample::Dot }
    }
}

/// The legend, in one row on `area` (a strip above the panels).
pub fn legend(area: &DrawingArea<SVGBackend<'_>, Shift>, entries: &[Entry<'_>]) -> Result<()> {
    let y = area.dim_in_pixel().1 as i32 / 2;
    let mut x = px(60) as i32;
    for entry in entries {
        let w = px(if entry.sample == Sample::Dot { 12 } else { 36 }) as i32;
        match entry.sample {
            Sample::Dashes => {
                for k in 0..3 {
                    let a = x + k * w / 3;
                    area.draw(&PathElement::new(vec![(a, y), (a + w / 5, y)], solid(entry.colour))).map_err(e)?;
                }
            }
            Sample::Line => area.draw(&PathElement::new(vec![(x, y), (x + w, y)], solid(entry.colour))).map_err(e)?,
            Sample::Dot => area.draw(&Circle::new((x + w / 2, y), DOT, entry.colour.filled())).map_err(e)?,
        }
        let style = font(13).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(entry.label.to_string(), (x + w + px(8) as i32, y), style)).map_err(e)?;
        x += w + px(24) as i32 + px(8) as i32 * entry.label.chars().count() as i32;
    }
    Ok(())
}

/// Whether figures carry their titles ("Fig. 5: ..."): on unless a command's
/// `--no-titles` turns them off for the process, for a paper's own captions.
static TITLES: AtomicBool = AtomicBool::new(true);

/// Draw the figures of this process with their titles, or without.
pub fn set_titles(on: bool) {
    TITLES.store(on, Ordering::Relaxed);
}

/// The figure's area inside its margins, below `title` (none with titles off).
pub fn titled<'a>(
    root: &DrawingArea<SVGBackend<'a>, Shift>,
    title: &str,
) -> Result<DrawingArea<SVGBackend<'a>, Shift>> {
    let root = root.margin(px(10), px(4), px(4), px(4));
    if TITLES.load(Ordering::Relaxed) {
        root.titled(title, font(16)).map_err(e)
    } else {
        Ok(root)
    }
}

/// A figure of `size` shown pixels drawn into `svg`: white, titled, its
/// legend in a strip above; returns the area below it, for the panels.
pub fn canvas<'a>(
    svg: &'a mut String,
    size: (u32, u32),
    title: &str,
    entries: &[Entry<'_>],
) -> Result<DrawingArea<SVGBackend<'a>, Shift>> {
    let root = SVGBackend::with_string(svg, (px(size.0), px(size.1))).into_drawing_area();
    root.fill(&WHITE).map_err(e)?;
    let root = titled(&root, title)?;
    let (top, body) = root.split_vertically(px(28));
    // a legend of one entry says nothing the axis does not
    if entries.len() > 1 {
        legend(&top, entries)?;
    }
    Ok(body)
}

/// A time panel's chart on `area`: the margins and label areas of every
/// time figure.
pub fn panel<'a, 'b>(area: &'a DrawingArea<SVGBackend<'b>, Shift>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.margin(px(6)).margin_right(px(24)).x_label_area_size(px(40)).y_label_area_size(px(78));
    b
}

/// The mesh of every chart: `x_desc` along x, `y_desc` up y, ticks
/// labelled in their shortest form ([`notation::tick`]), the fonts and the
/// faint grid of the figures.
pub fn mesh<'m, 'a, 'b, X, Y, DB>(
    m: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    x_desc: &str,
    y_desc: &str,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    DB: DrawingBackend,
{
    m.x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&notation::tick)
        .y_label_formatter(&notation::tick)
        .label_style(font(11))
        .axis_desc_style(font(12))
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.08))
}

/// The mesh of every time panel: time along x, `y_desc` up y. Panels
/// stacked over one time axis say what it is once, under the lowest
/// (`lowest`).
pub fn time_mesh<'m, 'a, 'b, X, Y, DB>(
    m: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    y_desc: &str,
    lowest: bool,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    DB: DrawingBackend,
{
    mesh(m, if lowest { "time t (s)" } else { "" }, y_desc)
}

/// Write the SVG (shown at 1/S of its drawing size) and its PNG beside it
/// (at twice the shown size, for print).
pub fn finish(svg: String, path: &Path, size: (u32, u32)) -> Result<()> {
    let (w, h) = size;
    let header = format!(r#"<svg width="{}" height="{}" viewBox="0 0 {} {}""#, w, h, px(w), px(h));
    let drawn = format!(r#"<svg width="{}" height="{}" viewBox="0 0 {} {}""#, px(w), px(h), px(w), px(h));
    let svg = svg.replacen(&drawn, &header, 1);
    // plotters gives each element an `opacity`, which resvg composites as
    // a layer of its own (a whole-canvas pixmap for each faint grid line:
    // half the cost of a figure). Its lines and polylines are strokes
    // alone and its polygons fills alone, for which `stroke-opacity` and
    // `fill-opacity` draw exactly the same.
    let svg = svg
        .replace("<line opacity=", "<line stroke-opacity=")
        .replace("<polyline fill=\"none\" opacity=", "<polyline fill=\"none\" stroke-opacity=")
        .replace("<polygon opacity=", "<polygon fill-opacity=");
    std::fs::write(path, &svg).with_context(|| format!("{}: cannot write", path.display()))?;
    let png = png(&svg, 2.0)?;
    let png_path = path.with_extension("png");
    std::fs::write(&png_path, png).with_context(|| format!("{}: cannot write", png_path.display()))
}

/// The font every figure's text is set in, carried by the binary
/// (DejaVu Sans, `master/assets/`), so the PNG is the same on any machine.
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Render an SVG to PNG at `zoom` times its shown size.
pub fn png(svg: &str, zoom: f32) -> Result<Vec<u8>> {
    let mut opt = resvg::usvg::Options::default();
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family("DejaVu Sans");
    let tree = resvg::usvg::Tree::from_str(svg, &opt).context("the figure is not valid SVG")?;
    let size = tree.size().to_int_size().scale_by(zoom).ok_or_else(|| anyhow!("empty figure"))?;
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| anyhow!("empty figure"))?;
    resvg::render(&tree, resvg::tiny_skia::Transform::from_scale(zoom, zoom), &mut pixmap.as_mut());
    encode(&pixmap)
}

/// The PNG of an opaque figure: RGB, fast compression (tiny-skia's own
/// encoder writes RGBA at the default level, several times slower, for
/// files a third larger).
fn encode(pixmap: &resvg::tiny_skia::Pixmap) -> Result<Vec<u8>> {
    let rgb: Vec<u8> = pixmap
        .pixels()
        .iter()
        .flat_map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue()]
        })
        .collect();
    if pixmap.pixels().iter().any(|p| p.alpha() != 255) {
        return pixmap.encode_png().map_err(|err| anyhow!("PNG: {err}"));
    }
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, pixmap.width(), pixmap.height());
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::FilterType::Up);
    let mut writer = encoder.write_header().map_err(|err| anyhow!("PNG: {err}"))?;
    writer.write_image_data(&rgb).map_err(|err| anyhow!("PNG: {err}"))?;
    writer.finish().map_err(|err| anyhow!("PNG: {err}"))?;
    Ok(out)
}
