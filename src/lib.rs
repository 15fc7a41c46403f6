//! # fluorender-rs
//!
//! A Rust rewrite of FluoRender (Wan et al. 2017, BMC Bioinformatics 18:280; FluoRender 2.34):
//! many-channel fluorescence volume rendering with GLSL slice-based rendering, channel
//! intermixing, and freehand segmentation, with OpenCL for compute.
//!
//! ## Layers
//!
//! | module | role | knows GL/CL? |
//! |---|---|---|
//! | [`volume`] | channels, voxels, boxes, bricks, the demo atlas | no |
//! | [`scene`] | channels with render settings, groups, camera, view | no |
//! | [`io`] | TIFF / NRRD / `.msk` / `.lbl` readers and writers, lazy datasets | no |
//! | [`project`] | FluoRender `.vrp` projects (INI and XML) ⇄ scene, legacy mapping | no |
//! | [`assets`] | shader/kernel sources, embedded or from disk | no |
//! | [`gpu`] | GL contexts (OSMesa, EGL, window), owned GL objects, programs; the only `unsafe` | GL |
//! | [`compute`] | OpenCL devices, contexts, kernel cache, GL⇄CL bridge; filters (user `kernel_main` kernels, built-ins in OpenCL and Rust) | CL |
//! | [`render`] | renderers over `gpu` | GL |
//! | [`segment`] | brush strokes → 3-D mask (init, occlusion, diffusion), undo, extract | CL |
//! | [`analysis`] | connected components, statistics, rulers, channel arithmetic, colocalisation | CL (optional) |
//! | [`app`] | the application state and the commands that change it (scripts and panels alike) | both (through `render`, `compute`) |
//! | [`ui`] | imgui panels: read the state, emit commands | no |
//! | [`desktop`] | the window loop: panels, commands, jobs, progressive drawing | both |
//! | [`doctor`] | what the machine offers and which paths are used | both |
//! | [`cli`], [`batch`] | command line and headless commands | both |
//!
//! Dependencies point one way, down this table's layers: model modules never import `gpu` or
//! `compute`; `app` imports neither `ui`, `desktop` nor `batch`; `ui` imports `app`;
//! `desktop` imports both; `batch` dispatches to everything. There are no import cycles
//! between top-level modules.

pub mod analysis;
pub mod app;
pub mod assets;
pub mod batch;
pub mod bench;
pub mod chart;
pub mod cli;
pub mod compute;
pub mod desktop;
pub mod doctor;
pub mod gpu;
pub mod io;
pub mod project;
pub mod render;
pub mod scene;
pub mod segment;
pub mod ui;
pub mod volume;
