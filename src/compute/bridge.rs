//! The GL⇄CL bridge: how a channel's voxels reach a CL kernel and its results reach a GL
//! texture.
//!
//! Host memory is authoritative for every channel and mask. GL textures and CL images are
//! caches updated by dirty box:
//!
//! * [`InteropPath::HostCopy`] (what CI tests): host → CL image with `clEnqueueWriteImage` of
//!   the box (row/slice pitch = the full volume's, no staging copy), results read back into the
//!   host array, host → GL with `glTexSubImage3D` of the box.
//! * [`InteropPath::Shared`]: only when the device lists `cl_khr_gl_sharing` and the GL context
//!   is EGL or GLX; the GL 3-D texture is wrapped with `clCreateFromGLTexture` and acquired /
//!   released around each kernel, as FluoRender's `KernelProgram` does.

use super::{ComputeContext, ComputeError};
use crate::gpu::{GpuContext, Texture3d};
use crate::volume::{SampleType, VoxelBox};
use ocl::enums::{ImageChannelDataType, ImageChannelOrder, MemObjectType};

/// How data cross between GL and CL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InteropPath {
    /// GL textures shared with CL through `cl_khr_gl_sharing`.
    Shared,
    /// Copies through host memory, by dirty box.
    HostCopy,
}

impl InteropPath {
    /// Name used in `doctor` output.
    pub fn name(self) -> &'static str {
        match self {
            InteropPath::Shared => "shared",
            InteropPath::HostCopy => "host-copy",
        }
    }

    /// Shared when the device lists the extension and the GL context can be shared (EGL or
    /// GLX, not OSMesa); host copies otherwise.
    pub fn decide(cl: Option<&ComputeContext>, gl: Option<&GpuContext>) -> InteropPath {
        match (cl, gl) {
            (Some(cl), Some(gl)) if cl.device.info.gl_sharing && gl.share_handles().is_some() => {
                InteropPath::Shared
            }
            _ => InteropPath::HostCopy,
        }
    }
}

/// The CL image format FluoRender gives kernels: `CL_R` with UNORM_INT8 / UNORM_INT16, or
/// FLOAT for float channels (kept float; see the filter documentation).
pub fn cl_image_format(sample: SampleType) -> (ImageChannelOrder, ImageChannelDataType) {
    let ty = match sample {
        SampleType::U8 => ImageChannelDataType::UnormInt8,
        SampleType::U16 => ImageChannelDataType::UnormInt16,
        SampleType::F32 => ImageChannelDataType::Float,
    };
    (ImageChannelOrder::R, ty)
}

fn check_box(
    dims: [u32; 3],
    b: &VoxelBox,
    bytes_per_voxel: usize,
    len: usize,
) -> Result<(), ComputeError> {
    if !b.fits_in(dims) {
        return Err(ComputeError::Device(format!(
            "box {b:?} is outside the volume {dims:?}"
        )));
    }
    let need = dims.iter().map(|&d| d as usize).product::<usize>() * bytes_per_voxel;
    if len < need {
        return Err(ComputeError::Device(format!(
            "host volume has {len} bytes, {need} needed for {dims:?}"
        )));
    }
    Ok(())
}

/// Host copy: a read-only CL image of a whole volume (`host` x fastest, `dims` voxels).
pub fn cl_image_from_host(
    cl: &ComputeContext,
    host: &[u8],
    dims: [u32; 3],
    sample: SampleType,
) -> Result<ocl::Image<u8>, ComputeError> {
    check_box(dims, &VoxelBox::whole(dims), sample.bytes(), host.len())?;
    let (order, ty) = cl_image_format(sample);
    ocl::Image::<u8>::builder()
        .channel_order(order)
        .channel_data_type(ty)
        .image_type(MemObjectType::Image3d)
        .dims([dims[0] as usize, dims[1] as usize, dims[2] as usize])
        .flags(ocl::flags::MEM_READ_ONLY | ocl::flags::MEM_COPY_HOST_PTR)
        .copy_host_slice(host)
        .queue(cl.queue.clone())
        .build()
        .map_err(|e| cl.call_error("3-D image creation", e))
}

/// Host copy: writes the voxels of `b` from the host volume into the CL image (same dims).
pub fn cl_image_write_box(
    cl: &ComputeContext,
    image: &ocl::Image<u8>,
    host: &[u8],
    dims: [u32; 3],
    sample: SampleType,
    b: &VoxelBox,
) -> Result<(), ComputeError> {
    let bpp = sample.bytes();
    check_box(dims, b, bpp, host.len())?;
    if b.is_empty() {
        return Ok(());
    }
    // Gather the box into one contiguous block: ocl's pitched writes are `unsafe`, and the
    // copy costs only the box, not the volume.
    let row_bytes = b.size[0] as usize * bpp;
    let mut staging = Vec::with_capacity(b.voxel_count() * bpp);
    for z in b.offset[2]..b.offset[2] + b.size[2] {
        for y in b.offset[1]..b.offset[1] + b.size[1] {
            let start = VoxelBox::new([b.offset[0], y, z], [1, 1, 1]).linear_start(dims) * bpp;
            staging.extend_from_slice(&host[start..start + row_bytes]);
        }
    }
    image
        .write(&staging)
        .origin(b.offset.map(|v| v as usize))
        .region(b.size.map(|v| v as usize))
        .enq()
        .map_err(|e| cl.call_error("image box write", e))
}

/// Host copy: the GL texture (same dims as the host volume) gets the voxels of `b`.
pub fn gl_texture_write_box(
    tex: &Texture3d,
    host: &[u8],
    dims: [u32; 3],
    b: &VoxelBox,
) -> Result<(), crate::gpu::GpuError> {
    tex.upload_box(b.offset, b.size, host, dims, b.offset)
}

/// Shared path: a CL image over a GL 3-D texture. Acquire before a kernel uses it, release
/// after, with GL idle in between (`glFinish` is the caller's).
pub struct SharedTexture {
    image: ocl::Image<u8>,
}

impl SharedTexture {
    /// Wraps `tex` (requires a context made with [`ComputeContext::new_shared`]).
    pub fn new(cl: &ComputeContext, tex: &Texture3d, writable: bool) -> Result<Self, ComputeError> {
        if !cl.shared_with_gl {
            return Err(ComputeError::Device(
                "the CL context was not created for GL sharing".into(),
            ));
        }
        let flags = if writable {
            ocl::flags::MEM_READ_WRITE
        } else {
            ocl::flags::MEM_READ_ONLY
        };
        let desc = ocl::builders::ImageDescriptor::new(
            MemObjectType::Image3d,
            tex.dims[0] as usize,
            tex.dims[1] as usize,
            tex.dims[2] as usize,
            0,
            0,
            0,
            None,
        );
        let image = ocl::Image::<u8>::from_gl_texture(
            &cl.queue,
            flags,
            desc,
            ocl::core::GlTextureTarget::GlTexture3d,
            0,
            tex.raw(),
        )
        .map_err(|e| cl.call_error("clCreateFromGLTexture", e))?;
        Ok(Self { image })
    }

    /// Acquires the texture for CL.
    pub fn acquire(&self, cl: &ComputeContext) -> Result<&ocl::Image<u8>, ComputeError> {
        self.image
            .cmd()
            .gl_acquire()
            .enq()
            .map_err(|e| cl.call_error("clEnqueueAcquireGLObjects", e))?;
        Ok(&self.image)
    }

    /// Releases it back to GL and waits.
    pub fn release(&self, cl: &ComputeContext) -> Result<(), ComputeError> {
        self.image
            .cmd()
            .gl_release()
            .enq()
            .map_err(|e| cl.call_error("clEnqueueReleaseGLObjects", e))?;
        cl.queue.finish().map_err(|e| cl.call_error("clFinish", e))
    }
}
