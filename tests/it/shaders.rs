//! Every file of `glsl/` compiles and links on OSMesa and on EGL.

use crate::support::{disk_assets, headless_gpu};
use fluorender::assets::shader_programs;
use fluorender::gpu::{GlBackend, Program};

fn compile_all(backend: GlBackend) {
    let assets = disk_assets();
    let pairs =
        shader_programs(&assets).unwrap_or_else(|e| panic!("glsl/ breaks its conventions:\n{e}"));
    assert!(!pairs.is_empty());
    // A context is current per thread: give each backend its own.
    let handle = std::thread::spawn(move || {
        let Some(gpu) = headless_gpu(backend) else {
            return 0;
        };
        for p in &pairs {
            if let Err(e) = Program::from_assets(gpu.gl(), &assets, &p.vert, &p.frag, &[]) {
                panic!("{} on {}: {e}", p.frag, backend.name());
            }
        }
        pairs.len()
    });
    let n = handle.join().unwrap();
    eprintln!("{}: {n} programs compiled and linked", backend.name());
}

#[test]
fn every_volume_shader_variant_builds() {
    use fluorender::render::volume_renderer::VolumeShaderKey;
    let Some(gpu) = headless_gpu(GlBackend::Egl) else {
        return;
    };
    let assets = disk_assets();
    for key in VolumeShaderKey::representative() {
        Program::from_assets(
            gpu.gl(),
            &assets,
            "volume/volume.vert",
            "volume/volume.frag",
            &key.defines(),
        )
        .unwrap_or_else(|e| panic!("{key:?}: {e}"));
    }
    for id in 0..=8u32 {
        Program::from_assets(
            gpu.gl(),
            &assets,
            "util/fullscreen.vert",
            "compose/mip_colormap.frag",
            &[("COLORMAP_ID".into(), id.to_string())],
        )
        .unwrap_or_else(|e| panic!("mip colormap {id}: {e}"));
    }
}

#[test]
fn every_glsl_program_builds_on_osmesa() {
    compile_all(GlBackend::Osmesa);
}

#[test]
fn every_glsl_program_builds_on_egl() {
    compile_all(GlBackend::Egl);
}

#[test]
fn a_compile_error_names_the_file_and_carries_the_log() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let bad = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(undefined_thing); }\n";
    let good_vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n";
    let err = Program::from_sources(gpu.gl(), "glsl/good.vert", good_vs, "glsl/broken.frag", bad)
        .err()
        .expect("must fail");
    let msg = err.to_string();
    assert!(msg.contains("glsl/broken.frag"), "{msg}");
    assert!(msg.contains("undefined_thing"), "driver log missing: {msg}");
}
