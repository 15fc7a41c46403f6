//! Channel arithmetic (FluoRender's `VolumeCalculator` and `VolCalShader`, reference §5.2).
//!
//! Two-operand operations (types 1–4, 8) work on normalized intensities
//! (stored value · `scalar_scale` / type range, 1.0 = the channel's `max_value`):
//!
//! | op | type | value | name |
//! |---|---|---|---|
//! | subtract | 1 | `clamp(A − B, 0, 1)` | `A15_SUB_B15` |
//! | add | 2 | `clamp(A + B, 0, 1)` | `A15_ADD_B15` |
//! | divide | 3 | `A, B > 1e−5 ? clamp(A / B, 0, 1) : 0` | `A15_DIV_B15` |
//! | intersect | 4 | `min(A, B)` | `A15_AND_B15` |
//! | intersect with masks | 8 | `min(A · mA, B · mB)` | `A15_AND_B15` |
//!
//! where `A15` is the first operand's name cut to 15 characters. The result has the larger
//! dims and the larger spacing of the two per axis (an operand with smaller dims is sampled
//! at the result voxel's texture coordinate, nearest voxel) and is 16-bit if either operand's
//! `max_value` is above 255, else 8-bit; it stores `round(r · 65535)` or `round(r · 255)` with
//! that type's full range as `max_value`, as FluoRender's empty result volume does.
//!
//! One-operand operations keep the operand's dims and spacing: apply mask (type 5,
//! `_EXTRACTED`, value · mask/255) and apply the inverted mask (type 6, `_DELETED`,
//! value · (1 − mask/255); type 7, in place, when the name already contains `_DELETED`) are
//! 16-bit if the operand's `max_value` > 255, else 8-bit (`CreateVolumeResult1`; float stays
//! float) — these are also the brush's Extract and Delete ([`crate::segment::extract`]);
//! fill holes (type 9, `_FILLED`, FluoRender's bounding-box ray test) is 8-bit 0/255.

use super::AnalysisError;
use crate::volume::{Mask, Volume, Voxels};
use rayon::prelude::*;

/// A two-operand operation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CalcOp {
    /// Type 1, `A − B`.
    Sub,
    /// Type 2, `A + B`.
    Add,
    /// Type 3, `A / B`.
    Div,
    /// Type 4, `min(A, B)`.
    And,
}

impl CalcOp {
    /// FluoRender's type id.
    pub fn type_id(self) -> u32 {
        match self {
            CalcOp::Sub => 1,
            CalcOp::Add => 2,
            CalcOp::Div => 3,
            CalcOp::And => 4,
        }
    }

    /// The name infix (`_SUB_` …).
    pub fn infix(self) -> &'static str {
        match self {
            CalcOp::Sub => "_SUB_",
            CalcOp::Add => "_ADD_",
            CalcOp::Div => "_DIV_",
            CalcOp::And => "_AND_",
        }
    }

    /// The operation on two normalized values.
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            CalcOp::Sub => (a - b).clamp(0.0, 1.0),
            CalcOp::Add => (a + b).clamp(0.0, 1.0),
            CalcOp::Div => {
                if a > 1e-5 && b > 1e-5 {
                    (a / b).clamp(0.0, 1.0)
                } else {
                    0.0
                }
            }
            CalcOp::And => a.min(b),
        }
    }
}

/// The first 15 characters of a name (FluoRender's `Left(15)`).
fn left15(s: &str) -> String {
    s.chars().take(15).collect()
}

/// The result name of `op` on volumes named `a` and `b`, e.g. `A15_SUB_B15`.
pub fn result_name(op: CalcOp, a: &str, b: &str) -> String {
    format!("{}{}{}", left15(a), op.infix(), left15(b))
}

/// For each result index along one axis, the source index in an axis of `src` voxels.
fn axis_map(src: u32, dst: u32) -> Vec<usize> {
    (0..dst)
        .map(|i| {
            if src == dst {
                i as usize
            } else {
                let t = (i as f64 + 0.5) / dst as f64;
                ((t * src as f64).floor() as usize).min(src as usize - 1)
            }
        })
        .collect()
}

/// An empty result of `dims`: 16-bit when `sixteen`, else 8-bit, filled from normalized
/// values `f(i)`.
fn result_volume(
    name: String,
    dims: [u32; 3],
    spacing: [f64; 3],
    unit: String,
    sixteen: bool,
    f: impl Fn(usize) -> f64 + Sync,
) -> Volume {
    let n = super::voxel_count(dims);
    let (voxels, max_value) = if sixteen {
        let v: Vec<u16> = (0..n)
            .into_par_iter()
            .map(|i| (f(i).clamp(0.0, 1.0) * 65535.0).round() as u16)
            .collect();
        (Voxels::U16(v), 65535.0)
    } else {
        let v: Vec<u8> = (0..n)
            .into_par_iter()
            .map(|i| (f(i).clamp(0.0, 1.0) * 255.0).round() as u8)
            .collect();
        (Voxels::U8(v), 255.0)
    };
    Volume {
        name,
        dims,
        spacing,
        unit,
        voxels,
        max_value,
    }
}

/// Types 1–4 (and 8 with `masks`): `op` on `a` and `b`, named and typed as FluoRender does.
pub fn calculate(
    op: CalcOp,
    a: &Volume,
    b: &Volume,
    masks: Option<(&Mask, &Mask)>,
) -> Result<Volume, AnalysisError> {
    if let Some((ma, mb)) = masks {
        super::check_mask(a, ma)?;
        super::check_mask(b, mb)?;
    }
    let dims = [0, 1, 2].map(|k| a.dims[k].max(b.dims[k]));
    if dims.contains(&0) || a.voxel_count() == 0 || b.voxel_count() == 0 {
        return Err(AnalysisError::Invalid(format!(
            "{:?} or {:?} has no voxels",
            a.name, b.name
        )));
    }
    let spacing = [0, 1, 2].map(|k| a.spacing[k].max(b.spacing[k]));
    let sixteen = a.max_value > 255.0 || b.max_value > 255.0;
    let maps = |v: &Volume| [0, 1, 2].map(|k| axis_map(v.dims[k], dims[k]));
    let (am, bm) = (maps(a), maps(b));
    let (nx, ny) = (dims[0] as usize, dims[1] as usize);
    let src = |v: &Volume, m: &[Vec<usize>; 3], i: usize| {
        let (x, y, z) = (i % nx, (i / nx) % ny, i / (nx * ny));
        (m[2][z] * v.dims[1] as usize + m[1][y]) * v.dims[0] as usize + m[0][x]
    };
    let unit = if a.unit.is_empty() {
        b.unit.clone()
    } else {
        a.unit.clone()
    };
    Ok(result_volume(
        result_name(op, &a.name, &b.name),
        dims,
        spacing,
        unit,
        sixteen,
        |i| {
            let (ia, ib) = (src(a, &am, i), src(b, &bm, i));
            let (mut va, mut vb) = (a.normalized(ia), b.normalized(ib));
            if let Some((ma, mb)) = masks {
                va *= ma.data[ia] as f64 / 255.0;
                vb *= mb.data[ib] as f64 / 255.0;
            }
            op.apply(va, vb)
        },
    ))
}

/// FluoRender's name test in `VolumeSelector::Erase` (and `DataTreeCtrl::BrushCreateInv`):
/// deleting from a channel whose name contains `_DELETED` is calculator type 7, which
/// replaces that channel's data in place (`VolumeData::Replace`), so the name stays.
pub fn deletes_in_place(name: &str) -> bool {
    name.contains("_DELETED")
}

/// Types 5–7: `vol`'s stored values times `w(i)` in [0, 1], typed as FluoRender's
/// `VolumeCalculator::CreateVolumeResult1` types the result: 16-bit if the source's
/// `max_value` > 255, else 8-bit (`bits = GetMaxValue() > 255.0 ? 16 : 8`); float stays
/// float (FluoRender has no float channels). Values are `round(raw · w)`; `max_value` is the
/// source's (255 for an 8-bit result), so the copied transfer function shows the result as
/// the source. FluoRender multiplies the *texture* value, which for 16-bit data whose max
/// ≤ 255 would store `raw/65535` into 8 bits, i.e. erase it; here such data keeps its
/// values (they fit in 8 bits).
fn masked(vol: &Volume, name: String, w: impl Fn(usize) -> f64 + Sync) -> Volume {
    let n = vol.voxel_count();
    let val = |i: usize| (vol.raw(i) * w(i)).round();
    let (voxels, max_value) = match &vol.voxels {
        Voxels::F32(v) => (
            Voxels::F32(
                v.par_iter()
                    .enumerate()
                    .map(|(i, &x)| (x as f64 * w(i)) as f32)
                    .collect(),
            ),
            vol.max_value,
        ),
        _ if vol.max_value > 255.0 => (
            Voxels::U16(
                (0..n)
                    .into_par_iter()
                    .map(|i| val(i).clamp(0.0, 65535.0) as u16)
                    .collect(),
            ),
            vol.max_value,
        ),
        _ => (
            Voxels::U8(
                (0..n)
                    .into_par_iter()
                    .map(|i| val(i).clamp(0.0, 255.0) as u8)
                    .collect(),
            ),
            255.0,
        ),
    };
    Volume {
        name,
        dims: vol.dims,
        spacing: vol.spacing,
        unit: vol.unit.clone(),
        voxels,
        max_value,
    }
}

/// Type 5, extract: `value · mask/255`, named `<name>_EXTRACTED`, 16-bit if the source's
/// `max_value` > 255, else 8-bit (float stays float). FluoRender 2.34: the brush's Extract
/// (`Selection/VolumeSelector.cpp`, `VolumeSelector::Extract`) →
/// `VolumeCalculator::CalculateGroup(5)` → `CalculateSingle` → `Calculate` →
/// `CreateVolumeResult1` (`Calculate/VolumeCalculator.cpp`). The one implementation of
/// extraction: `fluorender calc mask`, `fluorender segment --extract` and the app's Extract
/// ([`crate::segment::extract`]) all use it.
pub fn apply_mask(vol: &Volume, mask: &Mask) -> Result<Volume, AnalysisError> {
    super::check_mask(vol, mask)?;
    Ok(masked(vol, format!("{}_EXTRACTED", vol.name), |i| {
        mask.data[i] as f64 / 255.0
    }))
}

/// Type 6, delete: `value · (1 − mask/255)`, named `<name>_DELETED`, typed as
/// [`apply_mask`]; a channel whose name already contains `_DELETED` keeps its name
/// ([`deletes_in_place`]: FluoRender's `VolumeSelector::Erase` then runs type 7, which
/// `CalculateSingle` puts back into the source with `VolumeData::Replace`). The one
/// implementation of deletion: `fluorender calc delete`, `fluorender segment --delete` and the
/// app's Delete.
pub fn apply_inverted_mask(vol: &Volume, mask: &Mask) -> Result<Volume, AnalysisError> {
    super::check_mask(vol, mask)?;
    let name = if deletes_in_place(&vol.name) {
        vol.name.clone()
    } else {
        format!("{}_DELETED", vol.name)
    };
    Ok(masked(vol, name, |i| 1.0 - mask.data[i] as f64 / 255.0))
}

/// A mask of the voxels of `vol` above 0 (255 there, 0 elsewhere), for using a channel as
/// the mask of another.
pub fn mask_from_volume(vol: &Volume) -> Mask {
    Mask {
        dims: vol.dims,
        data: (0..vol.voxel_count())
            .into_par_iter()
            .map(|i| if vol.raw(i) > 0.0 { 255 } else { 0 })
            .collect(),
    }
}

/// The 8-bit value FluoRender's fill-holes test compares: u8 as stored, u16 as
/// `value · scalar_scale / 257`, float as normalized × 255 (all truncated).
fn fill_value(vol: &Volume, i: usize) -> u8 {
    match &vol.voxels {
        Voxels::U8(v) => v[i],
        Voxels::U16(v) => (v[i] as f64 * vol.scalar_scale() / 257.0).clamp(0.0, 255.0) as u8,
        Voxels::F32(_) => (vol.normalized(i) * 255.0).clamp(0.0, 255.0) as u8,
    }
}

/// Type 9, fill holes (`VolumeCalculator::FillHoles`): voxels above `threshold` (normalized)
/// become 255; then, inside their bounding box and in FluoRender's visiting order, an empty
/// voxel becomes 255 when a set voxel is found both ways along x within half the box width,
/// along y within half the box height, and along z within the box depth. 8-bit,
/// `<name>_FILLED`.
pub fn fill_holes(vol: &Volume, threshold: f64) -> Volume {
    let [nx, ny, nz] = vol.dims.map(|d| d as i64);
    let n = vol.voxel_count();
    let idx = |i: i64, j: i64, k: i64| ((k * ny + j) * nx + i) as usize;
    let mut r = vec![0u8; n];
    let (mut lo, mut hi) = ([i64::MAX; 3], [i64::MIN; 3]);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let id = idx(i, j, k);
                if fill_value(vol, id) as f64 > threshold * 255.0 {
                    r[id] = 255;
                    for (a, c) in [i, j, k].into_iter().enumerate() {
                        lo[a] = lo[a].min(c);
                        hi[a] = hi[a].max(c);
                    }
                }
            }
        }
    }
    if lo[0] <= hi[0] {
        let dx = (hi[0] - lo[0]) as f64 / 2.0;
        let dy = (hi[1] - lo[1]) as f64 / 2.0;
        let dz = (hi[2] - lo[2]) as f64;
        // Searches from `c` down and up along one axis for a set voxel within `reach`.
        let found = |r: &[u8], c: i64, lo: i64, hi: i64, reach: f64, at: &dyn Fn(i64) -> usize| {
            let mut s = c;
            let mut neg = false;
            while s >= lo && s >= (c as f64 - reach) as i64 {
                if r[at(s)] != 0 {
                    neg = true;
                    break;
                }
                s -= 1;
            }
            let mut s = c;
            let mut pos = false;
            while s <= hi && s <= (c as f64 + reach) as i64 {
                if r[at(s)] != 0 {
                    pos = true;
                    break;
                }
                s += 1;
            }
            neg && pos
        };
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    let id = idx(i, j, k);
                    if r[id] != 0 {
                        continue;
                    }
                    if !found(&r, i, lo[0], hi[0], dx, &|s| idx(s, j, k)) {
                        continue;
                    }
                    if !found(&r, j, lo[1], hi[1], dy, &|s| idx(i, s, k)) {
                        continue;
                    }
                    if found(&r, k, lo[2], hi[2], dz, &|s| idx(i, j, s)) {
                        r[id] = 255;
                    }
                }
            }
        }
    }
    Volume {
        name: format!("{}_FILLED", vol.name),
        dims: vol.dims,
        spacing: vol.spacing,
        unit: vol.unit.clone(),
        voxels: Voxels::U8(r),
        max_value: 255.0,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_fluorender() {
        assert_eq!(
            result_name(CalcOp::Sub, "zf_ch01_long_name.tif", "b.tif"),
            "zf_ch01_long_na_SUB_b.tif"
        );
        assert_eq!(result_name(CalcOp::And, "a", "b"), "a_AND_b");
    }

    #[test]
    fn divide_guards_small_values() {
        assert_eq!(CalcOp::Div.apply(0.5, 0.0), 0.0);
        assert_eq!(CalcOp::Div.apply(0.25, 0.5), 0.5);
        assert_eq!(CalcOp::Div.apply(0.9, 0.1), 1.0);
        assert_eq!(CalcOp::Sub.apply(0.2, 0.5), 0.0);
    }
}
