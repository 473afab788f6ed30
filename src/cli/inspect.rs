//! `gelcrawl inspect`: summarise an MCAP recording.

use super::{Failure, emit};
use clap::Args;
use gelcrawl::record;
use std::path::PathBuf;

#[derive(Args)]
pub(super) struct InspectArgs {
    /// The recording (.mcap).
    file: PathBuf,
}

pub(super) fn inspect(args: &InspectArgs) -> Result<(), Failure> {
    let i = record::inspect::inspect_file(&args.file)?;
    emit(&record::inspect::report(&args.file, &i))
}
