//! Automatic threshold (§4.9): FluoRender 2.34's histogram rule and the paper-era masked
//! histogram peak scan.

/// Which rule picks the threshold.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum AutoThreshold {
    /// FluoRender 2.34 (`VolumeData::GetAutoThreshold`): 128-bin histogram of the whole
    /// channel, `mean + σ` of bin positions `i/(bins−1)`; `mean` when σ < 1e-4.
    Head,
    /// v2.20 (`calc_hist_3d`): histogram under the seeds of a threshold-0 init pass (64 bins for
    /// 8-bit, 1024 for 16-bit), scanned from the high end for the first bin above the mean count
    /// and above its lower neighbour; `est = i/bins`.
    Paper,
}

/// Bins of the HEAD rule.
pub const HEAD_BINS: usize = 128;
/// `bg_varth`.
pub const VARTH: f64 = 1e-4;
/// `bg_gauth`.
pub const GAUTH: f64 = 1.0;

/// The HEAD rule on a histogram (normalized threshold).
pub fn head_rule(hist: &[u64]) -> f64 {
    let bins = hist.len();
    if bins <= 1 {
        return 0.0;
    }
    let (mut sum, mut sum_sq, mut total) = (0.0, 0.0, 0.0);
    for (i, &h) in hist.iter().enumerate() {
        let val = i as f64 / (bins - 1) as f64;
        let f = h as f64;
        sum += val * f;
        sum_sq += val * val * f;
        total += f;
    }
    if total == 0.0 {
        total = 1.0;
    }
    let mean = sum / total;
    let var = ((sum_sq - 2.0 * mean * sum + total * mean * mean) / total)
        .max(0.0)
        .sqrt();
    if var < VARTH {
        mean
    } else {
        mean + var * GAUTH
    }
}

/// The paper-era peak scan on a masked histogram; `None` when no bin qualifies.
pub fn paper_rule(hist: &[u64]) -> Option<f64> {
    let bins = hist.len();
    if bins < 2 {
        return None;
    }
    let total: u64 = hist.iter().sum();
    let mean = total as f64 / bins as f64;
    (1..bins)
        .rev()
        .find(|&i| hist[i] as f64 > mean && hist[i] > hist[i - 1])
        .map(|i| i as f64 / bins as f64)
}

/// Bins of the paper rule for a sample type: 64 for 8-bit, 1024 otherwise.
pub fn paper_bins(sample: crate::volume::SampleType) -> usize {
    match sample {
        crate::volume::SampleType::U8 => 64,
        _ => 1024,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_rule_mean_plus_sigma() {
        // All in bin 0: σ = 0 → mean = 0.
        let mut h = vec![0u64; 128];
        h[0] = 100;
        assert_eq!(head_rule(&h), 0.0);
        // Half at 0, half at 1: mean 0.5, σ 0.5 → 1.0.
        h[127] = 100;
        assert!((head_rule(&h) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn paper_rule_finds_the_high_peak() {
        let mut h = vec![1u64; 64];
        h[40] = 50;
        h[10] = 80;
        assert_eq!(paper_rule(&h), Some(40.0 / 64.0));
        assert_eq!(paper_rule(&[0, 0, 0]), None);
    }
}
