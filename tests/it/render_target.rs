//! Rendering into RGBA32F framebuffers: known pixels, identical on OSMesa and EGL.

use crate::support::{disk_assets, headless_gpu};
use fluorender::gpu::{Framebuffer, GlBackend, Program, TexFormat, Texture3d, VertexArray};

const W: u32 = 37;
const H: u32 = 19;
/// Values no normalized format can hold.
const VALUE: [f32; 4] = [2.5, -1.0, 0.25, 1000.0];

/// Draws glsl/util/fill.frag with a horizontal ramp and reads the target back.
fn fill_pixels(backend: GlBackend) -> Option<Vec<f32>> {
    std::thread::spawn(move || {
        let gpu = headless_gpu(backend)?;
        let assets = disk_assets();
        let program = Program::from_assets(
            gpu.gl(),
            &assets,
            "util/fullscreen.vert",
            "util/fill.frag",
            &[],
        )
        .unwrap();
        let fb = Framebuffer::new_rgba32f(gpu.gl(), W, H, "test target").unwrap();
        let vao = VertexArray::empty(gpu.gl()).unwrap();
        fb.bind();
        gpu.clear_color([0.0; 4]);
        gpu.set_blend(None);
        program.use_program();
        program.set_vec4("u_value", VALUE);
        program.set_vec2("u_ramp", [1.0, 0.0]);
        program.set_vec2("u_size", [W as f32, H as f32]);
        vao.draw(glow::TRIANGLES, 0, 3);
        gpu.check_error("fill draw").unwrap();
        Some(fb.read_rgba_f32())
    })
    .join()
    .unwrap()
}

#[test]
fn rgba32f_target_holds_known_values_on_both_backends() {
    let Some(os) = fill_pixels(GlBackend::Osmesa) else {
        return;
    };
    let Some(egl) = fill_pixels(GlBackend::Egl) else {
        return;
    };
    assert_eq!(os.len(), (W * H * 4) as usize);
    for y in 0..H {
        for x in 0..W {
            let k = (x as f32 + 0.5) / W as f32;
            let i = ((y * W + x) * 4) as usize;
            for c in 0..4 {
                let want = VALUE[c] * k;
                let got = os[i + c];
                // One ulp of slack for the driver's FMA contraction; values are far outside [0, 1].
                assert!(
                    (got - want).abs() <= want.abs() * 2e-7 + 1e-7,
                    "pixel ({x},{y}) channel {c}: {got} != {want}"
                );
            }
        }
    }
    // Same Mesa, same llvmpipe: the two backends give bit-identical pixels.
    let os_bits: Vec<u32> = os.iter().map(|f| f.to_bits()).collect();
    let egl_bits: Vec<u32> = egl.iter().map(|f| f.to_bits()).collect();
    assert_eq!(os_bits, egl_bits, "OSMesa and EGL differ");
}

#[test]
fn texture3d_round_trips_every_format() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let dims = [13u32, 7, 5];
    let n = (dims[0] * dims[1] * dims[2]) as usize;
    let u8s: Vec<u8> = (0..n).map(|i| (i * 7 % 256) as u8).collect();
    let u16s: Vec<u8> = (0..n)
        .flat_map(|i| ((i * 613 % 65536) as u16).to_ne_bytes())
        .collect();
    let f32s: Vec<u8> = (0..n)
        .flat_map(|i| (i as f32 * -0.37 + 1e4).to_ne_bytes())
        .collect();
    let u32s: Vec<u8> = (0..n)
        .flat_map(|i| (i as u32 * 2_654_435_761).to_ne_bytes())
        .collect();
    for (fmt, data) in [
        (TexFormat::R8, &u8s),
        (TexFormat::R16, &u16s),
        (TexFormat::R32F, &f32s),
        (TexFormat::R32UI, &u32s),
    ] {
        let tex = Texture3d::new(gpu.gl(), dims, fmt, Some(data)).unwrap();
        assert_eq!(&tex.read_all().unwrap(), data, "{fmt:?}");
    }
}

#[test]
fn texture3d_box_upload_uses_volume_strides() {
    let Some(gpu) = headless_gpu(GlBackend::Egl) else {
        return;
    };
    // A 9×8×7 source; its box at (2,3,1) of size 4×3×5 goes to texel (1,0,2) of a 6×4×8 texture.
    let src_dims = [9u32, 8, 7];
    let src: Vec<u8> = (0..(9 * 8 * 7)).map(|i| (i % 251) as u8 + 1).collect();
    let tex = Texture3d::new(gpu.gl(), [6, 4, 8], TexFormat::R8, None).unwrap();
    let zeros = vec![0u8; 6 * 4 * 8];
    tex.upload_box([0, 0, 0], [6, 4, 8], &zeros, [6, 4, 8], [0, 0, 0])
        .unwrap();
    tex.upload_box([1, 0, 2], [4, 3, 5], &src, src_dims, [2, 3, 1])
        .unwrap();
    let back = tex.read_all().unwrap();
    for z in 0..8u32 {
        for y in 0..4u32 {
            for x in 0..6u32 {
                let got = back[((z * 4 + y) * 6 + x) as usize];
                let inside = (1..5).contains(&x) && y < 3 && (2..7).contains(&z);
                let want = if inside {
                    let (sx, sy, sz) = (x - 1 + 2, y + 3, z - 2 + 1);
                    src[((sz * 8 + sy) * 9 + sx) as usize]
                } else {
                    0
                };
                assert_eq!(got, want, "texel ({x},{y},{z})");
            }
        }
    }
    // A box outside the texture is refused, not written.
    assert!(tex
        .upload_box([5, 0, 0], [2, 1, 1], &src, src_dims, [0, 0, 0])
        .is_err());
}

#[test]
fn oversized_texture_is_refused_before_allocating() {
    let Some(gpu) = headless_gpu(GlBackend::Osmesa) else {
        return;
    };
    let max = gpu.info.max_3d_texture_size as u32;
    let err = Texture3d::new(gpu.gl(), [max + 1, 1, 1], TexFormat::R8, None)
        .err()
        .expect("must fail");
    assert!(err.to_string().contains("smaller bricks"), "{err}");
}
