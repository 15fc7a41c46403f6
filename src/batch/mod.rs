//! Headless commands: what each subcommand does, on top of the library.
//!
//! One file per command group; `run` only dispatches.

mod analysis_cmd;
mod convert_cmd;
mod doctor_cmd;
mod filter_cmd;
mod info_cmd;
mod project_cmd;
pub(crate) mod render_cmd;
mod script_cmd;
mod segment_cmd;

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
        Command::Script(a) => script_cmd::run(&cli, a, &assets),
        Command::Bench(a) => {
            let backend = cli.gl.resolve(false);
            let backend = if backend == crate::gpu::GlBackend::Window {
                crate::gpu::GlBackend::Auto
            } else {
                backend
            };
            let r = crate::bench::run(
                a.suite,
                a.quick,
                &a.out,
                backend,
                &assets,
                a.python.as_deref(),
            )?;
            println!(
                "wrote {} and {}",
                a.out.join("results.json").display(),
                a.out.join("index.html").display()
            );
            if let Some(render) = r["suites"].get("render") {
                for row in render["channels"].as_array().into_iter().flatten() {
                    println!(
                        "  render {:>3} channels: full {:>7.0} ms, first progressive {:>5.0} ms",
                        row["channels"],
                        row["full_ms"].as_f64().unwrap_or(0.0),
                        row["first_progressive_ms"].as_f64().unwrap_or(0.0)
                    );
                }
            }
            Ok(())
        }
        Command::Info(a) if a.files.iter().any(|f| project_cmd::is_project(f)) => {
            project_cmd::info_mixed(a)
        }
        Command::Info(a) => info_cmd::run(a),
        Command::ProjectInfo(a) => project_cmd::info(a),
        Command::ProjectSave(a) => project_cmd::save(a),
        Command::Convert(a) => convert_cmd::run(a),
        Command::Segment(a) => segment_cmd::run(&cli, a, &assets),
        Command::Filter(a) => filter_cmd::run(&cli, a, &assets),
        Command::Components(a) => analysis_cmd::components_run(&cli, a, &assets),
        Command::Measure(a) => analysis_cmd::measure_run(a),
        Command::Calc(a) => analysis_cmd::calc_run(a),
        Command::Colocalize(a) => analysis_cmd::colocalize_run(a),
    }
}
