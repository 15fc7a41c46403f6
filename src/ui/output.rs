//! Output adjustment (tone mapping, §2.15) of the current channel, its group and the view, in
//! FluoRender's UI units: gamma shown as 1/γ, luminance as (b−1)·256, equalization as e·100.

use super::UiState;
use crate::app::{AppCommand, AppState};
use crate::scene::ToneMap;
use imgui::Ui;

/// Edits `t` in FluoRender's units; `linked` edits the three components together.
fn tone_ui(ui: &Ui, id: &str, t: &mut ToneMap, linked: &mut bool) -> bool {
    let _id = ui.push_id(id);
    let mut ch = false;
    ui.checkbox("Same for R, G, B", linked);
    let comps: &[(usize, &str)] = if *linked {
        &[(0, "")]
    } else {
        &[(0, " R"), (1, " G"), (2, " B")]
    };
    for &(k, suffix) in comps {
        let mut g = (1.0 / t.gamma[k].max(1e-6)) as f32;
        if ui.slider(format!("Gamma{suffix}"), 0.1, 10.0, &mut g) {
            t.gamma[k] = 1.0 / (g as f64).max(0.01);
            ch = true;
        }
        let mut l = ((t.brightness[k] - 1.0) * 256.0) as f32;
        if ui.slider(format!("Luminance{suffix}"), -256.0, 256.0, &mut l) {
            t.brightness[k] = l as f64 / 256.0 + 1.0;
            ch = true;
        }
        let mut e = (t.hdr[k] * 100.0) as f32;
        if ui.slider(format!("Equalization{suffix}"), 0.0, 100.0, &mut e) {
            t.hdr[k] = e as f64 / 100.0;
            ch = true;
        }
    }
    if *linked && ch {
        t.gamma = [t.gamma[0]; 3];
        t.brightness = [t.brightness[0]; 3];
        t.hdr = [t.hdr[0]; 3];
    }
    ch
}

/// Per-panel link state of the three tone editors.
#[derive(Clone, Copy, Debug)]
pub struct Links(pub [bool; 3]);

impl Default for Links {
    fn default() -> Self {
        Self([true; 3])
    }
}

/// The output adjustment panel.
pub fn output_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    let links = &mut st.tone_links;
    let c = app.selected;
    if let Some(ch) = app.scene.channels.get(c) {
        ui.text(format!("Channel: {}", ch.name));
        let mut s = ch.settings.clone();
        if tone_ui(ui, "channel", &mut s.tone, &mut links.0[0]) {
            out.push(AppCommand::SetChannelSettings {
                channel: c,
                settings: Box::new(s),
            });
        }
        ui.separator();
        if let Some((gi, g)) = app
            .scene
            .groups
            .iter()
            .enumerate()
            .find(|(_, g)| g.channels.contains(&c))
        {
            ui.text(format!("Group: {} (sets each of its channels)", g.name));
            let mut t = g.tone;
            if tone_ui(ui, "group", &mut t, &mut links.0[1]) {
                out.push(AppCommand::SetGroup {
                    group: gi,
                    mix: None,
                    tone: Some(t),
                    visible: None,
                    name: None,
                });
            }
            ui.separator();
        }
    }
    ui.text("View");
    let mut t = app.scene.tone;
    if tone_ui(ui, "view", &mut t, &mut links.0[2]) {
        super::view_settings::view(out, |v| v.tone = Some(t));
    }
    if ui.button("Reset view adjustment") {
        super::view_settings::view(out, |v| v.tone = Some(ToneMap::default()));
    }
}
