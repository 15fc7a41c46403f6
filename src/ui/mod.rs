//! imgui panels of the desktop application.
//!
//! Each panel is a function `*_ui(ui, app, st, out)`: it reads the [`AppState`], keeps its own
//! widget state in [`UiState`], and pushes the [`AppCommand`]s the user asked for onto `out`.
//! Panels never call GL and never change the state themselves; the desktop loop
//! ([`crate::desktop`]) applies the commands, so a panel's effect is exactly what a script line
//! would do. `ui` imports `app` (the commands and the state it reads); `app` knows nothing of
//! `ui`.
//!
//! ## Files
//!
//! ```text
//! menu.rs (File menu, keys) · render_view.rs (the view: rotate, pan, zoom, paint, rulers)
//! layers.rs (workspace) │ properties.rs · output.rs · view_settings.rs · brush.rs ·
//! analysis.rs · kernel.rs (the tool tabs) │ status.rs (frame, job, Cancel)
//! file_dialog.rs · movie.rs (dialogs) ─► AppCommands, or DesktopActions for the loop
//! ```
//!
//! ## Deliberate differences from FluoRender
//!
//! * Values are shown in FluoRender's units (gamma as 1/γ, luminance as (b−1)·256) but the
//!   ranges are the model's: a 1/γ whose inverse is no gamma is ignored, and the settings a
//!   panel emits are checked when they are applied.
//! * A brush stroke is sent once, when the button is released, as one `paint` command.
//!
//! ## Where it fails (each case has a test)
//!
//! * Idle frames emit nothing, and every drag, click and key emits the command a script line
//!   would (`tests::panels_emit_the_commands_the_user_asks_for`, no window or GL needed).
//! * File names match extensions whatever their case (`file_dialog::tests`).

pub mod analysis;
pub mod brush;
pub mod file_dialog;
pub mod kernel;
pub mod layers;
pub mod menu;
pub mod movie;
pub mod output;
pub mod properties;
pub mod render_view;
pub mod status;
pub mod view_settings;

use crate::app::{AppCommand, AppState};
use imgui::Ui;

/// Transient state of the panels (what is typed, dragged, open).
#[derive(Default)]
pub struct UiState {
    /// The brush tool is active: left drag paints instead of rotating.
    pub brush_active: bool,
    /// Points of the stroke being drawn (view pixels, pressure).
    pub stroke: Vec<[f64; 3]>,
    /// The file dialog, when open.
    pub file_dialog: Option<file_dialog::FileDialog>,
    /// Log lines, newest last.
    pub log: Vec<String>,
    /// The log window is shown.
    pub show_log: bool,
    /// Closing was asked for while there are unsaved changes.
    pub confirm_close: bool,
    /// The user confirmed closing.
    pub close_now: bool,
    /// A frame summary for the status bar.
    pub frame_text: String,
    /// Fraction of the current frame drawn.
    pub frame_fraction: f32,
    /// Running job: name, fraction, message (the status bar shows it with Cancel).
    pub job: Option<(String, f32, String)>,
    /// Cancel pressed for the running job.
    pub cancel_job: bool,
    /// The camera is being dragged (the renderer draws at interactive quality).
    pub interacting: bool,
    /// The tone editors (channel, group, view) edit R, G and B together.
    pub tone_links: output::Links,
    /// A tab of the tool panel to bring to the front once (lower-case name).
    pub show_panel: Option<String>,
    /// Actions the desktop loop handles itself (window screenshot, movie export).
    pub desktop: Vec<DesktopAction>,
    /// The kernel editor's text and file.
    pub kernel: kernel::KernelEditor,
    /// The movie export dialog, when open.
    pub movie_dialog: Option<movie::MovieDialog>,
    /// The analysis and rulers panels (the ruler tool's state included).
    pub analysis: analysis::AnalysisUi,
}

/// What a panel asks of the desktop loop rather than of the state.
#[derive(Clone, Debug, PartialEq)]
pub enum DesktopAction {
    /// Save the whole window (panels included) as a PNG.
    WindowScreenshot(std::path::PathBuf),
    /// Quit (after the unsaved-changes question).
    Quit,
}

impl UiState {
    /// Adds a log line.
    pub fn log(&mut self, line: impl Into<String>) {
        let line = line.into();
        tracing::info!("{line}");
        self.log.push(line);
        if self.log.len() > 500 {
            self.log.remove(0);
        }
    }
}

/// Width of the left (layers) column, pixels.
pub const LEFT_W: f32 = 270.0;
/// Width of the right (properties) column, pixels.
pub const RIGHT_W: f32 = 400.0;
/// Height of the status bar, pixels.
pub const STATUS_H: f32 = 30.0;

/// Where the panels go in a window of `size` (logical pixels) below a menu bar `menu_h` high.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Left column: position, size.
    pub left: ([f32; 2], [f32; 2]),
    /// Render view: position, size.
    pub view: ([f32; 2], [f32; 2]),
    /// Right column: position, size.
    pub right: ([f32; 2], [f32; 2]),
    /// Status bar: position, size.
    pub status: ([f32; 2], [f32; 2]),
}

impl Layout {
    /// The layout of a window of `size` below a menu bar `menu_h` high.
    pub fn of(size: [f32; 2], menu_h: f32) -> Self {
        let [w, h] = size;
        let body_h = (h - menu_h - STATUS_H).max(1.0);
        let view_w = (w - LEFT_W - RIGHT_W).max(1.0);
        Self {
            left: ([0.0, menu_h], [LEFT_W, body_h]),
            view: ([LEFT_W, menu_h], [view_w, body_h]),
            right: ([LEFT_W + view_w, menu_h], [RIGHT_W, body_h]),
            status: ([0.0, menu_h + body_h], [w, STATUS_H]),
        }
    }

    /// The window size whose render view is `view` pixels (for `--script` sizes).
    pub fn window_for_view(view: [u32; 2], menu_h: f32) -> [u32; 2] {
        [
            view[0] + (LEFT_W + RIGHT_W) as u32,
            view[1] + (menu_h + STATUS_H) as u32,
        ]
    }
}

/// Height of the main menu bar with imgui's default font and style.
pub const MENU_H: f32 = 19.0;

/// Draws every panel of the window (not the render view's image, which the caller places with
/// [`render_view::view_ui`]).
pub fn panels_ui(
    ui: &Ui,
    layout: &Layout,
    app: &AppState,
    st: &mut UiState,
    out: &mut Vec<AppCommand>,
) {
    use imgui::Condition;
    menu::menu_ui(ui, app, st, out);
    let fixed = |name: &'static str, (pos, size): ([f32; 2], [f32; 2])| {
        ui.window(name)
            .position(pos, Condition::Always)
            .size(size, Condition::Always)
            .movable(false)
            .resizable(false)
            .collapsible(false)
    };
    fixed("Workspace", layout.left).build(|| layers::layers_ui(ui, app, st, out));
    fixed("Tools", layout.right).build(|| {
        // Widgets take 60 % of the column, labels the rest.
        let _w = ui.push_item_width(RIGHT_W * 0.6);
        if let Some(_bar) =
            ui.tab_bar_with_flags("tools", imgui::TabBarFlags::FITTING_POLICY_SCROLL)
        {
            let want = st.show_panel.take();
            let tab = |name: &str| {
                let flags = if want.as_deref() == Some(&name.to_ascii_lowercase()) {
                    imgui::TabItemFlags::SET_SELECTED
                } else {
                    imgui::TabItemFlags::empty()
                };
                ui.tab_item_with_flags(name, None, flags)
            };
            if let Some(_t) = tab("Properties") {
                properties::properties_ui(ui, app, st, out);
            }
            if let Some(_t) = tab("Output") {
                output::output_ui(ui, app, st, out);
            }
            if let Some(_t) = tab("View") {
                view_settings::view_settings_ui(ui, app, st, out);
            }
            if let Some(_t) = tab("Brush") {
                brush::brush_ui(ui, app, st, out);
            }
            if let Some(_t) = tab("Kernel") {
                kernel::kernel_ui(ui, app, st, out);
            }
            if let Some(_t) = tab("Analysis") {
                analysis::analysis_ui(ui, app, st, out);
            }
            if let Some(_t) = tab("Rulers") {
                analysis::rulers_ui(ui, app, st, out);
            }
        }
    });
    ui.window("Status")
        .position(layout.status.0, Condition::Always)
        .size(layout.status.1, Condition::Always)
        .title_bar(false)
        .movable(false)
        .resizable(false)
        .scroll_bar(false)
        .build(|| status::status_ui(ui, app, st));
    if let Some(mut d) = st.file_dialog.take() {
        match d.ui(ui) {
            file_dialog::DialogResult::Open => st.file_dialog = Some(d),
            file_dialog::DialogResult::Cancelled => {}
            file_dialog::DialogResult::Chosen(paths) => {
                menu::file_chosen(d.purpose, paths, app, st, out);
            }
        }
    }
    if st.show_log {
        let mut open = true;
        ui.window("Log")
            .opened(&mut open)
            .size([600.0, 300.0], Condition::FirstUseEver)
            .build(|| {
                for l in &st.log {
                    ui.text_wrapped(l);
                }
                if ui.scroll_y() >= ui.scroll_max_y() {
                    ui.set_scroll_here_y_with_ratio(1.0);
                }
            });
        st.show_log = open;
    }
    movie::movie_dialog_ui(ui, app, st, out);
    menu::confirm_close_ui(ui, app, st);
}

/// A slider over an `f64` (imgui edits `f32`).
pub fn slider_f64(ui: &Ui, label: &str, v: &mut f64, min: f64, max: f64) -> bool {
    let mut f = *v as f32;
    if ui.slider(label, min as f32, max as f32, &mut f) {
        *v = f as f64;
        true
    } else {
        false
    }
}

/// A colour editor over `[f64; 3]`.
pub fn color_f64(ui: &Ui, label: &str, v: &mut [f64; 3]) -> bool {
    let mut f = v.map(|x| x as f32);
    if ui.color_edit3(label, &mut f) {
        *v = f.map(f64::from);
        true
    } else {
        false
    }
}

/// A combo box over a list of names; `true` when the choice changed.
pub fn combo(ui: &Ui, label: &str, index: &mut usize, items: &[&str]) -> bool {
    ui.combo_simple_string(label, index, items)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    //! The panels driven by synthetic input, without a window or GL: what commands come out.
    use super::*;
    use crate::scene::Scene;
    use imgui::{Key, MouseButton};

    /// imgui has one global context; the tests take turns.
    static IMGUI: std::sync::Mutex<()> = std::sync::Mutex::new(());

    const DISPLAY: [f32; 2] = [1200.0, 800.0];

    struct Harness {
        ctx: imgui::Context,
    }

    impl Harness {
        fn new() -> Self {
            let mut ctx = imgui::Context::create();
            ctx.set_ini_filename(None);
            ctx.fonts().build_rgba32_texture();
            Self { ctx }
        }

        fn frame(
            &mut self,
            app: &AppState,
            st: &mut UiState,
            input: impl FnOnce(&mut imgui::Io),
        ) -> Vec<AppCommand> {
            let io = self.ctx.io_mut();
            io.display_size = DISPLAY;
            io.update_delta_time(std::time::Duration::from_millis(16));
            input(io);
            let ui = self.ctx.new_frame();
            let layout = Layout::of(DISPLAY, MENU_H);
            let mut out = Vec::new();
            render_view::view_ui(ui, &layout, app, st, &mut out, None);
            panels_ui(ui, &layout, app, st, &mut out);
            self.ctx.render();
            out
        }
    }

    fn view_centre() -> [f32; 2] {
        let (p, s) = Layout::of(DISPLAY, MENU_H).view;
        [p[0] + s[0] / 2.0, p[1] + s[1] / 2.0]
    }

    #[test]
    fn panels_emit_the_commands_the_user_asks_for() {
        let _turn = IMGUI.lock().unwrap_or_else(|e| e.into_inner());
        let mut h = Harness::new();
        let app = AppState::new(
            Scene::demo(&crate::volume::demo::DemoAtlas::with_channels(3)),
            [512, 512],
        );
        let mut st = UiState::default();
        // Idle frames change nothing.
        for _ in 0..3 {
            assert_eq!(h.frame(&app, &mut st, |_| {}), vec![]);
        }
        let c = view_centre();
        // Left drag in the view rotates.
        h.frame(&app, &mut st, |io| io.add_mouse_pos_event(c));
        h.frame(&app, &mut st, |io| {
            io.add_mouse_button_event(MouseButton::Left, true)
        });
        let out = h.frame(&app, &mut st, |io| {
            io.add_mouse_pos_event([c[0] + 10.0, c[1]])
        });
        assert!(
            out.iter()
                .any(|o| matches!(o, AppCommand::Orbit { dx, .. } if *dx > 0.0)),
            "{out:?}"
        );
        h.frame(&app, &mut st, |io| {
            io.add_mouse_button_event(MouseButton::Left, false)
        });
        // Right drag pans.
        h.frame(&app, &mut st, |io| {
            io.add_mouse_button_event(MouseButton::Right, true)
        });
        let out = h.frame(&app, &mut st, |io| {
            io.add_mouse_pos_event([c[0], c[1] + 7.0])
        });
        assert!(
            out.iter()
                .any(|o| matches!(o, AppCommand::Pan { dy, .. } if (*dy - 7.0).abs() < 1e-3)),
            "{out:?}"
        );
        h.frame(&app, &mut st, |io| {
            io.add_mouse_button_event(MouseButton::Right, false)
        });
        // The wheel zooms.
        let out = h.frame(&app, &mut st, |io| io.add_mouse_wheel_event([0.0, 1.0]));
        assert!(
            out.iter().any(
                |o| matches!(o, AppCommand::Zoom { factor } if (*factor - render_view::ZOOM_PER_NOTCH).abs() < 1e-9)
            ),
            "{out:?}"
        );
        // B turns the brush on; a left drag is then a stroke, applied on release.
        h.frame(&app, &mut st, |io| io.add_key_event(Key::B, true));
        h.frame(&app, &mut st, |io| io.add_key_event(Key::B, false));
        assert!(st.brush_active);
        h.frame(&app, &mut st, |io| {
            io.add_mouse_button_event(MouseButton::Left, true)
        });
        h.frame(&app, &mut st, |io| {
            io.add_mouse_pos_event([c[0] + 20.0, c[1] + 3.0])
        });
        h.frame(&app, &mut st, |io| {
            io.add_mouse_pos_event([c[0] + 30.0, c[1] + 3.0])
        });
        let out = h.frame(&app, &mut st, |io| {
            io.add_mouse_button_event(MouseButton::Left, false)
        });
        let paint = out
            .iter()
            .find_map(|o| match o {
                AppCommand::Paint { points, r1, r2, .. } => Some((points.clone(), *r1, *r2)),
                _ => None,
            })
            .unwrap_or_else(|| panic!("no paint in {out:?}"));
        assert!(paint.0.len() >= 2, "{paint:?}");
        assert_eq!((paint.1, paint.2), (app.brush.r1, app.brush.r2));
        let (vp, _) = Layout::of(DISPLAY, MENU_H).view;
        let last = paint.0.last().unwrap();
        assert!(
            (last[0] - (c[0] + 30.0 - vp[0]) as f64).abs() < 1e-3,
            "stroke points are view pixels: {last:?}"
        );
        // Shortcuts: 3 picks the unselect brush, Ctrl+Z undoes.
        let mut out = h.frame(&app, &mut st, |io| io.add_key_event(Key::Alpha3, true));
        out.extend(h.frame(&app, &mut st, |io| io.add_key_event(Key::Alpha3, false)));
        assert!(
            out.iter().any(|o| matches!(
                o,
                AppCommand::SetBrush { brush } if brush.mode == crate::segment::SelectMode::Erase
            )),
            "{out:?}"
        );
        h.frame(&app, &mut st, |io| {
            io.add_key_event(Key::ModCtrl, true);
            io.add_key_event(Key::LeftCtrl, true);
        });
        let out = h.frame(&app, &mut st, |io| io.add_key_event(Key::Z, true));
        assert!(out.contains(&AppCommand::Undo), "{out:?}");
    }
}
