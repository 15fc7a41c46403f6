//! Per-channel render settings with FluoRender 2.34's defaults (`volume_default`,
//! `outadj_default` in `Settings/fluorender.xml`, reference §2.5, §9.2).

/// FluoRender 2.34 colormap names → ids (§2.6).
pub const COLORMAPS: [&str; 9] = [
    "rainbow",
    "primary-secondary",
    "hot",
    "cool",
    "diverging",
    "monochrome",
    "high-key",
    "low-key",
    "transparency",
];

/// How a channel's slices are blended (FluoRender `RenderMode`).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum RenderMode {
    /// Direct volume rendering: premultiplied "over" (FluoRender Standard).
    Dvr,
    /// Maximum intensity projection (MAX blending).
    Mip,
}

/// Where a channel's colour comes from (FluoRender `ColorMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorMode {
    /// Nothing is drawn.
    Disabled,
    /// The channel colour (main) or mask colour.
    SingleColor,
    /// A colormap (§2.6).
    Colormap,
    /// Label colours (§2.11).
    Component,
}

/// How channels combine (FluoRender `ChannelMixMode`; numbers as stored in projects).
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub enum MixMode {
    /// 1: each channel composited over the ones before (the first listed ends on top).
    Layered,
    /// 2: channels interleaved slice by slice within each brick.
    Depth,
    /// 3: channels added (default).
    Composite,
}

impl MixMode {
    /// FluoRender's numeric id.
    pub fn id(self) -> u32 {
        match self {
            MixMode::Layered => 1,
            MixMode::Depth => 2,
            MixMode::Composite => 3,
        }
    }
}

/// The 2-D adjustment of a channel, group or view (§2.15): gamma γ, brightness b, equalization e,
/// per colour component.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ToneMap {
    /// γ per component (the UI shows 1/γ).
    pub gamma: [f64; 3],
    /// Brightness b (UI "Lum." = (b−1)·256).
    pub brightness: [f64; 3],
    /// Equalization e in [0, 1] (UI ×100).
    pub hdr: [f64; 3],
}

impl Default for ToneMap {
    /// `outadj_default`: γ 1, b 1.13672, e 0.
    fn default() -> Self {
        Self {
            gamma: [1.0; 3],
            brightness: [1.13672; 3],
            hdr: [0.0; 3],
        }
    }
}

impl ToneMap {
    /// No change at all: γ 1, b 1, e 0.
    pub fn identity() -> Self {
        Self {
            gamma: [1.0; 3],
            brightness: [1.0; 3],
            hdr: [0.0; 3],
        }
    }

    /// FluoRender's effective brightness `b' = b>1 ? (b<2 ? 1/(2−b) : 256) : b`.
    pub fn effective_brightness(b: f64) -> f64 {
        if b > 1.0 {
            if b < 2.0 {
                1.0 / (2.0 - b)
            } else {
                256.0
            }
        } else {
            b
        }
    }

    /// Whether equalization is on for any component (needs the mip pyramid).
    pub fn uses_hdr(&self) -> bool {
        self.hdr.iter().any(|&e| e != 0.0)
    }
}

/// Everything that decides how one channel is drawn. Field names follow FluoRender's
/// property keys; defaults are `volume_default` of FluoRender 2.34.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ChannelSettings {
    /// Drawn or hidden (hidden channels hold no GPU memory).
    pub visible: bool,
    /// Main colour (linear RGB).
    pub color: [f64; 3],
    /// Mask colour; `None` = FluoRender's automatic hue-rotated colour.
    pub mask_color: Option<[f64; 3]>,
    /// `3dgamma`: the shader uses 1/gamma3d. Default 0.7.
    pub gamma3d: f64,
    /// Left threshold (normalized). Default 0.
    pub lo_thresh: f64,
    /// Right threshold (normalized). Default 1.
    pub hi_thresh: f64,
    /// Soft threshold width. Default 0.
    pub soft_thresh: f64,
    /// Boundary (edge) enhancement low / high / max (default 0 / 0.5 / 0.5: no effect).
    pub boundary: [f64; 3],
    /// Low and high offset ("saturation"), default 0 / 1.
    pub offsets: [f64; 2],
    /// Luminance multiplier, default 1.
    pub luminance: f64,
    /// Alpha multiplier (channel alpha), default 0.705882.
    pub alpha: f64,
    /// Alpha enabled; when off the channel is drawn "solid".
    pub alpha_enabled: bool,
    /// Alpha power: 1, or 2 in FluoRender's "transparent" mode.
    pub alpha_power: f64,
    /// Samples per voxel-diagonal unit (`samplerate`), default 2.
    pub sample_rate: f64,
    /// DVR or MIP.
    pub render_mode: RenderMode,
    /// Intensity inversion (`inv`).
    pub invert: bool,
    /// Shading on.
    pub shading: bool,
    /// Shading strength and shine (HEAD model), default 1 / 1.
    pub shading_params: [f64; 2],
    /// Screen-space shadow (§2.9) on.
    pub shadow: bool,
    /// Shadow intensity (`shadow_darkness`), default 0.5.
    pub shadow_intensity: f64,
    /// FluoRender ≤ 2.24 material (ambient, diffuse, specular, shininess): when set, shading
    /// uses the paper-era model instead of HEAD's (projects saved by 2.24 and older).
    pub legacy_shading: Option<[f64; 4]>,
    /// Main colour mode.
    pub main_mode: ColorMode,
    /// Colour mode for masked voxels.
    pub mask_mode: ColorMode,
    /// Colormap id 0..=8 (HEAD numbering, §2.6).
    pub colormap: u32,
    /// Colormap value source (HEAD `ColormapProj`, 1 = intensity).
    pub colormap_proj: u32,
    /// Colormap direction: +1 or −1.
    pub colormap_inv: f64,
    /// Colormap range low / high.
    pub colormap_range: [f64; 2],
    /// Radial colormap (projection 6): centre (physical units from the volume's corner) and
    /// radius; `cm = 1 − |p − centre| / r`.
    pub colormap_radial: [f64; 4],
    /// Linear colormap (projection 7): two planes (n, d) in physical units;
    /// `cm = d0 / (d0 − d1)` with `d = dot(p, n) + d`.
    pub colormap_planes: [[f64; 4]; 2],
    /// Time point and number of time points (projection 5: `cm = t / T`).
    pub time_position: [f64; 2],
    /// Clip box in normalized volume coordinates: (x0, x1, y0, y1, z0, z1).
    pub clip: [f64; 6],
    /// The channel's own 2-D adjustment.
    pub tone: ToneMap,
    /// Display scaling per axis on top of the spacing (project key `scaling`, legacy `scl`);
    /// default 1, 1, 1. Part of the model matrix ([`crate::scene::Camera::model`]): the
    /// renderer, its CPU reference, the brush and `render --json` all apply it.
    pub scaling: [f64; 3],
    /// Per-channel mix mode override (project `channel_mix_mode` of a volume, legacy
    /// `depth_ovrd = 2` → depth); `None` = follow the group and view (default).
    pub mix_override: Option<MixMode>,
    /// Listed in the view's legend (`legend`, default true).
    pub legend: bool,
    /// Noise reduction (`noise_red`; default false): the channel's slices are drawn at the
    /// denoise size and resampled by the Lanczos/bicubic filter ([`crate::render::denoise`]).
    pub noise_reduction: bool,
}

impl Default for ChannelSettings {
    fn default() -> Self {
        Self {
            visible: true,
            color: [1.0; 3],
            mask_color: None,
            gamma3d: 0.7,
            lo_thresh: 0.0,
            hi_thresh: 1.0,
            soft_thresh: 0.0,
            boundary: [0.0, 0.5, 0.5],
            offsets: [0.0, 1.0],
            luminance: 1.0,
            alpha: 0.705882,
            alpha_enabled: true,
            alpha_power: 1.0,
            sample_rate: 2.0,
            render_mode: RenderMode::Dvr,
            invert: false,
            shading: false,
            shading_params: [1.0, 1.0],
            legacy_shading: None,
            shadow: false,
            shadow_intensity: 0.5,
            main_mode: ColorMode::SingleColor,
            mask_mode: ColorMode::SingleColor,
            colormap: 0,
            colormap_proj: 1,
            colormap_inv: 1.0,
            colormap_range: [0.0, 1.0],
            colormap_radial: [0.0, 0.0, 0.0, 1.0],
            colormap_planes: [[1.0, 0.0, 0.0, 0.0], [-1.0, 0.0, 0.0, 1.0]],
            time_position: [0.0, 1.0],
            clip: [0.0, 1.0, 0.0, 1.0, 0.0, 1.0],
            tone: ToneMap::default(),
            scaling: [1.0; 3],
            mix_override: None,
            legend: true,
            noise_reduction: false,
        }
    }
}

impl ChannelSettings {
    /// Settings with the given colour.
    pub fn with_color(color: [f64; 3]) -> Self {
        Self {
            color,
            ..Self::default()
        }
    }

    /// The mask colour in use: the explicit one, or FluoRender's hue-rotated default
    /// (`VolumeRenderer::set_color`: h<30: h−180, <90: h+120, <210: h−120, else h−180; s=v=1).
    pub fn effective_mask_color(&self) -> [f64; 3] {
        if let Some(c) = self.mask_color {
            return c;
        }
        let h = hue_degrees(self.color);
        let h2 = if h < 30.0 {
            h - 180.0
        } else if h < 90.0 {
            h + 120.0
        } else if h < 210.0 {
            h - 120.0
        } else {
            h - 180.0
        };
        hsv_to_rgb(h2.rem_euclid(360.0), 1.0, 1.0)
    }
}

/// Hue in degrees of an RGB colour (0 for greys).
pub fn hue_degrees(c: [f64; 3]) -> f64 {
    let (r, g, b) = (c[0], c[1], c[2]);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    if d <= 0.0 {
        return 0.0;
    }
    let h = if max == r {
        60.0 * (((g - b) / d).rem_euclid(6.0))
    } else if max == g {
        60.0 * ((b - r) / d + 2.0)
    } else {
        60.0 * ((r - g) / d + 4.0)
    };
    h.rem_euclid(360.0)
}

pub use crate::volume::color::hsv_to_rgb;

/// FluoRender's default colour of channel `i` of `n` read from files: one channel white, three
/// red, green and blue, otherwise hues spread by the golden angle.
pub fn default_color(i: usize, n: usize) -> [f64; 3] {
    match (n, i) {
        (1, _) => [1.0; 3],
        (3, 0) => [1.0, 0.0, 0.0],
        (3, 1) => [0.0, 1.0, 0.0],
        (3, 2) => [0.0, 0.0, 1.0],
        _ => hsv_to_rgb((i as f64 * 222.492_235_949_962_15) % 360.0, 0.8, 1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brightness_remap() {
        assert_eq!(ToneMap::effective_brightness(0.5), 0.5);
        assert_eq!(ToneMap::effective_brightness(1.5), 2.0);
        assert_eq!(ToneMap::effective_brightness(3.0), 256.0);
    }

    #[test]
    fn default_mask_colour_rotates_hue() {
        // Red (h=0 < 30) → h−180 = 180: cyan.
        let s = ChannelSettings::with_color([1.0, 0.0, 0.0]);
        let m = s.effective_mask_color();
        assert!(
            (m[0] - 0.0).abs() < 1e-12 && (m[1] - 1.0).abs() < 1e-12 && (m[2] - 1.0).abs() < 1e-12
        );
        // Green (h=120 <210) → 0: red.
        let g = ChannelSettings::with_color([0.0, 1.0, 0.0]).effective_mask_color();
        assert!((g[0] - 1.0).abs() < 1e-12 && g[1].abs() < 1e-12);
    }
}
