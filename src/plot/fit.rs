//! The figures of `gelcrawl fit`: every observation against the fitted model (docs/fit.md).
//!
//! Scalar observations (steps, speeds) in one chart per quantity, by observation number: the
//! observed value with its ±σ bar and the fitted model's value. Each trajectory in its own
//! chart: observed displacements with ±σ bars against time, the model through them.

use super::output::CsvTable;
use super::render;
use super::render::{Drawn, Figure, Rendered};
use super::theme::{Dash, INK, Look, Marker, Scale, palette};
use crate::error::Result;
use crate::fit::{FitResult, ObservationFit};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One chart: points (x, observed, σ, model) in display units, per series name.
struct FitFigure {
    title: String,
    subtitle: String,
    x_label: String,
    y_label: String,
    /// (series name, points): x, observed, sigma, model.
    series: Vec<(String, Vec<[f64; 4]>)>,
    /// Draw the model as a line (trajectories) or as markers (scalars).
    line: bool,
}

impl Figure for FitFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let mut legend = Vec::new();
        for (i, (name, _)) in self.series.iter().enumerate() {
            let label = if name.is_empty() {
                String::new()
            } else {
                format!(", {name}")
            };
            legend.push(Look::markers(
                format!("observed ± σ{label}"),
                INK,
                Marker::Circle,
            ));
            legend.push(if self.line {
                Look::line(format!("fitted model{label}"), palette(i), Dash::Solid)
            } else {
                Look::markers(format!("fitted model{label}"), palette(i), Marker::Square)
            });
        }
        let area = render::frame(root, k, &self.title, &self.subtitle, &legend)?;
        let all = || self.series.iter().flat_map(|(_, p)| p.iter());
        // scalars by observation number: half a number of room on each side
        let x = if self.line {
            render::span(all().map(|p| p[0]), 0.05).unwrap_or(0.0..1.0)
        } else {
            let hi = all().map(|p| p[0]).fold(1.0, f64::max);
            0.5..hi + 0.5
        };
        let y = render::span(
            all()
                .flat_map(|p| [p[1] - p[2], p[1] + p[2], p[3]])
                .chain([0.0]),
            0.05,
        )
        .unwrap_or(0.0..1.0);
        let mut chart = render::chart(&area, k, x, y, &self.x_label, &self.y_label)?;
        for (i, (_, pts)) in self.series.iter().enumerate() {
            for p in pts {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(p[0], p[1] - p[2]), (p[0], p[1] + p[2])],
                        k.stroke(INK, 1.5),
                    )))
                    .drawn()?;
            }
            let obs: Vec<(f64, f64)> = pts.iter().map(|p| (p[0], p[1])).collect();
            render::series(
                &mut chart,
                k,
                &Look::markers("", INK, Marker::Circle).marker_size(4.0),
                &obs,
            )?;
            let model: Vec<(f64, f64)> = pts.iter().map(|p| (p[0], p[3])).collect();
            let look = if self.line {
                Look::line("", palette(i), Dash::Solid).width(2.5)
            } else {
                Look::markers("", palette(i), Marker::Square).marker_size(5.0)
            };
            render::series(&mut chart, k, &look, &model)?;
        }
        chart.plotting_area().present().drawn()
    }
}

fn table(series: &[(String, Vec<[f64; 4]>)], x: &str, unit: &str) -> CsvTable {
    let mut t = CsvTable::new([
        "series".to_string(),
        x.to_string(),
        format!("observed_{unit}"),
        format!("sigma_{unit}"),
        format!("model_{unit}"),
    ]);
    for (name, pts) in series {
        for p in pts {
            let mut row = vec![name.clone()];
            row.extend(p.iter().map(|v| crate::format::cell(Some(*v))));
            t.push(row);
        }
    }
    t
}

/// The figures of a fit: `fit-steps`, `fit-speeds` (when there are such observations) and
/// `fit-trajectory-N` for the N-th observation when it is a trajectory.
pub fn figures(r: &FitResult) -> Result<Vec<Rendered>> {
    let mut out = Vec::new();
    let subtitle = format!(
        "{}: {}; χ² = {:.3} for {} degrees of freedom",
        crate::report::printable(&r.name),
        r.parameters
            .iter()
            .map(|p| format!("{} = {:.5}", p.key, p.estimate))
            .collect::<Vec<_>>()
            .join(", "),
        r.chi_square,
        r.degrees_of_freedom
    );
    for (kind, unit, factor, stem, label) in [
        ("step", "cm", 100.0, "fit-steps", "steady step [cm]"),
        (
            "mean_step",
            "cm",
            100.0,
            "fit-mean-steps",
            "step over all cycles [cm]",
        ),
        (
            "speed",
            "cm_per_min",
            6000.0,
            "fit-speeds",
            "speed [cm/min]",
        ),
    ] {
        let pts: Vec<[f64; 4]> = r
            .observations
            .iter()
            .enumerate()
            .filter(|(_, o)| o.kind == kind)
            .map(|(i, o)| {
                [
                    (i + 1) as f64,
                    o.observed[0] * factor,
                    o.sigma[0] * factor,
                    o.model[0] * factor,
                ]
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        let series = vec![(String::new(), pts)];
        let tab = table(&series, "observation", unit);
        out.push(render::render(
            &FitFigure {
                title: format!("Observed {kind} against the fitted model"),
                subtitle: subtitle.clone(),
                x_label: "observation (number in the calibration file)".into(),
                y_label: label.into(),
                series,
                line: false,
            },
            stem,
            vec![(String::new(), tab)],
        )?);
    }
    for (i, o) in r.observations.iter().enumerate() {
        if o.kind != "trajectory" {
            continue;
        }
        let series = trajectory_series(o);
        let tab = table(&series, "t_min", "cm");
        out.push(render::render(
            &FitFigure {
                title: format!(
                    "Trajectory {} against the fitted model",
                    crate::report::printable(&o.name)
                ),
                subtitle: subtitle.clone(),
                x_label: "time [min]".into(),
                y_label: "displacement from t = 0 [cm]".into(),
                series,
                line: true,
            },
            &format!("fit-trajectory-{}", i + 1),
            vec![(String::new(), tab)],
        )?);
    }
    Ok(out)
}

fn trajectory_series(o: &ObservationFit) -> Vec<(String, Vec<[f64; 4]>)> {
    let mut out: Vec<(String, Vec<[f64; 4]>)> = Vec::new();
    for j in 0..o.observed.len() {
        let name = &o.series[j];
        let p = [
            o.times_s[j] / 60.0,
            o.observed[j] * 100.0,
            o.sigma[j] * 100.0,
            o.model[j] * 100.0,
        ];
        match out.iter_mut().find(|(n, _)| n == name) {
            Some((_, v)) => v.push(p),
            None => out.push((name.clone(), vec![p])),
        }
    }
    out
}
