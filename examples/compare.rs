//! `gelcrawl compare` as a stand-alone example: the dynamic model side by side with the
//! quasi-static theory of Vernerey & Shen (2017).
//!
//!     cargo run --release --example compare -- --axis geometry.confinement=0.25,0.43,0.67,1 \
//!         --axis friction.s_over_w=0,0.2,0.3,0.5 --optimum

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "compare",
    about = "Compare the dynamic step with the paper's quasi-static theory and measurements"
)]
struct Cli {
    #[command(flatten)]
    args: gelcrawl::compare::CompareArgs,
}

fn main() -> ExitCode {
    match gelcrawl::compare::compare_command(&Cli::parse().args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // the whole context chain on one line, e.g. "at grid point ...: unknown key ..."
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
