//! `gelcrawl plot profiles`: the strain eps(X) along the particle at the end of the last
//! swelling phase, one curve per grid point (the paper's fig. 5a), the grid points simulated in
//! parallel.

use super::output::CsvTable;
use super::render::{Drawn, Figure, Rendered};
use super::theme::{Dash, Look, Marker, Scale, palette};
use super::{render, theme};
use crate::error::{Context, Result, bail};
use crate::format::cell;
use crate::grid::{Axis, Point, build_points, parse_axis};
use crate::parallel::{map, with_jobs};
use crate::scenario::ScenarioSource;
use crate::schedule::Phase;
use crate::simulate::{self, StepEvent};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::PathBuf;

/// What `plot profiles` draws: one curve per point of the grid of `axes` over the scenario file
/// (None: the embedded default) with the common `overrides`.
#[derive(Debug, Clone, Default)]
pub struct ProfilesOptions {
    pub file: Option<PathBuf>,
    /// Grid axes `KEY=VALUES`, as `compare`'s.
    pub axes: Vec<String>,
    pub overrides: Vec<String>,
    /// Plot eps/eps_S instead of eps.
    pub normalized: bool,
    /// Number of worker threads (None: all cores).
    pub jobs: Option<usize>,
}

/// The strain profile of one grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The grid point's axis values ("key=value, ...").
    pub point: String,
    /// The legend label (keys without their section).
    pub label: String,
    /// Element centres X/L0 and strains lambda - 1 there.
    pub x_over_l0: Vec<f64>,
    pub eps: Vec<f64>,
    /// Time of the profile \[s\]: the end of the last swelling phase.
    pub t_s: f64,
    pub eps_s: f64,
    pub reference_length_m: f64,
    /// The last cycle's swelling anchor point and the strain there.
    pub alpha_swell: Option<f64>,
    pub eps_ap: Option<f64>,
}

/// The paper's symbol of a scenario key, else the key without its section.
pub fn symbol(key: &str) -> &str {
    match key {
        "friction.s_over_w" => "s/w",
        "geometry.confinement" => "c",
        "geometry.channel_radius" => "R",
        "geometry.dry_length" => "L_d",
        "friction.mu_plus" => "μ+",
        "friction.mu_minus" => "μ−",
        _ => key.rsplit('.').next().unwrap_or(key),
    }
}

fn legend_label(p: &Point) -> String {
    if p.labels.is_empty() {
        return p.scenario.name.clone();
    }
    p.labels
        .iter()
        .map(|(k, v)| format!("{} = {v}", symbol(k)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Simulates one point and keeps the strain at the last accepted step of the last cycle's
/// swelling phase (the integrator stops exactly at the phase switch).
pub fn profile(p: &Point) -> Result<Profile> {
    let s = &p.scenario;
    let last = s.schedule.cycles.saturating_sub(1) as usize;
    let mut lambda: Vec<f64> = Vec::new();
    let mut t_s = f64::NAN;
    let mut obs = |e: &StepEvent| -> crate::Result<()> {
        if e.phase == Phase::Swell && e.cycle == last {
            lambda.clear();
            lambda.extend_from_slice(e.snapshot.lambda);
            t_s = e.snapshot.t;
        }
        Ok(())
    };
    let r = simulate::run(s, &mut obs, &|| false)
        .map_err(crate::Error::from)
        .with_context(|| format!("at grid point {}", p.describe()))?;
    if lambda.is_empty() {
        bail!(
            "at grid point {}: the last cycle has no swelling phase",
            p.describe()
        );
    }
    let n = lambda.len();
    let cycle = r.cycles.last();
    Ok(Profile {
        point: p.describe(),
        label: legend_label(p),
        x_over_l0: (0..n).map(|e| (e as f64 + 0.5) / n as f64).collect(),
        eps: lambda.iter().map(|l| l - 1.0).collect(),
        t_s,
        eps_s: r.derived.eps_swollen,
        reference_length_m: r.derived.reference_length_m,
        alpha_swell: cycle.and_then(|c| c.alpha_swell),
        eps_ap: cycle.and_then(|c| c.eps_ap),
    })
}

/// The profiles of every point, in parallel, and the warnings of the points whose simulation
/// failed: those are left out (an error only if every point fails).
pub fn profiles(points: &[Point], jobs: Option<usize>) -> Result<(Vec<Profile>, Vec<String>)> {
    let work = || -> Vec<Result<Profile>> { map(points, profile) };
    let results = with_jobs(jobs, work)?;
    let mut out = Vec::new();
    let mut warnings = Vec::new();
    let mut first_error = None;
    for r in results {
        match r {
            Ok(p) => out.push(p),
            Err(e) => {
                warnings.push(format!("{e:#}; its curve is left out"));
                first_error.get_or_insert(e);
            }
        }
    }
    match first_error {
        Some(e) if out.is_empty() => Err(e.context("no profile could be computed")),
        _ => Ok((out, warnings)),
    }
}

/// The plotted strain: eps, or eps/eps_S.
fn y(p: &Profile, eps: f64, normalized: bool) -> f64 {
    if normalized { eps / p.eps_s } else { eps }
}

/// profiles.csv: X/L0 and one strain column per curve (all curves share the element grid).
pub fn table(ps: &[Profile], normalized: bool) -> Result<CsvTable> {
    let Some(first) = ps.first() else {
        bail!("no profile to plot");
    };
    if let Some(p) = ps
        .iter()
        .find(|p| p.x_over_l0.len() != first.x_over_l0.len())
    {
        bail!(
            "the curves need the same numerics.elements: {} has {}, {} has {}",
            first.point,
            first.x_over_l0.len(),
            p.point,
            p.x_over_l0.len()
        );
    }
    let name = if normalized { "eps_over_eps_s" } else { "eps" };
    let mut t = CsvTable::new(
        std::iter::once("X_over_L0".to_string())
            .chain(ps.iter().map(|p| format!("{name} ({})", p.point))),
    );
    for i in 0..first.x_over_l0.len() {
        let mut row = vec![cell(Some(first.x_over_l0[i]))];
        row.extend(ps.iter().map(|p| cell(Some(y(p, p.eps[i], normalized)))));
        t.push(row);
    }
    Ok(t)
}

/// profiles-anchor.csv: per curve the swelling anchor point and the strain there.
pub fn anchor_table(ps: &[Profile], normalized: bool) -> CsvTable {
    let mut t = CsvTable::new([
        "curve",
        "t_min",
        "alpha_swell",
        "X_ap_over_L0",
        if normalized {
            "eps_ap_over_eps_s"
        } else {
            "eps_ap"
        },
        "eps_s",
        "reference_length_cm",
    ]);
    for p in ps {
        t.push(vec![
            p.point.clone(),
            cell(Some(p.t_s / 60.0)),
            cell(p.alpha_swell),
            cell(p.alpha_swell.map(|a| (1.0 - a) / 2.0)),
            cell(p.eps_ap.map(|e| y(p, e, normalized))),
            cell(Some(p.eps_s)),
            cell(Some(p.reference_length_m * 100.0)),
        ]);
    }
    t
}

struct ProfilesFigure<'a> {
    profiles: &'a [Profile],
    normalized: bool,
    subtitle: String,
}

impl Figure for ProfilesFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, k: Scale) -> Result<()> {
        let looks: Vec<Look> = self
            .profiles
            .iter()
            .enumerate()
            .map(|(i, p)| Look::line(p.label.clone(), palette(i), Dash::Solid).width(2.5))
            .collect();
        let mut legend = looks.clone();
        legend.push(Look::markers(
            "swelling anchor point",
            theme::INK,
            Marker::Diamond,
        ));
        let area = render::frame(
            root,
            k,
            "Strain along the particle at the end of the last swelling phase",
            &self.subtitle,
            &legend,
        )?;
        let values = self.profiles.iter().flat_map(|p| {
            p.eps
                .iter()
                .map(move |&e| y(p, e, self.normalized))
                .chain([0.0])
        });
        let yr = render::span(values, 0.06).unwrap_or(0.0..1.0);
        let mut chart = render::chart(
            &area,
            k,
            0.0..1.0,
            yr,
            "reference position X/L₀ (0 = back, 1 = front)",
            if self.normalized {
                "normalised strain ε/ε_S"
            } else {
                "axial strain ε = λ − 1"
            },
        )?;
        for (p, look) in self.profiles.iter().zip(&looks) {
            let pts: Vec<(f64, f64)> = p
                .x_over_l0
                .iter()
                .zip(&p.eps)
                .map(|(&x, &e)| (x, y(p, e, self.normalized)))
                .collect();
            render::series(&mut chart, k, look, &pts)?;
            if let (Some(a), Some(e)) = (p.alpha_swell, p.eps_ap) {
                let ap = Look::markers("", look.color, Marker::Diamond).marker_size(7.0);
                render::series(
                    &mut chart,
                    k,
                    &ap,
                    &[((1.0 - a) / 2.0, y(p, e, self.normalized))],
                )?;
            }
        }
        chart.plotting_area().present().drawn()
    }
}

pub fn render(ps: &[Profile], normalized: bool, subtitle: String) -> Result<Rendered> {
    let tables = vec![
        (String::new(), table(ps, normalized)?),
        ("-anchor".to_string(), anchor_table(ps, normalized)),
    ];
    render::render(
        &ProfilesFigure {
            profiles: ps,
            normalized,
            subtitle,
        },
        "profiles",
        tables,
    )
}

/// The profiles figure, and the warnings of the grid points left out.
pub fn figures(a: &ProfilesOptions) -> Result<(Vec<Rendered>, Vec<String>)> {
    let axes: Vec<Axis> = a
        .axes
        .iter()
        .map(|s| parse_axis(s))
        .collect::<Result<_>>()?;
    let source = ScenarioSource::read(a.file.as_deref())?;
    let points = build_points(&source, &a.overrides, &axes)?;
    let (ps, warnings) = profiles(&points, a.jobs)?;
    let mut subtitle = points
        .first()
        .map(|p| p.scenario.name.clone())
        .unwrap_or_default();
    if !a.overrides.is_empty() {
        subtitle.push_str(&format!(" with {}", a.overrides.join(", ")));
    }
    Ok((vec![render(&ps, a.normalized, subtitle)?], warnings))
}
