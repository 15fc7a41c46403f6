//! The application core the desktop UI drives: a state (scene, selected channel, brush
//! selectors) and the commands that change it. Panels emit [`AppCommand`]s and never touch GL;
//! the same commands come from `fluorender script FILE`, which is how the app is driven without a
//! person (and how the UI is tested).

pub mod analysis;
mod command;
pub mod jobs;
mod state;

pub use command::{AppCommand, Area, CommandInfo, Effect, MovieAxis, Script};
pub use state::{
    check_movie, movie_camera, movie_frame_path, AppState, BrushTool, CommandOutcome, KernelReport,
    OpenedProject,
};
