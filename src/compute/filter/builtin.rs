//! The built-in filters: FluoRender's shipped `CL_code/*.cl` operations, each with an OpenCL
//! kernel in `opencl/filters/` and a Rust implementation in [`super::rust`].
//!
//! All of them compute on the stored sample values (`RAW(v) = rint(v · VSCL)` for integer
//! channels), clamp to edge at the volume border, and store `clamp(r, 0, VSCL)` truncated to
//! `DWL`. Differences from FluoRender, chosen deliberately:
//!
//! * working on the integer sample values makes box/min/max/median/laplacian/sobel exact;
//!   FluoRender sums normalized floats, whose rounding can land one LSB below an exact integer
//!   result (e.g. the mean of 27 equal voxels);
//! * median takes the 14th of 27 sorted values (the median); `median.cl` took the 13th;
//! * background removal clamps at the border (FluoRender's MIRRORED_REPEAT with unnormalized
//!   coordinates is undefined in OpenCL) and sums its window exactly, in integers.

use crate::compute::Backend;

/// One built-in filter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BuiltinFilter {
    /// 3×3×3 mean (`box.cl`).
    Box,
    /// 7×7×7 Gaussian with FluoRender's separable weights (`gauss_3d.cl`).
    Gauss,
    /// 3×3×3 median (`median.cl`).
    Median,
    /// 3×3×3 minimum, grayscale erosion (`min.cl`, `erosion_3d.cl`).
    Min,
    /// 3×3×3 maximum, grayscale dilation (`max.cl`).
    Max,
    /// 3-D Sobel gradient magnitude (`sobel.cl`).
    Sobel,
    /// 3×3×3 Laplacian, centre −26, others 1 (`laplacian.cl`).
    Laplacian,
    /// Morphological gradient `max(3×3×3) − v` (`morph_grad.cl`).
    MorphGradient,
    /// `VSCL` where `v ≥ 0.3`, else 0 (`binarization.cl`).
    Binarize,
    /// 3×3×3 sharpen, centre 2, others −1/26 (`sharpening.cl`).
    Sharpen,
    /// Background removal by local mean and σ over 40×40×10 (`remove_backg_3d.cl`).
    Background,
}

/// FluoRender's `gauss_3d.cl` weights (they sum to 1).
pub const GAUSS_WEIGHTS: [f32; 7] = [0.0030, 0.0133, 0.0219, 0.9236, 0.0219, 0.0133, 0.0030];
/// `binarization.cl`'s threshold on the normalized value.
pub const BINARIZE_THRESHOLD: f32 = 0.3;
/// Background window offsets per axis, inclusive (`KX 40`, `KY 40`, `KZ 10` from −K/2).
pub const BACKGROUND_WINDOW: [(isize, isize); 3] = [(-20, 19), (-20, 19), (-5, 4)];
/// Voxels in the background window.
pub const BACKGROUND_N: u64 = 16000;
/// Background: σ below this (normalized) means flat, and the voxel is cleared.
pub const BACKGROUND_VTH: f32 = 0.0001;
/// Background: keep voxels at least this many σ above the mean.
pub const BACKGROUND_GTH: f32 = 2.0;
/// Background: subtract the mean from voxels more than this many σ above it.
pub const BACKGROUND_GTH2: f32 = 4.0;

impl BuiltinFilter {
    /// Every built-in, in the order of the benchmark chart.
    pub const ALL: [BuiltinFilter; 11] = [
        BuiltinFilter::Box,
        BuiltinFilter::Gauss,
        BuiltinFilter::Median,
        BuiltinFilter::Min,
        BuiltinFilter::Max,
        BuiltinFilter::Sobel,
        BuiltinFilter::Laplacian,
        BuiltinFilter::MorphGradient,
        BuiltinFilter::Binarize,
        BuiltinFilter::Sharpen,
        BuiltinFilter::Background,
    ];

    /// The name used on the command line (`--builtin NAME`).
    pub fn name(self) -> &'static str {
        match self {
            BuiltinFilter::Box => "box",
            BuiltinFilter::Gauss => "gauss",
            BuiltinFilter::Median => "median",
            BuiltinFilter::Min => "min",
            BuiltinFilter::Max => "max",
            BuiltinFilter::Sobel => "sobel",
            BuiltinFilter::Laplacian => "laplacian",
            BuiltinFilter::MorphGradient => "morph-gradient",
            BuiltinFilter::Binarize => "binarize",
            BuiltinFilter::Sharpen => "sharpen",
            BuiltinFilter::Background => "background",
        }
    }

    /// Its kernel file under `opencl/`.
    pub fn file(self) -> &'static str {
        match self {
            BuiltinFilter::Box => "filters/box.cl",
            BuiltinFilter::Gauss => "filters/gauss.cl",
            BuiltinFilter::Median => "filters/median.cl",
            BuiltinFilter::Min => "filters/min.cl",
            BuiltinFilter::Max => "filters/max.cl",
            BuiltinFilter::Sobel => "filters/sobel.cl",
            BuiltinFilter::Laplacian => "filters/laplacian.cl",
            BuiltinFilter::MorphGradient => "filters/morph_gradient.cl",
            BuiltinFilter::Binarize => "filters/binarize.cl",
            BuiltinFilter::Sharpen => "filters/sharpen.cl",
            BuiltinFilter::Background => "filters/background.cl",
        }
    }

    /// Whether the file is a FluoRender `kernel_main` kernel (run by the user-kernel runner);
    /// background runs its own three kernels.
    pub fn is_kernel_main(self) -> bool {
        self != BuiltinFilter::Background
    }

    /// How far (voxels per axis) the filter reads from the voxel it writes: the halo each
    /// brick image gets so bricked results have no seams.
    pub fn reach(self) -> [u32; 3] {
        match self {
            BuiltinFilter::Gauss => [3; 3],
            BuiltinFilter::Binarize => [0; 3],
            BuiltinFilter::Background => [20, 20, 5],
            _ => [1; 3],
        }
    }

    /// The backend used when none is asked for, chosen by the filter benchmark
    /// ([`super::bench`], `cargo run --release --example bench_filters`) on 256³ on this
    /// project's CI-class machine (2 cores shared, PoCL 3.1 "pthread" CPU device; ms per call,
    /// best of 2; max error vs the Rust reference 0 LSB for OpenCL on every filter):
    ///
    /// | filter | u8 OpenCL | u8 Rust | u8 scipy | u16 OpenCL | u16 Rust | u16 scipy |
    /// |---|---|---|---|---|---|---|
    /// | box | 2927 | 231 | 551 | 2086 | 251 | 534 |
    /// | gauss | 38028 | 501 | 407 | 31645 | 211 | 455 |
    /// | median | 9383 | 2611 | 4419 | 12757 | 2743 | 5145 |
    /// | min | 7713 | 236 | 415 | 7677 | 344 | 465 |
    /// | max | 9402 | 257 | 497 | 7541 | 334 | 499 |
    /// | sobel | 8575 | 1327 | 1442 | 5336 | 868 | 1826 |
    /// | laplacian | 4690 | 447 | 390 | 4723 | 356 | 532 |
    /// | morph-gradient | 3517 | 277 | 526 | 5978 | 372 | 629 |
    /// | binarize | 287 | 125 | 50 | 421 | 139 | 61 |
    /// | sharpen | 6774 | 382 | 429 | 6102 | 449 | 577 |
    /// | background | 5992 | 909 | 1200 | 7748 | 1656 | 1492 |
    ///
    /// Rust is 2× (binarize) to 150× (gauss: 343 image reads per voxel in the kernel_main form
    /// against three 7-tap passes) faster on a CPU device, so Rust is the default for every
    /// filter. TODO(filters): no GPU was available to measure; rerun the benchmark on one and
    /// make the choice depend on the device type if OpenCL wins there.
    pub fn default_backend(self) -> Backend {
        match self {
            // Every filter: Rust measured faster, see the table.
            BuiltinFilter::Box
            | BuiltinFilter::Gauss
            | BuiltinFilter::Median
            | BuiltinFilter::Min
            | BuiltinFilter::Max
            | BuiltinFilter::Sobel
            | BuiltinFilter::Laplacian
            | BuiltinFilter::MorphGradient
            | BuiltinFilter::Binarize
            | BuiltinFilter::Sharpen
            | BuiltinFilter::Background => Backend::Rust,
        }
    }

    /// Parses a `--builtin` name (also accepts `_` for `-`).
    pub fn from_name(name: &str) -> Option<BuiltinFilter> {
        let n = name.trim().to_ascii_lowercase().replace('_', "-");
        Self::ALL.into_iter().find(|f| f.name() == n)
    }
}

impl std::fmt::Display for BuiltinFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
