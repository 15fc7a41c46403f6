//! Long work (loading, extraction, filters, components) off the UI thread.
//!
//! A [`Work`] runs on its own thread against data it captured (channel sources are `Arc`s, so
//! nothing is copied) and returns an [`Apply`]: a closure that the UI thread runs on the
//! [`super::AppState`] once the work is done. The state is therefore untouched until the work
//! has succeeded; a failed or cancelled job leaves everything loaded as it was.
//!
//! Cancellation is cooperative: the work calls [`JobCtx::check`] between steps (files, channels,
//! bricks). A step that cannot be interrupted runs to its end and its result is thrown away.

use super::{AppState, CommandOutcome};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::{mpsc, Arc, Mutex};
use std::time::Instant;

/// What the UI thread runs on the state when a job has finished.
pub type Apply = Box<dyn FnOnce(&mut AppState) -> anyhow::Result<CommandOutcome> + Send>;

/// The part of a command that runs off the UI thread.
pub type Work = Box<dyn FnOnce(&JobCtx) -> anyhow::Result<Apply> + Send>;

/// The job was cancelled by the user.
#[derive(Debug, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

/// Progress and cancellation shared by a job and the UI.
#[derive(Clone, Default)]
pub struct JobCtx {
    progress: Arc<AtomicU32>,
    cancel: Arc<AtomicBool>,
    message: Arc<Mutex<String>>,
}

impl JobCtx {
    /// Reports `fraction` (0–1) of the work done and what is being done.
    pub fn progress(&self, fraction: f64, message: impl Into<String>) {
        self.progress.store(
            (fraction.clamp(0.0, 1.0) as f32).to_bits(),
            Ordering::Relaxed,
        );
        if let Ok(mut m) = self.message.lock() {
            *m = message.into();
        }
    }

    /// Fails with [`Cancelled`] once the user has cancelled.
    pub fn check(&self) -> Result<(), Cancelled> {
        if self.is_cancelled() {
            Err(Cancelled)
        } else {
            Ok(())
        }
    }

    /// Reads the whole of channel `ch` into memory ("reading NAME" at 0 %), then checks for
    /// cancellation: the first step of the jobs that work on one channel.
    pub fn read_channel(
        &self,
        ch: &crate::scene::SceneChannel,
    ) -> Result<crate::volume::Volume, Cancelled> {
        self.progress(0.0, format!("reading {}", ch.name));
        let vol = ch.to_volume();
        self.check()?;
        Ok(vol)
    }

    /// Whether the user has cancelled.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// The last reported fraction and message.
    pub fn status(&self) -> (f32, String) {
        let f = f32::from_bits(self.progress.load(Ordering::Relaxed));
        let m = self.message.lock().map(|m| m.clone()).unwrap_or_default();
        (f, m)
    }
}

/// How a job ended.
pub enum JobEnd {
    /// Finished; apply this to the state.
    Done(Apply),
    /// Failed with this error (the state is unchanged).
    Failed(anyhow::Error),
    /// Cancelled (the state is unchanged).
    Cancelled,
}

/// A running job.
pub struct Job {
    /// What it does, for the status bar.
    pub name: String,
    ctx: JobCtx,
    rx: mpsc::Receiver<anyhow::Result<Apply>>,
    /// When it started.
    pub started: Instant,
}

impl Job {
    /// Starts `work` on a new thread.
    pub fn spawn(name: impl Into<String>, work: Work) -> Self {
        let ctx = JobCtx::default();
        let (tx, rx) = mpsc::channel();
        let thread_ctx = ctx.clone();
        let name = name.into();
        let spawned = std::thread::Builder::new()
            .name(format!("job: {name}"))
            .spawn(move || {
                let r =
                    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&thread_ctx)))
                        .unwrap_or_else(|_| {
                            Err(anyhow::anyhow!("the job panicked (a bug; see the log)"))
                        });
                let _ = tx.send(r);
            });
        if let Err(e) = spawned {
            let (tx, rx2) = mpsc::channel();
            let _ = tx.send(Err(anyhow::anyhow!("cannot start a thread: {e}")));
            return Self {
                name,
                ctx,
                rx: rx2,
                started: Instant::now(),
            };
        }
        Self {
            name,
            ctx,
            rx,
            started: Instant::now(),
        }
    }

    /// Asks the job to stop.
    pub fn cancel(&self) {
        self.ctx.cancel.store(true, Ordering::Relaxed);
    }

    /// The last reported fraction and message.
    pub fn status(&self) -> (f32, String) {
        self.ctx.status()
    }

    /// Whether cancel was asked for.
    pub fn is_cancelled(&self) -> bool {
        self.ctx.is_cancelled()
    }

    /// `Some` once the job has ended.
    pub fn poll(&self) -> Option<JobEnd> {
        match self.rx.try_recv() {
            Ok(r) => Some(self.end(r)),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(JobEnd::Failed(anyhow::anyhow!(
                "the job ended without a result"
            ))),
        }
    }

    /// Blocks until the job has ended.
    pub fn wait(self) -> JobEnd {
        match self.rx.recv() {
            Ok(r) => self.end(r),
            Err(_) => JobEnd::Failed(anyhow::anyhow!("the job ended without a result")),
        }
    }

    fn end(&self, r: anyhow::Result<Apply>) -> JobEnd {
        match r {
            _ if self.ctx.is_cancelled() => JobEnd::Cancelled,
            Ok(apply) => JobEnd::Done(apply),
            Err(e) if e.downcast_ref::<Cancelled>().is_some() => JobEnd::Cancelled,
            Err(e) => JobEnd::Failed(e),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn a_cancelled_job_leaves_the_state_alone() {
        let (go_tx, go_rx) = mpsc::channel::<()>();
        let job = Job::spawn(
            "wait",
            Box::new(move |ctx: &JobCtx| {
                go_rx.recv().ok();
                ctx.check()?;
                Ok(Box::new(|s: &mut AppState| {
                    s.selected = 99;
                    Ok(CommandOutcome::text("changed"))
                }) as Apply)
            }),
        );
        assert!(job.poll().is_none());
        job.cancel();
        go_tx.send(()).unwrap();
        assert!(matches!(job.wait(), JobEnd::Cancelled));
    }

    #[test]
    fn errors_and_panics_are_reported_not_raised() {
        let job = Job::spawn("fail", Box::new(|_: &JobCtx| anyhow::bail!("no such file")));
        match job.wait() {
            JobEnd::Failed(e) => assert!(e.to_string().contains("no such file")),
            _ => panic!("expected a failure"),
        }
        let job = Job::spawn(
            "panic",
            Box::new(|_: &JobCtx| -> anyhow::Result<Apply> { panic!("boom") }),
        );
        assert!(matches!(job.wait(), JobEnd::Failed(_)));
        let job = Job::spawn(
            "ok",
            Box::new(|ctx: &JobCtx| {
                ctx.progress(0.5, "half");
                Ok(Box::new(|s: &mut AppState| {
                    s.selected = 0;
                    Ok(CommandOutcome::text("ok"))
                }) as Apply)
            }),
        );
        let mut state = AppState::new(Scene::new(Vec::new()), [8, 8]);
        match job.wait() {
            JobEnd::Done(apply) => assert_eq!(apply(&mut state).unwrap().description, "ok"),
            _ => panic!("expected success"),
        }
    }
}
