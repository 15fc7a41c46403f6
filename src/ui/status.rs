//! The status bar: frame progress, the running job with Cancel, the last log line.

use super::UiState;
use crate::app::AppState;
use imgui::{ProgressBar, Ui};

/// The status bar.
pub fn status_ui(ui: &Ui, _app: &AppState, st: &mut UiState) {
    ProgressBar::new(st.frame_fraction)
        .size([140.0, 0.0])
        .overlay_text(if st.frame_fraction >= 1.0 {
            "frame done"
        } else {
            "drawing"
        })
        .build(ui);
    ui.same_line();
    ui.text(&st.frame_text);
    if let Some((name, f, msg)) = &st.job {
        ui.same_line();
        ProgressBar::new(*f)
            .size([200.0, 0.0])
            .overlay_text(format!("{name}: {msg}"))
            .build(ui);
        ui.same_line();
        if ui.small_button("Cancel") {
            st.cancel_job = true;
        }
    }
    if let Some(last) = st.log.last() {
        ui.same_line();
        ui.text_disabled(last);
    }
}
