//! Exact connected-component labelling at 6-, 18- or 26-connectivity.
//!
//! Labels are numbered 1, 2, … in **raster order of each component's first voxel** (x fastest,
//! then y, then z) — the numbering `scipy.ndimage.label` and `cc3d` produce — so every
//! implementation below gives the same array, not merely the same partition; 0 is background.
//!
//! * [`label_rust`] — run-based two-pass union-find. Each row is cut into runs of foreground
//!   (one scan per row, parallel over slices); runs of a row are joined with the runs of the
//!   already-visited neighbour rows (y−1 in the slice; y−1, y, y+1 in the slice below) by a
//!   merge walk in which an x-dilation of 0 or 1 encodes the connectivity. Unions always link
//!   the larger root under the smaller, so a component's root is its first run in raster
//!   order and one increasing pass both flattens the forest and numbers the labels. Slabs of
//!   slices are joined in parallel on disjoint parts of the parent array, then the slab seams
//!   are merged. Work is proportional to runs, not voxels, except for the row scan and the
//!   final fill.
//! * [`label_opencl`] — `opencl/analysis/components.cl`: label equivalence on the label array
//!   itself (each voxel starts as its own index; a link pass hooks the current root of every
//!   voxel under the smallest neighbouring root with `atomic_min`; a compress pass jumps every
//!   pointer to its root), repeated until no link happens. The converged root of a component
//!   is its smallest voxel index, i.e. its first voxel in raster order, and one in-place host
//!   pass renumbers roots to 1, 2, ….
//! * [`label_reference`] — a slow, obvious breadth-first flood fill, for tests.
//!
//! FluoRender's own growth-based generator (not an exact labelling) is in
//! [`growth`](super::growth).

use super::{voxel_count, AnalysisError};
use crate::compute::{Backend, ComputeContext, ComputeError};
use crate::volume::{LabelVolume, Mask, Volume, Voxels};
use rayon::prelude::*;

/// Which neighbours touch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Connectivity {
    /// Faces only.
    Six,
    /// Faces and edges.
    Eighteen,
    /// Faces, edges and corners.
    TwentySix,
}

impl Connectivity {
    /// From the neighbour count 6, 18 or 26.
    pub fn from_neighbours(n: u32) -> Result<Self, AnalysisError> {
        match n {
            6 => Ok(Connectivity::Six),
            18 => Ok(Connectivity::Eighteen),
            26 => Ok(Connectivity::TwentySix),
            _ => Err(AnalysisError::Invalid(format!(
                "connectivity {n}: use 6, 18 or 26"
            ))),
        }
    }

    /// The neighbour count, 6, 18 or 26.
    pub fn neighbours(self) -> u32 {
        match self {
            Connectivity::Six => 6,
            Connectivity::Eighteen => 18,
            Connectivity::TwentySix => 26,
        }
    }

    /// Largest |dx|+|dy|+|dz| of a neighbour: 1, 2 or 3.
    pub fn reach(self) -> u32 {
        match self {
            Connectivity::Six => 1,
            Connectivity::Eighteen => 2,
            Connectivity::TwentySix => 3,
        }
    }
}

/// Which voxels count as foreground: strictly above a threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Threshold {
    /// In the channel's own units (the stored value: 0..255, 0..65535 or the float value).
    Raw(f64),
    /// In FluoRender's normalized intensity (1.0 = the channel's `max_value`).
    Normalized(f64),
}

impl Threshold {
    /// The threshold in stored units for `vol`.
    pub fn raw_for(self, vol: &Volume) -> f64 {
        match self {
            Threshold::Raw(t) => t,
            Threshold::Normalized(t) => t * raw_per_normalized(vol),
        }
    }
}

/// Stored units per normalized unit: 255 for 8-bit, `max_value` for 16-bit and float (the
/// inverse of `texture_value · scalar_scale / raw`).
pub fn raw_per_normalized(vol: &Volume) -> f64 {
    match vol.voxels {
        Voxels::U8(_) => 255.0,
        Voxels::U16(_) => vol.max_value.max(1.0),
        Voxels::F32(_) => {
            if vol.max_value > 0.0 {
                vol.max_value
            } else {
                1.0
            }
        }
    }
}

/// Options of [`components`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComponentOptions {
    /// Foreground: voxels strictly above this (and inside the mask, if one is given).
    pub threshold: Threshold,
    /// Which neighbours touch.
    pub connectivity: Connectivity,
    /// Drop components with fewer voxels.
    pub min_size: Option<u64>,
    /// Drop components with more voxels.
    pub max_size: Option<u64>,
}

impl Default for ComponentOptions {
    fn default() -> Self {
        Self {
            threshold: Threshold::Raw(0.0),
            connectivity: Connectivity::TwentySix,
            min_size: None,
            max_size: None,
        }
    }
}

/// A labelling: the label volume and the voxel count of each label.
#[derive(Clone, Debug, PartialEq)]
pub struct Labeling {
    /// Labels 1..=count in raster order of first voxel, 0 = background.
    pub labels: LabelVolume,
    /// `sizes[l - 1]` = voxels of label `l`.
    pub sizes: Vec<u64>,
}

impl Labeling {
    /// Number of components.
    pub fn count(&self) -> usize {
        self.sizes.len()
    }
}

/// The foreground of `vol` (1 = foreground): stored value strictly above the threshold, and
/// inside `mask` (mask value > 0) when one is given.
pub fn foreground(
    vol: &Volume,
    mask: Option<&Mask>,
    threshold: Threshold,
) -> Result<Vec<u8>, AnalysisError> {
    if let Some(m) = mask {
        super::check_mask(vol, m)?;
    }
    let t = threshold.raw_for(vol);
    let mut fg = vec![0u8; vol.voxel_count()];
    macro_rules! fill {
        ($v:expr) => {
            match mask {
                Some(m) => fg
                    .par_iter_mut()
                    .zip($v.par_iter())
                    .zip(m.data.par_iter())
                    .for_each(|((f, &x), &mv)| *f = u8::from(mv > 0 && (x as f64) > t)),
                None => fg
                    .par_iter_mut()
                    .zip($v.par_iter())
                    .for_each(|(f, &x)| *f = u8::from((x as f64) > t)),
            }
        };
    }
    match &vol.voxels {
        Voxels::U8(v) => fill!(v),
        Voxels::U16(v) => fill!(v),
        Voxels::F32(v) => fill!(v),
    }
    Ok(fg)
}

/// Labels the components of `vol` (inside `mask`, above the threshold) with `backend`, then
/// applies the size filter. `cl` is needed for [`Backend::Opencl`].
pub fn components(
    vol: &Volume,
    mask: Option<&Mask>,
    opts: &ComponentOptions,
    backend: Backend,
    cl: Option<&ComputeContext>,
) -> Result<Labeling, AnalysisError> {
    let fg = foreground(vol, mask, opts.threshold)?;
    let mut l = match backend {
        Backend::Rust => label_rust_filtered(
            &fg,
            vol.dims,
            opts.connectivity,
            opts.min_size,
            opts.max_size,
        )?,
        Backend::Opencl => {
            let cl = cl.ok_or_else(|| {
                AnalysisError::Compute(ComputeError::Device(
                    "no OpenCL device for the opencl backend; install pocl-opencl-icd or use --backend rust"
                        .into(),
                ))
            })?;
            let l = label_opencl(cl, &fg, vol.dims, opts.connectivity)?;
            filter_sizes(l, opts.min_size, opts.max_size)
        }
    };
    l.labels.spacing = vol.spacing;
    Ok(l)
}

fn check_len(fg: &[u8], dims: [u32; 3]) -> Result<usize, AnalysisError> {
    let n = voxel_count(dims);
    if fg.len() != n {
        return Err(AnalysisError::Invalid(format!(
            "foreground has {} voxels for dims {dims:?} (need {n})",
            fg.len()
        )));
    }
    if n >= u32::MAX as usize {
        return Err(AnalysisError::TooLarge(format!("dims {dims:?}")));
    }
    Ok(n)
}

/// A run of foreground voxels `x0..x1` in one row.
#[derive(Clone, Copy, Debug)]
struct Run {
    x0: u32,
    x1: u32,
}

/// The runs of one slice, row by row.
struct SliceRuns {
    runs: Vec<Run>,
    /// `runs[row_start[y]..row_start[y + 1]]` are the runs of row y.
    row_start: Vec<u32>,
}

impl SliceRuns {
    fn row(&self, y: usize) -> (&[Run], u32) {
        let a = self.row_start[y];
        let b = self.row_start[y + 1];
        (&self.runs[a as usize..b as usize], a)
    }
}

/// Index of the first non-zero byte of `row` at or after `x`, or `row.len()`; eight bytes at
/// a time.
#[inline]
fn next_nonzero(row: &[u8], mut x: usize) -> usize {
    let n = row.len();
    while x + 8 <= n {
        let mut w = [0u8; 8];
        w.copy_from_slice(&row[x..x + 8]);
        let w = u64::from_le_bytes(w);
        if w != 0 {
            return x + (w.trailing_zeros() / 8) as usize;
        }
        x += 8;
    }
    while x < n && row[x] == 0 {
        x += 1;
    }
    x
}

/// Index of the first zero byte of `row` at or after `x`, or `row.len()`; eight bytes at a
/// time (the lowest byte flagged by the has-zero-byte trick is always a true zero).
#[inline]
fn next_zero(row: &[u8], mut x: usize) -> usize {
    const LO: u64 = 0x0101_0101_0101_0101;
    const HI: u64 = 0x8080_8080_8080_8080;
    let n = row.len();
    while x + 8 <= n {
        let mut w = [0u8; 8];
        w.copy_from_slice(&row[x..x + 8]);
        let w = u64::from_le_bytes(w);
        let z = w.wrapping_sub(LO) & !w & HI;
        if z != 0 {
            return x + (z.trailing_zeros() / 8) as usize;
        }
        x += 8;
    }
    while x < n && row[x] != 0 {
        x += 1;
    }
    x
}

fn slice_runs(slice: &[u8], nx: usize, ny: usize) -> SliceRuns {
    let mut runs = Vec::new();
    let mut row_start = Vec::with_capacity(ny + 1);
    for y in 0..ny {
        row_start.push(runs.len() as u32);
        let row = &slice[y * nx..(y + 1) * nx];
        let mut x = next_nonzero(row, 0);
        while x < nx {
            let end = next_zero(row, x);
            runs.push(Run {
                x0: x as u32,
                x1: end as u32,
            });
            x = next_nonzero(row, end);
        }
    }
    row_start.push(runs.len() as u32);
    SliceRuns { runs, row_start }
}

/// Union-find over a window `base..base + parent.len()` of the global run ids. Invariant:
/// `parent[x] <= x`, so roots are the smallest ids of their sets.
struct UnionFind<'a> {
    parent: &'a mut [u32],
    base: u32,
}

impl UnionFind<'_> {
    #[inline]
    fn find(&mut self, mut x: u32) -> u32 {
        loop {
            let p = self.parent[(x - self.base) as usize];
            if p == x {
                return x;
            }
            let gp = self.parent[(p - self.base) as usize];
            self.parent[(x - self.base) as usize] = gp;
            x = gp;
        }
    }

    /// Union of `a` with an earlier run `b < a`: while `a` is still its own root it is simply
    /// hooked under `b`'s root (smaller than `a`), saving a find.
    #[inline]
    fn union_earlier(&mut self, a: u32, b: u32) {
        let pa = self.parent[(a - self.base) as usize];
        if pa == a {
            let rb = self.find(b);
            self.parent[(a - self.base) as usize] = rb;
        } else if self.parent[(b - self.base) as usize] != pa {
            // Most neighbours of a run already hang from the root it was hooked under; the
            // check above skips both finds for them.
            self.union(a, b);
        }
    }

    #[inline]
    fn union(&mut self, a: u32, b: u32) {
        let ra = self.find(a);
        let rb = self.find(b);
        if ra < rb {
            self.parent[(rb - self.base) as usize] = ra;
        } else if rb < ra {
            self.parent[(ra - self.base) as usize] = rb;
        }
    }
}

/// Joins every run of `a` with the runs of `b` (an earlier row) it touches, `d` = allowed x
/// offset (0 or 1).
#[inline]
fn connect_rows(uf: &mut UnionFind, a: &[Run], a_id: u32, b: &[Run], b_id: u32, d: u32) {
    let (mut i, mut j) = (0usize, 0usize);
    while i < a.len() && j < b.len() {
        let (ra, rb) = (a[i], b[j]);
        if ra.x0 < rb.x1 + d && rb.x0 < ra.x1 + d {
            uf.union_earlier(a_id + i as u32, b_id + j as u32);
        }
        if ra.x1 < rb.x1 {
            i += 1;
        } else {
            j += 1;
        }
    }
}

/// The already-visited neighbour rows of row (y, z): (dy, dz, x dilation) for `reach`.
fn neighbour_rows(reach: u32) -> Vec<(i32, i32, u32)> {
    [(-1, 0), (0, -1), (-1, -1), (1, -1)]
        .into_iter()
        .filter_map(|(dy, dz): (i32, i32)| {
            let base = dy.unsigned_abs() + dz.unsigned_abs();
            (base <= reach).then(|| (dy, dz, (reach - base).min(1)))
        })
        .collect()
}

/// Joins the rows of slice `z` with their neighbour rows (`dz = -1` only when `with_below`).
#[allow(clippy::too_many_arguments)]
fn join_slice(
    uf: &mut UnionFind,
    slices: &[SliceRuns],
    offsets: &[u32],
    z: usize,
    ny: usize,
    nbrs: &[(i32, i32, u32)],
    same_slice: bool,
    with_below: bool,
) {
    for y in 0..ny {
        let (cur, cur_local) = slices[z].row(y);
        if cur.is_empty() {
            continue;
        }
        let cur_id = offsets[z] + cur_local;
        for &(dy, dz, d) in nbrs {
            if (dz == 0 && !same_slice) || (dz == -1 && !with_below) {
                continue;
            }
            let yy = y as i64 + dy as i64;
            if yy < 0 || yy >= ny as i64 || (z as i64 + dz as i64) < 0 {
                continue;
            }
            let zz = (z as i64 + dz as i64) as usize;
            let (other, other_local) = slices[zz].row(yy as usize);
            if !other.is_empty() {
                connect_rows(uf, cur, cur_id, other, offsets[zz] + other_local, d);
            }
        }
    }
}

/// Exact labelling of `fg` (non-zero = foreground) with the run-based union-find (see the
/// module docs). Labels in raster order of first voxel.
pub fn label_rust(
    fg: &[u8],
    dims: [u32; 3],
    connectivity: Connectivity,
) -> Result<Labeling, AnalysisError> {
    label_rust_filtered(fg, dims, connectivity, None, None)
}

/// [`label_rust`] with the size filter applied before the label volume is written (kept
/// components renumbered 1.. in raster order).
pub fn label_rust_filtered(
    fg: &[u8],
    dims: [u32; 3],
    connectivity: Connectivity,
    min_size: Option<u64>,
    max_size: Option<u64>,
) -> Result<Labeling, AnalysisError> {
    let n = check_len(fg, dims)?;
    let (nx, ny, nz) = (dims[0] as usize, dims[1] as usize, dims[2] as usize);
    if n == 0 {
        return Ok(Labeling {
            labels: LabelVolume {
                dims,
                spacing: [1.0; 3],
                labels: Vec::new(),
            },
            sizes: Vec::new(),
        });
    }
    let plane = nx * ny;
    // 1. Runs of every row, slices in parallel.
    let slices: Vec<SliceRuns> = fg
        .par_chunks(plane)
        .map(|s| slice_runs(s, nx, ny))
        .collect();
    let mut offsets = Vec::with_capacity(nz + 1);
    let mut total: u64 = 0;
    for s in &slices {
        offsets.push(total as u32);
        total += s.runs.len() as u64;
    }
    if total >= u32::MAX as u64 {
        return Err(AnalysisError::TooLarge(format!("{total} runs")));
    }
    offsets.push(total as u32);
    let total = total as usize;
    let mut parent: Vec<u32> = (0..total as u32).collect();
    let nbrs = neighbour_rows(connectivity.reach());

    // 2. Union inside slabs of slices, in parallel on disjoint windows of `parent`.
    let threads = rayon::current_num_threads().max(1);
    let slab_len = nz.div_ceil(threads * 2).max(1);
    let slab_starts: Vec<usize> = (0..nz).step_by(slab_len).collect();
    {
        let mut windows: Vec<(usize, usize, &mut [u32])> = Vec::new();
        let mut rest: &mut [u32] = &mut parent;
        for (k, &z0) in slab_starts.iter().enumerate() {
            let z1 = slab_starts.get(k + 1).copied().unwrap_or(nz);
            let len = (offsets[z1] - offsets[z0]) as usize;
            let (w, r) = rest.split_at_mut(len);
            windows.push((z0, z1, w));
            rest = r;
        }
        windows.into_par_iter().for_each(|(z0, z1, w)| {
            let mut uf = UnionFind {
                parent: w,
                base: offsets[z0],
            };
            for z in z0..z1 {
                join_slice(&mut uf, &slices, &offsets, z, ny, &nbrs, true, z > z0);
            }
        });
    }
    // 3. Seams between slabs.
    {
        let mut uf = UnionFind {
            parent: &mut parent,
            base: 0,
        };
        for &z0 in slab_starts.iter().skip(1) {
            join_slice(&mut uf, &slices, &offsets, z0, ny, &nbrs, false, true);
        }
    }
    // 4. Flatten (parent[r] <= r, so one increasing pass reaches every root) and number the
    //    roots in run order = raster order of first voxel.
    let mut run_label = vec![0u32; total];
    let mut sizes: Vec<u64> = Vec::new();
    let mut r = 0usize;
    for s in &slices {
        for run in &s.runs {
            let p = parent[parent[r] as usize];
            parent[r] = p;
            let l = if p as usize == r {
                sizes.push(0);
                sizes.len() as u32
            } else {
                run_label[p as usize]
            };
            run_label[r] = l;
            sizes[l as usize - 1] += (run.x1 - run.x0) as u64;
            r += 1;
        }
    }
    // 5. Size filter: renumber the kept labels in order.
    let filtering = min_size.is_some() || max_size.is_some();
    let (remap, sizes) = if filtering {
        size_remap(&sizes, min_size, max_size)
    } else {
        (Vec::new(), sizes)
    };
    // 6. Write the label volume, slices in parallel.
    let mut labels = vec![0u32; n];
    labels
        .par_chunks_mut(plane)
        .zip(slices.par_iter())
        .zip(offsets.par_iter())
        .for_each(|((out, s), &off)| {
            for y in 0..ny {
                let (runs, local) = s.row(y);
                for (k, run) in runs.iter().enumerate() {
                    let mut l = run_label[(off + local) as usize + k];
                    if filtering {
                        l = remap[l as usize];
                    }
                    if l != 0 {
                        out[y * nx + run.x0 as usize..y * nx + run.x1 as usize].fill(l);
                    }
                }
            }
        });
    Ok(Labeling {
        labels: LabelVolume {
            dims,
            spacing: [1.0; 3],
            labels,
        },
        sizes,
    })
}

/// `remap[old]` = new label (0 = dropped; index 0 unused) and the kept sizes.
fn size_remap(sizes: &[u64], min_size: Option<u64>, max_size: Option<u64>) -> (Vec<u32>, Vec<u64>) {
    let mut remap = vec![0u32; sizes.len() + 1];
    let mut kept = Vec::new();
    for (i, &s) in sizes.iter().enumerate() {
        if min_size.is_some_and(|m| s < m) || max_size.is_some_and(|m| s > m) {
            continue;
        }
        kept.push(s);
        remap[i + 1] = kept.len() as u32;
    }
    (remap, kept)
}

/// Drops components with fewer than `min_size` or more than `max_size` voxels and renumbers
/// the rest 1.. in their previous order.
pub fn filter_sizes(l: Labeling, min_size: Option<u64>, max_size: Option<u64>) -> Labeling {
    if min_size.is_none() && max_size.is_none() {
        return l;
    }
    let (remap, sizes) = size_remap(&l.sizes, min_size, max_size);
    let mut labels = l.labels;
    labels
        .labels
        .par_iter_mut()
        .for_each(|v| *v = remap.get(*v as usize).copied().unwrap_or(0));
    Labeling { labels, sizes }
}

/// Renumbers any labelling (arbitrary non-zero ids) to 1.. in raster order of first voxel,
/// with sizes.
pub fn renumber_raster(dims: [u32; 3], ids: &[u32]) -> Labeling {
    let mut map = std::collections::HashMap::new();
    let mut sizes: Vec<u64> = Vec::new();
    let labels = ids
        .iter()
        .map(|&id| {
            if id == 0 {
                return 0;
            }
            let l = *map.entry(id).or_insert_with(|| {
                sizes.push(0);
                sizes.len() as u32
            });
            sizes[l as usize - 1] += 1;
            l
        })
        .collect();
    Labeling {
        labels: LabelVolume {
            dims,
            spacing: [1.0; 3],
            labels,
        },
        sizes,
    }
}

/// Offsets (dx, dy, dz) of the neighbours at `connectivity`.
pub fn neighbour_offsets(connectivity: Connectivity) -> Vec<[i32; 3]> {
    let reach = connectivity.reach() as i32;
    let mut v = Vec::new();
    for dz in -1..=1i32 {
        for dy in -1..=1i32 {
            for dx in -1..=1i32 {
                let m = dx.abs() + dy.abs() + dz.abs();
                if m > 0 && m <= reach {
                    v.push([dx, dy, dz]);
                }
            }
        }
    }
    v
}

/// The slow, obvious labelling (breadth-first flood fill from each unlabelled foreground
/// voxel in raster order); the reference the fast paths are tested against.
pub fn label_reference(
    fg: &[u8],
    dims: [u32; 3],
    connectivity: Connectivity,
) -> Result<Labeling, AnalysisError> {
    let n = check_len(fg, dims)?;
    let offs = neighbour_offsets(connectivity);
    let (nx, ny, nz) = (dims[0] as i64, dims[1] as i64, dims[2] as i64);
    let mut labels = vec![0u32; n];
    let mut sizes = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for start in 0..n {
        if fg[start] == 0 || labels[start] != 0 {
            continue;
        }
        sizes.push(0u64);
        let l = sizes.len() as u32;
        labels[start] = l;
        queue.push_back(start);
        while let Some(i) = queue.pop_front() {
            sizes[l as usize - 1] += 1;
            let (x, y, z) = (i as i64 % nx, (i as i64 / nx) % ny, i as i64 / (nx * ny));
            for o in &offs {
                let (xx, yy, zz) = (x + o[0] as i64, y + o[1] as i64, z + o[2] as i64);
                if xx < 0 || yy < 0 || zz < 0 || xx >= nx || yy >= ny || zz >= nz {
                    continue;
                }
                let j = ((zz * ny + yy) * nx + xx) as usize;
                if fg[j] != 0 && labels[j] == 0 {
                    labels[j] = l;
                    queue.push_back(j);
                }
            }
        }
    }
    Ok(Labeling {
        labels: LabelVolume {
            dims,
            spacing: [1.0; 3],
            labels,
        },
        sizes,
    })
}

/// Background marker of the OpenCL label array.
const CL_BACKGROUND: u32 = u32::MAX;

/// Exact labelling on the OpenCL device (`opencl/analysis/components.cl`, see the module
/// docs); the same labels as [`label_rust`].
pub fn label_opencl(
    cl: &ComputeContext,
    fg: &[u8],
    dims: [u32; 3],
    connectivity: Connectivity,
) -> Result<Labeling, AnalysisError> {
    let n = check_len(fg, dims)?;
    if n == 0 {
        return label_rust(fg, dims, connectivity);
    }
    let mut raw = label_opencl_roots(cl, fg, dims, connectivity)?;
    // Roots are the smallest index of their component; one increasing pass renumbers in
    // place: a root's entry becomes its label before any later voxel reads it.
    let mut sizes: Vec<u64> = Vec::new();
    for i in 0..n {
        let r = raw[i];
        if r == CL_BACKGROUND {
            raw[i] = 0;
        } else if r as usize == i {
            sizes.push(1);
            raw[i] = sizes.len() as u32;
        } else if (r as usize) < i {
            let l = raw[r as usize];
            raw[i] = l;
            sizes[l as usize - 1] += 1;
        } else {
            return Err(AnalysisError::Compute(cl.call_error(
                "components labelling",
                format!("voxel {i} points at a later root {r}; the kernels did not converge"),
            )));
        }
    }
    Ok(Labeling {
        labels: LabelVolume {
            dims,
            spacing: [1.0; 3],
            labels: raw,
        },
        sizes,
    })
}

/// Runs the kernels; returns per voxel the index of its component's first voxel, or
/// [`CL_BACKGROUND`].
fn label_opencl_roots(
    cl: &ComputeContext,
    fg: &[u8],
    dims: [u32; 3],
    connectivity: Connectivity,
) -> Result<Vec<u32>, AnalysisError> {
    let n = fg.len();
    let program = cl.program("analysis/components.cl", "")?;
    let e = |what: &'static str| move |err: ocl::Error| cl.call_error(what, err);
    let fg_buf = ocl::Buffer::<u8>::builder()
        .queue(cl.queue.clone())
        .len(n)
        .copy_host_slice(fg)
        .flags(ocl::flags::MEM_READ_ONLY)
        .build()
        .map_err(e("foreground buffer"))?;
    let label_buf = ocl::Buffer::<u32>::builder()
        .queue(cl.queue.clone())
        .len(n)
        .build()
        .map_err(e("label buffer"))?;
    let changed = ocl::Buffer::<u32>::builder()
        .queue(cl.queue.clone())
        .len(1)
        .fill_val(0u32)
        .build()
        .map_err(e("flag buffer"))?;
    let gws = [dims[0] as usize, dims[1] as usize, dims[2] as usize];
    let init = ocl::Kernel::builder()
        .program(&program)
        .name("cc_init")
        .queue(cl.queue.clone())
        .global_work_size(n)
        .arg(&fg_buf)
        .arg(&label_buf)
        .arg(n as u32)
        .build()
        .map_err(e("kernel cc_init"))?;
    let link = ocl::Kernel::builder()
        .program(&program)
        .name("cc_link")
        .queue(cl.queue.clone())
        .global_work_size(gws)
        .arg(&fg_buf)
        .arg(&label_buf)
        .arg(dims[0])
        .arg(dims[1])
        .arg(dims[2])
        .arg(connectivity.reach() as i32)
        .arg(&changed)
        .build()
        .map_err(e("kernel cc_link"))?;
    let compress = ocl::Kernel::builder()
        .program(&program)
        .name("cc_compress")
        .queue(cl.queue.clone())
        .global_work_size(n)
        .arg(&label_buf)
        .arg(n as u32)
        .build()
        .map_err(e("kernel cc_compress"))?;
    crate::gpu::cl::enqueue_kernel(&init).map_err(e("cc_init launch"))?;
    // A round that links anything removes at least one root, so n + 1 rounds always suffice
    // (in practice a handful: hooking under the smallest neighbour plus pointer jumping
    // shrinks the roots geometrically); the bound only guards against a broken device.
    let max_rounds = n + 1;
    let mut flag = [0u32; 1];
    for _ in 0..max_rounds {
        changed.write(&[0u32][..]).enq().map_err(e("flag reset"))?;
        crate::gpu::cl::enqueue_kernel(&link).map_err(e("cc_link launch"))?;
        crate::gpu::cl::enqueue_kernel(&compress).map_err(e("cc_compress launch"))?;
        changed.read(&mut flag[..]).enq().map_err(e("flag read"))?;
        if flag[0] == 0 {
            let mut out = vec![0u32; n];
            label_buf.read(&mut out).enq().map_err(e("label read"))?;
            return Ok(out);
        }
    }
    Err(AnalysisError::Compute(cl.call_error(
        "components labelling",
        format!("no convergence after {max_rounds} rounds"),
    )))
}
