//! Link arguments of the extension module.
//!
//! The extension opts in to the `gelcrawl-portable-math` crate (src/lib.rs), which defines the C
//! maths symbols (`exp`, `log`, `pow`, `tanh`, `sin`, …) over the `libm` crate, so that its
//! results equal the CLI's and the wasm32 build's bit for bit (portable-math/src/lib.rs,
//! docs/model.md §11). In an executable those definitions bind first. In
//! this shared object they are exported and its own calls go through the GOT, which the dynamic
//! linker fills from the global scope: the Python interpreter has loaded glibc's libm.so already,
//! so without `-Bsymbolic` the extension would call glibc's `exp` and its numbers would differ
//! from the CLI's in the last bits. `-Bsymbolic` binds the library's references to its own
//! definitions at link time (ELF linkers; Mach-O and PE bind differently and need nothing).
fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let family = std::env::var("CARGO_CFG_TARGET_FAMILY").unwrap_or_default();
    let elf = family.split(',').any(|f| f == "unix") && !matches!(os.as_str(), "macos" | "ios");
    if elf {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-Bsymbolic");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
