//! View settings: mix mode, background, projection, depth attenuation, clipping of all channels.

use super::{color_f64, combo, slider_f64, UiState};
use crate::app::{AppCommand, AppState};
use crate::scene::{Fog, MixMode, ToneMap};
use imgui::Ui;

const MIX: [&str; 3] = ["layered", "depth", "composite"];

fn mix_index(m: MixMode) -> usize {
    match m {
        MixMode::Layered => 0,
        MixMode::Depth => 1,
        MixMode::Composite => 2,
    }
}

fn mix_of(i: usize) -> MixMode {
    match i {
        0 => MixMode::Layered,
        1 => MixMode::Depth,
        _ => MixMode::Composite,
    }
}

/// Pushes a [`AppCommand::SetView`] of what `f` sets (the rest stays).
pub(super) fn view(out: &mut Vec<AppCommand>, f: impl FnOnce(&mut ViewChange)) {
    let mut v = ViewChange::default();
    f(&mut v);
    out.push(AppCommand::SetView {
        mix: v.mix,
        background: v.background,
        tone: v.tone,
        fog: v.fog,
        perspective: v.perspective,
        aov: v.aov,
    });
}

/// The view settings one [`AppCommand::SetView`] changes (`None`: stays).
#[derive(Default)]
pub(super) struct ViewChange {
    pub(super) mix: Option<MixMode>,
    pub(super) background: Option<[f64; 3]>,
    pub(super) tone: Option<ToneMap>,
    pub(super) fog: Option<Fog>,
    pub(super) perspective: Option<bool>,
    pub(super) aov: Option<f64>,
}

/// The view settings panel.
pub fn view_settings_ui(ui: &Ui, app: &AppState, _st: &mut UiState, out: &mut Vec<AppCommand>) {
    let sc = &app.scene;
    let mut m = mix_index(sc.mix);
    if combo(ui, "View mix mode", &mut m, &MIX) {
        view(out, |v| v.mix = Some(mix_of(m)));
    }
    for (gi, g) in sc.groups.iter().enumerate() {
        let mut gm = mix_index(g.mix);
        if combo(ui, &format!("{} mix", g.name), &mut gm, &MIX) {
            out.push(AppCommand::SetGroup {
                group: gi,
                mix: Some(mix_of(gm)),
                tone: None,
                visible: None,
                name: None,
            });
        }
    }
    let mut bg = sc.background;
    if color_f64(ui, "Background", &mut bg) {
        view(out, |v| v.background = Some(bg));
    }
    ui.separator();
    let mut persp = sc.camera.perspective;
    if ui.checkbox("Perspective", &mut persp) {
        view(out, |v| v.perspective = Some(persp));
    }
    let mut aov = sc.camera.aov;
    if slider_f64(ui, "Angle of view", &mut aov, 5.0, 90.0) {
        view(out, |v| v.aov = Some(aov));
    }
    ui.text(format!("Zoom {:.2}", sc.camera.scale));
    ui.same_line();
    if ui.small_button("Reset view") {
        out.push(AppCommand::ResetView);
    }
    ui.separator();
    let mut fog = sc.fog;
    let mut fch = ui.checkbox("Depth attenuation", &mut fog.enabled);
    fch |= slider_f64(ui, "Attenuation", &mut fog.intensity, 0.0, 1.0);
    if fch {
        view(out, |v| v.fog = Some(fog));
    }
    ui.separator();
    ui.text("Clipping (all channels)");
    let Some(first) = sc.channels.first() else {
        return;
    };
    let mut clip = first.settings.clip;
    let mut cch = false;
    for (i, l) in ["X min", "X max", "Y min", "Y max", "Z min", "Z max"]
        .iter()
        .enumerate()
    {
        cch |= slider_f64(ui, &format!("{l}##all"), &mut clip[i], 0.0, 1.0);
    }
    if ui.small_button("Reset all clipping") {
        clip = [0.0, 1.0, 0.0, 1.0, 0.0, 1.0];
        cch = true;
    }
    if cch {
        for (c, ch) in sc.channels.iter().enumerate() {
            if ch.settings.clip != clip {
                let mut s = ch.settings.clone();
                s.clip = clip;
                out.push(AppCommand::SetChannelSettings {
                    channel: c,
                    settings: Box::new(s),
                });
            }
        }
    }
}
