//! `projtex bench obb`: oriented-box quality and speed per method.

/// Arguments of `projtex bench obb`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: &Args) -> anyhow::Result<()> {
    anyhow::bail!("bench obb is not implemented yet")
}
