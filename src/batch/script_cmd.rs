//! `fluorender script`: UI actions from a file, applied to the application state headless.

use super::UsageError;
use crate::app::{AppState, Script};
use crate::assets::Assets;
use crate::cli::{Cli, ScriptArgs};
use crate::gpu::{GlBackend, GpuContext};
use crate::scene::Scene;

pub(super) fn run(cli: &Cli, args: &ScriptArgs, assets: &Assets) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.script)
        .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", args.script.display()))?;
    let script: Script = serde_json::from_str(&text).map_err(|e| {
        UsageError(format!(
            "{}: {e} (see README \"script\")",
            args.script.display()
        ))
    })?;
    let [w, h] = script.size;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(UsageError(format!(
            "{}: size {w}×{h} is outside 1..=16384",
            args.script.display()
        ))
        .into());
    }
    let backend = match cli.gl.resolve(false) {
        GlBackend::Window => GlBackend::Auto,
        b => b,
    };
    // The GL context is made only when a screenshot needs it.
    let mut gpu: Option<GpuContext> = None;
    let mut renderer = None;
    let mut state = AppState::new(Scene::new(Vec::new()), [w, h]);
    state.assets = assets.clone();
    state.cl_device = cli.cl_device.clone();
    let mut log = Vec::new();
    for (i, cmd) in script.actions.iter().enumerate() {
        if cmd.needs_gl() && gpu.is_none() {
            gpu = Some(GpuContext::headless(backend)?);
        }
        let outcome = state
            .apply(cmd, gpu.as_ref(), assets, &mut renderer)
            .map_err(|e| anyhow::anyhow!("{} action {}: {e:#}", args.script.display(), i + 1))?;
        if !args.json {
            println!("{:>3}. {}", i + 1, outcome.description);
        }
        log.push(outcome);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&log)?);
    }
    Ok(())
}
