//! `fluorender`: parse the command line, set up logging, run, map errors to exit codes.

fn main() -> std::process::ExitCode {
    use clap::Parser as _;
    let cli = fluorender::cli::Cli::parse();
    use tracing_subscriber::prelude::*;
    let level = cli.log.level();
    // winit and its X11 helpers warn about harmless display quirks (Xvfb's 0 mm screen);
    // show them only when debugging.
    let quiet = if level >= tracing::Level::DEBUG {
        level
    } else {
        tracing::Level::ERROR
    };
    let filter = tracing_subscriber::filter::Targets::new()
        .with_default(level)
        .with_target("winit", quiet)
        .with_target("sctk", quiet)
        .with_target("calloop", quiet);
    tracing_subscriber::registry()
        .with(
            tracing_subscriber::fmt::layer()
                .with_writer(std::io::stderr)
                .with_target(false),
        )
        .with(filter)
        .init();
    match fluorender::batch::run(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<fluorender::batch::UsageError>().is_some() {
                std::process::ExitCode::from(2)
            } else {
                std::process::ExitCode::from(1)
            }
        }
    }
}
