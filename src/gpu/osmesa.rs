//! OSMesa (Mesa's off-screen software GL), loaded at run time with `libloading`.
//!
//! No `-dev` package is needed: `libOSMesa.so.8` (Debian `libosmesa6`) is opened with
//! `dlopen` and a 3.3 core-profile context is requested with `OSMesaCreateContextAttribs`.
//! The context renders into a small host buffer we own; all real rendering goes to FBOs.

use super::GpuError;
use std::ffi::{c_void, CStr, CString};

const OSMESA_FORMAT: i32 = 0x22;
const OSMESA_RGBA: i32 = 0x1908;
const OSMESA_DEPTH_BITS: i32 = 0x30;
const OSMESA_STENCIL_BITS: i32 = 0x31;
const OSMESA_ACCUM_BITS: i32 = 0x32;
const OSMESA_PROFILE: i32 = 0x33;
const OSMESA_CORE_PROFILE: i32 = 0x34;
const OSMESA_CONTEXT_MAJOR_VERSION: i32 = 0x36;
const OSMESA_CONTEXT_MINOR_VERSION: i32 = 0x37;

type CreateContextAttribs = unsafe extern "C" fn(*const i32, *mut c_void) -> *mut c_void;
type MakeCurrent = unsafe extern "C" fn(*mut c_void, *mut c_void, u32, i32, i32) -> u8;
type GetProcAddress = unsafe extern "C" fn(*const std::os::raw::c_char) -> *const c_void;
type DestroyContext = unsafe extern "C" fn(*mut c_void);

/// Library names tried, in order.
pub const LIBRARY_NAMES: &[&str] = &["libOSMesa.so.8", "libOSMesa.so", "libOSMesa.so.6"];

/// Side length of the default framebuffer we hand to OSMesa (never read; we render to FBOs).
const BACKING_SIZE: i32 = 16;

/// A current OSMesa context and the library it came from.
pub struct OsMesaContext {
    ctx: *mut c_void,
    destroy: DestroyContext,
    get_proc: GetProcAddress,
    // Kept alive for the context's lifetime: OSMesa renders its default framebuffer into it.
    _backing: Vec<u8>,
    // Dropped last: the function pointers above point into it.
    _lib: libloading::Library,
}

impl OsMesaContext {
    /// Loads OSMesa and makes a new 3.3 core context current on this thread.
    pub fn new() -> Result<Self, GpuError> {
        let mut errors = Vec::new();
        let lib = LIBRARY_NAMES
            .iter()
            .find_map(|name| {
                // SAFETY: loading a system library whose initialisers are Mesa's own.
                match unsafe { libloading::Library::new(name) } {
                    Ok(l) => Some(l),
                    Err(e) => {
                        errors.push(format!("{name}: {e}"));
                        None
                    }
                }
            })
            .ok_or_else(|| GpuError::Backend {
                backend: "osmesa",
                reason: format!(
                    "cannot load OSMesa ({}); install Debian's libosmesa6 (ci/setup does)",
                    errors.join("; ")
                ),
            })?;
        let sym_err = |name: &str, e: libloading::Error| GpuError::Backend {
            backend: "osmesa",
            reason: format!("{name} missing from libOSMesa: {e}; Mesa too old for a core context?"),
        };
        // SAFETY: the symbol types match Mesa's osmesa.h declarations.
        let (create, make_current, get_proc, destroy) = unsafe {
            let create: CreateContextAttribs = *lib
                .get::<CreateContextAttribs>(b"OSMesaCreateContextAttribs\0")
                .map_err(|e| sym_err("OSMesaCreateContextAttribs", e))?;
            let make_current: MakeCurrent = *lib
                .get::<MakeCurrent>(b"OSMesaMakeCurrent\0")
                .map_err(|e| sym_err("OSMesaMakeCurrent", e))?;
            let get_proc: GetProcAddress = *lib
                .get::<GetProcAddress>(b"OSMesaGetProcAddress\0")
                .map_err(|e| sym_err("OSMesaGetProcAddress", e))?;
            let destroy: DestroyContext = *lib
                .get::<DestroyContext>(b"OSMesaDestroyContext\0")
                .map_err(|e| sym_err("OSMesaDestroyContext", e))?;
            (create, make_current, get_proc, destroy)
        };
        let attribs = [
            OSMESA_FORMAT,
            OSMESA_RGBA,
            OSMESA_DEPTH_BITS,
            24,
            OSMESA_STENCIL_BITS,
            8,
            OSMESA_ACCUM_BITS,
            0,
            OSMESA_PROFILE,
            OSMESA_CORE_PROFILE,
            OSMESA_CONTEXT_MAJOR_VERSION,
            3,
            OSMESA_CONTEXT_MINOR_VERSION,
            3,
            0,
        ];
        // SAFETY: attribs is 0-terminated; no share list.
        let ctx = unsafe { create(attribs.as_ptr(), std::ptr::null_mut()) };
        if ctx.is_null() {
            return Err(GpuError::Backend {
                backend: "osmesa",
                reason:
                    "OSMesaCreateContextAttribs refused a 3.3 core context; Mesa ≥ 17 is needed"
                        .into(),
            });
        }
        let mut backing = vec![0u8; (BACKING_SIZE * BACKING_SIZE * 4) as usize];
        // SAFETY: ctx is valid; backing is RGBA u8 of BACKING_SIZE² pixels and outlives ctx.
        let ok = unsafe {
            make_current(
                ctx,
                backing.as_mut_ptr().cast(),
                glow::UNSIGNED_BYTE,
                BACKING_SIZE,
                BACKING_SIZE,
            )
        };
        if ok == 0 {
            // SAFETY: ctx was created above and is not current.
            unsafe { destroy(ctx) };
            return Err(GpuError::Backend {
                backend: "osmesa",
                reason: "OSMesaMakeCurrent failed".into(),
            });
        }
        Ok(Self {
            ctx,
            destroy,
            get_proc,
            _backing: backing,
            _lib: lib,
        })
    }

    /// GL entry point lookup for glow.
    pub fn get_proc_address(&self, name: &CStr) -> *const c_void {
        // SAFETY: name is NUL-terminated; OSMesa returns null for unknown names.
        unsafe { (self.get_proc)(name.as_ptr()) }
    }

    /// A glow context over this OSMesa context.
    pub fn glow(&self) -> glow::Context {
        // SAFETY: the context is current on this thread (made so in `new`).
        unsafe {
            glow::Context::from_loader_function_cstr(|name| {
                let owned = CString::from(name);
                self.get_proc_address(&owned)
            })
        }
    }
}

impl Drop for OsMesaContext {
    fn drop(&mut self) {
        // SAFETY: ctx was created by this library, which is still loaded.
        unsafe { (self.destroy)(self.ctx) };
    }
}
