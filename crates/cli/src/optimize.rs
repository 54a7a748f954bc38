//! `skyfront optimize`: run an optimiser on a named test problem.

/// Options of `skyfront optimize`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("skyfront optimize is not implemented yet")
}
