//! Analysis in the application: connected components of the current channel (a job), channel
//! statistics (a job), and rulers placed on the view by picking voxels along the view ray.
//!
//! The numbers come from [`crate::analysis`] (the same functions as `fluorender components` and
//! `fluorender measure`); this module only gathers the inputs from the scene and keeps the
//! results in the [`AppState`].
//!
//! | file | what |
//! |---|---|
//! | [`components`] | the components and statistics jobs, the table's columns and sort |
//! | [`rulers`] | placing, finishing, deleting and exporting rulers; a project's rulers |

pub mod components;
pub mod rulers;

pub use crate::analysis::pick::{pick_along_ray, RayPick};
pub(super) use components::prepare;
pub use components::{
    cell, intensity_stats, sorted_order, AnalysisResult, ChannelStatistics, IntensityStats,
    HISTOGRAM_BINS, TABLE_COLUMNS,
};
pub(super) use rulers::place_project_rulers;
pub use rulers::{
    points_needed, project_rulers, rulers_table, PendingRuler, PlacedRuler, RulerState,
};

use super::{AppCommand, AppState, CommandOutcome};

/// Applies the analysis commands that run at once.
pub(super) fn apply(s: &mut AppState, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
    match cmd {
        AppCommand::ClearComponents | AppCommand::ExportComponents { .. } => {
            components::apply(s, cmd)
        }
        _ => rulers::apply(s, cmd),
    }
}
