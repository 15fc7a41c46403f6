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

pub use crate::cli::UsageError;
pub use crate::project::is_project_file;

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    let assets = Assets::from_option(cli.asset_dir.as_deref());
    let Some(command) = &cli.command else {
        return desktop(&cli, &assets);
    };
    match command {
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
        Command::Info(a) if a.files.iter().any(|f| is_project_file(f)) => {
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

/// `fluorender [FILES]`: the desktop window.
fn desktop(cli: &Cli, assets: &Assets) -> anyhow::Result<()> {
    let d = &cli.desktop;
    if !matches!(
        cli.gl,
        crate::gpu::GlBackend::Auto | crate::gpu::GlBackend::Window
    ) {
        return Err(UsageError(format!(
            "the desktop window needs a window context; --gl {} is headless (use a subcommand, e.g. `render`)",
            cli.gl.name()
        ))
        .into());
    }
    if let Some(f) = d.files.iter().find(|f| !f.exists()) {
        use clap::CommandFactory as _;
        let subcommands: Vec<String> = Cli::command()
            .get_subcommands()
            .map(|c| c.get_name().to_string())
            .collect();
        return Err(UsageError(format!(
            "{}: no such file, and not a subcommand ({})",
            f.display(),
            subcommands.join(", ")
        ))
        .into());
    }
    if d.brick_size < 8 || d.brick_size > 2048 {
        return Err(
            UsageError(format!("--brick-size {} is outside 8..=2048", d.brick_size)).into(),
        );
    }
    if !(d.up_time_ms.is_finite() && d.up_time_ms > 0.0) {
        return Err(UsageError(format!("--up-time {} must be positive", d.up_time_ms)).into());
    }
    if std::env::var_os("DISPLAY").is_none() {
        anyhow::bail!(
            "the desktop window needs a display (DISPLAY is unset): run it under X (or Xvfb), or use a headless subcommand, e.g. `fluorender render --demo -o demo.png` (see --help)"
        );
    }
    crate::desktop::run(
        crate::desktop::DesktopOptions {
            files: d.files.clone(),
            script: d.script.clone(),
            exit_after_frames: d.exit_after_frames,
            size: d.window_size.map(|(w, h)| [w, h]),
            brick_size: d.brick_size,
            up_time_ms: d.up_time_ms,
            cl_device: cli.cl_device.clone(),
        },
        assets,
    )
}
