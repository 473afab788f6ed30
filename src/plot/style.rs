//! What every figure shares: the embedded font, sizes and colours, the two backends (SVG and
//! PNG from the same drawing code), the legend strip, the data CSV, and the atomic writes.

use crate::error::{Context, Result, bail, foreign};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Figure size in SVG pixels (3:2; text sized like a 10 x 6.7 in figure with 9-12 pt
/// labels); the PNG is rendered at [`PNG_SCALE`] times this.
pub const WIDTH: u32 = 960;
pub const HEIGHT: u32 = 640;
/// 1800 x 1200 PNG: sharp at a column width in print and on screen.
pub const PNG_SCALE: f64 = 1.875;

/// The font family every text uses (DejaVu Sans, registered under this name).
const FAMILY: &str = "sans-serif";

/// Registers the embedded DejaVu Sans once: text layout needs no system font.
fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // the embedded files are valid fonts; a failure would show as a drawing error
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Okabe-Ito colour-blind-safe palette (green and black are kept for the optimum and the
/// measurements).
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(230, 159, 0),   // orange
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(110, 110, 110), // grey
];
pub const GREEN: RGBColor = RGBColor(0, 158, 115);
pub const INK: RGBColor = RGBColor(0, 0, 0);
pub const GRID: RGBColor = RGBColor(225, 225, 225);
/// Background band of the cold (swelling) phases.
pub const COLD_BAND: RGBColor = RGBColor(170, 200, 235);
/// Opacity of the background bands (the grid shows through).
pub const BAND_ALPHA: f64 = 0.4;
/// Cells without a value in a heat map.
pub const MISSING: RGBColor = RGBColor(215, 215, 215);

pub fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Sizes scaled to the backend (1 for SVG, [`PNG_SCALE`] for PNG).
#[derive(Debug, Clone, Copy)]
pub struct Scale(pub f64);

impl Scale {
    pub fn px(self, x: f64) -> i32 {
        (x * self.0).round() as i32
    }
    pub fn upx(self, x: f64) -> u32 {
        (x * self.0).round().max(1.0) as u32
    }
    pub fn font(self, size: f64) -> TextStyle<'static> {
        (FAMILY, size * self.0).into_font().color(&INK)
    }
    pub fn bold(self, size: f64) -> TextStyle<'static> {
        (FAMILY, size * self.0, FontStyle::Bold)
            .into_font()
            .color(&INK)
    }
    pub fn stroke(self, color: RGBColor, width: f64) -> ShapeStyle {
        color.stroke_width(self.upx(width))
    }
}

/// A drawing error (from either backend) as text.
pub trait OrMsg<T> {
    fn m(self) -> Result<T, String>;
}

impl<T, E: std::fmt::Display> OrMsg<T> for std::result::Result<T, E> {
    fn m(self) -> Result<T, String> {
        self.map_err(|e| e.to_string())
    }
}

/// One figure: the same code draws it on the SVG and on the PNG backend.
pub trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        k: Scale,
    ) -> std::result::Result<(), String>;
}

pub fn render_svg(fig: &impl Figure) -> Result<String> {
    register_fonts();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).m().map_err(crate::Error::input)?;
        fig.draw(&root, Scale(1.0))
            .map_err(|e| crate::error::input!("drawing the SVG failed: {e}"))?;
        root.present().m().map_err(crate::Error::input)?;
    }
    Ok(text)
}

/// Supersampling of the PNG: drawn at this many times its size, then averaged down (the
/// bitmap backend draws lines without anti-aliasing).
const SUPERSAMPLE: usize = 2;

pub fn render_png(fig: &impl Figure) -> Result<Vec<u8>> {
    register_fonts();
    let (w, h) = (
        (WIDTH as f64 * PNG_SCALE) as usize,
        (HEIGHT as f64 * PNG_SCALE) as usize,
    );
    let n = SUPERSAMPLE;
    let (bw, bh) = (w * n, h * n);
    let mut big = vec![0u8; bw * bh * 3];
    {
        let root = BitMapBackend::with_buffer(&mut big, (bw as u32, bh as u32)).into_drawing_area();
        root.fill(&WHITE).m().map_err(crate::Error::input)?;
        fig.draw(&root, Scale(PNG_SCALE * n as f64))
            .map_err(|e| crate::error::input!("drawing the PNG failed: {e}"))?;
        root.present().m().map_err(crate::Error::input)?;
    }
    let mut rgb = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0usize;
                for dy in 0..n {
                    for dx in 0..n {
                        sum += big[((y * n + dy) * bw + x * n + dx) * 3 + c] as usize;
                    }
                }
                rgb[(y * w + x) * 3 + c] = ((sum + n * n / 2) / (n * n)) as u8;
            }
        }
    }
    let (w, h) = (w as u32, h as u32);
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.add_text_chunk(
            "Software".into(),
            format!("gelcrawl {}", env!("CARGO_PKG_VERSION")),
        )
        .context("PNG metadata")?;
        let mut wr = enc.write_header().context("PNG header")?;
        wr.write_image_data(&rgb).context("PNG encoding")?;
    }
    Ok(out)
}

/// A CSV table: a header (names with units) and rows of cells.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl Table {
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Table {
        Table {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }
    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }
    pub fn to_csv(&self) -> Result<Vec<u8>> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header).map_err(foreign)?;
        for r in &self.rows {
            w.write_record(r).map_err(foreign)?;
        }
        w.into_inner().map_err(|e| crate::error::input!("CSV: {e}"))
    }
}

/// A number cell: Rust's shortest round-trip form (in exponent form from 1e16 on, where the
/// plain form would print up to 309 digits), empty when missing or not finite.
pub fn cell(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() && v.abs() >= 1e16 => format!("{v:e}"),
        Some(v) if v.is_finite() => format!("{v}"),
        _ => String::new(),
    }
}

/// The cell of `x` times 10^`exp10` (a unit conversion, e.g. 2 for m to cm): [`cell`] of the
/// product, or, when the product overflows f64 (a 1e308 m step is 1e310 cm), the shortest form
/// of `x` with its exponent shifted, so that a finite value never becomes an empty cell.
pub fn cell_scaled(x: Option<f64>, exp10: i32) -> String {
    let Some(v) = x.filter(|v| v.is_finite()) else {
        return String::new();
    };
    let scaled = v * 10f64.powi(exp10);
    if scaled.is_finite() && (scaled == 0.0) == (v == 0.0) {
        return cell(Some(scaled));
    }
    let text = format!("{v:e}");
    match text.split_once('e') {
        Some((mantissa, exp)) => match exp.parse::<i32>() {
            Ok(e) => format!("{mantissa}e{}", e + exp10),
            Err(_) => text,
        },
        None => text,
    }
}

/// A rendered figure and its data, ready to be written.
pub struct Rendered {
    pub stem: String,
    pub svg: String,
    pub png: Vec<u8>,
    /// CSV files beside the figure: (file name suffix after the stem, table); "" is `STEM.csv`.
    pub tables: Vec<(String, Table)>,
}

pub fn render(fig: &impl Figure, stem: &str, tables: Vec<(String, Table)>) -> Result<Rendered> {
    Ok(Rendered {
        stem: stem.to_string(),
        svg: render_svg(fig)?,
        png: render_png(fig)?,
        tables,
    })
}

/// Whether the existing file at `path` (if any) is one gelcrawl wrote for this figure: an SVG
/// or PNG of that kind, or a data CSV with the same header line. Anything else is never
/// replaced (README "Output files").
fn replaceable(path: &Path, new: &[u8]) -> Result<()> {
    use std::io::Read;
    let mut head = Vec::new();
    // a device or FIFO is written through, never replaced (and a FIFO must not be opened here:
    // that would wait for a writer)
    if crate::atomic::is_stream(path) {
        return Ok(());
    }
    match std::fs::File::open(path) {
        Ok(f) => {
            f.take(4096)
                .read_to_end(&mut head)
                .with_context(|| format!("cannot read the existing {}", path.display()))?;
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => {
            return Err(e).with_context(|| format!("cannot read the existing {}", path.display()));
        }
    }
    let first_line = |b: &[u8]| b.split(|&c| c == b'\n').next().map(<[u8]>::to_vec);
    let ours = match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => head.starts_with(b"<svg") || head.starts_with(b"<?xml"),
        Some("png") => head.starts_with(b"\x89PNG\r\n\x1a\n"),
        _ => head.is_empty() || first_line(&head) == first_line(new),
    };
    if !ours {
        bail!(
            "{} exists and is not this figure's file (gelcrawl replaces only a figure or plot \
             data it wrote): refusing to overwrite it; move it away or choose another --output \
             or --prefix",
            path.display()
        );
    }
    Ok(())
}

/// Writes every rendered figure (all of them are rendered before anything is written) into
/// the output directory, creating it if needed; returns the paths written. No file written
/// may be one of `inputs` (what the figures were read from), and an existing file is replaced
/// only if it is this figure's ([`replaceable`]); all files are written before any is put in
/// place, so a failure (e.g. a full disk) leaves every old file as it was.
pub fn write_all(
    dir: &Path,
    prefix: &str,
    figures: &[Rendered],
    inputs: &[&Path],
) -> Result<Vec<PathBuf>> {
    // an OS failure (no permission, a full disk) is an I/O failure, not bad input
    std::fs::create_dir_all(dir).map_err(|e| {
        crate::Error::io(
            dir,
            format!("cannot create the output directory {}", dir.display()),
            &e,
        )
    })?;
    // encode every CSV first: nothing is written unless everything is ready
    let mut files: Vec<(PathBuf, std::borrow::Cow<[u8]>)> = Vec::new();
    for f in figures {
        let stem = format!("{prefix}{}", f.stem);
        files.push((dir.join(format!("{stem}.svg")), f.svg.as_bytes().into()));
        files.push((dir.join(format!("{stem}.png")), f.png.as_slice().into()));
        for (suffix, t) in &f.tables {
            files.push((dir.join(format!("{stem}{suffix}.csv")), t.to_csv()?.into()));
        }
    }
    let outputs: Vec<(&str, &Path)> = files
        .iter()
        .map(|(p, _)| ("the plot file", p.as_path()))
        .collect();
    let ins: Vec<(&str, &Path)> = inputs.iter().map(|p| ("the input", *p)).collect();
    crate::atomic::check_outputs(&outputs, &ins)?;
    for (path, bytes) in &files {
        replaceable(path, bytes)?;
    }
    let mut staged = crate::atomic::Staged::new();
    for (path, bytes) in &files {
        staged.add(path, bytes)?;
    }
    staged.commit()?;
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

/// How a series is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
}

/// Marker shapes (filled).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
}

pub const MARKERS: [Marker; 5] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::Cross,
];

/// How one series looks; also its legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Look {
    pub label: String,
    pub color: RGBColor,
    /// None: markers only.
    pub dash: Option<Dash>,
    pub width: f64,
    pub marker: Option<Marker>,
    pub marker_size: f64,
    /// A filled box (a background band or a colour patch) instead of a line.
    pub patch: bool,
    /// Opacity of a patch.
    pub alpha: f64,
}

impl Look {
    pub fn line(label: impl Into<String>, color: RGBColor, dash: Dash) -> Look {
        Look {
            label: label.into(),
            color,
            dash: Some(dash),
            width: 2.5,
            marker: None,
            marker_size: 5.0,
            patch: false,
            alpha: 1.0,
        }
    }
    pub fn markers(label: impl Into<String>, color: RGBColor, marker: Marker) -> Look {
        Look {
            dash: None,
            marker: Some(marker),
            ..Look::line(label, color, Dash::Solid)
        }
    }
    pub fn patch(label: impl Into<String>, color: RGBColor) -> Look {
        Look {
            patch: true,
            ..Look::line(label, color, Dash::Solid)
        }
    }
    pub fn alpha(mut self, a: f64) -> Look {
        self.alpha = a;
        self
    }
    pub fn with_marker(mut self, m: Marker) -> Look {
        self.marker = Some(m);
        self
    }
    pub fn width(mut self, w: f64) -> Look {
        self.width = w;
        self
    }
    pub fn marker_size(mut self, s: f64) -> Look {
        self.marker_size = s;
        self
    }
}

pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A number for a tick label on an axis spanning `span`: as many decimals as the tick spacing
/// needs, no trailing zeros, round-off next to zero shown as 0, no "-0".
pub fn tick_in(v: f64, span: f64) -> String {
    let span = if span.is_finite() && span > 0.0 {
        span
    } else {
        v.abs().max(1.0)
    };
    if v.abs() < 1e-9 * span {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) && span < 1e-2 || a >= 1e5 {
        return format!("{v:.1e}");
    }
    // ticks are about span/10 apart: one more digit than that spacing's
    let decimals = (-(span / 10.0).log10()).ceil().max(0.0) as usize + 1;
    let t = format!("{v:.decimals$}");
    let t = if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    };
    if t == "-0" { "0".into() } else { t }
}

/// [`tick_in`] for a value on its own (the span taken from the value).
pub fn tick(v: f64) -> String {
    tick_in(v, v.abs())
}

/// [lo, hi] of the finite values, widened by `pad` of the span on each side (a single value
/// gets a span of its own size, or 1).
pub fn span(values: impl IntoIterator<Item = f64>, pad: f64) -> Option<Range<f64>> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return Some(lo - d..hi + d);
    }
    let d = (hi - lo) * pad;
    Some(lo - d..hi + d)
}

/// The title at the top, the legend strip under it; returns the area left for the chart.
pub fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    k: Scale,
    title: &str,
    subtitle: &str,
    legend: &[Look],
) -> std::result::Result<DrawingArea<DB, Shift>, String> {
    let (w, _) = root.dim_in_pixel();
    // the subtitle wraps at word boundaries to the width
    let sub_font = k.font(17.0).color(&RGBColor(70, 70, 70));
    let max_w = w as i32 - k.px(48.0);
    let mut lines: Vec<String> = Vec::new();
    for word in subtitle.split_whitespace() {
        let candidate = match lines.last() {
            Some(l) => format!("{l} {word}"),
            None => word.to_string(),
        };
        let (cw, _) = root.estimate_text_size(&candidate, &sub_font).m()?;
        match lines.last_mut() {
            Some(l) if cw as i32 <= max_w => *l = candidate,
            None => lines.push(candidate),
            Some(_) => lines.push(word.to_string()),
        }
    }
    let line_h = k.px(24.0);
    let title_h = k.px(46.0) + line_h * lines.len() as i32;
    let (top, rest) = root.split_vertically(title_h);
    top.draw(&Text::new(
        title.to_string(),
        (k.px(24.0), k.px(12.0)),
        k.bold(24.0),
    ))
    .m()?;
    for (i, line) in lines.iter().enumerate() {
        top.draw(&Text::new(
            line.clone(),
            (k.px(24.0), k.px(44.0) + line_h * i as i32),
            sub_font.clone(),
        ))
        .m()?;
    }
    if legend.is_empty() {
        return Ok(rest);
    }
    // lay the entries out in rows across the width
    let font = k.font(17.0);
    let sample = k.px(46.0);
    let gap = k.px(26.0);
    let left = k.px(110.0);
    let right = w as i32 - k.px(24.0);
    let mut rows: Vec<Vec<(i32, &Look)>> = vec![Vec::new()];
    let mut x = left;
    for l in legend {
        let (tw, _) = root.estimate_text_size(&l.label, &font).m()?;
        let width = sample + k.px(8.0) + tw as i32;
        if x + width > right && !rows.last().is_some_and(|r| r.is_empty()) {
            rows.push(Vec::new());
            x = left;
        }
        rows.last_mut().expect("a row").push((x, l));
        x += width + gap;
    }
    let row_h = k.px(28.0);
    let (strip, chart_area) = rest.split_vertically(row_h * rows.len() as i32 + k.px(8.0));
    for (r, row) in rows.iter().enumerate() {
        let y = k.px(4.0) + r as i32 * row_h + row_h / 2;
        for &(x, l) in row {
            legend_sample(&strip, k, l, (x, y), sample)?;
            strip
                .draw(&Text::new(
                    l.label.clone(),
                    (x + sample + k.px(8.0), y - k.px(10.0)),
                    font.clone(),
                ))
                .m()?;
        }
    }
    Ok(chart_area)
}

fn legend_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    k: Scale,
    l: &Look,
    (x, y): (i32, i32),
    len: i32,
) -> std::result::Result<(), String> {
    if l.patch {
        area.draw(&Rectangle::new(
            [(x, y - k.px(9.0)), (x + len, y + k.px(9.0))],
            l.color.mix(l.alpha).filled(),
        ))
        .m()?;
        return Ok(());
    }
    if let Some(d) = l.dash {
        let pts = vec![(x, y), (x + len, y)];
        let style = k.stroke(l.color, l.width);
        match d {
            Dash::Solid => area.draw(&PathElement::new(pts, style)).m()?,
            Dash::Dashed => area
                .draw(&DashedPathElement::new(pts, k.px(8.0), k.px(5.0), style))
                .m()?,
            Dash::Dotted => area
                .draw(&DashedPathElement::new(pts, k.px(2.5), k.px(4.0), style))
                .m()?,
        }
    }
    if let Some(m) = l.marker {
        marker_at(area, k, m, l.color, l.marker_size, (x + len / 2, y))?;
    }
    Ok(())
}

/// Draws one marker centred at a pixel position of `area`.
pub(crate) fn marker_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    k: Scale,
    m: Marker,
    color: RGBColor,
    size: f64,
    (x, y): (i32, i32),
) -> std::result::Result<(), String> {
    let r = k.px(size);
    let fill = color.filled();
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), r, fill)).m(),
        Marker::Square => area
            .draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], fill))
            .m(),
        Marker::Triangle => area
            .draw(&Polygon::new(
                vec![
                    (x, y - r - r / 3),
                    (x - r - r / 6, y + r),
                    (x + r + r / 6, y + r),
                ],
                fill,
            ))
            .m(),
        Marker::Diamond => area
            .draw(&Polygon::new(
                vec![
                    (x, y - r - r / 3),
                    (x + r, y),
                    (x, y + r + r / 3),
                    (x - r, y),
                ],
                fill,
            ))
            .m(),
        Marker::Cross => {
            let s = k.stroke(color, 2.5);
            area.draw(&PathElement::new(vec![(x - r, y - r), (x + r, y + r)], s))
                .m()?;
            area.draw(&PathElement::new(vec![(x - r, y + r), (x + r, y - r)], s))
                .m()
        }
    }
}

/// A chart with the house style: labelled axes, light grid, readable ticks.
pub fn chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    k: Scale,
    x: Range<f64>,
    y: Range<f64>,
    x_label: &str,
    y_label: &str,
) -> std::result::Result<Chart<'a, DB>, String> {
    chart_with_ticks(area, k, (x, None), (y, None), (x_label, y_label))
}

/// [`chart`] with the ticks of an axis at given values (e.g. the grid values of a heat map)
/// instead of automatic ones; such an axis has no grid lines.
pub fn chart_with_ticks<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    k: Scale,
    (x, x_ticks): (Range<f64>, Option<&[f64]>),
    (y, y_ticks): (Range<f64>, Option<&[f64]>),
    (x_label, y_label): (&str, &str),
) -> std::result::Result<Chart<'a, DB>, String> {
    let (xs, ys) = (x.end - x.start, y.end - y.start);
    let (x0, y0) = (x.start, y.start);
    let mut c = ChartBuilder::on(area)
        .margin_left(k.px(16.0))
        .margin_right(k.px(30.0))
        .margin_top(k.px(10.0))
        .margin_bottom(k.px(10.0))
        .x_label_area_size(k.px(64.0))
        .y_label_area_size(k.px(92.0))
        .build_cartesian_2d(x, y)
        .m()?;
    c.configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(k.font(20.0))
        .label_style(k.font(16.0))
        .x_labels(if x_ticks.is_some() { 0 } else { 9 })
        .y_labels(if y_ticks.is_some() { 0 } else { 8 })
        .x_label_formatter(&|v| tick_in(*v, xs))
        .y_label_formatter(&|v| tick_in(*v, ys))
        .bold_line_style(GRID.stroke_width(k.upx(1.0)))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(k.upx(1.5)))
        .set_all_tick_mark_size(k.px(6.0))
        .draw()
        .m()?;
    // explicit ticks: a mark and a label at each value, drawn in the parent area's pixels
    let (ox, oy) = area.get_base_pixel();
    let font = k.font(16.0);
    for &v in x_ticks.unwrap_or(&[]) {
        let (px, py) = c.backend_coord(&(v, y0));
        let (px, py) = (px - ox, py - oy);
        area.draw(&PathElement::new(
            vec![(px, py), (px, py + k.px(6.0))],
            INK.stroke_width(k.upx(1.5)),
        ))
        .m()?;
        area.draw(&Text::new(
            tick_in(v, xs),
            (px, py + k.px(12.0)),
            font.clone().pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .m()?;
    }
    for &v in y_ticks.unwrap_or(&[]) {
        let (px, py) = c.backend_coord(&(x0, v));
        let (px, py) = (px - ox, py - oy);
        area.draw(&PathElement::new(
            vec![(px - k.px(6.0), py), (px, py)],
            INK.stroke_width(k.upx(1.5)),
        ))
        .m()?;
        area.draw(&Text::new(
            tick_in(v, ys),
            (px - k.px(12.0), py),
            font.clone().pos(Pos::new(HPos::Right, VPos::Center)),
        ))
        .m()?;
    }
    Ok(c)
}

/// Splits (x, maybe y) points into the runs of consecutive present values (a missing value
/// breaks the line: it is never drawn as zero).
pub fn runs(points: impl IntoIterator<Item = (f64, Option<f64>)>) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (x, y) in points {
        match y.filter(|v| v.is_finite()) {
            Some(y) => out.last_mut().expect("a run").push((x, y)),
            None => {
                if !out.last().is_some_and(|r| r.is_empty()) {
                    out.push(Vec::new());
                }
            }
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

/// Draws a series of points with its look: a line (solid, dashed or dotted) through them and
/// markers on them.
pub fn series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    k: Scale,
    look: &Look,
    points: &[(f64, f64)],
) -> std::result::Result<(), String> {
    let style = k.stroke(look.color, look.width);
    match look.dash {
        Some(Dash::Solid) => {
            chart
                .draw_series(LineSeries::new(points.iter().copied(), style))
                .m()?;
        }
        Some(Dash::Dashed) => {
            chart
                .draw_series(DashedLineSeries::new(
                    points.iter().copied(),
                    k.px(9.0),
                    k.px(6.0),
                    style,
                ))
                .m()?;
        }
        Some(Dash::Dotted) => {
            chart
                .draw_series(DashedLineSeries::new(
                    points.iter().copied(),
                    k.px(2.5),
                    k.px(5.0),
                    style,
                ))
                .m()?;
        }
        None => {}
    }
    if let Some(m) = look.marker {
        let area = chart.plotting_area();
        for &p in points {
            let (px, py) = area.map_coordinate(&p);
            let (ox, oy) = area.get_base_pixel();
            // map_coordinate is absolute; marker_at draws relative to the area's origin
            let base = area.strip_coord_spec();
            marker_at(
                &base,
                k,
                m,
                look.color,
                look.marker_size,
                (px - ox, py - oy),
            )?;
        }
    }
    Ok(())
}

/// Vertical background bands over the x intervals `bands` (drawn first, under the data).
pub fn bands<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    bands: &[(f64, f64)],
    color: RGBColor,
) -> std::result::Result<(), String> {
    let (y0, y1) = {
        let r = chart.y_range();
        (r.start, r.end)
    };
    chart
        .draw_series(
            bands
                .iter()
                .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], color.mix(BAND_ALPHA).filled())),
        )
        .m()?;
    Ok(())
}

/// Viridis (matplotlib's perceptually uniform map), t in [0, 1].
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (STOPS.len() - 1) as f64;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The viridis colour bar of a colour map: the scale over `range` with the axis `label`, drawn
/// into `bar`, the strip to the right of the map (heat maps, the optimiser's 2-D figure).
pub fn colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    k: Scale,
    range: Range<f64>,
    label: &str,
) -> Result<(), String> {
    let span = range.end - range.start;
    let mut cb = ChartBuilder::on(bar)
        .margin_top(k.px(10.0))
        .margin_bottom(k.px(10.0) + k.px(64.0))
        .margin_left(k.px(10.0))
        .margin_right(k.px(30.0))
        .right_y_label_area_size(k.px(100.0))
        .build_cartesian_2d(0.0..1.0, range.clone())
        .m()?;
    cb.configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .disable_y_mesh()
        .y_desc(label)
        .axis_desc_style(k.font(18.0))
        .label_style(k.font(16.0))
        .y_labels(8)
        .set_all_tick_mark_size(k.px(6.0))
        .y_label_formatter(&|v| tick_in(*v, span))
        .axis_style(INK.stroke_width(k.upx(1.5)))
        .draw()
        .m()?;
    let steps = 128;
    let dv = span / steps as f64;
    cb.draw_series((0..steps).map(|i| {
        let v0 = range.start + i as f64 * dv;
        Rectangle::new(
            [(0.0, v0), (1.0, v0 + dv)],
            viridis((i as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .m()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_read_cleanly() {
        assert_eq!(tick_in(0.30000000000000004, 1.0), "0.3");
        assert_eq!(tick_in(-1.4e-17, 0.35), "0");
        assert_eq!(tick_in(-0.0, 1.0), "0");
        assert_eq!(tick_in(0.15, 0.35), "0.15");
        assert_eq!(tick_in(60.0, 64.0), "60");
        assert_eq!(tick_in(-0.00001, 0.00005), "-1.0e-5");
        assert_eq!(tick(12.0), "12");
        assert_eq!(tick(0.125), "0.125");
    }

    #[test]
    fn missing_values_break_lines() {
        let r = runs([
            (0.0, Some(1.0)),
            (1.0, None),
            (2.0, Some(2.0)),
            (3.0, Some(f64::NAN)),
            (4.0, Some(3.0)),
            (5.0, Some(4.0)),
        ]);
        assert_eq!(
            r,
            vec![
                vec![(0.0, 1.0)],
                vec![(2.0, 2.0)],
                vec![(4.0, 3.0), (5.0, 4.0)]
            ]
        );
    }

    #[test]
    fn spans_pad_and_survive_constants() {
        assert_eq!(span([1.0, 3.0], 0.5), Some(0.0..4.0));
        assert_eq!(span([0.0], 0.1), Some(-1.0..1.0));
        assert_eq!(span([f64::NAN], 0.1), None);
    }

    #[test]
    fn viridis_ends() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
    }
}
