//! Intensity histograms of a channel (cached per channel by `io::Dataset`).

use super::{Volume, Voxels};
use serde::Serialize;

/// A histogram of stored values over `[min, max]` in equal bins, with the exact range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Histogram {
    /// Smallest finite stored value (0 for an empty volume).
    pub min: f64,
    /// Largest finite stored value (0 for an empty volume).
    pub max: f64,
    /// Counts per bin; bin `i` covers `min + i·w .. min + (i+1)·w`, `w = (max − min) / bins`
    /// (the last bin includes `max`).
    pub counts: Vec<u64>,
    /// Voxels that are NaN or infinite (float only), counted in no bin.
    pub non_finite: u64,
}

impl Histogram {
    /// Histogram of `vol` with `bins` bins (at least 1).
    pub fn of(vol: &Volume, bins: usize) -> Self {
        let bins = bins.max(1);
        let (min, max) = value_range(&vol.voxels);
        let mut counts = vec![0u64; bins];
        let mut non_finite = 0;
        let scale = if max > min {
            bins as f64 / (max - min)
        } else {
            0.0
        };
        let mut add = |v: f64| {
            let i = (((v - min) * scale) as usize).min(bins - 1);
            counts[i] += 1;
        };
        match &vol.voxels {
            Voxels::U8(v) => v.iter().for_each(|&x| add(x as f64)),
            Voxels::U16(v) => v.iter().for_each(|&x| add(x as f64)),
            Voxels::F32(v) => v.iter().for_each(|&x| {
                if x.is_finite() {
                    add(x as f64)
                } else {
                    non_finite += 1
                }
            }),
        }
        Self {
            min,
            max,
            counts,
            non_finite,
        }
    }

    /// Total voxels counted in bins.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
}

/// (min, max) of the finite stored values; (0, 0) when there are none.
pub fn value_range(voxels: &Voxels) -> (f64, f64) {
    fn mm<T: Copy + PartialOrd + Into<f64>>(v: &[T]) -> (f64, f64) {
        let mut it = v.iter().copied();
        let Some(first) = it.next() else {
            return (0.0, 0.0);
        };
        let (lo, hi) = it.fold((first, first), |(lo, hi), x| {
            (if x < lo { x } else { lo }, if x > hi { x } else { hi })
        });
        (lo.into(), hi.into())
    }
    match voxels {
        Voxels::U8(v) => mm(v),
        Voxels::U16(v) => mm(v),
        Voxels::F32(v) => {
            let mut lo = f32::INFINITY;
            let mut hi = f32::NEG_INFINITY;
            for &x in v.iter().filter(|x| x.is_finite()) {
                lo = lo.min(x);
                hi = hi.max(x);
            }
            if lo > hi {
                (0.0, 0.0)
            } else {
                (lo as f64, hi as f64)
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_range() {
        let v = Volume::new("h", [4, 1, 1], Voxels::U16(vec![0, 10, 10, 100])).unwrap();
        let h = Histogram::of(&v, 10);
        assert_eq!((h.min, h.max), (0.0, 100.0));
        assert_eq!(h.counts[0], 1);
        assert_eq!(h.counts[1], 2);
        assert_eq!(h.counts[9], 1);
        assert_eq!(h.total(), 4);
        let f = Volume::new("f", [3, 1, 1], Voxels::F32(vec![f32::NAN, -1.0, 2.0])).unwrap();
        let h = Histogram::of(&f, 3);
        assert_eq!((h.min, h.max, h.non_finite, h.total()), (-1.0, 2.0, 1, 2));
    }
}
