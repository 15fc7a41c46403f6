//! The data/layer tree: groups with their channels; select, show/hide, reorder by drag.

use super::UiState;
use crate::app::{AppCommand, AppState};
use imgui::{DragDropFlags, TreeNodeFlags, Ui};

/// Payload of a channel being dragged.
const DRAG_CHANNEL: &str = "FR_CHANNEL";

/// The layer tree panel.
pub fn layers_ui(ui: &Ui, app: &AppState, _st: &mut UiState, out: &mut Vec<AppCommand>) {
    let scene = &app.scene;
    ui.text(format!(
        "{} channels, {} shown",
        scene.channels.len(),
        scene.channels.iter().filter(|c| c.settings.visible).count()
    ));
    if ui.small_button("Show all") {
        for (i, c) in scene.channels.iter().enumerate() {
            if !c.settings.visible {
                out.push(AppCommand::SetVisible {
                    channel: i,
                    visible: true,
                });
            }
        }
    }
    ui.same_line();
    if ui.small_button("Show only current") {
        for (i, c) in scene.channels.iter().enumerate() {
            let want = i == app.selected;
            if c.settings.visible != want {
                out.push(AppCommand::SetVisible {
                    channel: i,
                    visible: want,
                });
            }
        }
    }
    ui.same_line();
    if ui.small_button("+ Group") {
        out.push(AppCommand::AddGroup);
    }
    ui.separator();
    ui.child_window("tree").build(|| {
        for (gi, g) in scene.groups.iter().enumerate() {
            let _id = ui.push_id_usize(gi);
            let mut visible = g.visible;
            if ui.checkbox("##gvis", &mut visible) {
                out.push(AppCommand::SetGroup {
                    group: gi,
                    mix: None,
                    tone: None,
                    visible: Some(visible),
                    name: None,
                });
            }
            ui.same_line();
            let node = ui
                .tree_node_config(format!("{} ({})###group", g.name, g.channels.len()))
                .flags(TreeNodeFlags::DEFAULT_OPEN)
                .push();
            // Dropping on the group header appends to the group.
            drop_target(ui, gi, g.channels.len(), out);
            if let Some(_node) = node {
                for (pos, &c) in g.channels.iter().enumerate() {
                    let Some(ch) = scene.channels.get(c) else {
                        continue;
                    };
                    let _cid = ui.push_id_usize(c + 1_000_000);
                    let mut vis = ch.settings.visible;
                    if ui.checkbox("##vis", &mut vis) {
                        out.push(AppCommand::SetVisible {
                            channel: c,
                            visible: vis,
                        });
                    }
                    ui.same_line();
                    let col = ch.settings.color.map(|v| v as f32);
                    ui.color_button_config("##col", [col[0], col[1], col[2], 1.0])
                        .size([12.0, 12.0])
                        .build();
                    ui.same_line();
                    let masked = scene.masks.get(&c).is_some_and(|m| m.mask.selected() > 0);
                    let label = format!("{}{}", ch.name, if masked { "  [mask]" } else { "" });
                    if ui
                        .selectable_config(&label)
                        .selected(app.selected == c)
                        .build()
                        && app.selected != c
                    {
                        out.push(AppCommand::SelectChannel { index: c });
                    }
                    if let Some(tip) = ui.drag_drop_source_config(DRAG_CHANNEL).begin_payload(c) {
                        ui.text(&ch.name);
                        tip.end();
                    }
                    drop_target(ui, gi, pos, out);
                }
            }
        }
    });
}

fn drop_target(ui: &Ui, group: usize, position: usize, out: &mut Vec<AppCommand>) {
    if let Some(target) = ui.drag_drop_target() {
        if let Some(Ok(p)) = target.accept_payload::<usize, _>(DRAG_CHANNEL, DragDropFlags::empty())
        {
            out.push(AppCommand::MoveChannel {
                channel: p.data,
                group,
                position,
            });
        }
        target.pop();
    }
}
