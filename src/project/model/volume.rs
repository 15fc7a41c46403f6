//! `[data/volume/N]`: the volume's file fields, then its `properties` in one table
//! ([`PROPERTIES`]) that reading and writing both walk, in the order a save writes them. A key
//! is a flag, a number (with its [`Range`] where the model has one), a triple or a HEAD
//! `… enable` switch of the volume, or a few keys read and written together by hand (units,
//! era differences, fields of the volume rather than its settings).
//!
//! Legacy (≤ 2.24) files renumber some enums (§7.4): those keys are read in both eras with the
//! era's meaning; HEAD-only keys in a legacy file are consumed unread (so a re-read of a file
//! this program wrote maps the same keys), and the few legacy-only keys are read only there.

use super::{color_mode_from_id, color_mode_id, mix_from_id, render_mode_id};
use super::{Enables, ProjectVolume, Reader, Version};
use crate::project::tree::{fmt_f64, fmt_vec3, Tree};
use crate::scene::range::{self, Range};
use crate::scene::{ChannelSettings, ColorMode, MixMode, RenderMode};

/// Which files a key is read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Era {
    /// Every version.
    Any,
    /// 2.25 and later; a legacy file's copy is consumed unread.
    Head,
    /// ≤ 2.24 only (never written).
    Legacy,
}

/// Reads keys of a volume's properties section into the volume.
type ReadFn = fn(&mut Reader, &str, Version, &mut ProjectVolume);
/// Writes keys of a volume's properties section.
type WriteFn = fn(&mut Tree, &str, &ProjectVolume);

/// How a key maps to the volume.
#[derive(Clone, Copy)]
enum Slot {
    /// A flag of the settings (`0`/`1`).
    Flag(fn(&mut ChannelSettings) -> &mut bool),
    /// A number of the settings, checked by the model's range when it has one.
    Num(fn(&mut ChannelSettings) -> &mut f64, Option<&'static Range>),
    /// Three numbers of the settings.
    Triple(fn(&mut ChannelSettings) -> &mut [f64; 3]),
    /// A HEAD feature switch.
    Enable(fn(&mut Enables) -> &mut bool),
    /// Read and written by these functions (`None`: read only).
    Custom(ReadFn, Option<WriteFn>),
}

/// One key (or group of keys) of `[data/volume/N/properties]`.
struct Key {
    /// The key (the first of a group).
    name: &'static str,
    era: Era,
    slot: Slot,
}

const fn key(name: &'static str, era: Era, slot: Slot) -> Key {
    Key { name, era, slot }
}

use Era::{Any, Head, Legacy};
use Slot::{Custom, Enable, Flag, Num, Triple};

/// Every properties key, in the order a save writes them.
const PROPERTIES: &[Key] = &[
    key("display", Any, Flag(|s| &mut s.visible)),
    key("3dgamma enable", Any, Enable(|e| &mut e.gamma3d)),
    key("3dgamma", Any, Num(|s| &mut s.gamma3d, Some(&range::GAMMA))),
    key("boundary enable", Any, Enable(|e| &mut e.boundary)),
    key("boundary low", Head, Num(|s| &mut s.boundary[0], None)),
    key("boundary high", Head, Num(|s| &mut s.boundary[1], None)),
    key("boundary max", Head, Num(|s| &mut s.boundary[2], None)),
    key("minmax enable", Any, Enable(|e| &mut e.minmax)),
    key("low offset", Head, Num(|s| &mut s.offsets[0], None)),
    key("high offset", Head, Num(|s| &mut s.offsets[1], None)),
    key("threshold enable", Any, Enable(|e| &mut e.threshold)),
    key("left_thresh", Any, Num(|s| &mut s.lo_thresh, None)),
    key("right_thresh", Any, Num(|s| &mut s.hi_thresh, None)),
    key("soft_thresh", Any, Num(|s| &mut s.soft_thresh, None)),
    key("luminance enable", Any, Enable(|e| &mut e.luminance)),
    key(
        "luminance",
        Head,
        Num(|s| &mut s.luminance, Some(&range::LUMINANCE)),
    ),
    key("color", Any, Triple(|s| &mut s.color)),
    key("hsv", Any, Custom(read_hsv, Some(write_hsv))),
    key(
        "mask_color",
        Any,
        Custom(read_mask_color, Some(write_mask_color)),
    ),
    key("enable_alpha", Any, Flag(|s| &mut s.alpha_enabled)),
    key("alpha", Any, Num(|s| &mut s.alpha, Some(&range::ALPHA))),
    key("shading", Any, Flag(|s| &mut s.shading)),
    key(
        "shading_strength",
        Head,
        Num(|s| &mut s.shading_params[0], None),
    ),
    key(
        "shading_shine",
        Head,
        Num(|s| &mut s.shading_params[1], None),
    ),
    key(
        "samplerate",
        Any,
        Custom(read_sample_rate, Some(write_sample_rate)),
    ),
    key("res", Any, Custom(read_spacing, Some(write_spacing))),
    key("scaling", Any, Custom(read_scaling, Some(write_scaling))),
    key("x1_val", Any, Custom(read_clip, Some(write_clip))),
    key(
        "clip_xneg",
        Any,
        Custom(read_clip_voxels, Some(write_clip_voxels)),
    ),
    key("gamma", Any, Triple(|s| &mut s.tone.gamma)),
    key("brightness", Any, Triple(|s| &mut s.tone.brightness)),
    key("hdr", Any, Triple(|s| &mut s.tone.hdr)),
    key(
        "main color mode",
        Any,
        Custom(read_color_modes, Some(write_color_modes)),
    ),
    key("colormap_inv", Any, Num(|s| &mut s.colormap_inv, None)),
    key("colormap", Any, Custom(read_colormap, Some(write_colormap))),
    key(
        "colormap_proj",
        Any,
        Custom(read_colormap_proj, Some(write_colormap_proj)),
    ),
    key(
        "colormap_lo_value",
        Any,
        Custom(read_colormap_range, Some(write_colormap_range)),
    ),
    key("alpha_power", Any, Num(|s| &mut s.alpha_power, None)),
    key("inv", Any, Flag(|s| &mut s.invert)),
    key(
        "mode",
        Any,
        Custom(read_render_mode, Some(write_render_mode)),
    ),
    key("noise_red", Any, Flag(|s| &mut s.noise_reduction)),
    key(
        "channel_mix_mode",
        Head,
        Custom(read_mix_override, Some(write_mix_override)),
    ),
    key("shadow", Any, Flag(|s| &mut s.shadow)),
    key(
        "shadow_darkness",
        Any,
        Num(|s| &mut s.shadow_intensity, Some(&range::SHADOW_INTENSITY)),
    ),
    key("ambient", Any, Custom(read_material, Some(write_material))),
    key("legend", Any, Flag(|s| &mut s.legend)),
    key("mask", Any, Custom(read_mask_file, Some(write_mask_file))),
    key("contrast", Legacy, Custom(read_legacy_contrast, None)),
    key("boundary", Legacy, Custom(read_legacy_boundary, None)),
    key("depth_ovrd", Legacy, Custom(read_legacy_depth, None)),
];

/// Reads `[sec]` (volume `index` of a file written by `ver`).
pub(super) fn read_volume(r: &mut Reader, sec: &str, index: usize, ver: Version) -> ProjectVolume {
    let legacy = ver.is_legacy();
    let mut v = ProjectVolume {
        name: r
            .string(sec, "name")
            .unwrap_or_else(|| format!("volume {index}")),
        path: r.string(sec, "path").unwrap_or_default(),
        resolved: None,
        searched: Vec::new(),
        cur_chan: match r.i64(sec, "cur_chan") {
            Some(c) => c.max(0) as usize,
            None => r
                .i64(sec, "tiff_chan")
                .map_or(0, |c| (c - 1).max(0) as usize),
        },
        cur_time: r.i64(sec, "cur_time").unwrap_or(0).max(0) as usize,
        reader_type: r.i64(sec, "reader_type").unwrap_or(0),
        time_id: r.string(sec, "time_id").unwrap_or_else(|| "_T".into()),
        spacing: None,
        clip_voxels: None,
        dims: None,
        mask: None,
        enables: Enables::default(),
        settings: ChannelSettings::default(),
    };
    let p = format!("{sec}/properties");
    for k in PROPERTIES {
        match (k.era, legacy) {
            (Head, true) => {
                r.raw(&p, k.name);
                continue;
            }
            (Legacy, false) => continue,
            _ => {}
        }
        let s = &mut v.settings;
        match k.slot {
            Flag(f) => {
                if let Some(x) = r.bool(&p, k.name) {
                    *f(s) = x;
                }
            }
            Num(f, range) => {
                let x = r.f64(&p, k.name);
                let x = match range {
                    Some(range) => x.and_then(|x| r.in_range(&p, k.name, x, range)),
                    None => x,
                };
                if let Some(x) = x {
                    *f(s) = x;
                }
            }
            Triple(f) => {
                if let Some(x) = r.vec3(&p, k.name) {
                    *f(s) = x;
                }
            }
            Enable(f) => {
                if let Some(x) = r.bool(&p, k.name) {
                    *f(&mut v.enables) = x;
                }
            }
            Custom(read, _) => read(r, &p, ver, &mut v),
        }
    }
    v
}

fn b(v: bool) -> String {
    (v as u8).to_string()
}

/// Writes `v` as `[sec]` (paths relative to `dir`).
pub(super) fn write_volume(t: &mut Tree, sec: &str, v: &ProjectVolume, dir: &std::path::Path) {
    t.set(sec, "name", v.name.clone());
    let path = match &v.resolved {
        Some(p) => crate::project::paths::relative_to(p, dir),
        None => v.path.clone(),
    };
    t.set(sec, "path", path);
    t.set(sec, "reader_type", v.reader_type.to_string());
    t.set(sec, "time_id", v.time_id.clone());
    t.set(sec, "cur_time", v.cur_time.to_string());
    t.set(sec, "cur_chan", v.cur_chan.to_string());
    let p = format!("{sec}/properties");
    let mut s = v.settings.clone();
    let mut e = v.enables;
    for k in PROPERTIES {
        match k.slot {
            Flag(f) => t.set(&p, k.name, b(*f(&mut s))),
            Num(f, _) => t.set(&p, k.name, fmt_f64(*f(&mut s))),
            Triple(f) => t.set(&p, k.name, fmt_vec3(*f(&mut s))),
            Enable(f) => t.set(&p, k.name, b(*f(&mut e))),
            Custom(_, Some(write)) => write(t, &p, v),
            Custom(_, None) => {}
        }
    }
}

// A UI cache of `color`.
fn read_hsv(r: &mut Reader, p: &str, _: Version, _: &mut ProjectVolume) {
    r.raw(p, "hsv");
}
fn write_hsv(t: &mut Tree, p: &str, v: &ProjectVolume) {
    let c = v.settings.color;
    let hue = crate::scene::settings::hue_degrees(c);
    let (mx, mn) = (
        c.iter().cloned().fold(f64::MIN, f64::max),
        c.iter().cloned().fold(f64::MAX, f64::min),
    );
    let sat = if mx > 0.0 { (mx - mn) / mx } else { 0.0 };
    t.set(p, "hsv", fmt_vec3([hue, sat, mx]));
}

// `mask_color` counts only with `mask_color_set`.
fn read_mask_color(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    let color = r.vec3(p, "mask_color");
    let set = r.bool(p, "mask_color_set").unwrap_or(false);
    v.settings.mask_color = if set { color } else { None };
}
fn write_mask_color(t: &mut Tree, p: &str, v: &ProjectVolume) {
    let s = &v.settings;
    t.set(p, "mask_color", fmt_vec3(s.effective_mask_color()));
    t.set(p, "mask_color_set", b(s.mask_color.is_some()));
}

// Version 1 counted five times the samples.
fn read_sample_rate(r: &mut Reader, p: &str, ver: Version, v: &mut ProjectVolume) {
    if let Some(x) = r.f64(p, "samplerate") {
        let x = if ver.major < 2 { x / 5.0 } else { x };
        if let Some(x) = r.in_range(p, "samplerate", x, &range::SAMPLE_RATE) {
            v.settings.sample_rate = x;
        }
    }
}
fn write_sample_rate(t: &mut Tree, p: &str, v: &ProjectVolume) {
    t.set(p, "samplerate", fmt_f64(v.settings.sample_rate));
}

// The volume's spacing: HEAD reads `res`, writes `spacing`; both are written so either
// reader finds it (§12.2). The other resolution keys are UI state.
fn read_spacing(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    let res = r.vec3(p, "res");
    let spacing = r.vec3(p, "spacing");
    v.spacing = res.or(spacing);
    for k in ["b_res", "s_res", "base_spacing", "spacing_scale"] {
        r.raw(p, k);
    }
}
fn write_spacing(t: &mut Tree, p: &str, v: &ProjectVolume) {
    if let Some(sp) = v.spacing {
        t.set(p, "res", fmt_vec3(sp));
        t.set(p, "spacing", fmt_vec3(sp));
    }
}

// `scaling`, legacy `scl`.
fn read_scaling(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    let scaling = r.vec3(p, "scaling");
    let scl = r.vec3(p, "scl");
    if let Some(x) = scaling.or(scl) {
        v.settings.scaling = x;
    }
}
fn write_scaling(t: &mut Tree, p: &str, v: &ProjectVolume) {
    t.set(p, "scaling", fmt_vec3(v.settings.scaling));
}

const CLIP_KEYS: [&str; 6] = ["x1_val", "x2_val", "y1_val", "y2_val", "z1_val", "z2_val"];
const CLIP_VOXEL_KEYS: [&str; 6] = [
    "clip_xneg",
    "clip_xpos",
    "clip_yneg",
    "clip_ypos",
    "clip_zneg",
    "clip_zpos",
];

// Normalized clip planes (v2.24 and our own files); HEAD's voxel planes below.
fn read_clip(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    for (i, k) in CLIP_KEYS.iter().enumerate() {
        if let Some(x) = r.f64(p, k) {
            v.settings.clip[i] = x.abs();
        }
    }
}
fn write_clip(t: &mut Tree, p: &str, v: &ProjectVolume) {
    let clip = v.effective_clip();
    for (i, k) in CLIP_KEYS.iter().enumerate() {
        t.set(p, k, fmt_f64(clip[i]));
    }
}

// HEAD's clip planes in voxels, all six or none; written from the data's size when known.
fn read_clip_voxels(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    let cv: Vec<Option<f64>> = CLIP_VOXEL_KEYS.iter().map(|k| r.f64(p, k)).collect();
    if cv.iter().all(Option::is_some) {
        v.clip_voxels = Some(std::array::from_fn(|i| cv[i].unwrap_or(0.0)));
    }
}
fn write_clip_voxels(t: &mut Tree, p: &str, v: &ProjectVolume) {
    let clip = v.effective_clip();
    let voxels = match v.dims {
        Some(d) => Some(std::array::from_fn::<f64, 6, _>(|i| {
            clip[i] * d[i / 2] as f64
        })),
        None => v.clip_voxels,
    };
    if let Some(cv) = voxels {
        for (i, k) in CLIP_VOXEL_KEYS.iter().enumerate() {
            t.set(p, k, fmt_f64(cv[i]));
        }
    }
}

// HEAD: `main color mode` (else `colormap_mode` 1 = colormap) and `mask color mode`; legacy:
// `colormap_mode` alone (1 = colormap, else a single colour).
fn read_color_modes(r: &mut Reader, p: &str, ver: Version, v: &mut ProjectVolume) {
    let s = &mut v.settings;
    let d = ChannelSettings::default();
    if ver.is_legacy() {
        r.raw(p, "main color mode");
        r.raw(p, "mask color mode");
        s.main_mode = match r.i64(p, "colormap_mode").unwrap_or(0) {
            1 => ColorMode::Colormap,
            _ => ColorMode::SingleColor,
        };
        return;
    }
    let main = r.i64(p, "main color mode").and_then(color_mode_from_id);
    s.mask_mode = r
        .i64(p, "mask color mode")
        .and_then(color_mode_from_id)
        .unwrap_or(d.mask_mode);
    let cm_mode = r.i64(p, "colormap_mode");
    s.main_mode = match main {
        Some(m) => m,
        None if cm_mode == Some(1) => ColorMode::Colormap,
        None => d.main_mode,
    };
}
fn write_color_modes(t: &mut Tree, p: &str, v: &ProjectVolume) {
    let s = &v.settings;
    t.set(p, "main color mode", color_mode_id(s.main_mode).to_string());
    t.set(p, "mask color mode", color_mode_id(s.mask_mode).to_string());
    t.set(p, "colormap_mode", b(s.main_mode == ColorMode::Colormap));
}

/// A HEAD id checked by the model's `range`.
fn read_id(r: &mut Reader, p: &str, key: &str, range: &Range) -> Option<u32> {
    let id = r.i64(p, key)?;
    r.in_range(p, key, id as f64, range).map(|x| x as u32)
}

// Legacy ids are one lower (0 and below: none).
fn read_colormap(r: &mut Reader, p: &str, ver: Version, v: &mut ProjectVolume) {
    if ver.is_legacy() {
        v.settings.colormap = match r.i64(p, "colormap").unwrap_or(0) {
            k if k <= 0 => 0,
            k => (k + 1).min(8) as u32,
        };
    } else if let Some(id) = read_id(r, p, "colormap", &range::COLORMAP) {
        v.settings.colormap = id;
    }
}
fn write_colormap(t: &mut Tree, p: &str, v: &ProjectVolume) {
    t.set(p, "colormap", v.settings.colormap.to_string());
}

// Legacy projections were renumbered (§7.4).
fn read_colormap_proj(r: &mut Reader, p: &str, ver: Version, v: &mut ProjectVolume) {
    if ver.is_legacy() {
        v.settings.colormap_proj = match r.i64(p, "colormap_proj").unwrap_or(0) {
            1 => 2,
            2 => 3,
            3 => 4,
            4 => 8,
            5 => 9,
            _ => 1,
        };
    } else if let Some(id) = read_id(r, p, "colormap_proj", &range::COLORMAP_PROJ) {
        v.settings.colormap_proj = id;
    }
}
fn write_colormap_proj(t: &mut Tree, p: &str, v: &ProjectVolume) {
    t.set(p, "colormap_proj", v.settings.colormap_proj.to_string());
}

// Both ends or neither.
fn read_colormap_range(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    if let (Some(lo), Some(hi)) = (r.f64(p, "colormap_lo_value"), r.f64(p, "colormap_hi_value")) {
        v.settings.colormap_range = [lo, hi];
    }
}
fn write_colormap_range(t: &mut Tree, p: &str, v: &ProjectVolume) {
    let [lo, hi] = v.settings.colormap_range;
    t.set(p, "colormap_lo_value", fmt_f64(lo));
    t.set(p, "colormap_hi_value", fmt_f64(hi));
}

// HEAD: 1 standard, 2 MIP. Legacy: 1 MIP, 2 white, 3 white MIP.
fn read_render_mode(r: &mut Reader, p: &str, ver: Version, v: &mut ProjectVolume) {
    let s = &mut v.settings;
    if ver.is_legacy() {
        let mode = r.i64(p, "mode").unwrap_or(0);
        s.render_mode = if mode == 1 || mode == 3 {
            RenderMode::Mip
        } else {
            RenderMode::Dvr
        };
        if mode == 2 || mode == 3 {
            s.color = [1.0; 3];
        }
    } else if let Some(m) = r.i64(p, "mode") {
        s.render_mode = if m == 2 {
            RenderMode::Mip
        } else {
            RenderMode::Dvr
        };
    }
}
fn write_render_mode(t: &mut Tree, p: &str, v: &ProjectVolume) {
    t.set(
        p,
        "mode",
        render_mode_id(v.settings.render_mode).to_string(),
    );
}

fn read_mix_override(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    v.settings.mix_override = r.i64(p, "channel_mix_mode").and_then(mix_from_id);
}
fn write_mix_override(t: &mut Tree, p: &str, v: &ProjectVolume) {
    if let Some(m) = v.settings.mix_override {
        t.set(p, "channel_mix_mode", m.id().to_string());
    }
}

// The ≤ 2.24 material: drives the renderer's legacy shading model (also kept in files this
// program writes, where HEAD ignores it); a legacy ambient sets the HEAD shading strength.
fn read_material(r: &mut Reader, p: &str, ver: Version, v: &mut ProjectVolume) {
    let s = &mut v.settings;
    let material: Vec<Option<f64>> = ["ambient", "diffuse", "specular", "shininess"]
        .iter()
        .map(|k| r.f64(p, k))
        .collect();
    if material.iter().all(Option::is_some) {
        s.legacy_shading = Some(std::array::from_fn(|i| material[i].unwrap_or(0.0)));
    }
    if let (true, Some(ambient)) = (ver.is_legacy(), material[0]) {
        s.shading_params[0] = (2.0 - ambient).clamp(0.0, 1.0);
    }
}
fn write_material(t: &mut Tree, p: &str, v: &ProjectVolume) {
    if let Some([a, d, sp, sh]) = v.settings.legacy_shading {
        t.set(p, "ambient", fmt_f64(a));
        t.set(p, "diffuse", fmt_f64(d));
        t.set(p, "specular", fmt_f64(sp));
        t.set(p, "shininess", fmt_f64(sh));
    }
}

fn read_mask_file(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    v.mask = r.string(p, "mask").filter(|m| !m.is_empty());
}
fn write_mask_file(t: &mut Tree, p: &str, v: &ProjectVolume) {
    if let Some(m) = &v.mask {
        t.set(p, "mask", m.clone());
    }
}

// Legacy `contrast` is HEAD's high offset.
fn read_legacy_contrast(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    let contrast = r.f64(p, "contrast").unwrap_or(1.0);
    v.settings.offsets = [0.0, contrast];
}

// Legacy `boundary` is HEAD's boundary low.
fn read_legacy_boundary(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    v.settings.boundary[0] = r.f64(p, "boundary").unwrap_or(0.0);
}

// Legacy `depth_ovrd = 2`: the channel mixes by depth.
fn read_legacy_depth(r: &mut Reader, p: &str, _: Version, v: &mut ProjectVolume) {
    if r.i64(p, "depth_ovrd") == Some(2) {
        v.settings.mix_override = Some(MixMode::Depth);
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_the_models_ranges_are_clamped_or_left_at_the_default() {
        let text = "ver_major=2\nver_minor=34\n[data/volume]\nnum=1\n[data/volume/0]\nname=a\n[data/volume/0/properties]\n3dgamma=0\nalpha=3\nluminance=-1\nsamplerate=-2\ncolormap=12\ncolormap_proj=5\n[views/0/properties]\naov=170\n";
        let p = crate::project::parse_str(text, std::path::Path::new("x.vrp")).unwrap();
        let s = &p.volumes[0].settings;
        let d = ChannelSettings::default();
        assert_eq!(s.gamma3d, d.gamma3d);
        assert_eq!(s.alpha, 1.0);
        assert_eq!(s.luminance, 0.0);
        assert_eq!(s.sample_rate, d.sample_rate);
        assert_eq!(s.colormap, d.colormap);
        assert_eq!(s.colormap_proj, 5);
        assert_eq!(p.view.camera.aov, 15.0);
        for key in ["3dgamma=0", "samplerate=-2", "colormap=12", "aov=170"] {
            assert!(
                p.warnings.iter().any(|w| w.contains(key)),
                "{key}: {:?}",
                p.warnings
            );
        }
        assert_eq!(p.warnings.len(), 4, "{:?}", p.warnings);
    }

    #[test]
    fn every_key_is_listed_once_and_legacy_keys_are_never_written() {
        let mut names: Vec<&str> = PROPERTIES.iter().map(|k| k.name).collect();
        names.sort_unstable();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n);
        for k in PROPERTIES {
            if k.era == Legacy {
                assert!(matches!(k.slot, Custom(_, None)), "{}", k.name);
            }
            if k.era == Head {
                // A legacy file's copy of a HEAD key is consumed by this one name.
                assert!(!matches!(k.slot, Custom(_, None)), "{}", k.name);
            }
        }
    }
}
