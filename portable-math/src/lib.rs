//! One maths library on every target (docs/model.md §11): the C maths symbols (`exp`, `log`,
//! `pow`, `tanh`, …) of a native build defined over the `libm` crate, the port of musl's libm
//! that Rust's standard library uses on wasm32 (compiled into compiler-builtins there).
//!
//! `f64::exp`, `ln`, `powf`, `tanh`, … lower to calls of the C functions of those names. On
//! Linux they resolve to glibc's libm, on `wasm32-unknown-unknown` to compiler-builtins' copy of
//! the `libm` crate. The two differ in the last bit for some arguments, and adaptive time
//! stepping carries a last-bit difference into the step sizes and from there into every printed
//! number (about 90 values of a run's JSON, the steps by up to 8e-11 relative). The callers are
//! gelcrawl's code and, through its generic code, diffsol's and nalgebra's (the BDF step-size
//! control), so routing gelcrawl's own call sites would not be enough: this crate replaces the
//! symbols for every caller in the process.
//!
//! It is a separate crate, not part of the `gelcrawl` library, so that a program linking the
//! library keeps its platform's maths unless it asks for these. A program opts in by naming
//! the crate: `use gelcrawl_portable_math as _;`. Only a referenced crate is linked, and rustc
//! keeps every `#[no_mangle]` item of a linked crate; a definition in the executable (or,
//! linked with `-Bsymbolic`, in a shared object such as the Python extension, python/build.rs)
//! binds before the one in libm.so. The `gelcrawl` binary, the Python extension, the web
//! crate's native tests and the repository's tests, benches and examples opt in.
//!
//! `sqrt`, `floor`, `ceil`, `trunc`, `round`, `fma` are exact in both libraries (and mostly
//! instructions); `cbrt` and `powi` (`__powidf2`) already come from compiler-builtins on both
//! targets.

/// Whether this build defines the C maths symbols over the `libm` crate (every native target).
/// On wasm32 the standard library uses that library anyway.
pub const ROUTED: bool = cfg!(not(target_family = "wasm"));

#[cfg(not(target_family = "wasm"))]
mod symbols {
    // The functions std's f64 methods lower to on Linux (exp, exp2, exp_m1, ln, log2, log10,
    // ln_1p, powf, the trigonometric and hyperbolic ones, hypot) and `sincos`, which LLVM calls
    // for a sin and a cos of the same argument on GNU targets.

    macro_rules! unary {
        ($($name:ident),* $(,)?) => {$(
            #[unsafe(no_mangle)]
            pub extern "C" fn $name(x: f64) -> f64 {
                libm::$name(x)
            }
        )*};
    }
    macro_rules! binary {
        ($($name:ident),* $(,)?) => {$(
            #[unsafe(no_mangle)]
            pub extern "C" fn $name(x: f64, y: f64) -> f64 {
                libm::$name(x, y)
            }
        )*};
    }

    unary!(
        exp, exp2, expm1, log, log2, log10, log1p, sin, cos, tan, asin, acos, atan, sinh, cosh,
        tanh
    );
    binary!(pow, atan2, hypot);

    /// `sincos` as separate `sin` and `cos`: wasm32 has no `sincos`, so the two are what a
    /// wasm build computes.
    ///
    /// # Safety
    /// `s` and `c` are valid for writes (as C's `sincos` requires; LLVM passes stack slots).
    #[unsafe(no_mangle)]
    pub unsafe extern "C" fn sincos(x: f64, s: *mut f64, c: *mut f64) {
        // SAFETY: the caller's contract, as for C's sincos
        unsafe {
            *s = libm::sin(x);
            *c = libm::cos(x);
        }
    }
}
