//! Rendering on top of [`crate::gpu`].
//!
//! * [`volume_renderer`] — FluoRender's many-channel slice renderer: bricks, view-aligned
//!   slices, the transfer function, DVR and MIP, mix modes and groups, RGBA32F compositing,
//!   tone mapping, time-budgeted streaming.
//! * [`slicing`] — the pure geometry of slices (no GL), [`transfer`] — the shader's uniforms and
//!   its per-sample colour in Rust, [`pool`] — brick textures under a memory budget,
//!   [`denoise`] — noise reduction (denoise-size blend buffer, Lanczos/bicubic resampling),
//!   [`reference`](mod@reference) — the CPU reference renderer the tests compare with, [`image_out`] — 8-bit
//!   output.

pub mod denoise;
pub mod image_out;
pub mod pool;
pub mod reference;
pub mod slicing;
pub mod transfer;
pub mod volume_renderer;
