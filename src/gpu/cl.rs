//! The OpenCL calls that ocl marks `unsafe`, kept here so that `unsafe` lives in one module.

/// Enqueues `kernel` with its configured global size.
///
/// ocl marks launches `unsafe` because a kernel can write anywhere in the buffers it was given;
/// every caller passes buffers sized for the global work size, and the kernels of `opencl/`
/// check their bounds. User kernels (FluoRender's `kernel_main`) get a result buffer of their
/// own, so a stray write cannot reach another channel.
pub fn enqueue_kernel(kernel: &ocl::Kernel) -> ocl::Result<()> {
    // SAFETY: see above — buffers are sized for the launch and owned by the caller.
    unsafe { kernel.enq() }
}

/// Number of OpenCL platforms, asked of the ICD loader directly.
///
/// ocl's `get_platform_ids` sleeps and retries for ten seconds when the loader reports
/// `CL_PLATFORM_NOT_FOUND_KHR` — which is simply the answer on a machine with no OpenCL driver.
/// Asking once here lets the program fall back to Rust at once.
pub fn platform_count() -> Result<u32, i32> {
    let mut n: ocl::core::ffi::cl_uint = 0;
    // SAFETY: querying the count only; both out-pointers are valid or null as the API allows.
    let err = unsafe { ocl::core::ffi::clGetPlatformIDs(0, std::ptr::null_mut(), &mut n) };
    if err == 0 {
        Ok(n)
    } else {
        Err(err)
    }
}
