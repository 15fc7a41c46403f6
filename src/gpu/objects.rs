//! GL objects that own their handles and delete them on `Drop`.
//!
//! Each holds an `Rc<Gl>`, so the context cannot be destroyed under it.

use super::{Gl, GpuError};
use glow::HasContext;
use std::rc::Rc;

/// Voxel formats of 3-D textures (FluoRender: data R8/R16 normalized, mask R8, label R32UI).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TexFormat {
    /// 8-bit normalized, one channel.
    R8,
    /// 16-bit normalized, one channel.
    R16,
    /// 32-bit float, one channel.
    R32F,
    /// 32-bit unsigned integer (labels), sampled with `usampler3D`.
    R32UI,
    /// 8-bit RGBA normalized.
    Rgba8,
    /// 32-bit float RGBA.
    Rgba32F,
}

impl TexFormat {
    /// (internal format, format, type) for `glTexImage*`.
    pub fn gl(self) -> (u32, u32, u32) {
        match self {
            TexFormat::R8 => (glow::R8, glow::RED, glow::UNSIGNED_BYTE),
            TexFormat::R16 => (glow::R16, glow::RED, glow::UNSIGNED_SHORT),
            TexFormat::R32F => (glow::R32F, glow::RED, glow::FLOAT),
            TexFormat::R32UI => (glow::R32UI, glow::RED_INTEGER, glow::UNSIGNED_INT),
            TexFormat::Rgba8 => (glow::RGBA8, glow::RGBA, glow::UNSIGNED_BYTE),
            TexFormat::Rgba32F => (glow::RGBA32F, glow::RGBA, glow::FLOAT),
        }
    }

    /// Bytes per texel.
    pub fn bytes(self) -> usize {
        match self {
            TexFormat::R8 => 1,
            TexFormat::R16 => 2,
            TexFormat::R32F | TexFormat::R32UI | TexFormat::Rgba8 => 4,
            TexFormat::Rgba32F => 16,
        }
    }

    /// Integer formats cannot be filtered linearly.
    pub fn is_integer(self) -> bool {
        matches!(self, TexFormat::R32UI)
    }
}

/// Texture unit used for uploads, read-backs and parameter changes, so that they never disturb
/// the textures bound for drawing on units 0..14.
const SCRATCH_UNIT: u32 = 15;

fn check_len(what: &str, got: usize, want: usize) -> Result<(), GpuError> {
    if got < want {
        return Err(GpuError::Resource(format!(
            "{what}: {got} bytes given, {want} needed"
        )));
    }
    Ok(())
}

/// A 3-D texture (a brick, a mask, a label volume).
pub struct Texture3d {
    gl: Rc<Gl>,
    handle: glow::Texture,
    /// Size in texels.
    pub dims: [u32; 3],
    /// Texel format.
    pub format: TexFormat,
}

impl Texture3d {
    /// Allocates `dims` texels of `format`, filled from `data` if given (tightly packed,
    /// x fastest), with LINEAR (or NEAREST for integer formats) filtering and CLAMP_TO_EDGE.
    pub fn new(
        gl: &Rc<Gl>,
        dims: [u32; 3],
        format: TexFormat,
        data: Option<&[u8]>,
    ) -> Result<Self, GpuError> {
        // SAFETY: plain query.
        let max = unsafe { gl.get_parameter_i32(glow::MAX_3D_TEXTURE_SIZE) } as u32;
        if dims.iter().any(|&d| d == 0 || d > max) {
            return Err(GpuError::Resource(format!(
                "3-D texture {}×{}×{} is outside the driver's 1..{max}; use smaller bricks",
                dims[0], dims[1], dims[2]
            )));
        }
        let want = dims.iter().map(|&d| d as usize).product::<usize>() * format.bytes();
        if let Some(d) = data {
            check_len("3-D texture upload", d.len(), want)?;
        }
        let (internal, fmt, ty) = format.gl();
        let filter = if format.is_integer() {
            glow::NEAREST
        } else {
            glow::LINEAR
        };
        // SAFETY: sizes checked above; data (if any) holds the whole texture.
        let handle = unsafe {
            let handle = gl.create_texture().map_err(GpuError::Resource)?;
            gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            gl.bind_texture(glow::TEXTURE_3D, Some(handle));
            gl.tex_parameter_i32(glow::TEXTURE_3D, glow::TEXTURE_MIN_FILTER, filter as i32);
            gl.tex_parameter_i32(glow::TEXTURE_3D, glow::TEXTURE_MAG_FILTER, filter as i32);
            for w in [
                glow::TEXTURE_WRAP_S,
                glow::TEXTURE_WRAP_T,
                glow::TEXTURE_WRAP_R,
            ] {
                gl.tex_parameter_i32(glow::TEXTURE_3D, w, glow::CLAMP_TO_EDGE as i32);
            }
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            gl.pixel_store_i32(glow::UNPACK_ROW_LENGTH, 0);
            gl.pixel_store_i32(glow::UNPACK_IMAGE_HEIGHT, 0);
            gl.tex_image_3d(
                glow::TEXTURE_3D,
                0,
                internal as i32,
                dims[0] as i32,
                dims[1] as i32,
                dims[2] as i32,
                0,
                fmt,
                ty,
                data.map(|d| &d[..want]),
            );
            gl.bind_texture(glow::TEXTURE_3D, None);
            handle
        };
        let tex = Self {
            gl: gl.clone(),
            handle,
            dims,
            format,
        };
        crate::gl_check!(gl)?;
        Ok(tex)
    }

    /// Uploads the box `offset`..`offset+size` from `src`, a volume of `src_dims` texels
    /// (x fastest) whose voxel `src_offset` goes to texel `offset`. Rows are addressed with
    /// `GL_UNPACK_ROW_LENGTH`/`IMAGE_HEIGHT`, as FluoRender does for bricks that are views into
    /// one array, so no copy is made.
    pub fn upload_box(
        &self,
        offset: [u32; 3],
        size: [u32; 3],
        src: &[u8],
        src_dims: [u32; 3],
        src_offset: [u32; 3],
    ) -> Result<(), GpuError> {
        for a in 0..3 {
            if offset[a] + size[a] > self.dims[a] || src_offset[a] + size[a] > src_dims[a] {
                return Err(GpuError::Resource(format!(
                    "upload box {offset:?}+{size:?} (source {src_offset:?} of {src_dims:?}) outside texture {:?}",
                    self.dims
                )));
            }
        }
        if size.contains(&0) {
            return Ok(());
        }
        let bpp = self.format.bytes();
        let start = ((src_offset[2] as usize * src_dims[1] as usize + src_offset[1] as usize)
            * src_dims[0] as usize
            + src_offset[0] as usize)
            * bpp;
        let end = (((src_offset[2] + size[2] - 1) as usize * src_dims[1] as usize
            + (src_offset[1] + size[1] - 1) as usize)
            * src_dims[0] as usize
            + (src_offset[0] + size[0]) as usize)
            * bpp;
        check_len("3-D texture box upload", src.len(), end)?;
        let (_, fmt, ty) = self.format.gl();
        // SAFETY: the bytes from `start` to `end` cover every texel GL reads with these strides.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            self.gl.bind_texture(glow::TEXTURE_3D, Some(self.handle));
            self.gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            self.gl
                .pixel_store_i32(glow::UNPACK_ROW_LENGTH, src_dims[0] as i32);
            self.gl
                .pixel_store_i32(glow::UNPACK_IMAGE_HEIGHT, src_dims[1] as i32);
            self.gl.tex_sub_image_3d(
                glow::TEXTURE_3D,
                0,
                offset[0] as i32,
                offset[1] as i32,
                offset[2] as i32,
                size[0] as i32,
                size[1] as i32,
                size[2] as i32,
                fmt,
                ty,
                glow::PixelUnpackData::Slice(&src[start..end]),
            );
            self.gl.pixel_store_i32(glow::UNPACK_ROW_LENGTH, 0);
            self.gl.pixel_store_i32(glow::UNPACK_IMAGE_HEIGHT, 0);
            self.gl.bind_texture(glow::TEXTURE_3D, None);
        }
        crate::gl_check!(self.gl)
    }

    /// Reads the whole texture back (tightly packed, x fastest).
    pub fn read_all(&self) -> Result<Vec<u8>, GpuError> {
        let n = self.dims.iter().map(|&d| d as usize).product::<usize>() * self.format.bytes();
        let mut out = vec![0u8; n];
        let (_, fmt, ty) = self.format.gl();
        // SAFETY: `out` holds the whole level 0 image.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            self.gl.bind_texture(glow::TEXTURE_3D, Some(self.handle));
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.get_tex_image(
                glow::TEXTURE_3D,
                0,
                fmt,
                ty,
                glow::PixelPackData::Slice(&mut out),
            );
            self.gl.bind_texture(glow::TEXTURE_3D, None);
        }
        crate::gl_check!(self.gl)?;
        Ok(out)
    }

    /// Binds to texture unit `unit`.
    pub fn bind(&self, unit: u32) {
        // SAFETY: plain state calls.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + unit);
            self.gl.bind_texture(glow::TEXTURE_3D, Some(self.handle));
        }
    }

    /// Switches between nearest (`true`) and linear filtering.
    pub fn set_nearest(&self, nearest: bool) {
        let f = if nearest || self.format.is_integer() {
            glow::NEAREST
        } else {
            glow::LINEAR
        } as i32;
        // SAFETY: plain state calls on our own texture.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            self.gl.bind_texture(glow::TEXTURE_3D, Some(self.handle));
            self.gl
                .tex_parameter_i32(glow::TEXTURE_3D, glow::TEXTURE_MIN_FILTER, f);
            self.gl
                .tex_parameter_i32(glow::TEXTURE_3D, glow::TEXTURE_MAG_FILTER, f);
            self.gl.bind_texture(glow::TEXTURE_3D, None);
        }
    }

    /// The raw GL name (for CL sharing).
    pub fn raw(&self) -> u32 {
        self.handle.0.get()
    }

    /// Bytes of GPU memory this texture holds.
    pub fn byte_size(&self) -> usize {
        self.dims.iter().map(|&d| d as usize).product::<usize>() * self.format.bytes()
    }
}

impl Drop for Texture3d {
    fn drop(&mut self) {
        // SAFETY: the context is alive (we hold an Rc to it).
        unsafe { self.gl.delete_texture(self.handle) }
    }
}

/// A 2-D texture (render targets, paint buffer, colormap strips).
pub struct Texture2d {
    gl: Rc<Gl>,
    handle: glow::Texture,
    /// Width and height in texels.
    pub size: [u32; 2],
    /// Texel format.
    pub format: TexFormat,
}

impl Texture2d {
    /// The raw GL name (the desktop shows render targets through imgui by it).
    pub fn raw(&self) -> u32 {
        self.handle.0.get()
    }

    /// Allocates a `w`×`h` texture of `format`, optionally filled from `data`, NEAREST filtered.
    pub fn new(
        gl: &Rc<Gl>,
        w: u32,
        h: u32,
        format: TexFormat,
        data: Option<&[u8]>,
    ) -> Result<Self, GpuError> {
        // SAFETY: plain query.
        let max = unsafe { gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE) } as u32;
        if w == 0 || h == 0 || w > max || h > max {
            return Err(GpuError::Resource(format!(
                "2-D texture {w}×{h} is outside the driver's 1..{max}"
            )));
        }
        let want = w as usize * h as usize * format.bytes();
        if let Some(d) = data {
            check_len("2-D texture upload", d.len(), want)?;
        }
        let (internal, fmt, ty) = format.gl();
        // SAFETY: size checked; data (if any) holds the whole image.
        let handle = unsafe {
            let handle = gl.create_texture().map_err(GpuError::Resource)?;
            gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            gl.bind_texture(glow::TEXTURE_2D, Some(handle));
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MIN_FILTER,
                glow::NEAREST as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MAG_FILTER,
                glow::NEAREST as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_WRAP_S,
                glow::CLAMP_TO_EDGE as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_WRAP_T,
                glow::CLAMP_TO_EDGE as i32,
            );
            gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
            gl.tex_image_2d(
                glow::TEXTURE_2D,
                0,
                internal as i32,
                w as i32,
                h as i32,
                0,
                fmt,
                ty,
                data.map(|d| &d[..want]),
            );
            gl.bind_texture(glow::TEXTURE_2D, None);
            handle
        };
        let tex = Self {
            gl: gl.clone(),
            handle,
            size: [w, h],
            format,
        };
        crate::gl_check!(gl)?;
        Ok(tex)
    }

    /// Binds to texture unit `unit`.
    pub fn bind(&self, unit: u32) {
        // SAFETY: plain state calls.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + unit);
            self.gl.bind_texture(glow::TEXTURE_2D, Some(self.handle));
        }
    }

    /// LINEAR (true) or NEAREST (false) minification and magnification, no mipmaps.
    pub fn set_linear(&self, linear: bool) {
        let f = if linear { glow::LINEAR } else { glow::NEAREST } as i32;
        // SAFETY: plain state calls on our own texture.
        unsafe {
            self.gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            self.gl.bind_texture(glow::TEXTURE_2D, Some(self.handle));
            self.gl
                .tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MIN_FILTER, f);
            self.gl
                .tex_parameter_i32(glow::TEXTURE_2D, glow::TEXTURE_MAG_FILTER, f);
            self.gl.bind_texture(glow::TEXTURE_2D, None);
        }
    }
}

impl Drop for Texture2d {
    fn drop(&mut self) {
        // SAFETY: the context is alive (we hold an Rc to it).
        unsafe { self.gl.delete_texture(self.handle) }
    }
}

/// A framebuffer with one RGBA32F colour attachment (FluoRender's `Render_RGBA` targets).
pub struct Framebuffer {
    gl: Rc<Gl>,
    handle: glow::Framebuffer,
    /// The colour attachment.
    pub color: Texture2d,
}

impl Framebuffer {
    /// A complete `w`×`h` RGBA32F framebuffer; `what` names it in errors.
    pub fn new_rgba32f(gl: &Rc<Gl>, w: u32, h: u32, what: &str) -> Result<Self, GpuError> {
        let color = Texture2d::new(gl, w, h, TexFormat::Rgba32F, None)?;
        // SAFETY: attaching a live texture to a new framebuffer.
        let (handle, status) = unsafe {
            let handle = gl.create_framebuffer().map_err(GpuError::Resource)?;
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(handle));
            gl.framebuffer_texture_2d(
                glow::FRAMEBUFFER,
                glow::COLOR_ATTACHMENT0,
                glow::TEXTURE_2D,
                Some(color.handle),
                0,
            );
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            (handle, status)
        };
        let fb = Self {
            gl: gl.clone(),
            handle,
            color,
        };
        if status != glow::FRAMEBUFFER_COMPLETE {
            return Err(GpuError::Framebuffer {
                what: what.to_string(),
                status,
            });
        }
        Ok(fb)
    }

    /// Like [`Framebuffer::new_rgba32f`], with a mip chain on the colour texture (trilinear
    /// filtering) for passes that read local averages (FluoRender's equalization).
    pub fn new_rgba32f_mipmapped(
        gl: &Rc<Gl>,
        w: u32,
        h: u32,
        what: &str,
    ) -> Result<Self, GpuError> {
        let fb = Self::new_rgba32f(gl, w, h, what)?;
        // SAFETY: plain state calls on our own texture.
        unsafe {
            gl.active_texture(glow::TEXTURE0 + SCRATCH_UNIT);
            gl.bind_texture(glow::TEXTURE_2D, Some(fb.color.handle));
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MIN_FILTER,
                glow::LINEAR_MIPMAP_LINEAR as i32,
            );
            gl.tex_parameter_i32(
                glow::TEXTURE_2D,
                glow::TEXTURE_MAG_FILTER,
                glow::LINEAR as i32,
            );
            gl.generate_mipmap(glow::TEXTURE_2D);
            gl.bind_texture(glow::TEXTURE_2D, None);
        }
        Ok(fb)
    }

    /// Rebuilds the colour texture's mip chain from level 0.
    pub fn generate_mipmaps(&self) {
        // SAFETY: plain state calls on our own texture.
        unsafe {
            self.gl
                .bind_texture(glow::TEXTURE_2D, Some(self.color.handle));
            self.gl.generate_mipmap(glow::TEXTURE_2D);
            self.gl.bind_texture(glow::TEXTURE_2D, None);
        }
    }

    /// Width and height.
    pub fn size(&self) -> [u32; 2] {
        self.color.size
    }

    /// Binds for drawing and reading, with the viewport set to the whole target.
    pub fn bind(&self) {
        // SAFETY: plain state calls.
        unsafe {
            self.gl
                .bind_framebuffer(glow::FRAMEBUFFER, Some(self.handle));
            self.gl
                .viewport(0, 0, self.color.size[0] as i32, self.color.size[1] as i32);
        }
    }

    /// Binds the default framebuffer again.
    pub fn unbind(gl: &Gl) {
        // SAFETY: plain state call.
        unsafe { gl.bind_framebuffer(glow::FRAMEBUFFER, None) }
    }

    /// Reads all pixels as RGBA f32, bottom row first.
    pub fn read_rgba_f32(&self) -> Vec<f32> {
        let [w, h] = self.color.size;
        let mut bytes = vec![0u8; w as usize * h as usize * 16];
        // SAFETY: `bytes` holds w*h RGBA f32 pixels.
        unsafe {
            self.gl
                .bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.handle));
            self.gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
            self.gl.read_pixels(
                0,
                0,
                w as i32,
                h as i32,
                glow::RGBA,
                glow::FLOAT,
                glow::PixelPackData::Slice(&mut bytes),
            );
        }
        bytes
            .chunks_exact(4)
            .map(|c| f32::from_ne_bytes([c[0], c[1], c[2], c[3]]))
            .collect()
    }

    /// Copies this framebuffer's colour into the default framebuffer (`w`×`h`), nearest filter.
    pub fn blit_to_default(&self, w: u32, h: u32) {
        let [sw, sh] = self.color.size;
        // SAFETY: plain state and blit calls.
        unsafe {
            self.gl
                .bind_framebuffer(glow::READ_FRAMEBUFFER, Some(self.handle));
            self.gl.bind_framebuffer(glow::DRAW_FRAMEBUFFER, None);
            self.gl.blit_framebuffer(
                0,
                0,
                sw as i32,
                sh as i32,
                0,
                0,
                w as i32,
                h as i32,
                glow::COLOR_BUFFER_BIT,
                glow::NEAREST,
            );
            self.gl.bind_framebuffer(glow::FRAMEBUFFER, None);
        }
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        // SAFETY: the context is alive (we hold an Rc to it).
        unsafe { self.gl.delete_framebuffer(self.handle) }
    }
}

/// A vertex buffer.
pub struct Buffer {
    gl: Rc<Gl>,
    handle: glow::Buffer,
    /// Size in bytes of the last upload.
    pub len: usize,
}

impl Buffer {
    /// An empty array buffer.
    pub fn new(gl: &Rc<Gl>) -> Result<Self, GpuError> {
        // SAFETY: plain create.
        let handle = unsafe { gl.create_buffer() }.map_err(GpuError::Resource)?;
        Ok(Self {
            gl: gl.clone(),
            handle,
            len: 0,
        })
    }

    /// Replaces the contents with `data` (STREAM_DRAW: slice polygons change every frame).
    pub fn upload_f32(&mut self, data: &[f32]) {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_ne_bytes()).collect();
        // SAFETY: plain upload.
        unsafe {
            self.gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.handle));
            self.gl
                .buffer_data_u8_slice(glow::ARRAY_BUFFER, &bytes, glow::STREAM_DRAW);
        }
        self.len = bytes.len();
    }

    /// Binds as the array buffer.
    pub fn bind(&self) {
        // SAFETY: plain state call.
        unsafe { self.gl.bind_buffer(glow::ARRAY_BUFFER, Some(self.handle)) }
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the context is alive (we hold an Rc to it).
        unsafe { self.gl.delete_buffer(self.handle) }
    }
}

/// A vertex array with float attributes read from one interleaved [`Buffer`].
pub struct VertexArray {
    gl: Rc<Gl>,
    handle: glow::VertexArray,
}

impl VertexArray {
    /// A vertex array reading `buffer` as interleaved f32 attributes of the given component
    /// counts (attribute i at location i).
    pub fn new(gl: &Rc<Gl>, buffer: &Buffer, components: &[i32]) -> Result<Self, GpuError> {
        let stride: i32 = components.iter().sum::<i32>() * 4;
        // SAFETY: attribute layout matches the buffer's interleaving.
        let handle = unsafe {
            let handle = gl.create_vertex_array().map_err(GpuError::Resource)?;
            gl.bind_vertex_array(Some(handle));
            buffer.bind();
            let mut offset = 0;
            for (i, &n) in components.iter().enumerate() {
                gl.enable_vertex_attrib_array(i as u32);
                gl.vertex_attrib_pointer_f32(i as u32, n, glow::FLOAT, false, stride, offset);
                offset += n * 4;
            }
            gl.bind_vertex_array(None);
            handle
        };
        Ok(Self {
            gl: gl.clone(),
            handle,
        })
    }

    /// An empty vertex array (for shaders that build vertices from `gl_VertexID`).
    pub fn empty(gl: &Rc<Gl>) -> Result<Self, GpuError> {
        // SAFETY: plain create.
        let handle = unsafe { gl.create_vertex_array() }.map_err(GpuError::Resource)?;
        Ok(Self {
            gl: gl.clone(),
            handle,
        })
    }

    /// Draws `count` vertices from `first` as `mode` (e.g. `glow::TRIANGLES`).
    pub fn draw(&self, mode: u32, first: i32, count: i32) {
        // SAFETY: the bound program's attributes match this array.
        unsafe {
            self.gl.bind_vertex_array(Some(self.handle));
            self.gl.draw_arrays(mode, first, count);
            self.gl.bind_vertex_array(None);
        }
    }
}

impl Drop for VertexArray {
    fn drop(&mut self) {
        // SAFETY: the context is alive (we hold an Rc to it).
        unsafe { self.gl.delete_vertex_array(self.handle) }
    }
}
