//! The OpenCL kernel editor (FluoRender's "Kernel" / OpenCL dialog): open a `.cl` file or a
//! built-in example, edit it, save it, run it on the current channel (`run-kernel`), or run a
//! built-in filter (`run-filter`). The last run's result, or its build errors at their lines,
//! show under the editor.

use super::file_dialog::{FileDialog, Purpose};
use super::UiState;
use crate::app::{AppCommand, AppState};
use crate::assets::AssetKind;
use crate::compute::filter::BuiltinFilter;
use imgui::Ui;
use std::path::{Path, PathBuf};

/// The starting text: FluoRender's `kernel_main` form, inverting the channel.
pub const TEMPLATE: &str = "\
// FluoRender kernel: one work-item per voxel of the brick image `data`;
// write result[x*y*k + x*j + i] as clamp(v, 0, 1) * VSCL.
#define DWL unsigned char
#define VSCL 255

const sampler_t samp =
\tCLK_NORMALIZED_COORDS_FALSE |
\tCLK_ADDRESS_CLAMP_TO_EDGE |
\tCLK_FILTER_NEAREST;

__kernel void kernel_main(
\tread_only image3d_t data,
\t__global DWL* result,
\tunsigned int x,
\tunsigned int y,
\tunsigned int z)
{
\tunsigned int i = get_global_id(0);
\tunsigned int j = get_global_id(1);
\tunsigned int k = get_global_id(2);
\tfloat v = read_imagef(data, samp, (int4)(i, j, k, 1)).x;
\tresult[x*y*k + x*j + i] = clamp(1.0f - v, 0.0f, 1.0f) * VSCL;
}
";

/// The editor's text, its file, and the choices of its combo boxes.
pub struct KernelEditor {
    /// The source being edited.
    pub text: String,
    /// Its file (none: not saved yet).
    pub path: Option<PathBuf>,
    /// The text as last opened or saved (the editor shows `*` when it differs).
    saved: String,
    /// Example chosen in the combo.
    example: usize,
    /// Built-in filter chosen in the combo.
    builtin: usize,
}

impl Default for KernelEditor {
    fn default() -> Self {
        Self {
            text: TEMPLATE.to_string(),
            path: None,
            saved: TEMPLATE.to_string(),
            example: 0,
            builtin: 0,
        }
    }
}

impl KernelEditor {
    /// The file name runs and messages use.
    pub fn name(&self) -> String {
        self.path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "untitled.cl".into())
    }

    /// Whether the text differs from the file.
    pub fn is_dirty(&self) -> bool {
        self.text != self.saved
    }

    /// Reads a kernel file into the editor.
    pub fn open(&mut self, path: &Path) -> std::io::Result<()> {
        let text = std::fs::read_to_string(path)?;
        self.text = text.clone();
        self.saved = text;
        self.path = Some(path.to_path_buf());
        Ok(())
    }

    /// Writes the text to `path`, which becomes the editor's file.
    pub fn save_to(&mut self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, &self.text)?;
        self.saved = self.text.clone();
        self.path = Some(path.to_path_buf());
        Ok(())
    }
}

/// The examples: every built-in in FluoRender's `kernel_main` form.
fn examples() -> Vec<BuiltinFilter> {
    BuiltinFilter::ALL
        .into_iter()
        .filter(|b| b.is_kernel_main())
        .collect()
}

/// Saves the editor's text to `path` (its file from now on) and says so in the log: the
/// Kernel tab's Save and the Save-kernel dialog's choice.
pub(super) fn save_kernel(st: &mut UiState, path: &Path) {
    let line = match st.kernel.save_to(path) {
        Ok(()) => format!("saved the kernel {}", path.display()),
        Err(e) => format!("cannot save the kernel {}: {e}", path.display()),
    };
    st.log(line);
}

/// The "Kernel" tab.
pub fn kernel_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    if ui.button("Open...") {
        st.file_dialog = Some(FileDialog::open(Purpose::OpenKernel));
    }
    ui.same_line();
    if ui.button("Save") {
        match st.kernel.path.clone() {
            Some(p) => save_kernel(st, &p),
            None => {
                st.file_dialog = Some(FileDialog::save(Purpose::SaveKernel, "kernel.cl"));
            }
        }
    }
    ui.same_line();
    if ui.button("Save as...") {
        let name = st.kernel.name();
        st.file_dialog = Some(FileDialog::save(Purpose::SaveKernel, &name));
    }
    let ex = examples();
    let ex_names: Vec<String> = ex
        .iter()
        .map(|b| b.file().trim_start_matches("filters/").to_string())
        .collect();
    let ex_refs: Vec<&str> = ex_names.iter().map(String::as_str).collect();
    {
        let _w = ui.push_item_width(160.0);
        super::combo(ui, "##example", &mut st.kernel.example, &ex_refs);
    }
    ui.same_line();
    if ui.button("Open example") {
        if let Some(b) = ex.get(st.kernel.example) {
            match app.assets.source(AssetKind::OpenCl, b.file()) {
                Ok(text) => {
                    st.kernel.text = text.clone();
                    st.kernel.saved = text;
                    st.kernel.path = None;
                    st.log(format!("opened the example {}", b.file()));
                }
                Err(e) => st.log(format!("cannot open the example {}: {e}", b.file())),
            }
        }
    }
    ui.text(format!(
        "{}{}",
        st.kernel.name(),
        if st.kernel.is_dirty() { " *" } else { "" }
    ));
    let report = app.kernel_report.as_ref();
    let lines_h = match report {
        Some(r) if !r.messages.is_empty() => 140.0,
        Some(_) => 50.0,
        None => 30.0,
    };
    let avail = ui.content_region_avail();
    let editor_h = (avail[1] - lines_h - 70.0).max(120.0);
    ui.input_text_multiline("##kernel source", &mut st.kernel.text, [-1.0, editor_h])
        .allow_tab_input(true)
        .build();
    let channel = app.scene.channels.get(app.selected).map(|c| c.name.clone());
    let no_channel = channel.is_none();
    if ui.button("Run on the current channel") {
        if no_channel {
            st.log("run kernel: there is no channel; load data first");
        } else {
            out.push(AppCommand::RunKernel {
                source: st.kernel.text.clone(),
                name: st.kernel.name(),
                channel: None,
            });
        }
    }
    if let Some(c) = &channel {
        ui.same_line();
        ui.text_disabled(c);
    }
    let names: Vec<&str> = BuiltinFilter::ALL.iter().map(|b| b.name()).collect();
    {
        let _w = ui.push_item_width(160.0);
        super::combo(ui, "##builtin", &mut st.kernel.builtin, &names);
    }
    ui.same_line();
    if ui.button("Run built-in filter") && !no_channel {
        if let Some(b) = BuiltinFilter::ALL.get(st.kernel.builtin) {
            out.push(AppCommand::RunFilter {
                builtin: b.name().to_string(),
                channel: None,
            });
        }
    }
    let Some(r) = report else {
        ui.text_disabled("Run a kernel: the result becomes a new channel <name>_CL.");
        return;
    };
    let colour = if r.ok {
        [0.5, 0.9, 0.5, 1.0]
    } else {
        [1.0, 0.45, 0.45, 1.0]
    };
    {
        let _c = ui.push_style_color(imgui::StyleColor::Text, colour);
        ui.text_wrapped(&r.summary);
    }
    if r.messages.is_empty() {
        return;
    }
    // Each message with the line it points at, in the source that was run.
    let lines: Vec<&str> = r.source.split('\n').collect();
    ui.child_window("kernel messages")
        .size([0.0, 0.0])
        .border(true)
        .build(|| {
            for m in &r.messages {
                let c = if m.is_error() {
                    [1.0, 0.45, 0.45, 1.0]
                } else {
                    [0.95, 0.8, 0.4, 1.0]
                };
                ui.text_colored(c, format!("line {}: {}", m.line, m.text));
                if let Some(l) = lines.get((m.line as usize).saturating_sub(1)) {
                    // Tabs as one space, so the caret stands under the compiler's column.
                    let shown = l.trim_end().replace('\t', " ");
                    ui.text_disabled(format!("{:>5} | {shown}", m.line));
                    let caret = " ".repeat(m.column.saturating_sub(1) as usize);
                    ui.text_disabled(format!("      | {caret}^"));
                }
            }
        });
}
