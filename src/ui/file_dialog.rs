//! A small file dialog drawn with imgui (open one or more files, or save one): the folder's
//! subfolders and matching files, a name field, OK and Cancel.

use imgui::{Condition, Ui};
use std::path::{Path, PathBuf};

/// What the chosen path is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// Volume files to open (replaces the scene).
    OpenVolume,
    /// A project to open.
    OpenProject,
    /// Where to save the current channel's mask.
    SaveMask,
    /// Where to save a screenshot of the render view.
    Screenshot,
    /// Where to save a screenshot of the whole window.
    WindowScreenshot,
    /// An OpenCL kernel to edit.
    OpenKernel,
    /// Where to save the edited kernel.
    SaveKernel,
    /// Where to save the scene as a project.
    SaveProject,
    /// Where to write the component table.
    ExportComponents,
    /// Where to write the rulers.
    ExportRulers,
}

impl Purpose {
    fn title(self) -> &'static str {
        match self {
            Purpose::OpenVolume => "Open volume",
            Purpose::OpenProject => "Open project",
            Purpose::SaveMask => "Save mask",
            Purpose::Screenshot => "Save screenshot",
            Purpose::WindowScreenshot => "Save window screenshot",
            Purpose::OpenKernel => "Open kernel",
            Purpose::SaveKernel => "Save kernel",
            Purpose::SaveProject => "Save project",
            Purpose::ExportComponents => "Export the component table",
            Purpose::ExportRulers => "Export the rulers",
        }
    }

    /// File name endings offered (lower case, without the dot).
    fn extensions(self) -> &'static [&'static str] {
        match self {
            Purpose::OpenVolume => &["tif", "tiff", "nrrd", "nhdr", "msk", "lbl"],
            Purpose::OpenProject => &["vrp"],
            Purpose::SaveMask => &["msk", "nrrd", "tif"],
            Purpose::Screenshot | Purpose::WindowScreenshot => &["png"],
            Purpose::OpenKernel | Purpose::SaveKernel => &["cl"],
            Purpose::SaveProject => &["vrp"],
            Purpose::ExportComponents => &["csv", "tsv", "txt"],
            Purpose::ExportRulers => &["tsv", "csv", "txt", "json"],
        }
    }
}

/// How the dialog ended this frame.
pub enum DialogResult {
    /// Still open.
    Open,
    /// Closed without a choice.
    Cancelled,
    /// These paths were chosen.
    Chosen(Vec<PathBuf>),
}

/// The dialog's state.
pub struct FileDialog {
    /// What it is for.
    pub purpose: Purpose,
    save: bool,
    dir: PathBuf,
    name: String,
    entries: Vec<(String, bool)>,
    picked: Vec<String>,
    error: Option<String>,
}

impl FileDialog {
    fn new(purpose: Purpose, save: bool, name: &str) -> Self {
        let dir = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/"));
        let mut d = Self {
            purpose,
            save,
            dir,
            name: name.to_string(),
            entries: Vec::new(),
            picked: Vec::new(),
            error: None,
        };
        d.refresh();
        d
    }

    /// A dialog that opens existing files.
    pub fn open(purpose: Purpose) -> Self {
        Self::new(purpose, false, "")
    }

    /// A dialog that names a file to write, `name` proposed.
    pub fn save(purpose: Purpose, name: &str) -> Self {
        Self::new(purpose, true, name)
    }

    fn refresh(&mut self) {
        self.entries.clear();
        self.picked.clear();
        match std::fs::read_dir(&self.dir) {
            Ok(rd) => {
                for e in rd.flatten() {
                    let name = e.file_name().to_string_lossy().into_owned();
                    if name.starts_with('.') {
                        continue;
                    }
                    let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(false);
                    if is_dir || matches_ext(&name, self.purpose.extensions()) {
                        self.entries.push((name, is_dir));
                    }
                }
                self.entries
                    .sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
                self.error = None;
            }
            Err(e) => self.error = Some(format!("{}: {e}", self.dir.display())),
        }
    }

    fn enter(&mut self, dir: PathBuf) {
        self.dir = dir;
        self.refresh();
    }

    /// Draws the dialog.
    pub fn ui(&mut self, ui: &Ui) -> DialogResult {
        let mut result = DialogResult::Open;
        let mut open = true;
        let display = ui.io().display_size;
        ui.window(self.purpose.title())
            .opened(&mut open)
            .position([display[0] * 0.5, display[1] * 0.5], Condition::Appearing)
            .position_pivot([0.5, 0.5])
            .size([560.0, 420.0], Condition::Appearing)
            .focus_on_appearing(true)
            .build(|| {
                let mut dir_text = self.dir.display().to_string();
                if ui
                    .input_text("Folder", &mut dir_text)
                    .enter_returns_true(true)
                    .build()
                {
                    self.enter(PathBuf::from(dir_text));
                }
                if let Some(e) = &self.error {
                    ui.text_colored([1.0, 0.4, 0.4, 1.0], e);
                }
                let list_h = ui.content_region_avail()[1] - 60.0;
                let mut go: Option<PathBuf> = None;
                let mut double: Option<String> = None;
                ui.child_window("entries")
                    .size([0.0, list_h.max(50.0)])
                    .border(true)
                    .build(|| {
                        if let Some(parent) = self.dir.parent() {
                            if ui.selectable("[..]") {
                                go = Some(parent.to_path_buf());
                            }
                        }
                        for (name, is_dir) in &self.entries {
                            if *is_dir {
                                if ui.selectable(format!("[{name}]")) {
                                    go = Some(self.dir.join(name));
                                }
                            } else {
                                let sel = self.picked.contains(name);
                                if ui
                                    .selectable_config(name)
                                    .selected(sel)
                                    .allow_double_click(true)
                                    .build()
                                {
                                    let multi = ui.io().key_ctrl
                                        && self.purpose == Purpose::OpenVolume
                                        && !self.save;
                                    if multi {
                                        if sel {
                                            self.picked.retain(|p| p != name);
                                        } else {
                                            self.picked.push(name.clone());
                                        }
                                    } else {
                                        self.picked = vec![name.clone()];
                                    }
                                    self.name = self.picked.join(", ");
                                    if ui.is_mouse_double_clicked(imgui::MouseButton::Left) {
                                        double = Some(name.clone());
                                    }
                                }
                            }
                        }
                    });
                if let Some(d) = go {
                    self.enter(d);
                }
                ui.input_text("File", &mut self.name).build();
                if self.purpose == Purpose::OpenVolume {
                    ui.same_line();
                    ui.text_disabled("(Ctrl+click: several)");
                }
                let ok = ui.button(if self.save { "Save" } else { "Open" }) || double.is_some();
                ui.same_line();
                if ui.button("Cancel") {
                    result = DialogResult::Cancelled;
                }
                if ok {
                    let names: Vec<String> = if !self.save && !self.picked.is_empty() {
                        self.picked.clone()
                    } else {
                        vec![self.name.trim().to_string()]
                    };
                    let paths: Vec<PathBuf> = names
                        .iter()
                        .filter(|n| !n.is_empty())
                        .map(|n| resolve(&self.dir, n))
                        .collect();
                    if paths.is_empty() {
                        self.error = Some("type or pick a file name".into());
                    } else if !self.save && paths.iter().any(|p| !p.is_file()) {
                        self.error = Some("no such file".into());
                    } else {
                        result = DialogResult::Chosen(paths);
                    }
                }
            });
        if !open {
            result = DialogResult::Cancelled;
        }
        result
    }
}

fn resolve(dir: &Path, name: &str) -> PathBuf {
    let p = PathBuf::from(name);
    if p.is_absolute() {
        p
    } else {
        dir.join(p)
    }
}

fn matches_ext(name: &str, exts: &[&str]) -> bool {
    let lower = name.to_ascii_lowercase();
    exts.iter().any(|e| lower.ends_with(&format!(".{e}")))
}

#[cfg(test)]
mod tests {
    #[test]
    fn extensions_match_case_insensitively() {
        assert!(super::matches_ext("A.TIF", &["tif"]));
        assert!(!super::matches_ext("a.tiff.txt", &["tif", "tiff"]));
    }
}
