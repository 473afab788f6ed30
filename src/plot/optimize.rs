//! The figure of `gelcrawl optimize` (docs/fit.md, "Optimisation"): the objective at every
//! evaluated design, the optimum marked, and how it falls off around it.
//!
//! - One variable (`optimize.svg`): the objective against the variable, a line through all
//!   evaluated points in order of the variable, each point marked by its stage (grid, local
//!   search, fall-off), locked runs as grey crosses, the optimum a red ring.
//! - Two variables (`optimize.svg`): the evaluated designs in the plane of the two variables,
//!   each coloured by its objective (viridis, with a colour bar), the optimum a red ring.
//! - More variables: one chart per variable (`optimize-K.svg`), the objective of every
//!   evaluation against variable K (a projection: the other variables differ from point to
//!   point).
//!
//! Values in report units: steps in cm, speeds in cm/min, lengths in cm, times in min.

use super::output::CsvTable;
use super::render;
use super::render::{Drawn, Figure, Rendered};
use super::theme::{Dash, INK, Look, Marker, Scale, palette, viridis};
use crate::error::{Result, bail};
use crate::optimize::{Goal, OptimizeResult, Variable};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The optimum's ring: red, off the viridis scale and the palette's first colours.
const MARK: RGBColor = RGBColor(220, 30, 30);
/// Points whose run locked (the objective is the creep of a locked crawler).
const LOCKED: RGBColor = RGBColor(150, 150, 150);

/// A variable in report units: (factor from SI, axis label).
fn display(v: &Variable) -> (f64, String) {
    match v.unit.as_str() {
        "m" => (100.0, format!("{} [cm]", v.key)),
        "s" => (1.0 / 60.0, format!("{} [min]", v.key)),
        "" => (1.0, v.key.clone()),
        u => (1.0, format!("{} [{u}]", v.key)),
    }
}

/// The objective in report units: (factor from SI, axis label, CSV column, unit).
fn objective(goal: Goal) -> (f64, &'static str, &'static str, &'static str) {
    match goal {
        Goal::Step => (100.0, "steady step per cycle [cm]", "step_cm", "cm"),
        Goal::Speed => (
            6000.0,
            "steady speed [cm/min]",
            "speed_cm_per_min",
            "cm/min",
        ),
    }
}

/// One evaluated design in report units.
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    value: f64,
    locked: bool,
    stage: &'static str,
}

const STAGES: [(&str, &str, Marker); 3] = [
    ("grid", "coarse grid", Marker::Circle),
    ("local", "local search", Marker::Square),
    (
        "fall-off",
        "fall-off (±5 %, ±10 % of the range)",
        Marker::Triangle,
    ),
];

struct OptimizeFigure {
    title: String,
    subtitle: String,
    /// Axis labels of the variables shown: one (a curve) or two (a map).
    x_labels: Vec<String>,
    /// Which variables of the points are shown (indices into `Point::x`).
    shown: Vec<usize>,
    y_label: String,
    /// The objective's unit ("cm", "cm/min").
    unit: &'static str,
    points: Vec<Point>,
    /// The optimum (all variables) and its value, in report units.
    optimum: (Vec<f64>, f64),
    /// Draw a line through the points in order of the variable (one variable only).
    line: bool,
}

impl OptimizeFigure {
    fn optimum_label(&self) -> String {
        format!(
            "optimum: {:.5} {} at {}",
            self.optimum.1,
            self.unit,
            self.shown
                .iter()
                .zip(&self.x_labels)
                .map(|(&i, l)| format!("{l} = {:.4}", self.optimum.0[i]))
                .collect::<Vec<_>>()
                .join(", ")
        )
    }

    fn draw_curve<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        k: Scale,
    ) -> Result<()> {
        let j = self.shown[0];
        let mut legend = Vec::new();
        if self.line {
            legend.push(Look::line("evaluated designs", palette(0), Dash::Solid).width(1.5));
        }
        for (i, (stage, label, m)) in STAGES.iter().enumerate() {
            if self.points.iter().any(|p| p.stage == *stage && !p.locked) {
                legend.push(Look::markers(*label, palette(i), *m));
            }
        }
        if self.points.iter().any(|p| p.locked) {
            legend.push(Look::markers("locked run", LOCKED, Marker::Cross));
        }
        legend.push(Look::markers(self.optimum_label(), MARK, Marker::Circle));
        let area = render::frame(root, k, &self.title, &self.subtitle, &legend)?;
        let x = render::span(self.points.iter().map(|p| p.x[j]), 0.03).unwrap_or(0.0..1.0);
        let y = render::span(
            self.points
                .iter()
                .map(|p| p.value)
                .chain([0.0, self.optimum.1]),
            0.05,
        )
        .unwrap_or(0.0..1.0);
        let mut chart = render::chart(&area, k, x, y, &self.x_labels[0], &self.y_label)?;
        if self.line {
            let mut pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p.x[j], p.value)).collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            render::series(
                &mut chart,
                k,
                &Look::line("", palette(0), Dash::Solid).width(1.5),
                &pts,
            )?;
        }
        for (i, (stage, _, m)) in STAGES.iter().enumerate() {
            let pts: Vec<(f64, f64)> = self
                .points
                .iter()
                .filter(|p| p.stage == *stage && !p.locked)
                .map(|p| (p.x[j], p.value))
                .collect();
            render::series(
                &mut chart,
                k,
                &Look::markers("", palette(i), *m).marker_size(5.0),
                &pts,
            )?;
        }
        let locked: Vec<(f64, f64)> = self
            .points
            .iter()
            .filter(|p| p.locked)
            .map(|p| (p.x[j], p.value))
            .collect();
        render::series(
            &mut chart,
            k,
            &Look::markers("", LOCKED, Marker::Cross).marker_size(6.0),
            &locked,
        )?;
        chart
            .draw_series(std::iter::once(Circle::new(
                (self.optimum.0[j], self.optimum.1),
                k.px(10.0),
                MARK.stroke_width(k.upx(3.0)),
            )))
            .drawn()?;
        chart.plotting_area().present().drawn()
    }

    fn draw_map<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let (a, b) = (self.shown[0], self.shown[1]);
        let mut legend = Vec::new();
        for (stage, label, m) in STAGES {
            if self.points.iter().any(|p| p.stage == stage) {
                legend.push(Look::markers(label, INK, m));
            }
        }
        if self.points.iter().any(|p| p.locked) {
            legend.push(Look::markers(
                "locked run (grey ring)",
                LOCKED,
                Marker::Circle,
            ));
        }
        legend.push(Look::markers(self.optimum_label(), MARK, Marker::Circle));
        let area = render::frame(root, k, &self.title, &self.subtitle, &legend)?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w as i32 - k.px(190.0));
        let x = render::span(self.points.iter().map(|p| p.x[a]), 0.05).unwrap_or(0.0..1.0);
        let y = render::span(self.points.iter().map(|p| p.x[b]), 0.05).unwrap_or(0.0..1.0);
        let mut chart = render::chart(&main, k, x, y, &self.x_labels[0], &self.x_labels[1])?;
        let range = render::span(self.points.iter().map(|p| p.value), 0.0).unwrap_or(0.0..1.0);
        let norm = |v: f64| (v - range.start) / (range.end - range.start);
        // lowest first, so the best points are drawn on top
        let mut pts = self.points.clone();
        pts.sort_by(|p, q| p.value.total_cmp(&q.value));
        let base = chart.plotting_area().strip_coord_spec();
        let (ox, oy) = chart.plotting_area().get_base_pixel();
        for p in &pts {
            let (px, py) = chart.plotting_area().map_coordinate(&(p.x[a], p.x[b]));
            let m = STAGES
                .iter()
                .find(|s| s.0 == p.stage)
                .map_or(Marker::Circle, |s| s.2);
            render::marker_at(&base, k, m, viridis(norm(p.value)), 7.0, (px - ox, py - oy))?;
            if p.locked {
                chart
                    .draw_series(std::iter::once(Circle::new(
                        (p.x[a], p.x[b]),
                        k.px(9.0),
                        LOCKED.stroke_width(k.upx(1.5)),
                    )))
                    .drawn()?;
            }
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (self.optimum.0[a], self.optimum.0[b]),
                k.px(11.0),
                MARK.stroke_width(k.upx(3.0)),
            )))
            .drawn()?;
        render::colour_bar(&bar, k, range, &self.y_label)?;
        root.present().drawn()
    }
}

impl Figure for OptimizeFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        if self.shown.len() == 2 {
            self.draw_map(root, k)
        } else {
            self.draw_curve(root, k)
        }
    }
}

/// Every evaluation with a value, and the optimum's fall-off, as a table in report units.
fn table(r: &OptimizeResult, points: &[Point]) -> CsvTable {
    let (_, _, column, _) = objective(r.goal);
    let mut header: Vec<String> = vec!["stage".into()];
    for v in &r.variables {
        let (_, label) = display(v);
        header.push(label);
    }
    header.push(column.into());
    header.push("locked".into());
    let mut t = CsvTable::new(header);
    for p in points {
        let mut row = vec![p.stage.to_string()];
        row.extend(p.x.iter().map(|v| crate::format::cell(Some(*v))));
        row.push(crate::format::cell(Some(p.value)));
        row.push(p.locked.to_string());
        t.push(row);
    }
    t
}

/// The figures of an optimisation: `optimize` for one or two variables, `optimize-K` (K = 1..)
/// per variable for more. Evaluations whose run failed have no value and are left out (their
/// number is in the subtitle).
pub fn figures(r: &OptimizeResult) -> Result<Vec<Rendered>> {
    let (fy, y_label, _, unit) = objective(r.goal);
    let scales: Vec<(f64, String)> = r.variables.iter().map(display).collect();
    let points: Vec<Point> = r
        .evaluations
        .iter()
        .filter_map(|e| {
            let v = e.value.filter(|v| v.is_finite())?;
            Some(Point {
                x: e.x.iter().zip(&scales).map(|(x, (f, _))| x * f).collect(),
                value: v * fy,
                locked: e.locked,
                stage: e.stage,
            })
        })
        .collect();
    if points.is_empty() {
        bail!("no evaluation of the optimisation has a value: nothing to draw");
    }
    let failed = r.evaluations.len() - points.len();
    let optimum: Vec<f64> = r
        .optimum
        .iter()
        .zip(&scales)
        .map(|(x, (f, _))| x * f)
        .collect();
    let subtitle = format!(
        "{} by {}: {} runs to the optimum ({} grid, {} local), {} evaluations in all{}",
        r.goal.name(),
        r.method,
        r.calls_to_optimum,
        r.grid_calls,
        r.local_calls,
        r.evaluations.len(),
        if failed > 0 {
            format!("; {failed} failed runs not shown")
        } else {
            String::new()
        }
    );
    let labels: Vec<String> = scales.iter().map(|(_, l)| l.clone()).collect();
    let tab = table(r, &points);
    let d = r.variables.len();
    let fig = |shown: Vec<usize>, title: String, line: bool| OptimizeFigure {
        title,
        subtitle: subtitle.clone(),
        x_labels: shown.iter().map(|&i| labels[i].clone()).collect(),
        shown,
        y_label: y_label.to_string(),
        unit,
        points: points.clone(),
        optimum: (optimum.clone(), r.value * fy),
        line,
    };
    let what = match r.goal {
        Goal::Step => "Steady step",
        Goal::Speed => "Steady speed",
    };
    if d <= 2 {
        let shown: Vec<usize> = (0..d).collect();
        let title = format!(
            "{what} over {}{}",
            r.variables
                .iter()
                .map(|v| v.key.as_str())
                .collect::<Vec<_>>()
                .join(" and "),
            if d == 1 {
                ": evaluated designs and the optimum"
            } else {
                ""
            }
        );
        return Ok(vec![render::render(
            &fig(shown, title, d == 1),
            "optimize",
            vec![(String::new(), tab)],
        )?]);
    }
    (0..d)
        .map(|j| {
            render::render(
                &fig(
                    vec![j],
                    format!(
                        "{what} against {} (all evaluations, the other variables vary)",
                        r.variables[j].key
                    ),
                    false,
                ),
                &format!("optimize-{}", j + 1),
                vec![(String::new(), tab.clone())],
            )
        })
        .collect()
}
