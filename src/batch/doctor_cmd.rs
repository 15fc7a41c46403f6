//! `fluorender doctor`.

use crate::assets::Assets;
use crate::cli::{Cli, DoctorArgs};
use crate::doctor;
use crate::gpu::{window, GlBackend, GpuContext};

pub(super) fn run(cli: &Cli, args: &DoctorArgs, assets: &Assets) -> anyhow::Result<()> {
    let window_probe = if args.window || cli.gl == GlBackend::Window {
        Some(probe_window())
    } else {
        None
    };
    let mut report = doctor::report(cli.cl_device.as_deref(), window_probe)?;
    if args.self_test {
        report.self_test = Some(doctor::self_test(cli.cl_device.as_deref(), assets));
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", doctor::format_text(&report));
    }
    if let Some(t) = &report.self_test {
        match (&t.report, &t.error) {
            (Some(r), _) if !r.ok => anyhow::bail!(
                "self-test failed: {} voxels differ after the GL<->CL round trip",
                r.mismatches
            ),
            (None, Some(e)) => anyhow::bail!("self-test could not run: {e}"),
            _ => {}
        }
    }
    Ok(())
}

struct ProbeWindow {
    info: Option<crate::gpu::GlInfo>,
}

impl window::WindowApp for ProbeWindow {
    fn init(&mut self, gpu: &GpuContext) -> anyhow::Result<()> {
        self.info = Some(gpu.info.clone());
        Ok(())
    }
    fn frame(&mut self, gpu: &GpuContext, w: u32, h: u32) -> anyhow::Result<window::FrameControl> {
        gpu.bind_default_framebuffer(w, h);
        gpu.clear_color([0.0, 0.0, 0.0, 1.0]);
        Ok(window::FrameControl::Exit)
    }
}

fn probe_window() -> doctor::GlProbe {
    let mut app = ProbeWindow { info: None };
    match window::run("fluorender doctor", 64, 64, &mut app) {
        Ok(()) if app.info.is_some() => doctor::GlProbe {
            backend: GlBackend::Window,
            ok: true,
            error: None,
            info: app.info,
        },
        Ok(()) => doctor::GlProbe {
            backend: GlBackend::Window,
            ok: false,
            error: Some("the window closed before its context was made".into()),
            info: None,
        },
        Err(e) => doctor::GlProbe {
            backend: GlBackend::Window,
            ok: false,
            error: Some(format!("{e:#}")),
            info: None,
        },
    }
}
