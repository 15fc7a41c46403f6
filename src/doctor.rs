//! `fluorender doctor`: what GL and OpenCL this machine offers, and which paths the program
//! will take. The JSON form (`--json`) is a stable interface, documented in the README.

use crate::compute::{self, ClInventory, InteropPath};
use crate::gpu::{GlBackend, GlInfo, GpuContext};
use serde::Serialize;

/// Version of the JSON layout; bumped only when a field changes meaning or disappears.
pub const SCHEMA_VERSION: u32 = 1;

/// One GL backend's probe.
#[derive(Clone, Debug, Serialize)]
pub struct GlProbe {
    /// `osmesa`, `egl` or `window`.
    pub backend: GlBackend,
    /// Whether a 3.3 core context was made.
    pub ok: bool,
    /// Why not, if not.
    pub error: Option<String>,
    /// What the context reports.
    pub info: Option<GlInfo>,
}

/// Which paths the program takes on this machine.
#[derive(Clone, Debug, Serialize)]
pub struct Paths {
    /// Headless backend `--gl auto` uses (the first that works of egl, osmesa), if any.
    pub headless_gl: Option<GlBackend>,
    /// Whether `$DISPLAY` is set, so `--gl auto` opens windows where one is wanted.
    pub display: bool,
    /// The OpenCL device chosen (`P:D name`), if any.
    pub cl_device: Option<String>,
    /// How data cross between GL and CL: `shared` or `host-copy`.
    pub gl_cl_interop: InteropPath,
    /// Where compute operations run by default: `opencl` when a device exists, else `rust`.
    pub compute: compute::Backend,
}

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct DoctorReport {
    /// [`SCHEMA_VERSION`].
    pub schema: u32,
    /// Program name and version.
    pub program: ProgramInfo,
    /// One probe per GL backend tried.
    pub gl: Vec<GlProbe>,
    /// Every OpenCL platform and device.
    pub opencl: ClInventory,
    /// The paths chosen.
    pub paths: Paths,
    /// The GL⇄CL round trip, when `--self-test` asked for it.
    pub self_test: Option<SelfTestOutcome>,
}

/// The self-test's result, or why it could not run.
#[derive(Clone, Debug, Serialize)]
pub struct SelfTestOutcome {
    /// The report, when it ran.
    pub report: Option<crate::compute::selftest::SelfTestReport>,
    /// Why it could not run.
    pub error: Option<String>,
}

/// Name and version of this build.
#[derive(Clone, Debug, Serialize)]
pub struct ProgramInfo {
    /// `fluorender`.
    pub name: &'static str,
    /// Crate version.
    pub version: &'static str,
}

/// Probes one headless backend on a thread of its own (a context is current per thread).
pub fn probe_headless(backend: GlBackend) -> GlProbe {
    let handle = std::thread::spawn(move || match GpuContext::headless(backend) {
        Ok(ctx) => GlProbe {
            backend,
            ok: true,
            error: None,
            info: Some(ctx.info.clone()),
        },
        Err(e) => GlProbe {
            backend,
            ok: false,
            error: Some(e.to_string()),
            info: None,
        },
    });
    handle.join().unwrap_or_else(|_| GlProbe {
        backend,
        ok: false,
        error: Some("the driver crashed the probe thread".into()),
        info: None,
    })
}

/// Runs every probe. `window` is the window backend's probe, when one was asked for.
pub fn report(cl_selector: Option<&str>, window: Option<GlProbe>) -> anyhow::Result<DoctorReport> {
    let mut gl: Vec<GlProbe> = [GlBackend::Osmesa, GlBackend::Egl]
        .into_iter()
        .map(probe_headless)
        .collect();
    let headless_gl = GlBackend::HEADLESS
        .iter()
        .copied()
        .find(|b| gl.iter().any(|p| p.backend == *b && p.ok));
    if let Some(w) = window {
        gl.push(w);
    }
    let opencl = compute::inventory();
    let chosen = compute::choose(cl_selector)?;
    let cl_device = chosen.as_ref().map(|d| d.info.label());
    // Sharing needs the extension and a sharable (EGL or GLX) context: never OSMesa.
    let sharable_gl = headless_gl == Some(GlBackend::Egl);
    let gl_cl_interop = match &chosen {
        Some(d) if d.info.gl_sharing && sharable_gl => InteropPath::Shared,
        _ => InteropPath::HostCopy,
    };
    Ok(DoctorReport {
        schema: SCHEMA_VERSION,
        program: ProgramInfo {
            name: "fluorender",
            version: env!("CARGO_PKG_VERSION"),
        },
        gl,
        opencl,
        paths: Paths {
            headless_gl,
            display: std::env::var_os("DISPLAY").is_some(),
            cl_device,
            gl_cl_interop,
            compute: if chosen.is_some() {
                compute::Backend::Opencl
            } else {
                compute::Backend::Rust
            },
        },
        self_test: None,
    })
}

/// Runs the GL⇄CL round trip (see [`crate::compute::selftest`]) on the headless GL of `auto`
/// and the chosen OpenCL device (or the Rust reference when there is none), on its own thread.
pub fn self_test(cl_selector: Option<&str>, assets: &crate::assets::Assets) -> SelfTestOutcome {
    let sel = cl_selector.map(str::to_string);
    let assets = assets.clone();
    let run = move || -> anyhow::Result<crate::compute::selftest::SelfTestReport> {
        let gpu = GpuContext::headless(GlBackend::Auto)?;
        let cl = compute::open(sel.as_deref(), &assets)?;
        // Where the device lists cl_khr_gl_sharing and the GL context can be shared, test the
        // sharing path (chosen at run time); otherwise the host copies.
        if InteropPath::decide(cl.as_ref(), Some(&gpu)) == InteropPath::Shared {
            if let (Some(c), Some(h)) = (cl.as_ref(), gpu.share_handles()) {
                let shared =
                    compute::ComputeContext::new_shared(c.device.clone(), &h, assets.clone())?;
                return crate::compute::selftest::run_shared(&gpu, &shared, [96, 80, 48]);
            }
        }
        crate::compute::selftest::run(&gpu, cl.as_ref(), [96, 80, 48])
    };
    match std::thread::spawn(run).join() {
        Ok(Ok(report)) => SelfTestOutcome {
            report: Some(report),
            error: None,
        },
        Ok(Err(e)) => SelfTestOutcome {
            report: None,
            error: Some(format!("{e:#}")),
        },
        Err(_) => SelfTestOutcome {
            report: None,
            error: Some("the self-test thread panicked".into()),
        },
    }
}

/// Human-readable form of the report.
pub fn format_text(r: &DoctorReport) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "fluorender {} doctor", r.program.version);
    let _ = writeln!(s, "\nOpenGL");
    for p in &r.gl {
        match (&p.info, &p.error) {
            (Some(i), _) => {
                let _ = writeln!(
                    s,
                    "  {:<7} ok    {} / {}",
                    p.backend.name(),
                    i.vendor,
                    i.renderer
                );
                let _ = writeln!(
                    s,
                    "          version {}, GLSL {}",
                    i.version, i.glsl_version
                );
                let _ = writeln!(
                    s,
                    "          max 3-D texture {}, max 2-D texture {}, RGBA32F render {}",
                    i.max_3d_texture_size,
                    i.max_texture_size,
                    if i.rgba32f_render { "yes" } else { "NO" }
                );
                let present: Vec<&str> = i
                    .key_extensions
                    .iter()
                    .filter(|(_, v)| **v)
                    .map(|(k, _)| k.as_str())
                    .collect();
                let _ = writeln!(
                    s,
                    "          {} extensions; key: {}",
                    i.extension_count,
                    present.join(" ")
                );
            }
            (None, e) => {
                let _ = writeln!(
                    s,
                    "  {:<7} FAIL  {}",
                    p.backend.name(),
                    e.as_deref().unwrap_or("unknown")
                );
            }
        }
    }
    let _ = writeln!(s, "\nOpenCL");
    if let Some(e) = &r.opencl.error {
        let _ = writeln!(s, "  {e}");
    }
    for p in &r.opencl.platforms {
        let _ = writeln!(
            s,
            "  platform {}: {} ({}) {}",
            p.index, p.name, p.vendor, p.version
        );
        for d in &p.devices {
            let _ = writeln!(
                s,
                "    device {}: {} [{}] {}",
                d.label(),
                d.vendor,
                d.device_type,
                d.version
            );
            let _ = writeln!(
                s,
                "      {}, driver {}, {} compute units, {} MiB",
                d.opencl_c_version, d.driver_version, d.compute_units, d.global_mem_mib
            );
            let _ = writeln!(
                s,
                "      images {}, 3-D image max {:?}, 3-D image writes {}, GL sharing {}",
                yes(d.image_support),
                d.image3d_max,
                yes(d.image3d_write),
                yes(d.gl_sharing)
            );
        }
    }
    let p = &r.paths;
    let _ = writeln!(s, "\nPaths");
    let _ = writeln!(
        s,
        "  headless GL: {}",
        p.headless_gl
            .map(|b| b.name())
            .unwrap_or("none (install libegl-mesa0 or libosmesa6)")
    );
    let _ = writeln!(
        s,
        "  display: {}",
        if p.display {
            "yes (windows possible)"
        } else {
            "none"
        }
    );
    let _ = writeln!(
        s,
        "  OpenCL device: {}",
        p.cl_device
            .as_deref()
            .unwrap_or("none (Rust implementations)")
    );
    let _ = writeln!(s, "  GL<->CL: {}", p.gl_cl_interop.name());
    if let Some(t) = &r.self_test {
        match (&t.report, &t.error) {
            (Some(rep), _) => {
                let _ = writeln!(
                    s,
                    "  self-test: {} — {:?} voxels host → {} → GL → host via {}, {} mismatches, {:.1} ms",
                    if rep.ok { "PASS" } else { "FAIL" },
                    rep.dims,
                    match rep.compute {
                        compute::Backend::Opencl => "OpenCL kernel",
                        compute::Backend::Rust => "Rust reference",
                    },
                    rep.interop.name(),
                    rep.mismatches,
                    rep.total_ms
                );
            }
            (None, e) => {
                let _ = writeln!(
                    s,
                    "  self-test: could not run: {}",
                    e.as_deref().unwrap_or("unknown")
                );
            }
        }
    }
    let _ = writeln!(
        s,
        "  compute: {}",
        match p.compute {
            compute::Backend::Opencl => "opencl",
            compute::Backend::Rust => "rust",
        }
    );
    s
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}
