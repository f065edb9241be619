//! `flipper_lift curve`. (In progress.)

/// Arguments of `flipper_lift curve`.
#[derive(clap::Args, Debug)]
pub struct CurveArgs {}

pub fn run(_a: CurveArgs) -> anyhow::Result<()> {
    anyhow::bail!("not yet")
}
