//! A maximum-intensity preview of many channels.
//!
//! Each channel is uploaded as one R8 3-D texture of its own bounding box (so empty space costs
//! neither memory nor fragments), drawn as one quad per z slice through the voxel centres with
//! MAX blending into an RGBA32F target, and freed again: GPU memory holds one channel at a time.
//! The camera looks down the volume's −Z axis, X to the right and Y up, orthographic, the
//! volume's XY extent fitted to the image with a 5 % margin.

use crate::assets::Assets;
use crate::gpu::{
    Blend, Buffer, Framebuffer, GpuContext, GpuError, Program, TexFormat, Texture3d, VertexArray,
};
use crate::volume::VoxelBox;
use glam::{Mat4, Vec3};

/// One channel to draw.
pub struct PreviewChannel<'a> {
    /// Where `voxels` sit in the volume.
    pub bbox: VoxelBox,
    /// 8-bit voxels of `bbox`, x fastest.
    pub voxels: &'a [u8],
    /// Display colour.
    pub color: [f32; 3],
}

/// What drawing cost.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct PreviewStats {
    /// Channels drawn.
    pub channels: usize,
    /// Slice quads drawn.
    pub slices: usize,
    /// Bytes uploaded to 3-D textures.
    pub uploaded_bytes: usize,
    /// Largest texture held at once, bytes.
    pub peak_texture_bytes: usize,
    /// Fragments shaded (sum of the slice quads' pixel areas).
    pub fragments: u64,
}

/// The preview renderer: program, target and vertex buffer, reused for every channel.
pub struct MipPreview {
    program: Program,
    target: Framebuffer,
    vertices: Buffer,
    vao: VertexArray,
    volume_dims: [u32; 3],
    /// Accumulated cost.
    pub stats: PreviewStats,
}

/// Orthographic matrix from voxel coordinates to clip space for a `w`×`h` image (see module
/// docs for the view).
pub fn clip_from_voxel(volume_dims: [u32; 3], w: u32, h: u32) -> Mat4 {
    let [nx, ny, nz] = volume_dims.map(|d| d as f32);
    let aspect = w as f32 / h as f32;
    // Width in voxels that shows all of X and all of Y at this aspect, plus the margin.
    let half_w = 0.5 * 1.05 * nx.max(ny * aspect);
    let half_h = half_w / aspect;
    let ortho = Mat4::orthographic_rh_gl(-half_w, half_w, -half_h, half_h, -nz, nz);
    ortho * Mat4::from_translation(-Vec3::new(0.5 * nx, 0.5 * ny, 0.5 * nz))
}

impl MipPreview {
    /// A `w`×`h` preview of a volume of `volume_dims` voxels.
    pub fn new(
        gpu: &GpuContext,
        assets: &Assets,
        w: u32,
        h: u32,
        volume_dims: [u32; 3],
    ) -> Result<Self, GpuError> {
        let gl = gpu.gl();
        let program = Program::from_assets(
            gl,
            assets,
            "preview/mip_slice.vert",
            "preview/mip_slice.frag",
            &[],
        )?;
        let target = Framebuffer::new_rgba32f(gl, w, h, "MIP preview target")?;
        let vertices = Buffer::new(gl)?;
        let vao = VertexArray::new(gl, &vertices, &[3, 3])?;
        let p = Self {
            program,
            target,
            vertices,
            vao,
            volume_dims,
            stats: PreviewStats::default(),
        };
        p.target.bind();
        gpu.clear_color([0.0; 4]);
        Ok(p)
    }

    /// Draws one channel into the target (MAX blending).
    pub fn draw_channel(
        &mut self,
        gpu: &GpuContext,
        ch: &PreviewChannel<'_>,
    ) -> Result<(), GpuError> {
        if ch.bbox.is_empty() {
            return Ok(());
        }
        let tex = Texture3d::new(gpu.gl(), ch.bbox.size, TexFormat::R8, Some(ch.voxels))?;
        let [ox, oy, oz] = ch.bbox.offset.map(|v| v as f32);
        let [sx, sy, sz] = ch.bbox.size.map(|v| v as f32);
        let mut verts = Vec::with_capacity(ch.bbox.size[2] as usize * 36);
        for k in 0..ch.bbox.size[2] {
            let tz = (k as f32 + 0.5) / sz;
            let z = oz + k as f32 + 0.5;
            let corners = [
                (ox, oy, 0.0, 0.0),
                (ox + sx, oy, 1.0, 0.0),
                (ox + sx, oy + sy, 1.0, 1.0),
                (ox, oy, 0.0, 0.0),
                (ox + sx, oy + sy, 1.0, 1.0),
                (ox, oy + sy, 0.0, 1.0),
            ];
            for (x, y, tx, ty) in corners {
                verts.extend_from_slice(&[x, y, z, tx, ty, tz]);
            }
        }
        self.vertices.upload_f32(&verts);
        let [w, h] = self.target.size();
        let m = clip_from_voxel(self.volume_dims, w, h);
        self.target.bind();
        gpu.set_blend(Some(Blend::MAX));
        self.program.use_program();
        self.program
            .set_mat4("u_clip_from_voxel", &m.to_cols_array());
        self.program.set_vec3("u_color", ch.color);
        self.program.set_i32("u_volume", 0);
        tex.bind(0);
        let n = (verts.len() / 6) as i32;
        self.vao.draw(glow::TRIANGLES, 0, n);
        crate::gl_check!(gpu.gl())?;
        // Projected area of one slice quad in pixels.
        let p0 = m.project_point3(Vec3::new(ox, oy, 0.0));
        let p1 = m.project_point3(Vec3::new(ox + sx, oy + sy, 0.0));
        let area = ((p1.x - p0.x).abs() * 0.5 * w as f32) * ((p1.y - p0.y).abs() * 0.5 * h as f32);
        self.stats.channels += 1;
        self.stats.slices += ch.bbox.size[2] as usize;
        self.stats.uploaded_bytes += tex.byte_size();
        self.stats.peak_texture_bytes = self.stats.peak_texture_bytes.max(tex.byte_size());
        self.stats.fragments += (area as u64) * ch.bbox.size[2] as u64;
        Ok(())
    }

    /// The target (for read-back or blitting to a window).
    pub fn target(&self) -> &Framebuffer {
        &self.target
    }
}
