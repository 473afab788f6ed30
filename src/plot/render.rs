//! Drawing: the two backends (SVG and PNG from the same drawing code), the frame with title
//! and legend strip, charts with the house style, series, bands and the colour bar.

use super::output::CsvTable;
use super::theme::{
    BAND_ALPHA, Dash, GRID, HEIGHT, INK, Look, Marker, PNG_SCALE, Scale, WIDTH, register_fonts,
    viridis,
};
use crate::error::Result;
use crate::format::tick_in;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::ops::Range;

/// A drawing error of either backend as the library's error. The backends draw into memory
/// (an SVG string, a bitmap buffer), so their failure (a font, a layout, the backend) is
/// neither bad input, which the figures refuse before drawing, nor a file's: it is a figure
/// that could not be drawn, [`crate::Error::failed`] (exit 1). Files are written afterwards by
/// [`super::output::write_all`], whose OS errors are [`crate::Error::Io`] with the path
/// (docs/layout.md "Errors").
pub trait Drawn<T> {
    fn drawn(self) -> Result<T>;
}

impl<T, E: std::error::Error + Send + Sync> Drawn<T>
    for std::result::Result<T, DrawingAreaErrorKind<E>>
{
    fn drawn(self) -> Result<T> {
        self.map_err(|e| crate::Error::failed(e.to_string()))
    }
}

/// One figure: the same code draws it on the SVG and on the PNG backend.
pub trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()>;
}

pub fn render_svg(fig: &impl Figure) -> Result<String> {
    register_fonts();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).drawn()?;
        fig.draw(&root, Scale(1.0))
            .map_err(|e| e.context("drawing the SVG failed"))?;
        root.present().drawn()?;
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
        root.fill(&WHITE).drawn()?;
        fig.draw(&root, Scale(PNG_SCALE * n as f64))
            .map_err(|e| e.context("drawing the PNG failed"))?;
        root.present().drawn()?;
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
        .map_err(|e| png_failed("PNG metadata", e))?;
        let mut wr = enc
            .write_header()
            .map_err(|e| png_failed("PNG header", e))?;
        wr.write_image_data(&rgb)
            .map_err(|e| png_failed("PNG encoding", e))?;
    }
    Ok(out)
}

/// The PNG encoder's failure (into memory, like the drawing: [`Drawn`]) at `stage`.
fn png_failed(stage: &str, e: png::EncodingError) -> crate::Error {
    crate::Error::failed(format!("{stage}: {e}"))
}

/// A rendered figure and its data, ready to be written.
pub struct Rendered {
    pub stem: String,
    pub svg: String,
    pub png: Vec<u8>,
    /// CSV files beside the figure: (file name suffix after the stem, table); "" is `STEM.csv`.
    pub tables: Vec<(String, CsvTable)>,
}

pub fn render(fig: &impl Figure, stem: &str, tables: Vec<(String, CsvTable)>) -> Result<Rendered> {
    Ok(Rendered {
        stem: stem.to_string(),
        svg: render_svg(fig)?,
        png: render_png(fig)?,
        tables,
    })
}

pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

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
) -> Result<DrawingArea<DB, Shift>> {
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
        let (cw, _) = root.estimate_text_size(&candidate, &sub_font).drawn()?;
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
    .drawn()?;
    for (i, line) in lines.iter().enumerate() {
        top.draw(&Text::new(
            line.clone(),
            (k.px(24.0), k.px(44.0) + line_h * i as i32),
            sub_font.clone(),
        ))
        .drawn()?;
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
        let (tw, _) = root.estimate_text_size(&l.label, &font).drawn()?;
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
                .drawn()?;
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
) -> Result<()> {
    if l.patch {
        area.draw(&Rectangle::new(
            [(x, y - k.px(9.0)), (x + len, y + k.px(9.0))],
            l.color.mix(l.alpha).filled(),
        ))
        .drawn()?;
        return Ok(());
    }
    if let Some(d) = l.dash {
        let pts = vec![(x, y), (x + len, y)];
        let style = k.stroke(l.color, l.width);
        match d {
            Dash::Solid => area.draw(&PathElement::new(pts, style)).drawn()?,
            Dash::Dashed => area
                .draw(&DashedPathElement::new(pts, k.px(8.0), k.px(5.0), style))
                .drawn()?,
            Dash::Dotted => area
                .draw(&DashedPathElement::new(pts, k.px(2.5), k.px(4.0), style))
                .drawn()?,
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
) -> Result<()> {
    let r = k.px(size);
    let fill = color.filled();
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), r, fill)).drawn(),
        Marker::Square => area
            .draw(&Rectangle::new([(x - r, y - r), (x + r, y + r)], fill))
            .drawn(),
        Marker::Triangle => area
            .draw(&Polygon::new(
                vec![
                    (x, y - r - r / 3),
                    (x - r - r / 6, y + r),
                    (x + r + r / 6, y + r),
                ],
                fill,
            ))
            .drawn(),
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
            .drawn(),
        Marker::Cross => {
            let s = k.stroke(color, 2.5);
            area.draw(&PathElement::new(vec![(x - r, y - r), (x + r, y + r)], s))
                .drawn()?;
            area.draw(&PathElement::new(vec![(x - r, y + r), (x + r, y - r)], s))
                .drawn()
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
) -> Result<Chart<'a, DB>> {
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
) -> Result<Chart<'a, DB>> {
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
        .drawn()?;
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
        .drawn()?;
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
        .drawn()?;
        area.draw(&Text::new(
            tick_in(v, xs),
            (px, py + k.px(12.0)),
            font.clone().pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .drawn()?;
    }
    for &v in y_ticks.unwrap_or(&[]) {
        let (px, py) = c.backend_coord(&(x0, v));
        let (px, py) = (px - ox, py - oy);
        area.draw(&PathElement::new(
            vec![(px - k.px(6.0), py), (px, py)],
            INK.stroke_width(k.upx(1.5)),
        ))
        .drawn()?;
        area.draw(&Text::new(
            tick_in(v, ys),
            (px - k.px(12.0), py),
            font.clone().pos(Pos::new(HPos::Right, VPos::Center)),
        ))
        .drawn()?;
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
) -> Result<()> {
    let style = k.stroke(look.color, look.width);
    match look.dash {
        Some(Dash::Solid) => {
            chart
                .draw_series(LineSeries::new(points.iter().copied(), style))
                .drawn()?;
        }
        Some(Dash::Dashed) => {
            chart
                .draw_series(DashedLineSeries::new(
                    points.iter().copied(),
                    k.px(9.0),
                    k.px(6.0),
                    style,
                ))
                .drawn()?;
        }
        Some(Dash::Dotted) => {
            chart
                .draw_series(DashedLineSeries::new(
                    points.iter().copied(),
                    k.px(2.5),
                    k.px(5.0),
                    style,
                ))
                .drawn()?;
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
) -> Result<()> {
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
        .drawn()?;
    Ok(())
}

/// The viridis colour bar of a colour map: the scale over `range` with the axis `label`, drawn
/// into `bar`, the strip to the right of the map (heat maps, the optimiser's 2-D figure).
pub fn colour_bar<DB: DrawingBackend>(
    bar: &DrawingArea<DB, Shift>,
    k: Scale,
    range: Range<f64>,
    label: &str,
) -> Result<()> {
    let span = range.end - range.start;
    let mut cb = ChartBuilder::on(bar)
        .margin_top(k.px(10.0))
        .margin_bottom(k.px(10.0) + k.px(64.0))
        .margin_left(k.px(10.0))
        .margin_right(k.px(30.0))
        .right_y_label_area_size(k.px(100.0))
        .build_cartesian_2d(0.0..1.0, range.clone())
        .drawn()?;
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
        .drawn()?;
    let steps = 128;
    let dv = span / steps as f64;
    cb.draw_series((0..steps).map(|i| {
        let v0 = range.start + i as f64 * dv;
        Rectangle::new(
            [(0.0, v0), (1.0, v0 + dv)],
            viridis((i as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .drawn()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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

    /// A figure's own error keeps its kind through the renderer (the backend's is a failed
    /// figure, [`Drawn`]), with the renderer's context.
    #[test]
    fn drawing_errors_keep_their_kind() {
        struct Refuses;
        impl Figure for Refuses {
            fn draw<DB: DrawingBackend>(&self, _: &DrawingArea<DB, Shift>, _: Scale) -> Result<()> {
                Err(crate::Error::input("nothing to plot: every point failed"))
            }
        }
        let e = render_svg(&Refuses).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Input);
        assert_eq!(
            e.to_string(),
            "drawing the SVG failed: nothing to plot: every point failed"
        );
        let e = render_png(&Refuses).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Input);
        assert!(e.to_string().starts_with("drawing the PNG failed: "), "{e}");
        let backend: std::result::Result<(), DrawingAreaErrorKind<std::io::Error>> =
            Err(DrawingAreaErrorKind::LayoutError);
        let e = backend.drawn().unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Simulation);
        assert_eq!(
            e.to_string(),
            DrawingAreaErrorKind::<std::io::Error>::LayoutError.to_string()
        );
    }

    #[test]
    fn spans_pad_and_survive_constants() {
        assert_eq!(span([1.0, 3.0], 0.5), Some(0.0..4.0));
        assert_eq!(span([0.0], 0.1), Some(-1.0..1.0));
        assert_eq!(span([f64::NAN], 0.1), None);
    }
}
