//! `bladesim bode`.

use crate::Report;

/// Arguments of `bladesim bode`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `bladesim bode`.
pub fn run(_args: &Args) -> anyhow::Result<Report> {
    anyhow::bail!("`bladesim bode` is not built yet")
}
