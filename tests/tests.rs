//! The integration tests: one binary, modules under `tests/it/`.
//!
//! GL tests run on OSMesa and EGL (Mesa llvmpipe on CI); CL tests on the first OpenCL device
//! (PoCL on CI); window tests under Xvfb. Where a backend is missing the test says so and
//! skips — except under `CI=true`, where a missing backend is a failure, so CI cannot go green
//! by skipping.
#![allow(clippy::unwrap_used)]

#[path = "it/support.rs"]
mod support;

#[path = "it/analysis.rs"]
mod analysis;
#[path = "it/analysis_cli.rs"]
mod analysis_cli;
#[path = "it/app_analysis.rs"]
mod app_analysis;
#[path = "it/bench.rs"]
mod bench;
#[path = "it/bridge.rs"]
mod bridge;
#[path = "it/cli.rs"]
mod cli;
#[path = "it/desktop.rs"]
mod desktop;
#[path = "it/filter_cli.rs"]
mod filter_cli;
#[path = "it/filters.rs"]
mod filters;
#[path = "it/golden.rs"]
mod golden;
#[path = "it/io_bad.rs"]
mod io_bad;
#[path = "it/io_cli.rs"]
mod io_cli;
#[path = "it/io_lazy.rs"]
mod io_lazy;
#[path = "it/io_nrrd.rs"]
mod io_nrrd;
#[path = "it/io_real.rs"]
mod io_real;
#[path = "it/io_roundtrip.rs"]
mod io_roundtrip;
#[path = "it/io_tiff.rs"]
mod io_tiff;
#[path = "it/kernels.rs"]
mod kernels;
#[path = "it/output_paths.rs"]
mod output_paths;
#[path = "it/project.rs"]
mod project;
#[path = "it/render_target.rs"]
mod render_target;
#[path = "it/renderer.rs"]
mod renderer;
#[path = "it/script.rs"]
mod script;
#[path = "it/segment.rs"]
mod segment;
#[path = "it/shaders.rs"]
mod shaders;
#[path = "it/tools.rs"]
mod tools;
#[path = "it/window.rs"]
mod window;
