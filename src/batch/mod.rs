//! Headless commands: what each subcommand does, on top of the library. With no subcommand,
//! [`run`] opens the desktop window ([`crate::desktop`]) after checking its flags.
//!
//! ## Layers
//!
//! ```text
//! main.rs ─► cli::Cli (clap: parse, help text) ─► batch::run (dispatch) ─► one file per group
//!            render_cmd (render, and the scene every view command builds) · segment_cmd ·
//!            filter_cmd · analysis_cmd (components, measure, calc, colocalize) · info_cmd ·
//!            convert_cmd · project_cmd (info, project-info, project-save) · script_cmd ·
//!            doctor_cmd
//! errors: cli::UsageError → exit 2, anything else → exit 1 (main.rs)
//! ```
//!
//! This is the layer that turns library errors into messages for a person: flag names
//! (`--time 3: f.tif has 1 time point(s)`) are added here, the library's errors name files and
//! values. `anyhow` is used here and in `desktop`/`main`, nowhere below.
//!
//! ## Deliberate differences from FluoRender
//!
//! * Every operation of the window also runs here without one (`render`, `segment`, `filter`,
//!   `components`, `script`, …), with `--json` output where a program reads the result.
//! * A value outside the model's range is a usage error where the model refuses it
//!   (`--gamma 0`, `--sample-rate -1`) and clamped where it clamps (`--alpha 2` is 1).
//!
//! ## Where it fails (each case has a test)
//!
//! * Usage errors exit 2, runtime errors 1, each with one `error:` line (`tests/it/cli.rs`
//!   `exit_codes`); bad volume files name the file (`tests/it/io_bad.rs`), bad projects the
//!   line (`tests/it/project.rs`), bad kernels their lines (`tests/it/filter_cli.rs`).
//! * Without OpenCL every command still runs on Rust
//!   (`tests/it/cli.rs` `without_any_opencl_platform_the_program_runs_on_rust`).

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
