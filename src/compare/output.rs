//! Text tables (cm for lengths) and CSV (SI) for a [`Comparison`].

use super::{Comparison, GroupOptimum, Row};
use crate::compare::optimum::Optimum;
use crate::format::{fixed_unsigned_zero as num, percent};
use std::fmt::Write;

fn cm(x: Option<f64>) -> String {
    num(x.map(|v| v * 100.0), 4)
}

fn yes_no(x: Option<bool>) -> String {
    match x {
        Some(true) => "yes".into(),
        Some(false) => "no".into(),
        None => "-".into(),
    }
}

/// A titled group of right-aligned columns.
struct Group {
    title: String,
    cols: Vec<(String, Vec<String>)>,
}

impl Group {
    fn new(title: &str) -> Group {
        Group {
            title: title.into(),
            cols: Vec::new(),
        }
    }
    fn col(mut self, header: &str, cells: Vec<String>) -> Group {
        self.cols.push((header.into(), cells));
        self
    }
    fn widths(&self) -> Vec<usize> {
        let mut w: Vec<usize> = self
            .cols
            .iter()
            .map(|(h, c)| {
                c.iter()
                    .map(String::len)
                    .chain([h.len()])
                    .max()
                    .unwrap_or(1)
            })
            .collect();
        let total = w.iter().sum::<usize>() + 2 * w.len().saturating_sub(1);
        if let Some(last) = w.last_mut()
            && self.title.len() > total
        {
            *last += self.title.len() - total;
        }
        w
    }
}

fn render(groups: &[Group], rows: usize) -> String {
    let widths: Vec<Vec<usize>> = groups.iter().map(Group::widths).collect();
    let span = |w: &[usize]| w.iter().sum::<usize>() + 2 * w.len().saturating_sub(1);
    let line = |cell: &dyn Fn(usize, usize) -> String, gi: usize, w: &[usize]| -> String {
        w.iter()
            .enumerate()
            .map(|(ci, &wd)| format!("{:>wd$}", cell(gi, ci)))
            .collect::<Vec<_>>()
            .join("  ")
    };
    let mut out = String::new();
    let titles: Vec<String> = groups
        .iter()
        .zip(&widths)
        .map(|(g, w)| format!("{:<width$}", g.title, width = span(w)))
        .collect();
    let _ = writeln!(out, "{}", titles.join(" | ").trim_end());
    let header: Vec<String> = (0..groups.len())
        .map(|gi| line(&|g, c| groups[g].cols[c].0.clone(), gi, &widths[gi]))
        .collect();
    let _ = writeln!(out, "{}", header.join(" | "));
    let rule: Vec<String> = widths.iter().map(|w| "-".repeat(span(w))).collect();
    let _ = writeln!(out, "{}", rule.join("-+-"));
    for r in 0..rows {
        let cells: Vec<String> = (0..groups.len())
            .map(|gi| line(&|g, c| groups[g].cols[c].1[r].clone(), gi, &widths[gi]))
            .collect();
        let _ = writeln!(out, "{}", cells.join(" | "));
    }
    out
}

/// The point columns: axes other than c and s/w (shown on their own), then c and s/w.
fn point_group(cmp: &Comparison) -> Group {
    let rows = &cmp.points;
    let mut g = Group::new("point");
    for (key, _) in &cmp.axes {
        if matches!(
            key.as_str(),
            "geometry.confinement" | "geometry.channel_radius" | "friction.s_over_w"
        ) {
            continue;
        }
        let short = key.rsplit('.').next().unwrap_or(key);
        g = g.col(short, rows.iter().map(|r| r.axes[key].clone()).collect());
    }
    g.col(
        "c",
        rows.iter().map(|r| num(Some(r.confinement), 3)).collect(),
    )
    .col("s/w", rows.iter().map(|r| num(r.s_over_w, 2)).collect())
}

fn steps_table(cmp: &Comparison) -> String {
    let r = &cmp.points;
    let col = |f: fn(&Row) -> Option<f64>| r.iter().map(|x| cm(f(x))).collect::<Vec<_>>();
    let rel = |f: fn(&Row) -> Option<f64>| r.iter().map(|x| percent(f(x))).collect::<Vec<_>>();
    let groups = [
        point_group(cmp),
        Group::new("step per cycle [cm]")
            .col("dynamic", col(|x| x.dynamic_step_m))
            .col("quasi-static", col(|x| x.quasistatic_step_m))
            .col("closed form", col(|x| x.closed_form_step_m))
            .col("measured", col(|x| x.measured_step_m)),
        Group::new("dynamic vs")
            .col("q-s", rel(|x| x.rel_diff_dynamic_vs_quasistatic))
            .col("c-f", rel(|x| x.rel_diff_dynamic_vs_closed_form))
            .col("meas", rel(|x| x.rel_diff_dynamic_vs_measured)),
    ];
    render(&groups, r.len())
}

fn details_table(cmp: &Comparison) -> String {
    let r = &cmp.points;
    let col =
        |f: fn(&Row) -> Option<f64>, p: usize| r.iter().map(|x| num(f(x), p)).collect::<Vec<_>>();
    let lens = |f: fn(&Row) -> Option<f64>| r.iter().map(|x| cm(f(x))).collect::<Vec<_>>();
    let flag = |f: fn(&Row) -> Option<bool>| r.iter().map(|x| yes_no(f(x))).collect::<Vec<_>>();
    let groups = [
        point_group(cmp),
        Group::new("friction")
            .col("mu+", col(|x| Some(x.mu_plus), 3))
            .col("mu-", col(|x| Some(x.mu_minus), 3)),
        Group::new("alpha (AP)")
            .col("dyn", col(|x| x.dynamic_alpha, 3))
            .col("q-s", col(|x| x.quasistatic_alpha, 3))
            .col("c-f", col(|x| x.closed_form_alpha, 3)),
        Group::new("eps_AP")
            .col("eps_S", col(|x| Some(x.eps_s), 3))
            .col("dyn", col(|x| x.dynamic_eps_ap, 3))
            .col("q-s", col(|x| x.quasistatic_eps_ap, 3))
            .col("c-f", col(|x| x.closed_form_eps_ap, 3)),
        Group::new("locked")
            .col("dyn", flag(|x| x.dynamic_locked))
            .col(
                "q-s",
                r.iter()
                    .map(|x| x.quasistatic_regime.map_or("-", |g| g.name()).to_string())
                    .collect(),
            ),
        Group::new("q-s sliding zones [cm]")
            .col("L0", lens(|x| Some(x.reference_length_m)))
            .col("l-", lens(|x| x.quasistatic_l_minus_m))
            .col("l+", lens(|x| x.quasistatic_l_plus_m))
            .col("margin", lens(|x| x.locking_margin_m)),
    ];
    render(&groups, r.len())
}

fn design_table(cmp: &Comparison) -> String {
    let r = &cmp.points;
    let col =
        |f: fn(&Row) -> Option<f64>, p: usize| r.iter().map(|x| num(f(x), p)).collect::<Vec<_>>();
    let groups = [
        point_group(cmp),
        Group::new("largest that crawls (quasi-static)")
            .col(
                "dry length [cm]",
                r.iter().map(|x| cm(x.critical_dry_length_m)).collect(),
            )
            .col("friction factor", col(|x| x.critical_friction_scale, 3))
            .col("c", col(|x| x.critical_confinement, 3)),
        Group::new("smallest").col("s/w", col(|x| x.critical_s_over_w, 3)),
    ];
    render(&groups, r.len())
}

fn optimum_cells(o: Option<&Optimum>) -> (String, String) {
    match o {
        Some(o) => (num(o.confinement, 4), cm(o.step_m)),
        None => ("-".into(), "-".into()),
    }
}

fn optimum_table(opt: &[GroupOptimum]) -> String {
    let cells = |f: fn(&GroupOptimum) -> Option<&Optimum>| -> (Vec<String>, Vec<String>) {
        opt.iter().map(|g| optimum_cells(f(g))).unzip()
    };
    let mut point = Group::new("ratchet");
    let keys: Vec<String> = opt
        .first()
        .map(|g| {
            g.axes
                .keys()
                .filter(|k| *k != "friction.s_over_w")
                .cloned()
                .collect()
        })
        .unwrap_or_default();
    for k in &keys {
        let short = k.rsplit('.').next().unwrap_or(k);
        point = point.col(short, opt.iter().map(|g| g.axes[k].clone()).collect());
    }
    point = point.col("s/w", opt.iter().map(|g| num(g.s_over_w, 2)).collect());
    let (cf_c, cf_s) = cells(|g| Some(&g.closed_form));
    let (qs_c, qs_s) = cells(|g| Some(&g.quasistatic));
    let (dy_c, dy_s) = cells(|g| g.dynamic.as_ref());
    let groups = [
        point,
        Group::new("closed form")
            .col("c*", cf_c)
            .col("step [cm]", cf_s),
        Group::new("quasi-static")
            .col("c*", qs_c)
            .col("step [cm]", qs_s),
        Group::new("dynamic").col("c*", dy_c).col("step [cm]", dy_s),
    ];
    render(&groups, opt.len())
}

/// The optimisers' notes, one line per group and note text (naming the models it concerns).
fn optimum_notes(opt: &[GroupOptimum]) -> String {
    let mut out = String::new();
    for g in opt {
        let mut notes: Vec<(&str, Vec<&str>)> = Vec::new();
        for o in [
            Some(&g.closed_form),
            Some(&g.quasistatic),
            g.dynamic.as_ref(),
        ]
        .into_iter()
        .flatten()
        {
            if let Some(n) = &o.note {
                match notes.iter_mut().find(|(t, _)| *t == n.as_str()) {
                    Some((_, models)) => models.push(o.model.name()),
                    None => notes.push((n, vec![o.model.name()])),
                }
            }
        }
        for (n, models) in notes {
            let _ = writeln!(
                out,
                "  s/w = {} ({}): {n}",
                num(g.s_over_w, 2),
                models.join(", ")
            );
        }
    }
    out
}

/// Errors and warnings, each warning once with the points it concerns.
fn notes(cmp: &Comparison) -> String {
    let mut out = String::new();
    let label = |r: &Row| {
        let mut parts = vec![format!("c = {:.3}", r.confinement)];
        if let Some(s) = r.s_over_w {
            parts.push(format!("s/w = {s}"));
        }
        for (k, v) in &r.axes {
            if !matches!(
                k.as_str(),
                "geometry.confinement" | "geometry.channel_radius" | "friction.s_over_w"
            ) {
                parts.push(format!("{k} = {v}"));
            }
        }
        parts.join(", ")
    };
    let mut warnings: Vec<(String, Vec<String>)> = Vec::new();
    for r in &cmp.points {
        if let Some(e) = &r.dynamic_error {
            let _ = writeln!(out, "error ({}): dynamic run failed: {e}", label(r));
        }
        if let Some(e) = &r.quasistatic_error {
            let _ = writeln!(
                out,
                "error ({}): quasi-static profile failed: {e}",
                label(r)
            );
        }
        for w in &r.warnings {
            match warnings.iter_mut().find(|(t, _)| t == w) {
                Some((_, pts)) => pts.push(label(r)),
                None => warnings.push((w.clone(), vec![label(r)])),
            }
        }
    }
    for (w, pts) in warnings {
        let _ = writeln!(out, "warning ({}): {w}", pts.join("; "));
    }
    out
}

const LEGEND: &str = "\
dynamic: mean step of the time-dependent model over the steady cycles 2..n (all cycles when
there are fewer than 3). quasi-static: the swollen profile of eq. (3.5) integrated from both
free ends, anchor point (AP) by continuity of the axial stress, step alpha L0 eps_bar (3.8), 0
when friction-locked. closed form: eqs. (3.6)-(3.11) with c_bar = 0.9. measured: the paper
(0.32 cm at c = 0.67, s/w = 0.5; 0 on symmetric ridges). 'dynamic vs': (dynamic - reference) /
|reference|. alpha = 1 - 2 X_AP/L0 (+1: AP at the back); the quasi-static anchor of a locked
particle is the middle of its stuck core. locked (q-s): the zones l-, l+ sliding from the ends
reach the reference strain before they meet, margin = L0 - (l- + l+) > 0; 'no swell': the cold
state is not more swollen than the reference. locked (dyn): a core of >= 5 % of L0 stuck through
the last swelling phase. Design rule: everything else fixed, the particle crawls up to that dry
length, friction factor (on mu+ and mu-) and confinement, and from that ratchet s/w up.
";

/// The human-readable report.
pub fn tables(cmp: &Comparison) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "scenario: {}", cmp.scenario);
    for o in &cmp.overrides {
        let _ = writeln!(out, "  --set {o}");
    }
    for (k, v) in &cmp.axes {
        let _ = writeln!(out, "  --axis {k}={}", v.join(","));
    }
    if !cmp.reading.is_corrected() {
        let _ = writeln!(
            out,
            "  --reading {}: the closed form and the quasi-static profile as printed where \
             usable\n  (appendix A's L0, the printed (3.5)); docs/model.md §9",
            cmp.reading
        );
    }
    let _ = writeln!(out);
    out.push_str(&steps_table(cmp));
    let _ = writeln!(out);
    out.push_str(&details_table(cmp));
    let _ = writeln!(out);
    out.push_str(&design_table(cmp));
    if let Some(opt) = &cmp.optimum {
        let _ = writeln!(
            out,
            "\noptimal confinement c* on [0.05, 1]: scan, then golden section to 1e-4 in c\n\
             (closed form, quasi-static) or 1e-2 (dynamic)"
        );
        out.push_str(&optimum_table(opt));
        out.push_str(&optimum_notes(opt));
    }
    let _ = writeln!(out);
    out.push_str(LEGEND);
    let n = notes(cmp);
    if !n.is_empty() {
        let _ = writeln!(out);
        out.push_str(&n);
    }
    out
}

/// Per-row scalar columns of the CSV, in order (the Row's JSON field names).
const CSV_FIELDS: [&str; 35] = [
    "scenario",
    "confinement",
    "s_over_w",
    "mu_plus",
    "mu_minus",
    "reference_length_m",
    "eps_s",
    "dynamic_step_m",
    "dynamic_step_all_cycles_m",
    "quasistatic_step_m",
    "closed_form_step_m",
    "measured_step_m",
    "rel_diff_dynamic_vs_quasistatic",
    "rel_diff_dynamic_vs_closed_form",
    "rel_diff_dynamic_vs_measured",
    "dynamic_alpha",
    "quasistatic_alpha",
    "closed_form_alpha",
    "dynamic_eps_ap",
    "quasistatic_eps_ap",
    "closed_form_eps_ap",
    "dynamic_locked",
    "quasistatic_locked",
    "quasistatic_regime",
    "quasistatic_l_minus_m",
    "quasistatic_l_plus_m",
    "locking_margin_m",
    "critical_dry_length_m",
    "critical_friction_scale",
    "critical_s_over_w",
    "critical_confinement",
    "dynamic_error",
    "quasistatic_error",
    "warnings",
    "axes",
];

/// The CSV cell of a field of the serialised [`Row`]: empty for an absent (or non-finite,
/// which serde_json writes as null) value, a list joined with "; ", numbers as serde writes
/// them (shortest round-trip text). Quoting is the csv writer's.
fn csv_cell(v: &serde_json::Value) -> String {
    use serde_json::Value;
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        Value::Array(a) => a
            .iter()
            .map(|x| x.as_str().map_or_else(|| x.to_string(), str::to_string))
            .collect::<Vec<_>>()
            .join("; "),
        other => other.to_string(),
    }
}

/// One line per grid point: the axis values first, then the fields of [`Row`] (SI units),
/// written through the `csv` crate from the row's serde serialisation.
pub fn csv(cmp: &Comparison) -> String {
    let axis_keys: Vec<&String> = cmp.axes.iter().map(|(k, _)| k).collect();
    let fields = &CSV_FIELDS[..CSV_FIELDS.len() - 1]; // axes get their own columns
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let header = axis_keys
        .iter()
        .map(|k| k.as_str())
        .chain(fields.iter().copied());
    // writing to memory cannot fail
    let _ = w.write_record(header);
    for r in &cmp.points {
        let json = serde_json::to_value(r).unwrap_or_default();
        let cells = axis_keys
            .iter()
            .map(|k| r.axes[*k].clone())
            .chain(fields.iter().map(|f| csv_cell(&json[*f])));
        let _ = w.write_record(cells);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}
