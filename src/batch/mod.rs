//! Headless commands: what each subcommand does, on top of the library.
//!
//! One file per command group; `run` only dispatches.

mod convert_cmd;
mod doctor_cmd;
mod info_cmd;
mod project_cmd;
mod render_cmd;

use crate::assets::Assets;
use crate::cli::{Cli, Command};

/// A usage error found after parsing (exit status 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    let assets = Assets::from_option(cli.asset_dir.as_deref());
    match &cli.command {
        Command::Doctor(a) => doctor_cmd::run(&cli, a, &assets),
        Command::Render(a) => render_cmd::run(&cli, a, &assets),
        Command::Info(a) if a.files.iter().any(|f| project_cmd::is_project(f)) => {
            project_cmd::info_mixed(a)
        }
        Command::Info(a) => info_cmd::run(a),
        Command::ProjectInfo(a) => project_cmd::info(a),
        Command::ProjectSave(a) => project_cmd::save(a),
        Command::Convert(a) => convert_cmd::run(a),
    }
}
