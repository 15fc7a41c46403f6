//! What a GL context reports: vendor, renderer, versions, limits, float render support.

use super::{Framebuffer, Gl, GlBackend};
use glow::HasContext;
use std::collections::BTreeMap;
use std::rc::Rc;

/// Extensions `doctor` reports by name (present or not).
pub const KEY_EXTENSIONS: &[&str] = &[
    "GL_KHR_debug",
    "GL_ARB_debug_output",
    "GL_ARB_texture_float",
    "GL_ARB_color_buffer_float",
    "GL_ARB_copy_image",
    "GL_ARB_texture_storage",
    "GL_ARB_compute_shader",
    "GL_ARB_shader_image_load_store",
    "GL_EXT_texture_norm16",
    "GL_ARB_texture_rg",
];

/// A GL context's description.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GlInfo {
    /// Backend that made the context.
    pub backend: GlBackend,
    /// `GL_VENDOR`.
    pub vendor: String,
    /// `GL_RENDERER`.
    pub renderer: String,
    /// `GL_VERSION`.
    pub version: String,
    /// Major and minor version.
    pub version_number: (u32, u32),
    /// `GL_SHADING_LANGUAGE_VERSION`.
    pub glsl_version: String,
    /// `GL_MAX_3D_TEXTURE_SIZE`.
    pub max_3d_texture_size: i32,
    /// `GL_MAX_TEXTURE_SIZE`.
    pub max_texture_size: i32,
    /// An RGBA32F framebuffer is complete and stores values outside [0, 1] exactly.
    pub rgba32f_render: bool,
    /// The extensions of [`KEY_EXTENSIONS`], each present or not.
    pub key_extensions: BTreeMap<String, bool>,
    /// Every extension the context reports.
    #[serde(skip)]
    pub extensions: Vec<String>,
    /// Number of extensions reported.
    pub extension_count: usize,
}

impl GlInfo {
    /// Queries the current context.
    pub fn query(gl: &Rc<Gl>, backend: GlBackend) -> Self {
        // SAFETY: plain queries on a current context.
        let (vendor, renderer, version, glsl_version, max3d, max2d) = unsafe {
            (
                gl.get_parameter_string(glow::VENDOR),
                gl.get_parameter_string(glow::RENDERER),
                gl.get_parameter_string(glow::VERSION),
                gl.get_parameter_string(glow::SHADING_LANGUAGE_VERSION),
                gl.get_parameter_i32(glow::MAX_3D_TEXTURE_SIZE),
                gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE),
            )
        };
        let v = gl.version();
        let mut extensions: Vec<String> = gl.supported_extensions().iter().cloned().collect();
        extensions.sort();
        let key_extensions = KEY_EXTENSIONS
            .iter()
            .map(|e| (e.to_string(), extensions.iter().any(|x| x == e)))
            .collect();
        let rgba32f_render = probe_rgba32f(gl);
        Self {
            backend,
            vendor,
            renderer,
            version,
            version_number: (v.major, v.minor),
            glsl_version,
            max_3d_texture_size: max3d,
            max_texture_size: max2d,
            rgba32f_render,
            key_extensions,
            extension_count: extensions.len(),
            extensions,
        }
    }
}

/// Clears a 4×4 RGBA32F target to values a normalized format cannot hold and reads them back.
fn probe_rgba32f(gl: &Rc<Gl>) -> bool {
    let fb = match Framebuffer::new_rgba32f(gl, 4, 4, "RGBA32F probe") {
        Ok(fb) => fb,
        Err(e) => {
            tracing::debug!("RGBA32F probe: {e}");
            return false;
        }
    };
    let want = [0.25f32, 2.5, -1.0, 1.0e6];
    fb.bind();
    // SAFETY: plain state calls on a bound complete framebuffer.
    unsafe {
        gl.clear_color(want[0], want[1], want[2], want[3]);
        gl.clear(glow::COLOR_BUFFER_BIT);
    }
    let px = fb.read_rgba_f32();
    Framebuffer::unbind(gl);
    px.chunks_exact(4).all(|p| p == want)
}
