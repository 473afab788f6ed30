//! `gelcrawl plot heatmap`: a colour map of one numeric sweep column over two others (cells
//! centred on the grid values, edges half-way between neighbours), with a colour bar. Cells
//! without a value (empty, failed point) are grey, never a colour of the scale.

use super::output::CsvTable;
use super::render;
use super::render::{Drawn, Figure, Rendered};
use super::sweep::{ColumnDisplay, SweepCells, quantity};
use super::theme::{Look, MISSING, Scale, viridis};
use crate::error::{Result, bail};
use crate::format::cell;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::PathBuf;

/// What `plot heatmap` draws: column `value` of the sweep CSV `file` over columns `x` and `y`,
/// keeping the rows that match every `COLUMN=VALUE` filter.
#[derive(Debug, Clone, Default)]
pub struct HeatmapOptions {
    pub file: PathBuf,
    pub x: String,
    pub y: String,
    pub value: String,
    pub filters: Vec<String>,
    /// Mark the cell of the largest value (e.g. the optimum of a timing study).
    pub mark_max: bool,
}

/// The grid of the colour map.
#[derive(Debug, Clone, PartialEq)]
pub struct Heat {
    pub source: String,
    pub x: ColumnDisplay,
    pub y: ColumnDisplay,
    pub value: ColumnDisplay,
    /// Distinct x and y values (displayed units), ascending.
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// cells\[iy\]\[ix\]: the value (displayed unit), None when missing.
    pub cells: Vec<Vec<Option<f64>>>,
    pub filters: Vec<String>,
    /// The marked cell (x, y, value; displayed units): the largest value, with --mark-max.
    pub marked: Option<(f64, f64, f64)>,
}

fn index_of(values: &[f64], v: f64) -> usize {
    values
        .iter()
        .position(|&w| w == v)
        .expect("the value was collected")
}

pub fn heat(sweep: &SweepCells, a: &HeatmapOptions) -> Result<Heat> {
    let (xc, yc, vc) = (
        sweep.numeric_column(&a.x, "--x")?,
        sweep.numeric_column(&a.y, "--y")?,
        sweep.numeric_column(&a.value, "--value")?,
    );
    if xc == yc {
        bail!("--x and --y are the same column {:?}", a.x);
    }
    let mut filters = Vec::new();
    for f in &a.filters {
        let Some((k, v)) = f.split_once('=') else {
            bail!("--where {f:?}: expected COLUMN=VALUE");
        };
        filters.push((sweep.column(k.trim())?, v.trim().to_string()));
    }
    let rows: Vec<usize> = (0..sweep.rows.len())
        .filter(|&i| filters.iter().all(|(c, v)| sweep.text(i, *c) == v))
        .collect();
    if rows.is_empty() {
        bail!(
            "{}: no row matches --where {}",
            sweep.path.display(),
            a.filters.join(" --where ")
        );
    }
    let (qx, qy, qv) = (
        quantity(sweep, xc)?,
        quantity(sweep, yc)?,
        quantity(sweep, vc)?,
    );
    let mut points = Vec::new();
    for &i in &rows {
        let (Some(x), Some(y)) = (sweep.number(i, xc)?, sweep.number(i, yc)?) else {
            continue;
        };
        let v = sweep.number(i, vc)?.map(|v| v * qv.factor);
        points.push((i, x * qx.factor, y * qy.factor, v));
    }
    let distinct = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let xs = distinct(points.iter().map(|p| p.1).collect());
    let ys = distinct(points.iter().map(|p| p.2).collect());
    if xs.is_empty() || ys.is_empty() {
        bail!(
            "{}: no row has values in both {} and {}",
            sweep.path.display(),
            a.x,
            a.y
        );
    }
    if points.iter().all(|p| p.3.is_none()) {
        bail!(
            "{}: no row has a value in column {} (empty cells and failed points have none)",
            sweep.path.display(),
            a.value
        );
    }
    // the cells are sized by the file's distinct values, not by a grid: 1100 rows of distinct
    // x and y made 1.2 million cells, a 208 MB SVG in 44 s (docs/limits.md)
    let max = crate::limits::MAX_GRID_POINTS;
    if xs.len().saturating_mul(ys.len()) > max {
        bail!(
            "{}: the heatmap would have {} x {} = {} cells ({} distinct values of {} by {} of \
             {}), above the limit of {max}: select a slice with --where COLUMN=VALUE",
            sweep.path.display(),
            xs.len(),
            ys.len(),
            xs.len().saturating_mul(ys.len()),
            xs.len(),
            a.x,
            ys.len(),
            a.y
        );
    }
    let mut cells = vec![vec![None; xs.len()]; ys.len()];
    let mut seen: Vec<Vec<Option<usize>>> = vec![vec![None; xs.len()]; ys.len()];
    for &(i, x, y, v) in &points {
        let (ix, iy) = (index_of(&xs, x), index_of(&ys, y));
        if let Some(j) = seen[iy][ix] {
            bail!(
                "{}: lines {} and {} both have {} = {} and {} = {}: the sweep has another axis; \
                 pick one slice with --where COLUMN=VALUE",
                sweep.path.display(),
                j + 2,
                i + 2,
                a.x,
                sweep.text(i, xc),
                a.y,
                sweep.text(i, yc)
            );
        }
        seen[iy][ix] = Some(i);
        cells[iy][ix] = v;
    }
    Ok(Heat {
        source: sweep
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| sweep.path.display().to_string()),
        x: qx,
        y: qy,
        value: qv,
        marked: if a.mark_max {
            cells
                .iter()
                .enumerate()
                .flat_map(|(iy, row)| {
                    row.iter()
                        .enumerate()
                        .filter_map(move |(ix, v)| v.map(|v| (ix, iy, v)))
                })
                .max_by(|a, b| a.2.total_cmp(&b.2))
                .map(|(ix, iy, v)| (xs[ix], ys[iy], v))
        } else {
            None
        },
        xs,
        ys,
        cells,
        filters: a.filters.clone(),
    })
}

/// heatmap.csv: x, y and the value of every cell that has one.
pub fn table(h: &Heat) -> CsvTable {
    let mut t = CsvTable::new([
        h.x.header.clone(),
        h.y.header.clone(),
        h.value.header.clone(),
    ]);
    for (iy, row) in h.cells.iter().enumerate() {
        for (ix, v) in row.iter().enumerate() {
            if v.is_some() {
                t.push(vec![cell(Some(h.xs[ix])), cell(Some(h.ys[iy])), cell(*v)]);
            }
        }
    }
    t
}

/// Cell edges: half-way between neighbours, the outer cells as wide as their neighbour's half.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let d = if v[0] == 0.0 { 0.5 } else { 0.05 * v[0].abs() };
        return vec![v[0] - d, v[0] + d];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    let n = v.len();
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().chain(c).collect(),
        None => String::new(),
    }
}

/// The marker of the largest cell: red, off the viridis scale.
const MARK: RGBColor = RGBColor(220, 30, 30);

struct HeatFigure<'a>(&'a Heat);

impl Figure for HeatFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let h = self.0;
        let any_missing = h.cells.iter().flatten().any(Option::is_none);
        let mut legend = if any_missing {
            vec![Look::patch("no value (missing or failed point)", MISSING)]
        } else {
            Vec::new()
        };
        if let Some((mx, my, mv)) = h.marked {
            legend.push(Look::patch(
                format!(
                    "largest: {:.4} ({}) at {} = {:.4}, {} = {:.4}",
                    mv, h.value.header, h.x.label, mx, h.y.label, my
                ),
                MARK,
            ));
        }
        let mut subtitle = h.source.clone();
        if !h.filters.is_empty() {
            subtitle.push_str(&format!(" where {}", h.filters.join(", ")));
        }
        let area = render::frame(
            root,
            k,
            &capitalised(&format!(
                "{} over {} and {}",
                h.value.label, h.x.label, h.y.label
            )),
            &subtitle,
            &legend,
        )?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w as i32 - k.px(190.0));
        let (ex, ey) = (edges(&h.xs), edges(&h.ys));
        let x = ex[0]..ex[ex.len() - 1];
        let y = ey[0]..ey[ey.len() - 1];
        // ticks at the grid values when they are few enough to read
        let ticks = |v: &'_ [f64]| -> Option<Vec<f64>> { (v.len() <= 16).then(|| v.to_vec()) };
        let (xt, yt) = (ticks(&h.xs), ticks(&h.ys));
        let mut chart = render::chart_with_ticks(
            &main,
            k,
            (x, xt.as_deref()),
            (y, yt.as_deref()),
            (&h.x.label, &h.y.label),
        )?;
        let values: Vec<f64> = h.cells.iter().flatten().flatten().copied().collect();
        let range = render::span(values.iter().copied(), 0.0).unwrap_or(0.0..1.0);
        let norm = |v: f64| (v - range.start) / (range.end - range.start);
        let mut rects = Vec::new();
        for (iy, row) in h.cells.iter().enumerate() {
            for (ix, v) in row.iter().enumerate() {
                let color = match v {
                    Some(v) => viridis(norm(*v)),
                    None => MISSING,
                };
                rects.push(Rectangle::new(
                    [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                    color.filled(),
                ));
            }
        }
        chart.draw_series(rects).drawn()?;
        // the grid values as thin white cell borders
        chart
            .draw_series(h.cells.iter().enumerate().flat_map(|(iy, row)| {
                let (ex, ey) = (&ex, &ey);
                (0..row.len()).map(move |ix| {
                    Rectangle::new(
                        [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                        WHITE.stroke_width(k.upx(1.0)),
                    )
                })
            }))
            .drawn()?;
        if let Some((mx, my, _)) = h.marked {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (mx, my),
                    k.px(9.0),
                    MARK.stroke_width(k.upx(3.0)),
                )))
                .drawn()?;
        }
        render::colour_bar(&bar, k, range, &h.value.label)?;
        root.present().drawn()
    }
}

pub fn render(h: &Heat) -> Result<Rendered> {
    render::render(&HeatFigure(h), "heatmap", vec![(String::new(), table(h))])
}

pub fn figures(a: &HeatmapOptions) -> Result<Vec<Rendered>> {
    let sweep = SweepCells::read(&a.file)?;
    Ok(vec![render(&heat(&sweep, a)?)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cell_edges_are_half_way() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(edges(&[2.0]), vec![1.9, 2.1]);
    }
}
