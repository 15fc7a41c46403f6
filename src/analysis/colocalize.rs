//! Colocalisation matrix (FluoRender's `Colocalize::Compute` and `ChannelCompare`, reference
//! §5.2) over channels of the same dims, on normalized intensities `v = value · scalar_scale`.
//!
//! | method | intensity-weighted | unweighted (count of voxels) |
//! |---|---|---|
//! | 0 dot product | Σ v₁·v₂ | v₁·v₂ > 0 |
//! | 1 min value | Σ min(v₁, v₂) | min(v₁, v₂) > 0 |
//! | 2 threshold | Σ v₁ where lo₁ < v₁ ≤ hi₁ and lo₂ < v₂ ≤ hi₂ (asymmetric) | same test |
//!
//! With masks, only voxels selected in both channels' masks count. Optionally each entry is
//! given as a percentage of the row's diagonal (`ratio`) or multiplied by the voxel volume
//! (`physical`).

use super::AnalysisError;
use crate::volume::{Mask, Volume};
use rayon::prelude::*;

/// How two channels are compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum ColocMethod {
    /// 0: product.
    DotProduct,
    /// 1: minimum.
    MinValue,
    /// 2: both inside their threshold ranges.
    Threshold,
}

impl ColocMethod {
    /// From FluoRender's method number 0, 1, 2.
    pub fn from_id(id: u32) -> Result<Self, AnalysisError> {
        match id {
            0 => Ok(ColocMethod::DotProduct),
            1 => Ok(ColocMethod::MinValue),
            2 => Ok(ColocMethod::Threshold),
            _ => Err(AnalysisError::Invalid(format!(
                "colocalisation method {id}: use 0 (dot product), 1 (min value) or 2 (threshold)"
            ))),
        }
    }
}

/// Options of [`colocalize`].
#[derive(Clone, Debug, PartialEq)]
pub struct ColocOptions {
    /// Method.
    pub method: ColocMethod,
    /// Sum intensities instead of counting voxels.
    pub int_weighted: bool,
    /// Per channel (low, high] normalized range for method 2 (FluoRender's left/right
    /// thresholds); missing entries mean (0, 1].
    pub thresholds: Vec<(f64, f64)>,
    /// Entry `[i][j]` as a percentage of `[i][i]`.
    pub ratio: bool,
    /// Multiply by the voxel volume of the first channel.
    pub physical: bool,
}

impl Default for ColocOptions {
    fn default() -> Self {
        Self {
            method: ColocMethod::DotProduct,
            int_weighted: true,
            thresholds: Vec::new(),
            ratio: false,
            physical: false,
        }
    }
}

fn compare(
    a: &Volume,
    b: &Volume,
    masks: Option<(&Mask, &Mask)>,
    opts: &ColocOptions,
    th_a: (f64, f64),
    th_b: (f64, f64),
) -> f64 {
    let w = opts.int_weighted;
    (0..a.voxel_count())
        .into_par_iter()
        .map(|i| {
            if let Some((ma, mb)) = masks {
                if ma.data[i] == 0 || mb.data[i] == 0 {
                    return 0.0;
                }
            }
            let (v1, v2) = (a.normalized(i), b.normalized(i));
            match opts.method {
                ColocMethod::DotProduct => {
                    let p = v1 * v2;
                    if w {
                        p
                    } else if p > 0.0 {
                        1.0
                    } else {
                        0.0
                    }
                }
                ColocMethod::MinValue => {
                    let m = v1.min(v2);
                    if w {
                        m
                    } else if m > 0.0 {
                        1.0
                    } else {
                        0.0
                    }
                }
                ColocMethod::Threshold => {
                    if v1 > th_a.0 && v1 <= th_a.1 && v2 > th_b.0 && v2 <= th_b.1 {
                        if w {
                            v1
                        } else {
                            1.0
                        }
                    } else {
                        0.0
                    }
                }
            }
        })
        .sum()
}

/// The colocalisation matrix of `vols` (all of the same dims); `masks`, when given, one per
/// volume.
pub fn colocalize(
    vols: &[&Volume],
    masks: Option<&[&Mask]>,
    opts: &ColocOptions,
) -> Result<Vec<Vec<f64>>, AnalysisError> {
    let k = vols.len();
    if k == 0 {
        return Ok(Vec::new());
    }
    for v in vols {
        if v.dims != vols[0].dims {
            return Err(AnalysisError::DimsMismatch {
                what: format!("colocalisation of {:?} and {:?}", vols[0].name, v.name),
                a: vols[0].dims,
                b: v.dims,
            });
        }
    }
    if let Some(m) = masks {
        if m.len() != k || m.iter().any(|m| m.dims != vols[0].dims) {
            return Err(AnalysisError::Invalid(
                "colocalisation: give one mask per channel, of the channels' dims".into(),
            ));
        }
    }
    let th = |i: usize| opts.thresholds.get(i).copied().unwrap_or((0.0, 1.0));
    let symmetric = !(opts.method == ColocMethod::Threshold && opts.int_weighted);
    let mut rm = vec![vec![0.0; k]; k];
    for i in 0..k {
        for j in 0..k {
            if symmetric && j < i {
                rm[i][j] = rm[j][i];
                continue;
            }
            let m = masks.map(|m| (m[i], m[j]));
            rm[i][j] = compare(vols[i], vols[j], m, opts, th(i), th(j));
        }
    }
    let s = vols[0].spacing;
    let voxel_volume = s[0] * s[1] * s[2];
    let out = (0..k)
        .map(|i| {
            (0..k)
                .map(|j| {
                    if opts.ratio {
                        if rm[i][i] != 0.0 {
                            rm[i][j] * 100.0 / rm[i][i]
                        } else {
                            0.0
                        }
                    } else if opts.physical {
                        rm[i][j] * voxel_volume
                    } else {
                        rm[i][j]
                    }
                })
                .collect()
        })
        .collect();
    Ok(out)
}
