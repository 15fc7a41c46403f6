//! The valid values of the channel and view parameters, checked in one place: the command
//! line, scripts, projects and the panels all call [`Range::check`] (or
//! [`ChannelSettings::checked`]) instead of each clamping in its own way.
//!
//! A value outside its range is either brought to the nearest end ([`OutOfRange::Clamp`]: a
//! fraction, an intensity) or refused ([`OutOfRange::Refuse`]: a divisor such as gamma, an id
//! that names nothing). A value that is not a finite number is always refused.

use super::ChannelSettings;

/// What happens to a value outside its range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutOfRange {
    /// It is brought to the nearest end of the range.
    Clamp,
    /// It is refused with a [`RangeError`].
    Refuse,
}

/// The values one parameter may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The parameter's name (the script property, e.g. `gamma`).
    pub name: &'static str,
    /// Smallest value.
    pub min: f64,
    /// Whether `min` itself is allowed (`false`: only values above it, e.g. a positive gamma).
    pub min_inclusive: bool,
    /// Largest value (may be infinite: no upper end).
    pub max: f64,
    /// What a value outside becomes.
    pub out_of_range: OutOfRange,
    /// The rule in words, for messages ("must be positive", "is outside 0..=8").
    pub rule: &'static str,
}

/// A value its [`Range`] refuses.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{name}: {value} {rule}")]
pub struct RangeError {
    /// The parameter.
    pub name: &'static str,
    /// The value given.
    pub value: f64,
    /// The rule it breaks ([`Range::rule`]).
    pub rule: &'static str,
}

impl Range {
    /// Whether `v` is inside the range as it is.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && (v > self.min || (self.min_inclusive && v == self.min)) && v <= self.max
    }

    /// `v` if it is inside, clamped to the range under [`OutOfRange::Clamp`], else an error.
    pub fn check(&self, v: f64) -> Result<f64, RangeError> {
        if self.contains(v) {
            return Ok(v);
        }
        match self.out_of_range {
            OutOfRange::Clamp if v.is_finite() && self.min_inclusive => {
                Ok(v.clamp(self.min, self.max))
            }
            _ => Err(RangeError {
                name: self.name,
                value: v,
                rule: self.rule,
            }),
        }
    }

    /// [`Self::check`] for an integer id.
    pub fn check_id(&self, id: u32) -> Result<u32, RangeError> {
        self.check(f64::from(id)).map(|v| v as u32)
    }
}

const fn positive(name: &'static str) -> Range {
    Range {
        name,
        min: 0.0,
        min_inclusive: false,
        max: f64::INFINITY,
        out_of_range: OutOfRange::Refuse,
        rule: "must be positive",
    }
}

const fn clamped(name: &'static str, min: f64, max: f64, rule: &'static str) -> Range {
    Range {
        name,
        min,
        min_inclusive: true,
        max,
        out_of_range: OutOfRange::Clamp,
        rule,
    }
}

const fn id(name: &'static str, max: f64, rule: &'static str) -> Range {
    Range {
        name,
        min: 0.0,
        min_inclusive: true,
        max,
        out_of_range: OutOfRange::Refuse,
        rule,
    }
}

/// `gamma3d`: the shader raises to 1/γ, so γ must be positive.
pub const GAMMA: Range = positive("gamma");
/// `alpha`: a fraction.
pub const ALPHA: Range = clamped("alpha", 0.0, 1.0, "is outside 0..=1");
/// `luminance`: a non-negative multiplier.
pub const LUMINANCE: Range = clamped("luminance", 0.0, f64::INFINITY, "must not be negative");
/// `sample_rate`: slices per voxel, positive.
pub const SAMPLE_RATE: Range = positive("sample_rate");
/// `shadow_intensity`: a fraction.
pub const SHADOW_INTENSITY: Range = clamped("shadow_intensity", 0.0, 1.0, "is outside 0..=1");
/// `colormap`: one of the nine colormaps.
pub const COLORMAP: Range = id("colormap", 8.0, "is outside 0..=8");
/// `colormap_proj`: one of the projections 0..=11 (§2.6).
pub const COLORMAP_PROJ: Range = id(
    "colormap_proj",
    11.0,
    "is outside 0..=11 (§2.6: 1 intensity … 10 change since t-1, 11 speed)",
);
/// The camera's perspective angle of view, degrees.
pub const AOV: Range = Range {
    name: "aov",
    min: 1.0,
    min_inclusive: true,
    max: 120.0,
    out_of_range: OutOfRange::Refuse,
    rule: "is outside 1..=120",
};

impl ChannelSettings {
    /// These settings with every ranged field checked ([`GAMMA`], [`ALPHA`], [`LUMINANCE`],
    /// [`SAMPLE_RATE`], [`SHADOW_INTENSITY`], [`COLORMAP`], [`COLORMAP_PROJ`]): clamped where
    /// the range clamps, the first refused value an error.
    pub fn checked(&self) -> Result<ChannelSettings, RangeError> {
        let mut s = self.clone();
        s.gamma3d = GAMMA.check(s.gamma3d)?;
        s.alpha = ALPHA.check(s.alpha)?;
        s.luminance = LUMINANCE.check(s.luminance)?;
        s.sample_rate = SAMPLE_RATE.check(s.sample_rate)?;
        s.shadow_intensity = SHADOW_INTENSITY.check(s.shadow_intensity)?;
        s.colormap = COLORMAP.check_id(s.colormap)?;
        s.colormap_proj = COLORMAP_PROJ.check_id(s.colormap_proj)?;
        Ok(s)
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn refused_clamped_and_kept_values() {
        assert_eq!(GAMMA.check(0.7), Ok(0.7));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = GAMMA.check(bad).unwrap_err();
            assert_eq!(e.rule, "must be positive");
        }
        assert_eq!(
            GAMMA.check(-2.0).unwrap_err().to_string(),
            "gamma: -2 must be positive"
        );
        assert_eq!(ALPHA.check(1.5), Ok(1.0));
        assert_eq!(ALPHA.check(-0.5), Ok(0.0));
        assert!(ALPHA.check(f64::NAN).is_err());
        assert_eq!(LUMINANCE.check(-3.0), Ok(0.0));
        assert_eq!(LUMINANCE.check(1e9), Ok(1e9));
        assert_eq!(COLORMAP.check_id(8), Ok(8));
        assert_eq!(
            COLORMAP.check_id(9).unwrap_err().to_string(),
            "colormap: 9 is outside 0..=8"
        );
        assert!(AOV.check(0.5).is_err() && AOV.check(120.0).is_ok());
    }

    #[test]
    fn default_settings_are_valid_and_checked_clamps_or_refuses() {
        let d = ChannelSettings::default();
        assert_eq!(d.checked(), Ok(d.clone()));
        let mut s = d.clone();
        s.alpha = 3.0;
        assert_eq!(s.checked().unwrap().alpha, 1.0);
        s.gamma3d = 0.0;
        assert_eq!(s.checked().unwrap_err().name, "gamma");
    }
}
