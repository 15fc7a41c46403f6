//! The render view: the volume image, camera control (left drag rotates, right or middle drag
//! pans, the wheel zooms), painting with the brush (both radii drawn at the cursor), and the
//! keyboard shortcuts.

use super::brush::{instant_paint, is_instant, MODES};
use super::file_dialog::{FileDialog, Purpose};
use super::{DesktopAction, Layout, UiState};
use crate::app::{AppCommand, AppState};
use imgui::{ButtonFlags, Condition, Key, MouseButton, TextureId, Ui};

/// Degrees of rotation per pixel of left drag.
pub const DEG_PER_PX: f64 = 0.5;
/// Zoom factor per wheel notch.
pub const ZOOM_PER_NOTCH: f64 = 1.1;

/// Draws the view window with `image` (the last rendered frame, `image_size` pixels) and turns
/// mouse input over it into commands. Returns the view's size in pixels (the renderer follows).
pub fn view_ui(
    ui: &Ui,
    layout: &Layout,
    app: &AppState,
    st: &mut UiState,
    out: &mut Vec<AppCommand>,
    image: Option<TextureId>,
) -> [u32; 2] {
    let mut size = [1, 1];
    let (pos, wsize) = layout.view;
    let padding = ui.push_style_var(imgui::StyleVar::WindowPadding([0.0, 0.0]));
    let border = ui.push_style_var(imgui::StyleVar::WindowBorderSize(0.0));
    ui.window("Render view")
        .position(pos, Condition::Always)
        .size(wsize, Condition::Always)
        .title_bar(false)
        .movable(false)
        .resizable(false)
        .scroll_bar(false)
        .scrollable(false)
        .bring_to_front_on_focus(false)
        .build(|| {
            let origin = ui.cursor_screen_pos();
            let avail = ui.content_region_avail();
            size = [avail[0].max(1.0) as u32, avail[1].max(1.0) as u32];
            let area = [size[0] as f32, size[1] as f32];
            ui.invisible_button_flags(
                "view",
                area,
                ButtonFlags::MOUSE_BUTTON_LEFT
                    | ButtonFlags::MOUSE_BUTTON_RIGHT
                    | ButtonFlags::MOUSE_BUTTON_MIDDLE,
            );
            let hovered = ui.is_item_hovered();
            let active = ui.is_item_active();
            let draw = ui.get_window_draw_list();
            if let Some(tex) = image {
                // GL rows run bottom-up.
                draw.add_image(tex, origin, [origin[0] + area[0], origin[1] + area[1]])
                    .uv_min([0.0, 1.0])
                    .uv_max([1.0, 0.0])
                    .build();
            }
            let io = ui.io();
            let mouse = io.mouse_pos;
            let local = [(mouse[0] - origin[0]) as f64, (mouse[1] - origin[1]) as f64];
            let delta = io.mouse_delta;
            st.interacting = false;
            if active && ui.is_mouse_down(MouseButton::Left) {
                if st.brush_active {
                    let far_enough = st
                        .stroke
                        .last()
                        .is_none_or(|p| (p[0] - local[0]).hypot(p[1] - local[1]) >= 1.0);
                    if far_enough {
                        st.stroke.push([local[0], local[1], 1.0]);
                    }
                } else if st.analysis.ruler_active {
                    // A click places a ruler point (below); dragging does nothing.
                } else if delta != [0.0, 0.0] {
                    st.interacting = true;
                    out.push(AppCommand::Orbit {
                        dx: delta[0] as f64 * DEG_PER_PX,
                        dy: delta[1] as f64 * DEG_PER_PX,
                    });
                }
            }
            if active
                && (ui.is_mouse_down(MouseButton::Right) || ui.is_mouse_down(MouseButton::Middle))
                && delta != [0.0, 0.0]
            {
                st.interacting = true;
                out.push(AppCommand::Pan {
                    dx: delta[0] as f64,
                    dy: delta[1] as f64,
                });
            }
            if ui.is_mouse_released(MouseButton::Left) && !st.stroke.is_empty() {
                let b = app.brush;
                out.push(AppCommand::Paint {
                    mode: b.mode,
                    r1: b.r1,
                    r2: b.r2,
                    points: st.stroke.drain(..).map(|p| p.to_vec()).collect(),
                    iterations: b.iterations,
                    threshold: b.params.threshold,
                    params: Some(b.params),
                });
            }
            if st.analysis.ruler_active
                && !st.brush_active
                && hovered
                && ui.is_mouse_clicked(MouseButton::Left)
            {
                out.push(super::analysis::ruler_click(st, local[0], local[1]));
            }
            super::analysis::overlay(&draw, origin, area, app, st);
            if hovered && io.mouse_wheel != 0.0 {
                st.interacting = true;
                out.push(AppCommand::Zoom {
                    factor: ZOOM_PER_NOTCH.powf(io.mouse_wheel as f64),
                });
            }
            if st.brush_active {
                // The stroke so far and both radii at the cursor.
                let stroke_col = [1.0, 0.8, 0.2, 0.6];
                for w in st.stroke.windows(2) {
                    draw.add_line(
                        [origin[0] + w[0][0] as f32, origin[1] + w[0][1] as f32],
                        [origin[0] + w[1][0] as f32, origin[1] + w[1][1] as f32],
                        stroke_col,
                    )
                    .thickness((app.brush.r1 * 2.0) as f32)
                    .build();
                }
                if hovered || active {
                    draw.add_circle(mouse, app.brush.r1 as f32, [1.0, 1.0, 1.0, 0.9])
                        .num_segments(48)
                        .build();
                    if app.brush.params.use_size2 {
                        draw.add_circle(mouse, app.brush.r2 as f32, [1.0, 1.0, 0.3, 0.7])
                            .num_segments(64)
                            .build();
                    }
                }
                let name = MODES
                    .iter()
                    .find(|m| m.0 == app.brush.mode)
                    .map(|m| m.1)
                    .unwrap_or("?");
                draw.add_text(
                    [origin[0] + 8.0, origin[1] + 8.0],
                    [1.0, 1.0, 0.4, 1.0],
                    format!("Brush: {name}  (B or Esc: rotate)"),
                );
            }
        });
    drop(border);
    drop(padding);
    shortcuts(ui, app, st, out);
    size
}

/// Keyboard shortcuts (ignored while a text field has the keyboard).
fn shortcuts(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    let io = ui.io();
    if io.want_text_input || st.file_dialog.is_some() {
        return;
    }
    let ctrl = io.key_ctrl;
    if ctrl && ui.is_key_pressed(Key::Z) {
        out.push(if io.key_shift {
            AppCommand::Redo
        } else {
            AppCommand::Undo
        });
    }
    if ctrl && ui.is_key_pressed(Key::Y) {
        out.push(AppCommand::Redo);
    }
    if ctrl && ui.is_key_pressed(Key::Q) {
        st.desktop.push(DesktopAction::Quit);
    }
    if ui.is_key_pressed(Key::F12) {
        st.file_dialog = Some(FileDialog::save(Purpose::Screenshot, "view.png"));
    }
    if ctrl {
        return;
    }
    if ui.is_key_pressed(Key::B) {
        st.brush_active = !st.brush_active;
        st.stroke.clear();
    }
    if ui.is_key_pressed(Key::Escape) {
        st.brush_active = false;
        st.stroke.clear();
        st.analysis.ruler_active = false;
    }
    if ui.is_key_pressed(Key::R) {
        st.analysis.ruler_active = !st.analysis.ruler_active;
        if st.analysis.ruler_active {
            st.brush_active = false;
        }
    }
    if ui.is_key_pressed(Key::Enter) && app.rulers.pending.is_some() {
        out.push(AppCommand::FinishRuler);
    }
    let keys = [
        Key::Alpha1,
        Key::Alpha2,
        Key::Alpha3,
        Key::Alpha4,
        Key::Alpha5,
        Key::Alpha6,
        Key::Alpha7,
        Key::Alpha8,
    ];
    for (k, (mode, _, _)) in keys.iter().zip(MODES.iter()) {
        if ui.is_key_pressed(*k) {
            if is_instant(*mode) {
                out.push(instant_paint(app, *mode));
            } else {
                let mut b = app.brush;
                b.mode = *mode;
                out.push(AppCommand::SetBrush { brush: b });
                st.brush_active = true;
            }
        }
    }
}
