//! The "Export movie" dialog: a rotation about an axis of the view, N frames over D degrees,
//! saved as PNG frames into a folder (the desktop loop records it, one frame per UI frame,
//! with progress and Cancel in the status bar).

use super::UiState;
use crate::app::{AppCommand, AppState, MovieAxis};
use imgui::{Condition, Ui};

/// What the dialog holds.
pub struct MovieDialog {
    /// Output folder.
    pub dir: String,
    /// Number of frames.
    pub frames: i32,
    /// Total rotation, degrees.
    pub degrees: f32,
    /// 0 = X, 1 = Y, 2 = Z.
    pub axis: usize,
}

impl Default for MovieDialog {
    fn default() -> Self {
        let dir = std::env::current_dir()
            .map(|d| d.join("movie").display().to_string())
            .unwrap_or_else(|_| "movie".into());
        Self {
            dir,
            frames: 36,
            degrees: 360.0,
            axis: 1,
        }
    }
}

/// Draws the dialog when it is open.
pub fn movie_dialog_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    let Some(mut d) = st.movie_dialog.take() else {
        return;
    };
    let mut open = true;
    let mut done = false;
    let display = ui.io().display_size;
    ui.window("Export movie")
        .opened(&mut open)
        .position([display[0] * 0.5, display[1] * 0.5], Condition::Appearing)
        .position_pivot([0.5, 0.5])
        .size([460.0, 190.0], Condition::Appearing)
        .focus_on_appearing(true)
        .build(|| {
            ui.input_text("Folder", &mut d.dir).build();
            ui.input_int("Frames", &mut d.frames).build();
            d.frames = d.frames.clamp(1, 100_000);
            ui.input_float("Degrees", &mut d.degrees).build();
            super::combo(ui, "Axis", &mut d.axis, &["X", "Y", "Z"]);
            let [w, h] = app.size;
            ui.text_disabled(format!(
                "{w}x{h} PNG frames frame_0000.png, ...; the camera is put back after"
            ));
            if ui.button("Export") {
                let dir = d.dir.trim();
                if dir.is_empty() {
                    st.log("export movie: give a folder");
                } else {
                    out.push(AppCommand::ExportMovie {
                        dir: dir.into(),
                        frames: d.frames as u32,
                        degrees: d.degrees as f64,
                        axis: [MovieAxis::X, MovieAxis::Y, MovieAxis::Z][d.axis.min(2)],
                    });
                    done = true;
                }
            }
            ui.same_line();
            if ui.button("Cancel") {
                done = true;
            }
        });
    if open && !done {
        st.movie_dialog = Some(d);
    }
}
