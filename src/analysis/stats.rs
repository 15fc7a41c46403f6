//! The per-component statistics table (FluoRender's `CompAnalyzer::Analyze` and
//! `OutputCompListStream`, reference §5.1), plus each component's bounding box.
//!
//! | column | meaning |
//! |---|---|
//! | `ID` | label (1.. in raster order of first voxel) |
//! | `PosX PosY PosZ` | centroid in voxel indices × spacing (physical units) |
//! | `SumN` | voxels |
//! | `SumI` | Σ normalized intensity (stored value · `scalar_scale` / type range; 1.0 = `max_value`) |
//! | `PhysN` | `SumN · sx · sy · sz` |
//! | `PhysI` | `SumI · sx · sy · sz` |
//! | `SurfN SurfI` | voxels on the volume border or with a 6-neighbour of another label; their Σ intensity |
//! | `Mean Sigma Min Max` | of the normalized intensity × `max_value`, i.e. in the channel's own units |
//! | `Dist` | distance from the centroid to the probe point (physical units; 0 without one) |
//! | `PcaL` | length along the first principal axis of the voxel positions, `√(12 λ₁)` (physical; exact for a uniform rod) |
//! | `MinX MinY MinZ MaxX MaxY MaxZ` | bounding box in voxel indices, inclusive |

use super::AnalysisError;
use crate::volume::{LabelVolume, Volume};
use rayon::prelude::*;
use std::io::Write as _;
use std::path::Path;

/// Column names, in order.
pub const COLUMNS: [&str; 22] = [
    "ID", "PosX", "PosY", "PosZ", "SumN", "SumI", "PhysN", "PhysI", "SurfN", "SurfI", "Mean",
    "Sigma", "Min", "Max", "Dist", "PcaL", "MinX", "MinY", "MinZ", "MaxX", "MaxY", "MaxZ",
];

/// One row of the table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ComponentStats {
    /// Label.
    pub id: u32,
    /// Centroid × spacing.
    pub pos: [f64; 3],
    /// Voxel count.
    pub sum_n: u64,
    /// Σ normalized intensity.
    pub sum_i: f64,
    /// Physical volume.
    pub phys_n: f64,
    /// Physical intensity sum.
    pub phys_i: f64,
    /// Surface voxels.
    pub surf_n: u64,
    /// Σ normalized intensity of the surface voxels.
    pub surf_i: f64,
    /// Mean intensity in channel units.
    pub mean: f64,
    /// Standard deviation (population) in channel units.
    pub sigma: f64,
    /// Minimum in channel units.
    pub min: f64,
    /// Maximum in channel units.
    pub max: f64,
    /// Distance to the probe point.
    pub dist: f64,
    /// Length along the first principal axis.
    pub pca_l: f64,
    /// Bounding box minimum (voxel indices).
    pub bbox_min: [u32; 3],
    /// Bounding box maximum (voxel indices, inclusive).
    pub bbox_max: [u32; 3],
}

/// Per-label sums. Integer samples and voxel positions are summed as integers, so the table
/// is exact and the same whatever order the threads add them in (a float sum is not: a
/// constant component could show σ = 0 in one run and 5e-6 in the next). Float samples are
/// summed in f64 and may differ in the last bits between runs.
#[derive(Clone)]
struct Acc {
    n: u64,
    /// Integer samples: Σ raw, Σ raw².
    isum: u128,
    isum2: u128,
    /// Float samples: Σ v, Σ v² (normalized).
    fsum: f64,
    fsum2: f64,
    min: f64,
    max: f64,
    s: [u64; 3],
    ss: [u128; 6],
    surf_n: u64,
    surf_isum: u128,
    surf_fsum: f64,
    lo: [u32; 3],
    hi: [u32; 3],
}

impl Default for Acc {
    fn default() -> Self {
        Self {
            n: 0,
            isum: 0,
            isum2: 0,
            fsum: 0.0,
            fsum2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            s: [0; 3],
            ss: [0; 6],
            surf_n: 0,
            surf_isum: 0,
            surf_fsum: 0.0,
            lo: [u32::MAX; 3],
            hi: [0; 3],
        }
    }
}

impl Acc {
    fn merge(&mut self, o: &Acc) {
        self.n += o.n;
        self.isum += o.isum;
        self.isum2 += o.isum2;
        self.fsum += o.fsum;
        self.fsum2 += o.fsum2;
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
        for a in 0..3 {
            self.s[a] += o.s[a];
            self.lo[a] = self.lo[a].min(o.lo[a]);
            self.hi[a] = self.hi[a].max(o.hi[a]);
        }
        for a in 0..6 {
            self.ss[a] += o.ss[a];
        }
        self.surf_n += o.surf_n;
        self.surf_isum += o.surf_isum;
        self.surf_fsum += o.surf_fsum;
    }
}

/// The raw integer sample at `i` (`None` for float volumes).
fn raw_integer(vol: &Volume, i: usize) -> Option<u64> {
    match &vol.voxels {
        crate::volume::Voxels::U8(v) => Some(v[i] as u64),
        crate::volume::Voxels::U16(v) => Some(v[i] as u64),
        crate::volume::Voxels::F32(_) => None,
    }
}

/// Normalized intensity per raw integer unit (`normalized = raw · k`).
fn per_raw_unit(vol: &Volume) -> f64 {
    match vol.voxels.sample_type() {
        crate::volume::SampleType::U8 => 1.0 / 255.0,
        crate::volume::SampleType::U16 => 1.0 / vol.max_value.max(1.0),
        crate::volume::SampleType::F32 => 1.0,
    }
}

/// Largest eigenvalue of the symmetric 3×3 matrix `[xx yy zz xy xz yz]`.
pub fn largest_eigenvalue(m: [f64; 6]) -> f64 {
    let [a, d, f, b, c, e] = m; // [[a b c] [b d e] [c e f]]
    let p1 = b * b + c * c + e * e;
    if p1 < 1e-300 {
        return a.max(d).max(f);
    }
    let q = (a + d + f) / 3.0;
    let p2 = (a - q).powi(2) + (d - q).powi(2) + (f - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let (ba, bd, bf) = ((a - q) / p, (d - q) / p, (f - q) / p);
    let (bb, bc, be) = (b / p, c / p, e / p);
    let det = ba * (bd * bf - be * be) - bb * (bb * bf - be * bc) + bc * (bb * be - bd * bc);
    let r = (det / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    q + 2.0 * p * phi.cos()
}

/// Options of [`analyze`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StatsOptions {
    /// Probe point (physical units) for `Dist`.
    pub probe: Option<[f64; 3]>,
}

/// The statistics of every label of `labels` over the intensities of `vol` (same dims).
pub fn analyze(
    vol: &Volume,
    labels: &LabelVolume,
    count: usize,
    opts: &StatsOptions,
) -> Result<Vec<ComponentStats>, AnalysisError> {
    if vol.dims != labels.dims {
        return Err(AnalysisError::DimsMismatch {
            what: format!("labels of {:?}", vol.name),
            a: vol.dims,
            b: labels.dims,
        });
    }
    let [nx, ny, nz] = vol.dims.map(|d| d as usize);
    let plane = nx * ny;
    let lab = &labels.labels;
    if let Some(&bad) = lab.iter().find(|&&l| l as usize > count) {
        return Err(AnalysisError::Invalid(format!(
            "label {bad} is above the component count {count}"
        )));
    }
    let acc: Vec<Acc> = (0..nz)
        .into_par_iter()
        .fold(
            || vec![Acc::default(); count + 1],
            |mut acc, z| {
                for y in 0..ny {
                    for x in 0..nx {
                        let i = z * plane + y * nx + x;
                        let l = lab[i];
                        if l == 0 {
                            continue;
                        }
                        let v = vol.normalized(i);
                        let raw = raw_integer(vol, i);
                        let a = &mut acc[l as usize];
                        a.n += 1;
                        match raw {
                            Some(r) => {
                                a.isum += r as u128;
                                a.isum2 += (r as u128) * (r as u128);
                            }
                            None => {
                                a.fsum += v;
                                a.fsum2 += v * v;
                            }
                        }
                        a.min = a.min.min(v);
                        a.max = a.max.max(v);
                        let p = [x as u64, y as u64, z as u64];
                        for (s, v) in a.s.iter_mut().zip(p) {
                            *s += v;
                        }
                        let q = p.map(u128::from);
                        a.ss[0] += q[0] * q[0];
                        a.ss[1] += q[1] * q[1];
                        a.ss[2] += q[2] * q[2];
                        a.ss[3] += q[0] * q[1];
                        a.ss[4] += q[0] * q[2];
                        a.ss[5] += q[1] * q[2];
                        let c = [x as u32, y as u32, z as u32];
                        for (k, &ck) in c.iter().enumerate() {
                            a.lo[k] = a.lo[k].min(ck);
                            a.hi[k] = a.hi[k].max(ck);
                        }
                        let border =
                            x == 0 || y == 0 || z == 0 || x + 1 == nx || y + 1 == ny || z + 1 == nz;
                        let surface = border
                            || lab[i - 1] != l
                            || lab[i + 1] != l
                            || lab[i - nx] != l
                            || lab[i + nx] != l
                            || lab[i - plane] != l
                            || lab[i + plane] != l;
                        if surface {
                            a.surf_n += 1;
                            match raw {
                                Some(r) => a.surf_isum += r as u128,
                                None => a.surf_fsum += v,
                            }
                        }
                    }
                }
                acc
            },
        )
        .reduce(
            || vec![Acc::default(); count + 1],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(&b) {
                    x.merge(y);
                }
                a
            },
        );
    let s = vol.spacing;
    let voxel_volume = s[0] * s[1] * s[2];
    let maxv = vol.max_value;
    let k = per_raw_unit(vol);
    let integer = vol.voxels.sample_type() != crate::volume::SampleType::F32;
    let rows = acc
        .iter()
        .enumerate()
        .skip(1)
        .filter(|(_, a)| a.n > 0)
        .map(|(id, a)| {
            let n = a.n as f64;
            let mean_v = [a.s[0] as f64 / n, a.s[1] as f64 / n, a.s[2] as f64 / n];
            let pos = [mean_v[0] * s[0], mean_v[1] * s[1], mean_v[2] * s[2]];
            let (sum, surf_sum, var) = if integer {
                // n·Σr² − (Σr)² is exact in integers and never negative.
                let nn = a.n as u128;
                let spread = (nn * a.isum2).saturating_sub(a.isum * a.isum) as f64;
                (
                    a.isum as f64 * k,
                    a.surf_isum as f64 * k,
                    spread / (n * n) * k * k,
                )
            } else {
                let mean = a.fsum / n;
                (a.fsum, a.surf_fsum, (a.fsum2 / n - mean * mean).max(0.0))
            };
            let mean = sum / n;
            // Covariance of physical positions, from exact integer sums.
            let cov = |i: usize, p: usize, q: usize| {
                let nn = a.n as i128;
                let cross = nn * a.ss[i] as i128 - a.s[p] as i128 * a.s[q] as i128;
                cross as f64 / (n * n) * s[p] * s[q]
            };
            let c = [
                cov(0, 0, 0),
                cov(1, 1, 1),
                cov(2, 2, 2),
                cov(3, 0, 1),
                cov(4, 0, 2),
                cov(5, 1, 2),
            ];
            let lambda = largest_eigenvalue(c).max(0.0);
            let dist = opts.probe.map_or(0.0, |p| {
                ((pos[0] - p[0]).powi(2) + (pos[1] - p[1]).powi(2) + (pos[2] - p[2]).powi(2)).sqrt()
            });
            ComponentStats {
                id: id as u32,
                pos,
                sum_n: a.n,
                sum_i: sum,
                phys_n: n * voxel_volume,
                phys_i: sum * voxel_volume,
                surf_n: a.surf_n,
                surf_i: surf_sum,
                mean: mean * maxv,
                sigma: var.sqrt() * maxv,
                min: a.min * maxv,
                max: a.max * maxv,
                dist,
                pca_l: (12.0 * lambda).sqrt(),
                bbox_min: a.lo,
                bbox_max: a.hi,
            }
        })
        .collect();
    Ok(rows)
}

/// Formats a float compactly (at most 6 decimals, no trailing zeros).
fn num(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// The table as text: tab-separated (FluoRender's layout) or comma-separated.
pub fn table_text(rows: &[ComponentStats], delimiter: char) -> String {
    let d = delimiter.to_string();
    let mut out = COLUMNS.join(&d);
    out.push('\n');
    for r in rows {
        let cells = [
            r.id.to_string(),
            num(r.pos[0]),
            num(r.pos[1]),
            num(r.pos[2]),
            r.sum_n.to_string(),
            num(r.sum_i),
            num(r.phys_n),
            num(r.phys_i),
            r.surf_n.to_string(),
            num(r.surf_i),
            num(r.mean),
            num(r.sigma),
            num(r.min),
            num(r.max),
            num(r.dist),
            num(r.pca_l),
            r.bbox_min[0].to_string(),
            r.bbox_min[1].to_string(),
            r.bbox_min[2].to_string(),
            r.bbox_max[0].to_string(),
            r.bbox_max[1].to_string(),
            r.bbox_max[2].to_string(),
        ];
        out.push_str(&cells.join(&d));
        out.push('\n');
    }
    out
}

/// Writes the table to `path`: comma-separated for `.csv`, tab-separated otherwise.
pub fn write_table(path: &Path, rows: &[ComponentStats]) -> Result<(), AnalysisError> {
    let csv = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let text = table_text(rows, if csv { ',' } else { '\t' });
    let mut f = std::fs::File::create(path).map_err(|e| AnalysisError::io(path, e))?;
    f.write_all(text.as_bytes())
        .map_err(|e| AnalysisError::io(path, e))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalue_of_diagonal_and_rotated() {
        assert!((largest_eigenvalue([3.0, 1.0, 2.0, 0.0, 0.0, 0.0]) - 3.0).abs() < 1e-12);
        // [[2 1 0][1 2 0][0 0 1]] has eigenvalues 3, 1, 1.
        assert!((largest_eigenvalue([2.0, 2.0, 1.0, 1.0, 0.0, 0.0]) - 3.0).abs() < 1e-9);
    }

    #[test]
    fn numbers_are_compact() {
        assert_eq!(num(1.0), "1");
        assert_eq!(num(0.25), "0.25");
        assert_eq!(num(-0.0000001), "0");
    }

    #[test]
    fn the_table_is_exact_and_the_same_on_any_number_of_threads() {
        use crate::volume::{LabelVolume, Voxels};
        let dims = [40u32, 30, 20];
        let n = 40 * 30 * 20;
        // Label 1: a constant slab of 77 (σ must be exactly 0); label 2: a ramp.
        let mut raw = vec![0u16; n];
        let mut lab = vec![0u32; n];
        for z in 0..20usize {
            for y in 0..30usize {
                for x in 0..40usize {
                    let i = (z * 30 + y) * 40 + x;
                    if x < 20 {
                        raw[i] = 77;
                        lab[i] = 1;
                    } else if y > 5 {
                        raw[i] = (x * 97 + y * 13 + z * 1001) as u16;
                        lab[i] = 2;
                    }
                }
            }
        }
        let vol = Volume::new("v", dims, Voxels::U16(raw.clone())).unwrap();
        let labels = LabelVolume {
            dims,
            spacing: [1.0; 3],
            labels: lab,
        };
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| analyze(&vol, &labels, 2, &StatsOptions::default()).unwrap())
        };
        let one = run(1);
        for t in [2, 3, 7] {
            assert_eq!(
                table_text(&run(t), '\t'),
                table_text(&one, '\t'),
                "{t} threads"
            );
        }
        assert_eq!(one[0].sigma, 0.0);
        assert_eq!(one[0].mean, 77.0);
        // Label 2 against a plain two-pass computation.
        let vals: Vec<f64> = raw
            .iter()
            .zip(&labels.labels)
            .filter(|(_, &l)| l == 2)
            .map(|(&r, _)| r as f64)
            .collect();
        let m = vals.iter().sum::<f64>() / vals.len() as f64;
        let sd = (vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / vals.len() as f64).sqrt();
        assert!((one[1].mean - m).abs() < 1e-9 * m, "{} vs {m}", one[1].mean);
        assert!(
            (one[1].sigma - sd).abs() < 1e-9 * sd,
            "{} vs {sd}",
            one[1].sigma
        );
    }
}
