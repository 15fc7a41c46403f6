//! The application core: a state (scene, current channel, brush selectors, rulers, the last
//! results) and the commands that change it. The desktop panels emit [`AppCommand`]s and never
//! touch GL; the same commands come from `fluorender script FILE`, which is how the app is
//! driven without a person (and how the UI is tested). Nothing here knows the window: that is
//! [`crate::desktop`], above this module, as [`crate::ui`] is.
//!
//! ## A command's way
//!
//! ```text
//! panel / script line ─► AppCommand ─► info(): name, area, job?, effect                   command.rs
//!                           │
//!            job ───────────┤ AppState::prepare ─► Work on its own thread (reads what it
//!                           │                      captured) ─► Apply on the UI thread           jobs.rs
//!            at once ───────┘ AppState::apply ─► the handler of its area                      state.rs
//!                             files · channel · layers · view · brush · output · tools      state/*.rs
//!                             components, statistics, rulers                                analysis/
//! effect: Changes → redraw and unsaved changes; Overlay (rulers) → unsaved changes only;
//!         Nothing (screenshots, saves, tool settings) → neither
//! ```
//!
//! Everything a command is besides its fields (its script name, which handler takes it,
//! whether it is a job, what it changes) is one row of [`AppCommand::info`]; the state, the
//! desktop and `fluorender script` all read it there.
//!
//! | file | what |
//! |---|---|
//! | `command.rs` | the commands (serde: one JSON object per action), [`CommandInfo`], [`Script`] |
//! | `state.rs` | [`AppState`], routing by [`Area`], the channel and selector helpers |
//! | `state/files.rs` | the demo atlas, volume files and projects (jobs), project saves, each channel's file |
//! | `state/channel.rs`, `layers.rs`, `view.rs` | the current channel's settings; groups and the layer list; camera and view |
//! | `state/brush.rs` | [`BrushTool`], strokes, undo/redo, auto threshold, the mask, extract/delete (a job) |
//! | `state/output.rs` | screenshots and headless movies |
//! | `state/tools.rs` | OpenCL kernels and built-in filters (jobs), [`KernelReport`] |
//! | `jobs.rs` | [`jobs::Job`]: work off the UI thread, progress, cooperative cancellation |
//! | `analysis/` | components and channel statistics (jobs), rulers |
//!
//! ## Deliberate differences from FluoRender
//!
//! * Long work (loading, the demo atlas, extract/delete, filters, components, statistics,
//!   project saves) runs as a job whose result changes the state only once it has succeeded:
//!   a failed or cancelled job leaves what was loaded as it was.
//! * A value is checked by the model's range ([`crate::scene::range`]) whoever sets it: a
//!   gamma or sample rate that is not positive and a colormap id that names none are refused,
//!   alpha and luminance are clamped.
//! * A filter's result named like its source replaces the source's voxels in place instead of
//!   adding a second `_CL` channel.
//!
//! ## Where it fails (each case has a test)
//!
//! * A command of the window (`drag`, `key`, `quit`, …) in a headless script is refused with
//!   a message naming `fluorender --script` (`state::tests::window_commands_are_refused_…`).
//! * A load of a missing file keeps the scene (`state::tests::a_failed_load_keeps_the_scene`).
//! * A job whose channel was replaced while it ran changes nothing
//!   (`state::tests::a_job_whose_channel_went_meanwhile_changes_nothing`); a cancelled one
//!   neither (`jobs::tests`).
//! * A kernel that does not build changes nothing and reports its lines
//!   (`tests/it/tools.rs`); a click beside the volume places no ruler point
//!   (`tests/it/app_analysis.rs`).

pub mod analysis;
mod command;
pub mod jobs;
mod state;

pub use command::{AppCommand, Area, CommandInfo, Effect, MovieAxis, Script};
pub use state::{
    check_movie, movie_camera, movie_frame_path, AppState, BrushTool, CommandOutcome, KernelReport,
    OpenedProject,
};
