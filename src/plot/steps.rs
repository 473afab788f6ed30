//! `gelcrawl plot steps`: the step per cycle against the confinement from a sweep CSV, one
//! colour per ratchet s/w, for the three models, with the paper's measurements and the optimal
//! confinement of each s/w (the paper's fig. 8b and its green line).
//!
//! The optimum of a model at one s/w is the grid point of the largest step, refined by the
//! vertex of the parabola through it and its two neighbours (the grid points of the next
//! smaller and larger confinement that have a value). The vertex of that parabola lies between
//! the two neighbours, since the middle point is the highest. At the edge of the grid (or when
//! the three steps are equal) the grid point itself is reported: the true optimum may then lie
//! outside the grid. No optimum is reported below 0.01 mm per cycle (the model does not crawl).

use super::output::CsvTable;
use super::render;
use super::render::{Drawn, Figure, Rendered};
use super::sweep::SweepCells;
use super::theme::{Dash, GREEN, INK, Look, MARKERS, Marker, Scale, palette};
use crate::compare::optimum::MIN_STEP_M;
use crate::compare::optimum::StepModel;
use crate::compare::{MEASURED, paper_reference_length_m};
use crate::error::{Result, bail};
use crate::format::cell;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// The three models in the order they are drawn, with their sweep column and line style.
pub const MODELS: [(StepModel, &str, Dash); 3] = [
    (StepModel::Dynamic, "steady_step_m", Dash::Solid),
    (StepModel::QuasiStatic, "quasistatic_step_m", Dash::Dashed),
    (StepModel::ClosedForm, "closed_form_step_m", Dash::Dotted),
];

/// One grid point: its confinement and the step of each model \[m\] (in [`MODELS`] order).
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    pub point: String,
    pub confinement: f64,
    pub steps_m: [Option<f64>; 3],
    pub reference_length_m: Option<f64>,
}

/// The points of one ratchet s/w (None: friction coefficients given directly), by confinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub s_over_w: Option<f64>,
    pub points: Vec<GridPoint>,
}

impl Group {
    pub fn label(&self) -> String {
        match self.s_over_w {
            Some(sw) => format!("s/w = {sw}"),
            None => "μ± given".into(),
        }
    }
    fn series(&self, model: usize) -> Vec<(f64, f64)> {
        self.points
            .iter()
            .filter_map(|p| p.steps_m[model].map(|s| (p.confinement, s)))
            .collect()
    }
    /// Whether every point is the paper's particle (its measurements then apply).
    fn is_paper_particle(&self) -> bool {
        self.points.iter().all(|p| {
            p.reference_length_m
                .is_some_and(|l| (l / paper_reference_length_m(p.confinement) - 1.0).abs() < 1e-6)
        })
    }
}

/// How an optimum was located.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Vertex of the parabola through the best grid point and its two neighbours.
    Parabolic,
    /// The best grid point (the three points are level).
    Grid,
    /// The best grid point is the first or the last: the optimum may lie outside the grid.
    GridEdge,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Parabolic => "parabolic",
            Method::Grid => "grid",
            Method::GridEdge => "grid-edge",
        }
    }
}

/// The optimal confinement of one model at one s/w.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOptimum {
    pub confinement: f64,
    pub step_m: f64,
    pub method: Method,
    /// The best grid point.
    pub grid_confinement: f64,
    pub grid_step_m: f64,
}

/// The optimum of (c, step) points sorted by c (see the module docs).
pub fn optimum(points: &[(f64, f64)]) -> Option<ModelOptimum> {
    let (i, &(c, s)) = points
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.1.total_cmp(&b.1.1).then(b.0.cmp(&a.0)))?;
    if s < MIN_STEP_M {
        return None;
    }
    let grid = |method| ModelOptimum {
        confinement: c,
        step_m: s,
        method,
        grid_confinement: c,
        grid_step_m: s,
    };
    if i == 0 || i + 1 == points.len() {
        return Some(grid(Method::GridEdge));
    }
    let ((x0, y0), (x1, y1), (x2, y2)) = (points[i - 1], points[i], points[i + 1]);
    // y = y1 + b (x - x1) + a (x - x1)^2 through the three points
    let (d0, d2) = (x0 - x1, x2 - x1);
    let (s0, s2) = ((y0 - y1) / d0, (y2 - y1) / d2);
    let a = (s2 - s0) / (d2 - d0);
    let b = s0 - a * d0;
    if !(a < 0.0 && a.is_finite()) {
        return Some(grid(Method::Grid));
    }
    let dx = -b / (2.0 * a);
    Some(ModelOptimum {
        confinement: x1 + dx,
        step_m: y1 + b * dx + a * dx * dx,
        method: Method::Parabolic,
        grid_confinement: c,
        grid_step_m: s,
    })
}

/// Groups the sweep's rows by s/w (in the order they first appear), each by confinement.
pub fn groups(sweep: &SweepCells) -> Result<Vec<Group>> {
    let c_col = sweep.column("confinement")?;
    let sw_col = sweep.column("s_over_w")?;
    let point_col = sweep.column("point")?;
    let l0_col = sweep.column("reference_length_m")?;
    let model_cols: Vec<usize> = MODELS
        .iter()
        .map(|(_, col, _)| sweep.column(col))
        .collect::<Result<_>>()?;
    let mut groups: Vec<Group> = Vec::new();
    // (s/w, c) of every row so far: a second row with both the same is another axis's slice
    let mut seen: std::collections::HashMap<(Option<u64>, u64), usize> =
        std::collections::HashMap::new();
    for i in 0..sweep.rows.len() {
        let Some(c) = sweep.number(i, c_col)? else {
            continue;
        };
        let sw = sweep.number(i, sw_col)?;
        if let Some(&j) = seen.get(&(sw.map(f64::to_bits), c.to_bits())) {
            let other: Vec<usize> = sweep
                .axis_columns()
                .filter(|&col| sweep.text(i, col) != sweep.text(j, col))
                .collect();
            let names: Vec<&str> = other
                .iter()
                .map(|&col| sweep.headers[col].as_str())
                .collect();
            let example = other.first().map_or(String::new(), |&col| {
                format!(
                    ", e.g. --where \"{}={}\"",
                    sweep.headers[col],
                    sweep.text(j, col)
                )
            });
            bail!(
                "{}: lines {} and {} both have confinement = {} and s_over_w = {}: the sweep has \
                 another axis ({}), whose slices would be mixed; pick one with --where \
                 COLUMN=VALUE{example}",
                sweep.path.display(),
                j + 2,
                i + 2,
                sweep.text(i, c_col),
                sweep.text(i, sw_col),
                if names.is_empty() {
                    "no axis column differs: a point recorded twice".to_string()
                } else {
                    names.join(", ")
                }
            );
        }
        seen.insert((sw.map(f64::to_bits), c.to_bits()), i);
        let mut steps = [None; 3];
        for (k, &col) in model_cols.iter().enumerate() {
            steps[k] = sweep.number(i, col)?;
        }
        let p = GridPoint {
            point: sweep.text(i, point_col).to_string(),
            confinement: c,
            steps_m: steps,
            reference_length_m: sweep.number(i, l0_col)?,
        };
        match groups.iter_mut().find(|g| g.s_over_w == sw) {
            Some(g) => g.points.push(p),
            None => groups.push(Group {
                s_over_w: sw,
                points: vec![p],
            }),
        }
    }
    for g in &mut groups {
        g.points
            .sort_by(|a, b| a.confinement.total_cmp(&b.confinement));
    }
    Ok(groups)
}

/// The paper's measurements that apply to a group: its s/w, the paper's particle.
pub fn measured(g: &Group) -> Vec<(f64, f64)> {
    let Some(sw) = g.s_over_w else {
        return Vec::new();
    };
    if !g.is_paper_particle() {
        return Vec::new();
    }
    MEASURED
        .iter()
        .filter(|(_, ms, _)| (sw - ms).abs() <= 0.005)
        .map(|&(c, _, step)| (c, step))
        .collect()
}

/// Everything the figure shows.
#[derive(Debug, Clone, PartialEq)]
pub struct StepsData {
    pub source: String,
    pub groups: Vec<Group>,
    /// Per group, per model (MODELS order).
    pub optima: Vec<[Option<ModelOptimum>; 3]>,
    pub measured: Vec<Vec<(f64, f64)>>,
    pub failed: usize,
    pub rows: usize,
}

pub fn data(sweep: &SweepCells) -> Result<StepsData> {
    let groups = groups(sweep)?;
    let optima = groups
        .iter()
        .map(|g| std::array::from_fn(|m| optimum(&g.series(m))))
        .collect();
    let measured = groups.iter().map(measured).collect();
    Ok(StepsData {
        source: sweep
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| sweep.path.display().to_string()),
        groups,
        optima,
        measured,
        failed: (0..sweep.rows.len()).filter(|&i| sweep.failed(i)).count(),
        rows: sweep.rows.len(),
    })
}

fn cm(x: Option<f64>) -> String {
    // m to cm without overflow (a 1e308 m step is a 1e310 cm cell, not an empty one)
    crate::format::cell_scaled(x, 2)
}

/// steps.csv: one row per grid point with at least one step.
pub fn table(d: &StepsData) -> CsvTable {
    let mut t = CsvTable::new([
        "point",
        "s_over_w",
        "confinement",
        "dynamic_step_cm",
        "quasistatic_step_cm",
        "closed_form_step_cm",
    ]);
    for g in &d.groups {
        for p in g
            .points
            .iter()
            .filter(|p| p.steps_m.iter().any(Option::is_some))
        {
            t.push(vec![
                p.point.clone(),
                cell(g.s_over_w),
                cell(Some(p.confinement)),
                cm(p.steps_m[0]),
                cm(p.steps_m[1]),
                cm(p.steps_m[2]),
            ]);
        }
    }
    t
}

/// steps-optimum.csv: the optimum of every model at every s/w.
pub fn optimum_table(d: &StepsData) -> CsvTable {
    let mut t = CsvTable::new([
        "model",
        "s_over_w",
        "confinement",
        "step_cm",
        "method",
        "grid_confinement",
        "grid_step_cm",
    ]);
    for (g, opts) in d.groups.iter().zip(&d.optima) {
        for ((model, _, _), o) in MODELS.iter().zip(opts) {
            if let Some(o) = o {
                t.push(vec![
                    model.name().to_string(),
                    cell(g.s_over_w),
                    cell(Some(o.confinement)),
                    cm(Some(o.step_m)),
                    o.method.name().to_string(),
                    cell(Some(o.grid_confinement)),
                    cm(Some(o.grid_step_m)),
                ]);
            }
        }
    }
    t
}

/// steps-measured.csv: the paper's measurements shown.
pub fn measured_table(d: &StepsData) -> CsvTable {
    let mut t = CsvTable::new(["s_over_w", "confinement", "step_cm"]);
    for (g, m) in d.groups.iter().zip(&d.measured) {
        for &(c, s) in m {
            t.push(vec![cell(g.s_over_w), cell(Some(c)), cm(Some(s))]);
        }
    }
    t
}

struct StepsFigure<'a>(&'a StepsData);

/// The green optimum curves' look for model `m`.
fn optimum_look(m: usize) -> Look {
    let (model, _, dash) = MODELS[m];
    Look::line(format!("optimum c*: {}", model.name()), GREEN, dash)
        .width(2.5)
        .with_marker(Marker::Diamond)
        .marker_size(6.5)
}

impl Figure for StepsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let d = self.0;
        let grey = RGBColor(90, 90, 90);
        let mut legend: Vec<Look> = d
            .groups
            .iter()
            .enumerate()
            .map(|(i, g)| Look::line(g.label(), palette(i), Dash::Solid).width(5.0))
            .collect();
        legend.push(Look::line("dynamic", grey, Dash::Solid).with_marker(Marker::Circle));
        legend.push(Look::line("quasi-static", grey, Dash::Dashed));
        legend.push(Look::line("closed form", grey, Dash::Dotted));
        for (i, (g, m)) in d.groups.iter().zip(&d.measured).enumerate() {
            if !m.is_empty() {
                legend.push(
                    Look::markers(
                        format!("measured (paper), {}", g.label()),
                        INK,
                        MARKERS[i % MARKERS.len()],
                    )
                    .marker_size(6.0),
                );
            }
        }
        let mut optimum_curves: Vec<(usize, Vec<(f64, f64)>)> = Vec::new();
        for m in 0..MODELS.len() {
            let mut pts: Vec<(f64, f64, f64)> = d
                .groups
                .iter()
                .zip(&d.optima)
                .filter_map(|(g, o)| Some((g.s_over_w?, o[m].as_ref()?)))
                .map(|(sw, o)| (sw, o.confinement, o.step_m))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            if !pts.is_empty() {
                legend.push(optimum_look(m));
                optimum_curves.push((m, pts.iter().map(|p| (p.1, p.2 * 100.0)).collect()));
            }
        }
        let subtitle = format!(
            "{}: {} points{}; dynamic: steady step (cycles 2..n); optimum: best grid point, parabolic refinement",
            d.source,
            d.rows,
            if d.failed > 0 {
                format!(" ({} failed, left out)", d.failed)
            } else {
                String::new()
            }
        );
        let area = render::frame(
            root,
            k,
            "Step per cycle against confinement (cf. Vernerey & Shen 2017, fig. 8b)",
            &subtitle,
            &legend,
        )?;
        let xs = d
            .groups
            .iter()
            .flat_map(|g| g.points.iter().map(|p| p.confinement))
            .chain(d.measured.iter().flatten().map(|m| m.0));
        let x = render::span(xs, 0.03).unwrap_or(0.0..1.0);
        let ys = d
            .groups
            .iter()
            .flat_map(|g| {
                g.points
                    .iter()
                    .flat_map(|p| p.steps_m.iter().flatten().copied())
            })
            .chain(d.measured.iter().flatten().map(|m| m.1))
            .chain(d.optima.iter().flatten().flatten().map(|o| o.step_m))
            .map(|v| v * 100.0)
            .chain([0.0]);
        let y = render::span(ys, 0.05).unwrap_or(0.0..1.0);
        let mut chart = render::chart(
            &area,
            k,
            x,
            y,
            "confinement c = R₀/R − 1",
            "step per cycle [cm]",
        )?;
        for (i, g) in d.groups.iter().enumerate() {
            for (m, (_, _, dash)) in MODELS.iter().enumerate() {
                let mut look = Look::line(g.label(), palette(i), *dash);
                if m == 0 {
                    look = look.with_marker(Marker::Circle).marker_size(4.5);
                }
                // a missing value breaks the line: never drawn as zero, nor bridged
                for run in render::runs(
                    g.points
                        .iter()
                        .map(|p| (p.confinement, p.steps_m[m].map(|s| s * 100.0))),
                ) {
                    render::series(&mut chart, k, &look, &run)?;
                }
            }
        }
        for (m, pts) in &optimum_curves {
            render::series(&mut chart, k, &optimum_look(*m), pts)?;
        }
        for (i, m) in d.measured.iter().enumerate() {
            let look = Look::markers("", INK, MARKERS[i % MARKERS.len()]).marker_size(6.5);
            let pts: Vec<(f64, f64)> = m.iter().map(|&(c, s)| (c, s * 100.0)).collect();
            render::series(&mut chart, k, &look, &pts)?;
        }
        chart.plotting_area().present().drawn()
    }
}

pub fn render(d: &StepsData) -> Result<Rendered> {
    render::render(
        &StepsFigure(d),
        "steps",
        vec![
            (String::new(), table(d)),
            ("-optimum".into(), optimum_table(d)),
            ("-measured".into(), measured_table(d)),
        ],
    )
}

/// The steps figure of the sweep CSV `file` (needs the columns confinement, s_over_w,
/// steady_step_m, quasistatic_step_m, closed_form_step_m), of the rows matching every
/// `COLUMN=VALUE` of `filters` (one slice of a sweep with a third axis; refused without).
pub fn figures(file: &Path, filters: &[String]) -> Result<Vec<Rendered>> {
    let mut sweep = SweepCells::read(file)?;
    sweep.select(filters)?;
    Ok(vec![render(&data(&sweep)?)?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parabolic_refinement_finds_the_vertex() {
        // y = 1 - (c - 0.47)^2 on an uneven grid: the vertex is exact
        let f = |c: f64| 1.0 - (c - 0.47f64).powi(2);
        let pts: Vec<(f64, f64)> = [0.2, 0.4, 0.5, 0.7, 0.9]
            .iter()
            .map(|&c| (c, f(c)))
            .collect();
        let o = optimum(&pts).unwrap();
        assert_eq!(o.method, Method::Parabolic);
        assert!((o.confinement - 0.47).abs() < 1e-12, "{o:?}");
        assert!((o.step_m - 1.0).abs() < 1e-12);
        assert_eq!(o.grid_confinement, 0.5);
    }

    #[test]
    fn edges_and_flat_tops_and_no_motion() {
        let o = optimum(&[(0.1, 0.003), (0.2, 0.002)]).unwrap();
        assert_eq!((o.method, o.confinement), (Method::GridEdge, 0.1));
        let o = optimum(&[(0.1, 0.003), (0.2, 0.003), (0.3, 0.003)]).unwrap();
        assert_eq!((o.method, o.confinement), (Method::GridEdge, 0.1));
        let o = optimum(&[(0.1, 0.001), (0.2, 0.003), (0.3, 0.003), (0.4, 0.001)]).unwrap();
        assert!(o.confinement > 0.2 && o.confinement < 0.3, "{o:?}");
        assert_eq!(optimum(&[(0.1, 1e-7), (0.2, 2e-7), (0.3, 0.0)]), None);
        assert_eq!(optimum(&[]), None);
    }
}
