//! `bladesim force`.

use crate::Report;

/// Arguments of `bladesim force`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim force`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim force` is not built yet")
}
