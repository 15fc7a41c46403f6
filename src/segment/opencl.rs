//! The OpenCL backend: `opencl/segment/brush.cl` (init with occlusion test, diffusion,
//! histogram). The channel is uploaded once as a plain buffer of its stored samples; each
//! stroke uploads its parameter block, the paint buffer and the mask of its region (work box
//! + one voxel), and reads the region back. Diffusion ping-pongs between two device buffers.

use super::field::{Field, PARAMS_LEN};
use super::rust::{read_box, region_of, write_box, StageTimes};
use super::SegmentError;
use crate::compute::{ComputeContext, ComputeError};
use crate::volume::{Mask, SampleType, Volume};
use std::time::Instant;

/// Device state for one channel.
pub struct ClBrush {
    cl: ComputeContext,
    program: ocl::Program,
    data: ocl::Buffer<u8>,
    dims: [u32; 3],
}

fn err(cl: &ComputeContext, what: &str, e: impl std::fmt::Display) -> SegmentError {
    SegmentError::Compute(cl.call_error(what, e))
}

impl ClBrush {
    /// Builds the kernels for the channel's sample type and uploads its voxels. Refuses a
    /// device without `cl_khr_fp64` (the kernels compute in double to match the reference).
    pub fn new(cl: ComputeContext, vol: &Volume) -> Result<Self, SegmentError> {
        if !cl.device.info.extensions.iter().any(|e| e == "cl_khr_fp64") {
            return Err(SegmentError::Compute(ComputeError::Device(format!(
                "{} lacks cl_khr_fp64 (the brush kernels compute in double)",
                cl.device_name()
            ))));
        }
        let opts = match vol.voxels.sample_type() {
            SampleType::U8 => "-D SAMPLE_T=uchar -D SAMPLE_NORM=255.0",
            SampleType::U16 => "-D SAMPLE_T=ushort -D SAMPLE_NORM=65535.0",
            SampleType::F32 => "-D SAMPLE_T=float -D SAMPLE_NORM=1.0",
        };
        let program = cl.program("segment/brush.cl", opts)?;
        let bytes = vol.voxels.as_bytes();
        let data = ocl::Buffer::<u8>::builder()
            .queue(cl.queue.clone())
            .flags(ocl::flags::MEM_READ_ONLY)
            .len(bytes.len().max(1))
            .copy_host_slice(&bytes)
            .build()
            .map_err(|e| err(&cl, "channel upload", e))?;
        Ok(Self {
            cl,
            program,
            data,
            dims: vol.dims,
        })
    }

    fn buffer<T: ocl::OclPrm>(
        &self,
        what: &str,
        src: &[T],
    ) -> Result<ocl::Buffer<T>, SegmentError> {
        let b = ocl::Buffer::<T>::builder()
            .queue(self.cl.queue.clone())
            .len(src.len().max(1));
        let b = if src.is_empty() {
            b.fill_val(T::default())
        } else {
            b.copy_host_slice(src)
        };
        b.build().map_err(|e| err(&self.cl, what, e))
    }

    fn launch(&self, k: &ocl::Kernel) -> Result<(), SegmentError> {
        crate::gpu::cl::enqueue_kernel(k).map_err(|e| err(&self.cl, "kernel launch", e))
    }

    /// Same contract as [`super::rust::run`].
    pub fn run(
        &self,
        field: &Field,
        mask: &mut Mask,
        iterations: u32,
        diffuse: bool,
    ) -> Result<StageTimes, SegmentError> {
        let mut t = StageTimes::default();
        let work = field.work;
        if work.is_empty() {
            return Ok(t);
        }
        let t0 = Instant::now();
        let region = region_of(&work, self.dims);
        let params = field.cl_params();
        debug_assert_eq!(params.len(), PARAMS_LEN);
        let p = self.buffer("parameter upload", &params)?;
        let paint = self.buffer("paint upload", &field.paint.data)?;
        let host_region = read_box(mask, &region);
        let a = self.buffer("mask upload", &host_region)?;
        let iterations = if diffuse { iterations } else { 0 };
        let stop = ocl::Buffer::<f64>::builder()
            .queue(self.cl.queue.clone())
            .len(if iterations > 0 {
                work.voxel_count()
            } else {
                1
            })
            .build()
            .map_err(|e| err(&self.cl, "stop buffer", e))?;
        self.cl
            .queue
            .finish()
            .map_err(|e| err(&self.cl, "clFinish", e))?;
        t.transfer_ms += t0.elapsed().as_secs_f64() * 1e3;
        let gws = [
            work.size[0] as usize,
            work.size[1] as usize,
            work.size[2] as usize,
        ];
        let ints = [
            work.offset[0] as i32,
            work.offset[1] as i32,
            work.offset[2] as i32,
            region.offset[0] as i32,
            region.offset[1] as i32,
            region.offset[2] as i32,
            region.size[0] as i32,
            region.size[1] as i32,
        ];
        let t1 = Instant::now();
        let mut kb = ocl::Kernel::builder();
        kb.program(&self.program)
            .name("brush_init")
            .queue(self.cl.queue.clone())
            .global_work_size(gws)
            .arg(&self.data)
            .arg(&p)
            .arg(&paint)
            .arg(&a)
            .arg(&stop)
            .arg((iterations > 0) as i32);
        for v in ints {
            kb.arg(v);
        }
        let init = kb
            .build()
            .map_err(|e| err(&self.cl, "kernel brush_init", e))?;
        self.launch(&init)?;
        self.cl
            .queue
            .finish()
            .map_err(|e| err(&self.cl, "clFinish", e))?;
        t.seed_ms = t1.elapsed().as_secs_f64() * 1e3;
        let t2 = Instant::now();
        let mut result = &a;
        let b;
        if iterations > 0 {
            b = ocl::Buffer::<u8>::builder()
                .queue(self.cl.queue.clone())
                .len(host_region.len().max(1))
                .build()
                .map_err(|e| err(&self.cl, "mask buffer", e))?;
            a.copy(&b, None, None)
                .enq()
                .map_err(|e| err(&self.cl, "mask copy", e))?;
            let make = |src: &ocl::Buffer<u8>, dst: &ocl::Buffer<u8>| {
                let mut kb = ocl::Kernel::builder();
                kb.program(&self.program)
                    .name("brush_diffuse")
                    .queue(self.cl.queue.clone())
                    .global_work_size(gws)
                    .arg(&self.data)
                    .arg(&p)
                    .arg(src)
                    .arg(dst)
                    .arg(&stop);
                for v in ints {
                    kb.arg(v);
                }
                kb.build()
                    .map_err(|e| err(&self.cl, "kernel brush_diffuse", e))
            };
            let ab = make(&a, &b)?;
            let ba = make(&b, &a)?;
            for i in 0..iterations {
                self.launch(if i % 2 == 0 { &ab } else { &ba })?;
            }
            if iterations % 2 == 1 {
                result = &b;
            }
            self.cl
                .queue
                .finish()
                .map_err(|e| err(&self.cl, "clFinish", e))?;
        }
        t.diffuse_ms = t2.elapsed().as_secs_f64() * 1e3;
        let t3 = Instant::now();
        let mut out = vec![0u8; host_region.len()];
        if !out.is_empty() {
            result
                .read(&mut out)
                .enq()
                .map_err(|e| err(&self.cl, "mask read-back", e))?;
        }
        write_box(mask, &region, &out);
        t.transfer_ms += t3.elapsed().as_secs_f64() * 1e3;
        Ok(t)
    }

    /// Same contract as [`super::rust::histogram`].
    pub fn histogram(
        &self,
        bins: usize,
        scale: f64,
        mask: Option<&Mask>,
    ) -> Result<Vec<u64>, SegmentError> {
        let n = self.dims.iter().map(|&d| d as usize).product::<usize>();
        let chunk = 1usize << 16;
        let items = n.div_ceil(chunk).max(1);
        let m = match mask {
            Some(m) => self.buffer("mask upload", &m.data)?,
            None => self.buffer::<u8>("mask upload", &[])?,
        };
        let rows = ocl::Buffer::<u32>::builder()
            .queue(self.cl.queue.clone())
            .len(items * bins)
            .build()
            .map_err(|e| err(&self.cl, "histogram buffer", e))?;
        let k = ocl::Kernel::builder()
            .program(&self.program)
            .name("brush_histogram")
            .queue(self.cl.queue.clone())
            .global_work_size(items)
            .arg(&self.data)
            .arg(&m)
            .arg(mask.is_some() as i32)
            .arg(&rows)
            .arg(n as i64)
            .arg(chunk as i64)
            .arg(bins as i32)
            .arg(scale)
            .build()
            .map_err(|e| err(&self.cl, "kernel brush_histogram", e))?;
        self.launch(&k)?;
        let mut host = vec![0u32; items * bins];
        rows.read(&mut host)
            .enq()
            .map_err(|e| err(&self.cl, "histogram read-back", e))?;
        let mut h = vec![0u64; bins];
        for r in host.chunks_exact(bins) {
            for (a, &b) in h.iter_mut().zip(r) {
                *a += b as u64;
            }
        }
        Ok(h)
    }
}
