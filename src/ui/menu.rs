//! The main menu bar, what a file dialog's choice does, and the unsaved-changes question.

use super::file_dialog::{FileDialog, Purpose};
use super::{DesktopAction, UiState};
use crate::app::{AppCommand, AppState};
use imgui::Ui;
use std::path::PathBuf;

/// The main menu bar.
pub fn menu_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    ui.main_menu_bar(|| {
        ui.menu("File", || {
            if ui.menu_item("Open volume...") {
                st.file_dialog = Some(FileDialog::open(Purpose::OpenVolume));
            }
            if ui.menu_item("Open project...") {
                st.file_dialog = Some(FileDialog::open(Purpose::OpenProject));
            }
            if ui.menu_item("Open kernel...") {
                st.file_dialog = Some(FileDialog::open(Purpose::OpenKernel));
            }
            if ui.menu_item("Load the demo atlas") {
                out.push(AppCommand::LoadDemo {
                    channels: crate::volume::demo::DEFAULT_CHANNELS,
                });
            }
            ui.separator();
            if ui.menu_item("Save project") {
                match app.project.as_ref().map(|p| p.project.file.clone()) {
                    Some(path) if !path.as_os_str().is_empty() => {
                        out.push(AppCommand::SaveProject { path })
                    }
                    _ => {
                        st.file_dialog = Some(FileDialog::save(Purpose::SaveProject, "project.vrp"))
                    }
                }
            }
            if ui.menu_item("Save project as...") {
                st.file_dialog = Some(FileDialog::save(Purpose::SaveProject, "project.vrp"));
            }
            if ui.menu_item("Save mask...") {
                st.file_dialog = Some(FileDialog::save(Purpose::SaveMask, "mask.msk"));
            }
            if ui
                .menu_item_config("Screenshot of the view...")
                .shortcut("F12")
                .build()
            {
                st.file_dialog = Some(FileDialog::save(Purpose::Screenshot, "view.png"));
            }
            if ui.menu_item("Screenshot of the window...") {
                st.file_dialog = Some(FileDialog::save(Purpose::WindowScreenshot, "window.png"));
            }
            if ui.menu_item("Export movie...") {
                st.movie_dialog = Some(super::movie::MovieDialog::default());
            }
            ui.separator();
            if ui.menu_item_config("Quit").shortcut("Ctrl+Q").build() {
                st.desktop.push(DesktopAction::Quit);
            }
        });
        ui.menu("Edit", || {
            if ui.menu_item_config("Undo").shortcut("Ctrl+Z").build() {
                out.push(AppCommand::Undo);
            }
            if ui.menu_item_config("Redo").shortcut("Ctrl+Y").build() {
                out.push(AppCommand::Redo);
            }
        });
        ui.menu("View", || {
            if ui.menu_item("Reset view") {
                out.push(AppCommand::ResetView);
            }
            ui.menu_item_config("Log").build_with_ref(&mut st.show_log);
        });
        let title = match app.scene.channels.get(app.selected) {
            Some(c) => format!("   current: {}", c.name),
            None => String::new(),
        };
        ui.text_disabled(format!(
            "{title}{}",
            if app.modified { "   (modified)" } else { "" }
        ));
    });
}

/// Turns a file dialog's choice into commands.
pub fn file_chosen(
    purpose: Purpose,
    paths: Vec<PathBuf>,
    _app: &AppState,
    st: &mut UiState,
    out: &mut Vec<AppCommand>,
) {
    let Some(first) = paths.first().cloned() else {
        return;
    };
    match purpose {
        Purpose::OpenVolume => out.push(AppCommand::Load { paths }),
        Purpose::OpenProject => out.push(AppCommand::OpenProject { path: first }),
        Purpose::SaveMask => out.push(AppCommand::SaveMask { path: first }),
        Purpose::Screenshot => out.push(AppCommand::Screenshot { path: first }),
        Purpose::WindowScreenshot => st.desktop.push(DesktopAction::WindowScreenshot(first)),
        Purpose::SaveProject => out.push(AppCommand::SaveProject { path: first }),
        Purpose::OpenKernel => {
            let line = match st.kernel.open(&first) {
                Ok(()) => format!("opened the kernel {}", first.display()),
                Err(e) => format!("cannot open the kernel {}: {e}", first.display()),
            };
            st.log(line);
            st.show_panel = Some("kernel".into());
        }
        Purpose::SaveKernel => super::kernel::save_kernel(st, &first),
        Purpose::ExportComponents => out.push(AppCommand::ExportComponents { path: first }),
        Purpose::ExportRulers => out.push(AppCommand::ExportRulers { path: first }),
    }
}

/// The "unsaved changes" question before closing.
pub fn confirm_close_ui(ui: &Ui, _app: &AppState, st: &mut UiState) {
    if st.confirm_close {
        ui.open_popup("Unsaved changes");
        st.confirm_close = false;
    }
    ui.modal_popup_config("Unsaved changes")
        .always_auto_resize(true)
        .build(|| {
            ui.text("The scene or a mask has changed since it was opened.");
            ui.text("Close anyway and lose the changes?");
            if ui.button("Close without saving") {
                st.close_now = true;
                ui.close_current_popup();
            }
            ui.same_line();
            if ui.button("Keep working") {
                ui.close_current_popup();
            }
        });
}
