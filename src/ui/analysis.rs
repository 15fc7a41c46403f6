//! The analysis and rulers panels: connected components of the current channel with a sortable
//! table, channel statistics with a histogram, rulers placed in the view with their lengths and
//! intensity profiles; and what they draw over the render view.

use super::file_dialog::{FileDialog, Purpose};
use super::{combo, slider_f64, UiState};
use crate::analysis::rulers::RulerKind;
use crate::app::analysis::{self as an, RayPick};
use crate::app::{AppCommand, AppState};
use imgui::{DrawListMut, TableColumnFlags, TableColumnSetup, TableFlags, Ui};

/// The panels' widget state.
pub struct AnalysisUi {
    /// The ruler tool is active: a left click in the view places a ruler point.
    pub ruler_active: bool,
    /// Kind of the next ruler.
    pub ruler_kind: RulerKind,
    /// How points are picked along the ray.
    pub pick: RayPick,
    threshold: f64,
    connectivity: usize,
    use_min: bool,
    min_size: i32,
    use_max: bool,
    max_size: i32,
    selection: bool,
    log_histogram: bool,
    /// Rows in display order and the result they were sorted for.
    order: Vec<usize>,
    order_serial: Option<u64>,
    sort: (usize, bool),
    /// The highlighted component (row index of the result), its box drawn in the view.
    pub selected_row: Option<usize>,
    /// The ruler whose profile is shown (drawn highlighted).
    pub selected_ruler: Option<usize>,
    /// Rulers in the list when last drawn (a new one becomes the selected one).
    seen_rulers: usize,
}

impl Default for AnalysisUi {
    fn default() -> Self {
        Self {
            ruler_active: false,
            ruler_kind: RulerKind::Line,
            pick: RayPick::Brightest,
            threshold: 0.1,
            connectivity: 2,
            use_min: false,
            min_size: 100,
            use_max: false,
            max_size: 100_000,
            selection: false,
            log_histogram: true,
            order: Vec::new(),
            order_serial: None,
            sort: (0, false),
            selected_row: None,
            selected_ruler: None,
            seen_rulers: 0,
        }
    }
}

const CONNECTIVITY: [u32; 3] = [6, 18, 26];
const KINDS: [(RulerKind, &str); 4] = [
    (RulerKind::Line, "Line (2 points)"),
    (RulerKind::Polyline, "Polyline (Enter ends)"),
    (RulerKind::Protractor, "Protractor (3 points)"),
    (RulerKind::Locator, "Locator (1 point)"),
];
const PICKS: [(RayPick, &str); 2] = [
    (RayPick::Brightest, "Brightest along the ray"),
    (RayPick::FirstAbove, "First above the low threshold"),
];

/// The analysis panel: components and channel statistics.
pub fn analysis_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    let a = &mut st.analysis;
    let c = app.selected;
    let Some(ch) = app.scene.channels.get(c) else {
        ui.text_disabled("No channel loaded.");
        return;
    };
    ui.text(format!("Channel {c}: {}", ch.name));
    ui.separator();
    ui.text("Connected components");
    slider_f64(ui, "Threshold", &mut a.threshold, 0.0, 1.0);
    if ui.is_item_hovered() {
        ui.tooltip_text("Normalized: voxels strictly above it are foreground (1 = the maximum)");
    }
    combo(ui, "Connectivity", &mut a.connectivity, &["6", "18", "26"]);
    ui.checkbox("Min size", &mut a.use_min);
    if a.use_min {
        ui.same_line();
        ui.input_int("##min", &mut a.min_size).build();
        a.min_size = a.min_size.max(1);
    }
    ui.checkbox("Max size", &mut a.use_max);
    if a.use_max {
        ui.same_line();
        ui.input_int("##max", &mut a.max_size).build();
        a.max_size = a.max_size.max(1);
    }
    let selected = app.selected_voxels(c);
    ui.checkbox(
        format!("Only inside the selection ({selected} voxels)"),
        &mut a.selection,
    );
    if ui.button("Analyze") {
        out.push(AppCommand::Components {
            threshold: a.threshold,
            connectivity: CONNECTIVITY[a.connectivity.min(2)],
            min_size: a.use_min.then_some(a.min_size as u64),
            max_size: a.use_max.then_some(a.max_size as u64),
            selection: a.selection,
        });
    }
    if let Some(r) = &app.analysis {
        ui.same_line();
        if ui.button("Clear") {
            out.push(AppCommand::ClearComponents);
        }
        ui.same_line();
        if ui.button("Export table...") {
            st.file_dialog = Some(FileDialog::save(
                Purpose::ExportComponents,
                "components.csv",
            ));
        }
        let (t, n, lo, hi) = r.params;
        let sizes = match (lo, hi) {
            (None, None) => String::new(),
            (lo, hi) => format!(
                ", sizes {}..{}",
                lo.map(|v| v.to_string()).unwrap_or_default(),
                hi.map(|v| v.to_string()).unwrap_or_default()
            ),
        };
        ui.text_wrapped(format!(
            "{} components of channel {} ({}), threshold {t:.3}, {n}-connected{sizes}{}; read {:.0} ms, labelled {:.0} ms",
            r.rows.len(),
            r.channel,
            r.channel_name,
            if r.in_selection {
                " in the selection"
            } else {
                ""
            },
            r.read_ms,
            r.ms
        ));
        component_table(ui, r, &mut st.analysis);
    }
    ui.separator();
    ui.text("Channel statistics");
    if ui.button("Compute") {
        out.push(AppCommand::ChannelStats);
    }
    ui.same_line();
    ui.checkbox("Log scale", &mut st.analysis.log_histogram);
    if let Some(s) = &app.channel_stats {
        ui.text(format!("Channel {} ({})", s.channel, s.channel_name));
        stats_block(ui, "all", &s.all, st.analysis.log_histogram);
        if let Some(sel) = &s.selection {
            ui.text("Selection");
            stats_block(ui, "sel", sel, st.analysis.log_histogram);
        }
    }
}

fn stats_block(ui: &Ui, id: &str, s: &an::IntensityStats, log: bool) {
    ui.text(format!(
        "voxels {}  min {:.4}  max {:.4}\nmean {:.4}  sigma {:.4}",
        s.voxels, s.min, s.max, s.mean, s.sigma
    ));
    let values: Vec<f32> = s
        .histogram
        .iter()
        .map(|&n| if log { (n as f32).ln_1p() } else { n as f32 })
        .collect();
    ui.plot_histogram(format!("##hist{id}"), &values)
        .graph_size([ui.content_region_avail()[0], 80.0])
        .scale_min(0.0)
        .overlay_text(if log {
            "ln(1 + voxels) per bin, intensity 0 to 1"
        } else {
            "voxels per bin, intensity 0 to 1"
        })
        .build();
}

fn component_table(ui: &Ui, r: &an::AnalysisResult, a: &mut AnalysisUi) {
    if a.order_serial != Some(r.serial) || a.order.len() != r.rows.len() {
        a.order = an::sorted_order(&r.rows, a.sort.0, a.sort.1);
        a.order_serial = Some(r.serial);
        a.selected_row = None;
    }
    let flags = TableFlags::SORTABLE
        | TableFlags::RESIZABLE
        | TableFlags::ROW_BG
        | TableFlags::BORDERS
        | TableFlags::SCROLL_X
        | TableFlags::SCROLL_Y
        | TableFlags::SIZING_FIXED_FIT;
    let Some(_t) = ui.begin_table_with_sizing(
        "components",
        an::TABLE_COLUMNS.len(),
        flags,
        [0.0, 260.0],
        0.0,
    ) else {
        return;
    };
    for (i, name) in an::TABLE_COLUMNS.iter().enumerate() {
        let mut col = TableColumnSetup::new(*name);
        if i == 0 {
            col.flags = TableColumnFlags::DEFAULT_SORT;
        }
        ui.table_setup_column_with(col);
    }
    ui.table_setup_scroll_freeze(1, 1);
    ui.table_headers_row();
    if let Some(mut specs) = ui.table_sort_specs_mut() {
        if specs.should_sort() {
            if let Some(s) = specs.specs().iter().next() {
                a.sort = (
                    s.column_idx(),
                    s.sort_direction() == Some(imgui::TableSortDirection::Descending),
                );
                a.order = an::sorted_order(&r.rows, a.sort.0, a.sort.1);
            }
            specs.set_sorted();
        }
    }
    let clipper = imgui::ListClipper::new(a.order.len() as i32).begin(ui);
    for k in clipper.iter() {
        let i = a.order[k as usize];
        let row = &r.rows[i];
        ui.table_next_row();
        ui.table_next_column();
        if ui
            .selectable_config(row.id.to_string())
            .selected(a.selected_row == Some(i))
            .span_all_columns(true)
            .build()
        {
            a.selected_row = (a.selected_row != Some(i)).then_some(i);
        }
        for col in 1..an::TABLE_COLUMNS.len() {
            ui.table_next_column();
            let v = an::cell(row, col);
            if col == 1 || col == 11 {
                ui.text(format!("{v:.0}"));
            } else {
                ui.text(format!("{v:.3}"));
            }
        }
    }
}

/// The rulers panel.
pub fn rulers_ui(ui: &Ui, app: &AppState, st: &mut UiState, out: &mut Vec<AppCommand>) {
    if ui.checkbox(
        "Place rulers in the view (R)",
        &mut st.analysis.ruler_active,
    ) && st.analysis.ruler_active
    {
        st.brush_active = false;
        st.stroke.clear();
    }
    ui.text_disabled("Left click picks a point; Esc goes back to rotating.");
    let a = &mut st.analysis;
    let mut k = KINDS.iter().position(|x| x.0 == a.ruler_kind).unwrap_or(0);
    let names: Vec<&str> = KINDS.iter().map(|x| x.1).collect();
    if combo(ui, "Kind", &mut k, &names) {
        a.ruler_kind = KINDS[k].0;
    }
    let mut p = PICKS.iter().position(|x| x.0 == a.pick).unwrap_or(0);
    let names: Vec<&str> = PICKS.iter().map(|x| x.1).collect();
    if combo(ui, "Point", &mut p, &names) {
        a.pick = PICKS[p].0;
    }
    if let Some(pending) = &app.rulers.pending {
        ui.text(format!(
            "Placing a {:?}: {} point(s)",
            pending.kind,
            pending.points.len()
        ));
        ui.same_line();
        if ui.small_button("Finish (Enter)") {
            out.push(AppCommand::FinishRuler);
        }
    }
    ui.separator();
    let list = &app.rulers.list;
    if list.len() > a.seen_rulers {
        a.selected_ruler = Some(list.len() - 1);
    }
    a.seen_rulers = list.len();
    if a.selected_ruler.is_some_and(|i| i >= list.len()) {
        a.selected_ruler = None;
    }
    let flags = TableFlags::ROW_BG | TableFlags::BORDERS | TableFlags::SCROLL_Y;
    if let Some(_t) = ui.begin_table_with_sizing("rulers", 5, flags, [0.0, 180.0], 0.0) {
        for name in ["Name", "Kind", "Length", "Angle", "Ch"] {
            ui.table_setup_column(name);
        }
        ui.table_setup_scroll_freeze(0, 1);
        ui.table_headers_row();
        for (i, r) in list.iter().enumerate() {
            let m = &r.measurement;
            ui.table_next_row();
            ui.table_next_column();
            if ui
                .selectable_config(&r.ruler.name)
                .selected(a.selected_ruler == Some(i))
                .span_all_columns(true)
                .build()
            {
                a.selected_ruler = Some(i);
            }
            ui.table_next_column();
            ui.text(format!("{:?}", r.ruler.kind).to_lowercase());
            ui.table_next_column();
            ui.text(format!("{:.3} {}", m.length, m.unit));
            ui.table_next_column();
            ui.text(m.angle_deg.map(|d| format!("{d:.1}°")).unwrap_or_default());
            ui.table_next_column();
            ui.text(r.channel.to_string());
        }
    }
    if let Some(i) = a.selected_ruler {
        if ui.button("Delete") {
            out.push(AppCommand::DeleteRuler { index: i });
            a.selected_ruler = None;
        }
        ui.same_line();
    }
    if !list.is_empty() && ui.button("Export...") {
        st.file_dialog = Some(FileDialog::save(Purpose::ExportRulers, "rulers.tsv"));
    }
    if let Some(r) = st.analysis.selected_ruler.and_then(|i| list.get(i)) {
        ui.separator();
        if r.profile.is_empty() {
            ui.text_disabled("A locator has no profile.");
        } else {
            let values: Vec<f32> = r.profile.iter().map(|p| p.intensity as f32).collect();
            let (peak, at) = r.profile.iter().map(|p| (p.intensity, p.dist)).fold(
                (f64::NEG_INFINITY, 0.0),
                |b, x| if x.0 > b.0 { x } else { b },
            );
            ui.text_wrapped(format!(
                "Profile of {}: {} samples over {:.3}, peak {peak:.3} at {at:.3}",
                r.ruler.name,
                values.len(),
                r.measurement.length
            ));
            ui.plot_lines("##profile", &values)
                .graph_size([ui.content_region_avail()[0], 120.0])
                .scale_min(0.0)
                .build();
        }
    }
}

/// What a view click does in ruler mode.
pub fn ruler_click(st: &UiState, x: f64, y: f64) -> AppCommand {
    AppCommand::AddRulerPoint {
        x,
        y,
        kind: st.analysis.ruler_kind,
        pick: st.analysis.pick,
    }
}

/// Draws the rulers (and the highlighted component's box) over the view at `origin`, `area`
/// pixels on screen.
pub fn overlay(draw: &DrawListMut, origin: [f32; 2], area: [f32; 2], app: &AppState, st: &UiState) {
    let [w, h] = app.size;
    if w == 0 || h == 0 {
        return;
    }
    let sx = area[0] / w as f32;
    let sy = area[1] / h as f32;
    let matrix = |c: usize| {
        app.scene.channels.get(c).map(|ch| {
            app.scene.camera.pixel_from_voxel(
                ch.source.dims(),
                ch.source.spacing(),
                ch.settings.scaling,
                w,
                h,
            )
        })
    };
    // Ruler points are voxel coordinates with centres at integers.
    let to_screen = |m: &glam::DMat4, p: [f64; 3]| -> Option<[f32; 2]> {
        let q = *m * glam::DVec4::new(p[0] + 0.5, p[1] + 0.5, p[2] + 0.5, 1.0);
        (q.w > 0.0).then(|| {
            [
                origin[0] + (q.x / q.w) as f32 * sx,
                origin[1] + (q.y / q.w) as f32 * sy,
            ]
        })
    };
    let draw_ruler = |m: &glam::DMat4, pts: &[[f64; 3]], col: [f32; 4], label: Option<String>| {
        let screen: Vec<[f32; 2]> = pts.iter().filter_map(|&p| to_screen(m, p)).collect();
        for s in screen.windows(2) {
            draw.add_line(s[0], s[1], col).thickness(2.0).build();
        }
        for s in &screen {
            draw.add_circle(*s, 3.5, col).filled(true).build();
        }
        // The label at the middle of the middle segment (the ends are often shared).
        let at = match screen.len() {
            0 => None,
            1 => Some(screen[0]),
            n => {
                let (p, q) = (screen[n / 2 - 1], screen[n / 2]);
                Some([(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0])
            }
        };
        if let (Some(t), Some(at)) = (label, at) {
            draw.add_text([at[0] + 6.0, at[1] - 6.0], col, t);
        }
    };
    for (i, r) in app.rulers.list.iter().enumerate() {
        let Some(m) = matrix(r.channel) else { continue };
        let col = if st.analysis.selected_ruler == Some(i) {
            [1.0, 0.9, 0.2, 1.0]
        } else {
            [0.3, 1.0, 0.5, 0.9]
        };
        let label = format!(
            "{} {:.2}{}",
            r.ruler.name,
            r.measurement.length,
            if r.measurement.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", r.measurement.unit)
            }
        );
        draw_ruler(&m, &r.ruler.points, col, Some(label));
    }
    if let Some(p) = &app.rulers.pending {
        if let Some(m) = matrix(p.channel) {
            draw_ruler(&m, &p.points, [1.0, 0.5, 0.2, 1.0], None);
        }
    }
    // The highlighted component's bounding box.
    if let (Some(a), Some(i)) = (&app.analysis, st.analysis.selected_row) {
        if let (Some(row), Some(m)) = (a.rows.get(i), matrix(a.channel)) {
            let (lo, hi) = (
                row.bbox_min.map(|v| v as f64 - 0.5),
                row.bbox_max.map(|v| v as f64 + 0.5),
            );
            let corner = |k: usize| {
                [
                    if k & 1 == 0 { lo[0] } else { hi[0] },
                    if k & 2 == 0 { lo[1] } else { hi[1] },
                    if k & 4 == 0 { lo[2] } else { hi[2] },
                ]
            };
            let col = [1.0, 1.0, 1.0, 0.9];
            for k in 0..8usize {
                for bit in [1usize, 2, 4] {
                    if k & bit == 0 {
                        if let (Some(s0), Some(s1)) =
                            (to_screen(&m, corner(k)), to_screen(&m, corner(k | bit)))
                        {
                            draw.add_line(s0, s1, col).thickness(1.5).build();
                        }
                    }
                }
            }
        }
    }
    if st.analysis.ruler_active && !st.brush_active {
        let kind = KINDS
            .iter()
            .find(|k| k.0 == st.analysis.ruler_kind)
            .map(|k| k.1)
            .unwrap_or("?");
        draw.add_text(
            [origin[0] + 8.0, origin[1] + 8.0],
            [0.4, 1.0, 0.6, 1.0],
            format!("Ruler: {kind}  (R or Esc: rotate)"),
        );
    }
}
