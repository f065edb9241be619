//! `flipper_lift figures`. (In progress.)

/// Arguments of `flipper_lift figures`.
#[derive(clap::Args, Debug)]
pub struct FiguresArgs {}

pub fn run(_a: FiguresArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet")
}
