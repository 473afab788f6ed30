//! Sweep throughput: a 64-point grid (8 confinements x 8 ratchets, the default 8-cycle scenario
//! at N = 100) run by `gelcrawl::sweep::run_sweep` on all cores, CSV included, side by side with
//! the same grid under the settle criterion (`schedule.settle_rtol = 1e-3`, at most the same 8
//! cycles: a point stops once its step and length change by less than 1e-3 for two consecutive
//! cycles, docs/periodic.md). Criterion reports the throughput in points per second.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use gelcrawl::sweep::{SweepOptions, run_sweep};

const GRID: &str = r#"
[[axis]]
key = "friction.s_over_w"
start = 0.15
stop = 0.5
count = 8
[[axis]]
key = "geometry.confinement"
start = 0.25
stop = 1.0
count = 8
"#;

/// The same grid, every point stopping once settled.
const SETTLED: &str = "[set]\nschedule.settle_rtol = 1e-3\n";

fn sweep_throughput(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    g.throughput(Throughput::Elements(64));
    for (name, extra) in [("64_points_all_cores", ""), ("64_points_settled", SETTLED)] {
        bench_grid(&mut g, name, extra);
    }
    g.finish();
}

fn bench_grid(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    extra: &str,
) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bench.sweep.toml");
    std::fs::write(&file, format!("{extra}{GRID}")).unwrap();
    let csv = dir.path().join("bench.csv");
    let args = SweepOptions {
        file,
        output: Some(csv.clone()),
        shard: None,
        jobs: None,
        max_points: gelcrawl::limits::MAX_GRID_POINTS,
        retry_failed: false,
    };
    g.bench_function(name, |b| {
        b.iter(|| {
            // a fresh CSV each time, or the sweep would resume and run nothing
            let _ = std::fs::remove_file(&csv);
            let s = run_sweep(&args, &(), &|| false).unwrap();
            assert_eq!(s.ran, 64);
            s.ok
        })
    });
}

// No HTML plots: gelcrawl's own plotters build registers its fonts with ab_glyph (embedded
// DejaVu), and cargo's feature unification hands criterion that same build, in which criterion's
// plots find no font and panic. The measurements and their console report are unaffected.
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = sweep_throughput
}
criterion_main!(benches);
