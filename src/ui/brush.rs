//! The brush tool panel: modes, both radii, threshold and auto-threshold, iterations, edge
//! detect, occlusion test, undo/redo, extract/delete, mask saving.

use super::file_dialog::{FileDialog, Purpose};
use super::{slider_f64, UiState};
use crate::app::{AppCommand, AppState};
use crate::segment::SelectMode;
use imgui::Ui;

/// The modes offered, with their shortcut keys (1–8) and FluoRender's button names.
pub const MODES: [(SelectMode, &str, &str); 8] = [
    (SelectMode::Select, "Select", "add to the selection (1)"),
    (SelectMode::Isolate, "Isolate", "clear, then select (2)"),
    (
        SelectMode::Erase,
        "Unselect",
        "erase inside the outer disc (3)",
    ),
    (
        SelectMode::Diffuse,
        "Fine-tune",
        "grow the selection inside the stroke (4)",
    ),
    (
        SelectMode::Solid,
        "Solid",
        "everything under the inner disc, all depths (5)",
    ),
    (SelectMode::Grow, "Grow", "grow from the stroke's end (6)"),
    (SelectMode::Clear, "Clear", "clear the selection (7)"),
    (SelectMode::Invert, "Invert", "invert the selection (8)"),
];

/// Modes that act on the whole mask at once (a button press, no stroke).
pub fn is_instant(mode: SelectMode) -> bool {
    matches!(
        mode,
        SelectMode::Clear | SelectMode::Invert | SelectMode::All
    )
}

/// The stroke-less command of an instant mode.
pub fn instant_paint(app: &AppState, mode: SelectMode) -> AppCommand {
    AppCommand::Paint {
        mode,
        r1: app.brush.r1,
        r2: app.brush.r2,
        points: Vec::new(),
        iterations: app.brush.iterations,
        threshold: app.brush.params.threshold,
        params: Some(app.brush.params),
    }
}

/// The brush panel.
pub fn brush_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    let mut b = app.brush;
    let mut ch = false;
    if ui.checkbox("Paint in the view (B)", &mut st.brush_active) {
        st.stroke.clear();
    }
    ui.text_disabled("Left drag paints; Esc or B goes back to rotating.");
    for (i, (mode, name, tip)) in MODES.iter().enumerate() {
        if i % 4 != 0 {
            ui.same_line();
        }
        let active = b.mode == *mode && !is_instant(*mode);
        let _c =
            active.then(|| ui.push_style_color(imgui::StyleColor::Button, [0.2, 0.5, 0.9, 1.0]));
        if ui.button(name) {
            if is_instant(*mode) {
                out.push(instant_paint(app, *mode));
            } else {
                b.mode = *mode;
                st.brush_active = true;
                ch = true;
            }
        }
        if ui.is_item_hovered() {
            ui.tooltip_text(tip);
        }
    }
    ui.separator();
    ch |= slider_f64(ui, "Seed radius (px)", &mut b.r1, 1.0, 200.0);
    ch |= ui.checkbox("Grow radius", &mut b.params.use_size2);
    if b.params.use_size2 {
        ch |= slider_f64(ui, "Grow radius (px)", &mut b.r2, 1.0, 400.0);
    }
    if b.r2 < b.r1 {
        b.r2 = b.r1;
    }
    ch |= slider_f64(ui, "Threshold", &mut b.params.threshold, 0.0, 1.0);
    ui.same_line();
    if ui.small_button("Auto") {
        out.push(AppCommand::AutoThreshold);
    }
    let mut it = b.iterations as i32;
    if ui.slider("Iterations", 0, 100, &mut it) {
        b.iterations = it.max(0) as u32;
        ch = true;
    }
    for (label, n) in [("Weak", 10), ("Normal", 30), ("Strong", 60)] {
        if ui.small_button(label) {
            b.iterations = n;
            ch = true;
        }
        ui.same_line();
    }
    ui.new_line();
    ch |= ui.checkbox("Edge detect", &mut b.params.edge_detect);
    if b.params.edge_detect {
        ch |= slider_f64(ui, "Edge falloff", &mut b.params.gm_falloff, 0.0, 5.0);
    }
    ch |= ui.checkbox(
        "Occlusion test (hidden removal)",
        &mut b.params.hidden_removal,
    );
    ch |= slider_f64(ui, "Stamp spacing", &mut b.params.spacing, 0.02, 1.0);
    ch |= ui.checkbox("Pen pressure", &mut b.params.use_pressure);
    if ch && b != app.brush {
        out.push(AppCommand::SetBrush { brush: b });
    }
    ui.separator();
    if ui.button("Undo (Ctrl+Z)") {
        out.push(AppCommand::Undo);
    }
    ui.same_line();
    if ui.button("Redo (Ctrl+Y)") {
        out.push(AppCommand::Redo);
    }
    let c = app.selected;
    let selected = app.selected_voxels(c);
    ui.text(format!("Selected voxels: {selected}"));
    if ui.button("Extract") {
        out.push(AppCommand::Extract { delete: false });
    }
    if ui.is_item_hovered() {
        ui.tooltip_text("Copy the selected voxels into a new channel");
    }
    ui.same_line();
    if ui.button("Delete") {
        out.push(AppCommand::Extract { delete: true });
    }
    if ui.is_item_hovered() {
        ui.tooltip_text("A new channel without the selected voxels");
    }
    ui.same_line();
    if ui.button("Save mask...") {
        st.file_dialog = Some(FileDialog::save(Purpose::SaveMask, "mask.msk"));
    }
}
