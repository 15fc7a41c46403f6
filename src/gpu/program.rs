//! Shader programs built from `glsl/` files, and a cache keyed by a hashable variant key.

use super::{Gl, GpuError};
use crate::assets::{AssetKind, Assets};
use glow::HasContext;
use std::cell::RefCell;
use std::collections::HashMap;
use std::hash::Hash;
use std::rc::Rc;

/// A linked program. Uniform locations are looked up once and cached.
pub struct Program {
    gl: Rc<Gl>,
    handle: glow::Program,
    /// `vert+frag` file names (and variant), for messages.
    pub name: String,
    locations: RefCell<HashMap<String, Option<glow::UniformLocation>>>,
}

fn describe(file: &str, defines: &[(String, String)]) -> String {
    if defines.is_empty() {
        format!("glsl/{file}")
    } else {
        let d: Vec<String> = defines.iter().map(|(k, v)| format!("{k}={v}")).collect();
        format!("glsl/{file} [{}]", d.join(", "))
    }
}

impl Program {
    /// Compiles `glsl/<vert>` and `glsl/<frag>` (with `#include`s expanded and `defines`
    /// inserted after `#version`) and links them.
    pub fn from_assets(
        gl: &Rc<Gl>,
        assets: &Assets,
        vert: &str,
        frag: &str,
        defines: &[(String, String)],
    ) -> Result<Self, GpuError> {
        let vs = assets.preprocessed(AssetKind::Glsl, vert, defines)?;
        let fs = assets.preprocessed(AssetKind::Glsl, frag, defines)?;
        Self::from_sources(
            gl,
            &describe(vert, defines),
            &vs,
            &describe(frag, defines),
            &fs,
        )
    }

    /// Compiles and links two stage sources; `vert_name`/`frag_name` name them in errors.
    pub fn from_sources(
        gl: &Rc<Gl>,
        vert_name: &str,
        vert_src: &str,
        frag_name: &str,
        frag_src: &str,
    ) -> Result<Self, GpuError> {
        let vs = compile(gl, glow::VERTEX_SHADER, vert_name, vert_src)?;
        let fs = match compile(gl, glow::FRAGMENT_SHADER, frag_name, frag_src) {
            Ok(fs) => fs,
            Err(e) => {
                // SAFETY: deleting our own shader.
                unsafe { gl.delete_shader(vs) };
                return Err(e);
            }
        };
        let name = format!("{vert_name} + {frag_name}");
        // SAFETY: linking shaders created above; they are deleted after linking either way.
        unsafe {
            let handle = gl.create_program().map_err(GpuError::Resource)?;
            gl.attach_shader(handle, vs);
            gl.attach_shader(handle, fs);
            gl.link_program(handle);
            gl.detach_shader(handle, vs);
            gl.detach_shader(handle, fs);
            gl.delete_shader(vs);
            gl.delete_shader(fs);
            if !gl.get_program_link_status(handle) {
                let log = gl.get_program_info_log(handle);
                gl.delete_program(handle);
                return Err(GpuError::ShaderLink { name, log });
            }
            Ok(Self {
                gl: gl.clone(),
                handle,
                name,
                locations: RefCell::new(HashMap::new()),
            })
        }
    }

    /// Makes this program current.
    pub fn use_program(&self) {
        // SAFETY: plain state call.
        unsafe { self.gl.use_program(Some(self.handle)) }
    }

    fn location(&self, name: &str) -> Option<glow::UniformLocation> {
        if let Some(l) = self.locations.borrow().get(name) {
            return *l;
        }
        // SAFETY: plain query.
        let l = unsafe { self.gl.get_uniform_location(self.handle, name) };
        if l.is_none() {
            tracing::trace!("uniform {name} not active in {}", self.name);
        }
        self.locations.borrow_mut().insert(name.to_string(), l);
        l
    }

    /// Sets an `int`/sampler uniform (program must be current).
    pub fn set_i32(&self, name: &str, v: i32) {
        let l = self.location(name);
        // SAFETY: plain uniform call; a None location is ignored by GL.
        unsafe { self.gl.uniform_1_i32(l.as_ref(), v) }
    }

    /// Sets a `float` uniform.
    pub fn set_f32(&self, name: &str, v: f32) {
        let l = self.location(name);
        // SAFETY: as above.
        unsafe { self.gl.uniform_1_f32(l.as_ref(), v) }
    }

    /// Sets a `vec2` uniform.
    pub fn set_vec2(&self, name: &str, v: [f32; 2]) {
        let l = self.location(name);
        // SAFETY: as above.
        unsafe { self.gl.uniform_2_f32(l.as_ref(), v[0], v[1]) }
    }

    /// Sets a `vec3` uniform.
    pub fn set_vec3(&self, name: &str, v: [f32; 3]) {
        let l = self.location(name);
        // SAFETY: as above.
        unsafe { self.gl.uniform_3_f32(l.as_ref(), v[0], v[1], v[2]) }
    }

    /// Sets a `vec4` uniform.
    pub fn set_vec4(&self, name: &str, v: [f32; 4]) {
        let l = self.location(name);
        // SAFETY: as above.
        unsafe { self.gl.uniform_4_f32(l.as_ref(), v[0], v[1], v[2], v[3]) }
    }

    /// Sets a `mat4` uniform from a column-major array.
    pub fn set_mat4(&self, name: &str, m: &[f32; 16]) {
        let l = self.location(name);
        // SAFETY: as above.
        unsafe { self.gl.uniform_matrix_4_f32_slice(l.as_ref(), false, m) }
    }
}

impl Drop for Program {
    fn drop(&mut self) {
        // SAFETY: the context is alive (we hold an Rc to it).
        unsafe { self.gl.delete_program(self.handle) }
    }
}

fn compile(gl: &Gl, stage: u32, name: &str, src: &str) -> Result<glow::Shader, GpuError> {
    // SAFETY: compiling a source string into a new shader object.
    unsafe {
        let sh = gl.create_shader(stage).map_err(GpuError::Resource)?;
        gl.shader_source(sh, src);
        gl.compile_shader(sh);
        if !gl.get_shader_compile_status(sh) {
            let log = gl.get_shader_info_log(sh);
            gl.delete_shader(sh);
            return Err(GpuError::ShaderCompile {
                file: name.to_string(),
                log,
            });
        }
        Ok(sh)
    }
}

/// Programs built on first use and kept, keyed by a variant key (FluoRender's `ShaderParams`).
pub struct ProgramCache<K: Hash + Eq + Clone> {
    programs: HashMap<K, Rc<Program>>,
}

impl<K: Hash + Eq + Clone> Default for ProgramCache<K> {
    fn default() -> Self {
        Self {
            programs: HashMap::new(),
        }
    }
}

impl<K: Hash + Eq + Clone> ProgramCache<K> {
    /// The program for `key`, building it with `build` the first time.
    pub fn get_or_create(
        &mut self,
        key: &K,
        build: impl FnOnce() -> Result<Program, GpuError>,
    ) -> Result<Rc<Program>, GpuError> {
        if let Some(p) = self.programs.get(key) {
            return Ok(p.clone());
        }
        let p = Rc::new(build()?);
        self.programs.insert(key.clone(), p.clone());
        Ok(p)
    }

    /// Number of programs built.
    pub fn len(&self) -> usize {
        self.programs.len()
    }

    /// Whether none is built yet.
    pub fn is_empty(&self) -> bool {
        self.programs.is_empty()
    }

    /// Forgets every program (after `--asset-dir` sources changed).
    pub fn clear(&mut self) {
        self.programs.clear();
    }
}
