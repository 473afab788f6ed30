//! In a binary that names the `gelcrawl-portable-math` crate (as the CLI, the Python extension,
//! the web crate and these tests do), `f64`'s transcendental functions are the `libm` crate's,
//! the library the wasm32 standard library uses, so native runs equal the browser explorer's to
//! the last bit (portable-math/src/lib.rs, docs/model.md §11).
//!
//! The arguments of `DIFFERING` are ones where glibc 2.36's result differs from the libm
//! crate's in the last bit (found by scanning 0.5 + k·1e-7); they would fail here if a call went
//! to the platform's libm. `black_box` keeps LLVM from folding the calls at compile time.
#![cfg(not(target_family = "wasm"))]

use std::hint::black_box as bb;

type Unary = fn(f64) -> f64;

/// (name, our call through std, the libm crate's function)
fn functions() -> Vec<(&'static str, Unary, Unary)> {
    vec![
        ("exp", |x| bb(x).exp(), libm::exp),
        ("exp2", |x| bb(x).exp2(), libm::exp2),
        ("exp_m1", |x| bb(x).exp_m1(), libm::expm1),
        ("ln", |x| bb(x).ln(), libm::log),
        ("log2", |x| bb(x).log2(), libm::log2),
        ("log10", |x| bb(x).log10(), libm::log10),
        ("ln_1p", |x| bb(x).ln_1p(), libm::log1p),
        ("powf", |x| bb(x).powf(bb(1.37)), |x| libm::pow(x, 1.37)),
        ("sin", |x| bb(x).sin(), libm::sin),
        ("cos", |x| bb(x).cos(), libm::cos),
        ("tan", |x| bb(x).tan(), libm::tan),
        // both halves used: LLVM calls `sincos` for them
        (
            "sin_cos",
            |x| {
                let (s, c) = bb(x).sin_cos();
                s + 2.0 * c
            },
            |x| libm::sin(x) + 2.0 * libm::cos(x),
        ),
        ("asin", |x| bb(x).asin(), libm::asin),
        ("acos", |x| bb(x).acos(), libm::acos),
        ("atan", |x| bb(x).atan(), libm::atan),
        ("atan2", |x| bb(x).atan2(bb(0.7)), |x| libm::atan2(x, 0.7)),
        ("sinh", |x| bb(x).sinh(), libm::sinh),
        ("cosh", |x| bb(x).cosh(), libm::cosh),
        ("tanh", |x| bb(x).tanh(), libm::tanh),
        ("hypot", |x| bb(x).hypot(bb(0.7)), |x| libm::hypot(x, 0.7)),
    ]
}

/// name, argument, glibc's result, the libm crate's result (bits, hexadecimal); `sin_cos` is
/// checked at the arguments where its sin and its cos half differ (LLVM calls `sincos` for it)
const DIFFERING: &str = "
exp       3fe0000035afe535 3ffa6129ba5ff3e3 3ffa6129ba5ff3e2
exp2      3fe00244e93e1c9b 3ff6a1bb262dab3c 3ff6a1bb262dab3b
exp_m1    3fe00023dc7e1ab8 3fe4c28e3c6ff9f9 3fe4c28e3c6ff9fa
ln        3fe0001599c53884 bfe62e17cb8cf238 bfe62e17cb8cf239
log2      3fe0001ad7f29abd bfefffb28c010f24 bfefffb28c010f25
log10     3fe0000035afe535 bfd34412f35be326 bfd34412f35be327
ln_1p     3fe0000da1a93294 3fd9f336199e9c63 3fd9f336199e9c62
powf      3fe00003c65e1dc3 3fd8c2db83972985 3fd8c2db83972986
sin       3fe00001ad7f29ac 3fdeaeeb66216d60 3fdeaeeb66216d61
cos       3fe0000bbe7a23b3 3fec152264f7d48a 3fec152264f7d489
tan       3fe000035afe5358 3fe17b53b74ee9cf 3fe17b53b74ee9d0
asin      3fe0000035afe535 3fe0c152762b88df 3fe0c152762b88de
acos      3fe0000390ae388d 3ff0c150293daa71 3ff0c150293daa72
atan      3fe0028d78f9e6e1 3fddb07c72617e0f 3fddb07c72617e10
atan2     3fe00000a10fafa0 3fe3d9160b8ff698 3fe3d9160b8ff699
sinh      3fe002acee0a3436 3fe0afd4770f7d58 3fe0afd4770f7d57
cosh      3fe000006b5fca6b 3ff20ac1a224ca52 3ff20ac1a224ca53
tanh      3fe000006b5fca6b 3fdd93548039f5ca 3fdd93548039f5cb
hypot     3fe00000d6bf94d6 3feb8706d9f6b968 3feb8706d9f6b967
sin_cos   3fe00001ad7f29ac 3fdeaeeb66216d60 3fdeaeeb66216d61
sin_cos.1 3fe0000bbe7a23b3 3fec152264f7d48a 3fec152264f7d489
";

fn differing() -> Vec<(&'static str, u64, u64, u64)> {
    let hex = |s: &str| u64::from_str_radix(s, 16).unwrap();
    DIFFERING
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            (w[0], hex(w[1]), hex(w[2]), hex(w[3]))
        })
        .collect()
}

// the crate says it defines the symbols; naming it also links it into this test binary (an
// unreferenced crate would not be, and the calls below would go to glibc)
const _: () = assert!(gelcrawl_portable_math::ROUTED);

#[test]
fn std_calls_return_the_libm_crate_bits_where_glibc_differs() {
    let fs = functions();
    let rows = differing();
    assert_eq!(
        rows.len(),
        fs.len() + 1,
        "one row per function, two for sin_cos"
    );
    for (name, arg, glibc, libm_bits) in rows {
        assert_ne!(glibc, libm_bits, "{name}: the argument must discriminate");
        let x = f64::from_bits(arg);
        let got = match name {
            // both halves used, so LLVM calls `sincos`
            "sin_cos" => {
                let (s, c) = bb(x).sin_cos();
                bb(c);
                s
            }
            "sin_cos.1" => {
                let (s, c) = bb(x).sin_cos();
                bb(s);
                c
            }
            _ => (fs.iter().find(|(n, _, _)| *n == name).unwrap().1)(x),
        }
        .to_bits();
        assert_eq!(
            got, libm_bits,
            "{name}({x:e}) = {got:#018x}: not the libm crate's {libm_bits:#018x} (glibc: {glibc:#018x})"
        );
    }
}

#[test]
fn std_calls_equal_the_libm_crate_over_a_range() {
    // 20 000 arguments per function over [0.01, 20) (asin, acos: (-0.999, 0.999)), the range
    // of the model's exponents, logarithms and powers
    for (name, ours, theirs) in functions() {
        let mut differing = 0;
        for k in 0..20_000u32 {
            let t = f64::from(k) / 20_000.0;
            let x = match name {
                "asin" | "acos" => -0.999 + 1.998 * t,
                _ => 0.01 + 19.99 * t,
            };
            let (a, b) = (ours(x), theirs(x));
            assert!(b.is_finite(), "{name}({x:e}) = {b}");
            if a.to_bits() != b.to_bits() {
                differing += 1;
            }
        }
        assert_eq!(
            differing, 0,
            "{name}: {differing} of 20000 differ from the libm crate's"
        );
    }
}
