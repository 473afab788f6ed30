//! The right-hand side and the Jacobian of the reduced ODE allocate no heap memory once warm
//! (the time stepper calls them thousands of times per run). Counted with a global allocator,
//! per thread: the test harness's own thread allocates when it reports a test running for over
//! 60 s on a loaded machine, which a process-wide counter once took for the model's allocation.

// the CLI's maths (the libm crate), so in-process numbers equal the binary's (docs/model.md §11)
use gelcrawl_portable_math as _;

use diffsol::{
    NalgebraContext, NalgebraVec, NonLinearOp, NonLinearOpJacobian, OdeEquations, Vector,
    VectorCommon,
};
use gelcrawl::linsolve::ReducedJacobian;
use gelcrawl::model::Crawler;
use gelcrawl::model::equations::CrawlerEquations;
use gelcrawl::scenario::{Scenario, StickLaw};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;
thread_local! {
    // const-initialised and without a destructor: safe to touch from inside the allocator
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn rhs_and_jacobian_do_not_allocate() {
    // both stick laws (docs/friction.md), one after the other
    for stick in [StickLaw::Regularised, StickLaw::Exact] {
        let n = 200;
        let mut s = Scenario::embedded_default();
        s.numerics.elements = n;
        s.friction.stick = stick;
        let eq = CrawlerEquations::new(Crawler::new(&s));
        let y = eq.crawler.perturbed_state(1.1, 0.05);
        let x = NalgebraVec::from_vec(y, NalgebraContext::default());
        let mut out = NalgebraVec::zeros(n + 1, NalgebraContext::default());
        let mut jac = ReducedJacobian::identity(n + 1, 0.0, NalgebraContext::default());
        eq.rhs().call_inplace(&x, 60.0, &mut out);
        eq.rhs().jacobian_inplace(&x, 60.0, &mut jac);
        let before = allocations();
        for k in 0..50 {
            let t = 30.0 + 4.0 * k as f64; // through the cold ramp, cold phase and into the hot ramp
            eq.rhs().call_inplace(&x, t, &mut out);
            eq.rhs().jacobian_inplace(&x, t, &mut jac);
        }
        let after = allocations();
        assert!(
            out.inner().iter().all(|v| v.is_finite()),
            "{stick:?}: solve failed"
        );
        assert_eq!(
            after - before,
            0,
            "{stick:?}: {} allocations in 50 RHS + Jacobian evaluations",
            after - before
        );
    }
}

/// A streaming sink that keeps nothing: what the sampler itself costs per sample.
struct Summing {
    interval: f64,
    samples: usize,
    sum: f64,
}

impl gelcrawl::simulate::StepObserver for Summing {
    fn step(&mut self, _: &gelcrawl::simulate::StepEvent) -> gelcrawl::Result<()> {
        Ok(())
    }
    fn sample_interval(&self) -> Option<f64> {
        Some(self.interval)
    }
    fn sample(&mut self, s: &gelcrawl::trajectory::Sample) -> gelcrawl::Result<()> {
        self.samples += 1;
        self.sum += s.snapshot.centre() + s.wall_shear(0) + s.axial_stress(0);
        Ok(())
    }
}

#[test]
fn sampling_does_not_allocate_per_sample() {
    // the same run sampled at two intervals: sampling never changes the steps taken, so the
    // allocations of the two runs differ only by what the sampler allocates per sample
    let mut s = Scenario::embedded_default();
    s.numerics.elements = 30;
    s.schedule.cycles = 1;
    let coarse = s.schedule.period() / 20.0;
    let mut counts = Vec::new();
    for interval in [coarse, coarse / 8.0] {
        let mut sink = Summing {
            interval,
            samples: 0,
            sum: 0.0,
        };
        let before = allocations();
        let r = gelcrawl::simulate::run(&s, &mut sink, &|| false).expect("runs");
        counts.push((allocations() - before, sink.samples, r.solver.steps));
        assert!(sink.sum.is_finite());
    }
    let [(a0, n0, steps0), (a1, n1, steps1)] = counts[..] else {
        unreachable!()
    };
    assert_eq!(steps0, steps1, "sampling changed the steps taken");
    assert!(n1 >= 7 * n0, "{n1} samples against {n0}");
    assert!(
        a1.abs_diff(a0) <= 8,
        "{} more allocations for {} more samples",
        a1 as i64 - a0 as i64,
        n1 - n0
    );
}
