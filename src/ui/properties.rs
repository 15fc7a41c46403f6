//! The properties panel of the current channel: every render setting (§2.5–2.11).

use super::{color_f64, combo, slider_f64, UiState};
use crate::app::{AppCommand, AppState};
use crate::scene::{ChannelSettings, ColorMode, MixMode, RenderMode};
use imgui::{TreeNodeFlags, Ui};

use crate::scene::settings::COLORMAPS;

/// Colormap value sources by id (`ColormapProj`, §2.6); 0 is "disabled".
pub const PROJECTIONS: [&str; 12] = [
    "disabled",
    "intensity",
    "Z",
    "Y",
    "X",
    "T",
    "radial",
    "linear",
    "gradient magnitude",
    "normal",
    "intensity change since t-1",
    "speed (normal flow)",
];

const COLOR_MODES: [&str; 4] = ["disabled", "single colour", "colormap", "component"];

fn mode_index(m: ColorMode) -> usize {
    match m {
        ColorMode::Disabled => 0,
        ColorMode::SingleColor => 1,
        ColorMode::Colormap => 2,
        ColorMode::Component => 3,
    }
}

fn mode_of(i: usize) -> ColorMode {
    match i {
        0 => ColorMode::Disabled,
        2 => ColorMode::Colormap,
        3 => ColorMode::Component,
        _ => ColorMode::SingleColor,
    }
}

/// The properties panel.
pub fn properties_ui(ui: &Ui, app: &AppState, _st: &mut UiState, out: &mut Vec<AppCommand>) {
    let c = app.selected;
    let Some(ch) = app.scene.channels.get(c) else {
        ui.text("No channel: open a volume (File > Open volume).");
        return;
    };
    let src = &ch.source;
    let d = src.dims();
    ui.text(format!("{}  (channel {c})", ch.name));
    ui.text_disabled(format!(
        "{}×{}×{} {:?}, spacing {:.3} {:.3} {:.3}",
        d[0],
        d[1],
        d[2],
        src.sample_type(),
        src.spacing()[0],
        src.spacing()[1],
        src.spacing()[2]
    ));
    let mut s = ch.settings.clone();
    if edit_settings(ui, &mut s) && s != ch.settings {
        out.push(AppCommand::SetChannelSettings {
            channel: c,
            settings: Box::new(s),
        });
    }
}

/// Every widget of the panel over `s`; `true` when something changed.
pub fn edit_settings(ui: &Ui, s: &mut ChannelSettings) -> bool {
    let mut ch = false;
    ch |= ui.checkbox("Visible", &mut s.visible);
    ui.same_line();
    let mut mip = s.render_mode == RenderMode::Mip;
    if ui.checkbox("MIP", &mut mip) {
        s.render_mode = if mip {
            RenderMode::Mip
        } else {
            RenderMode::Dvr
        };
        ch = true;
    }
    ui.same_line();
    ch |= ui.checkbox("Invert", &mut s.invert);
    ch |= color_f64(ui, "Colour", &mut s.color);
    if ui.collapsing_header("Transfer function", TreeNodeFlags::DEFAULT_OPEN) {
        // FluoRender shows 1/gamma3d as "Gamma"; a value whose inverse is no gamma is ignored.
        let mut g = 1.0 / s.gamma3d;
        if slider_f64(ui, "Gamma", &mut g, 0.05, 10.0) {
            if let Ok(v) = crate::scene::range::GAMMA.check(1.0 / g) {
                s.gamma3d = v;
                ch = true;
            }
        }
        ch |= slider_f64(ui, "Low threshold", &mut s.lo_thresh, 0.0, 1.0);
        ch |= slider_f64(ui, "High threshold", &mut s.hi_thresh, 0.0, 1.0);
        ch |= slider_f64(ui, "Soft threshold", &mut s.soft_thresh, 0.0, 0.5);
        ch |= slider_f64(ui, "Low offset", &mut s.offsets[0], 0.0, 1.0);
        ch |= slider_f64(ui, "High offset (saturation)", &mut s.offsets[1], 0.0, 1.0);
        ch |= slider_f64(ui, "Boundary low", &mut s.boundary[0], 0.0, 1.0);
        ch |= slider_f64(ui, "Boundary high", &mut s.boundary[1], 0.0, 1.0);
        ch |= slider_f64(ui, "Boundary max", &mut s.boundary[2], 0.0, 1.0);
        ch |= slider_f64(ui, "Luminance", &mut s.luminance, 0.0, 2.0);
        ch |= ui.checkbox("Alpha", &mut s.alpha_enabled);
        ui.same_line();
        let mut transparent = s.alpha_power > 1.5;
        if ui.checkbox("Transparent", &mut transparent) {
            s.alpha_power = if transparent { 2.0 } else { 1.0 };
            ch = true;
        }
        ch |= slider_f64(ui, "Alpha value", &mut s.alpha, 0.0, 1.0);
        ch |= slider_f64(ui, "Sample rate", &mut s.sample_rate, 0.1, 10.0);
    }
    if ui.collapsing_header("Colour modes and colormap", TreeNodeFlags::empty()) {
        let mut m = mode_index(s.main_mode);
        if combo(ui, "Main colour", &mut m, &COLOR_MODES) {
            s.main_mode = mode_of(m);
            ch = true;
        }
        let mut mm = mode_index(s.mask_mode);
        if combo(ui, "Mask colour mode", &mut mm, &COLOR_MODES) {
            s.mask_mode = mode_of(mm);
            ch = true;
        }
        let mut auto_mask = s.mask_color.is_none();
        if ui.checkbox("Automatic mask colour", &mut auto_mask) {
            s.mask_color = if auto_mask {
                None
            } else {
                Some(crate::volume::color::hsv_to_rgb(0.0, 1.0, 1.0))
            };
            ch = true;
        }
        if let Some(mc) = s.mask_color.as_mut() {
            ch |= color_f64(ui, "Mask colour", mc);
        }
        let mut cm = (s.colormap as usize).min(COLORMAPS.len() - 1);
        if combo(ui, "Colormap", &mut cm, &COLORMAPS) {
            s.colormap = cm as u32;
            ch = true;
        }
        let mut pj = (s.colormap_proj as usize).min(PROJECTIONS.len() - 1);
        if combo(ui, "Value from", &mut pj, &PROJECTIONS) {
            s.colormap_proj = pj as u32;
            ch = true;
        }
        let mut inv = s.colormap_inv < 0.0;
        if ui.checkbox("Reverse colormap", &mut inv) {
            s.colormap_inv = if inv { -1.0 } else { 1.0 };
            ch = true;
        }
        ch |= slider_f64(ui, "Colormap low", &mut s.colormap_range[0], 0.0, 1.0);
        ch |= slider_f64(ui, "Colormap high", &mut s.colormap_range[1], 0.0, 1.0);
        if s.colormap_proj == 6 {
            for (i, l) in ["Centre x", "Centre y", "Centre z", "Radius"]
                .iter()
                .enumerate()
            {
                let mut v = s.colormap_radial[i] as f32;
                if ui.input_float(l, &mut v).build() {
                    s.colormap_radial[i] = v as f64;
                    ch = true;
                }
            }
        }
    }
    if ui.collapsing_header("Shading and shadow", TreeNodeFlags::empty()) {
        ch |= ui.checkbox("Shading", &mut s.shading);
        ch |= slider_f64(ui, "Shading strength", &mut s.shading_params[0], 0.0, 2.0);
        ch |= slider_f64(ui, "Shine", &mut s.shading_params[1], 0.0, 10.0);
        if s.legacy_shading.is_some() {
            let mut legacy = true;
            if ui.checkbox("FluoRender 2.24 lighting (from the project)", &mut legacy) {
                s.legacy_shading = None;
                ch = true;
            }
        }
        ch |= ui.checkbox("Shadow", &mut s.shadow);
        ch |= slider_f64(ui, "Shadow intensity", &mut s.shadow_intensity, 0.0, 1.0);
    }
    if ui.collapsing_header("Clipping", TreeNodeFlags::empty()) {
        for (i, l) in ["X min", "X max", "Y min", "Y max", "Z min", "Z max"]
            .iter()
            .enumerate()
        {
            ch |= slider_f64(ui, l, &mut s.clip[i], 0.0, 1.0);
        }
        if ui.small_button("Reset clipping") {
            s.clip = [0.0, 1.0, 0.0, 1.0, 0.0, 1.0];
            ch = true;
        }
    }
    if ui.collapsing_header("Mixing and display", TreeNodeFlags::empty()) {
        let items = ["follow group", "layered", "depth", "composite"];
        let mut i = match s.mix_override {
            None => 0,
            Some(MixMode::Layered) => 1,
            Some(MixMode::Depth) => 2,
            Some(MixMode::Composite) => 3,
        };
        if combo(ui, "Mix override", &mut i, &items) {
            s.mix_override = match i {
                1 => Some(MixMode::Layered),
                2 => Some(MixMode::Depth),
                3 => Some(MixMode::Composite),
                _ => None,
            };
            ch = true;
        }
        for (i, l) in ["Scale x", "Scale y", "Scale z"].iter().enumerate() {
            ch |= slider_f64(ui, l, &mut s.scaling[i], 0.1, 10.0);
        }
        ch |= ui.checkbox("Noise reduction", &mut s.noise_reduction);
        ch |= ui.checkbox("In legend", &mut s.legend);
    }
    ch
}
