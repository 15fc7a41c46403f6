//! Rendering on top of [`crate::gpu`].
//!
//! So far: [`preview`], a maximum-intensity preview of many channels drawn as axis-aligned
//! slices of each channel's own bounding box. It proves the whole GL path (3-D textures,
//! RGBA32F targets, programs, blending, read-back) on every backend. FluoRender's
//! view-aligned, bricked, streamed slice renderer with its transfer function and intermixing
//! modes is built on the same objects.

pub mod image_out;
pub mod preview;
pub mod slicing;
