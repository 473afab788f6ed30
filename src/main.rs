//! The `gelcrawl` binary: the command line of [`cli`] over the `gelcrawl` library.

mod cli;

// the libm crate's maths for every caller in the process, so the binary's numbers equal the
// browser explorer's and the Python extension's bit for bit (docs/model.md §11)
use gelcrawl_portable_math as _;

fn main() -> std::process::ExitCode {
    cli::main()
}
