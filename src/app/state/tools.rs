//! OpenCL kernels and built-in filters on a channel (jobs): the result becomes a channel next
//! to its source, FluoRender's `_CL`; build errors are kept at the lines of the source.

use super::{AppState, CommandOutcome};
use crate::app::jobs::{Apply, JobCtx, Work};
use crate::app::AppCommand;
use crate::compute::filter::user::{build_messages, BuildMessage};
use crate::compute::filter::{
    filter_volume, resolve_backend, BuiltinFilter, FilterError, FilterKernel, FilterOptions,
};
use crate::compute::Backend;
use crate::scene::SceneChannel;
use std::sync::Arc;

/// What the last kernel or filter run did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct KernelReport {
    /// The kernel file name or `builtin NAME`.
    pub name: String,
    /// It ran and made (or replaced) a channel.
    pub ok: bool,
    /// One line: what was made, or why it failed.
    pub summary: String,
    /// Compiler messages at lines of the kernel source (build failures; warnings too).
    pub messages: Vec<BuildMessage>,
    /// The source the messages' lines refer to (user kernels; empty for built-ins).
    #[serde(skip)]
    pub source: String,
}

impl AppState {
    /// The jobs of [`crate::app::Area::Tools`]: a user kernel or a built-in filter on a
    /// channel.
    pub(super) fn prepare_tool(&self, cmd: &AppCommand) -> anyhow::Result<Work> {
        match cmd {
            AppCommand::RunKernel {
                source,
                name,
                channel,
            } => self.prepare_filter(
                FilterKernel::User {
                    file: name.clone(),
                    source: source.clone(),
                },
                *channel,
            ),
            AppCommand::RunFilter { builtin, channel } => match BuiltinFilter::from_name(builtin) {
                Some(b) => self.prepare_filter(FilterKernel::Builtin(b), *channel),
                None => Err(anyhow::anyhow!(
                    "run-filter: unknown built-in {builtin:?}; one of {}",
                    BuiltinFilter::ALL.map(|b| b.name()).join(", ")
                )),
            },
            _ => Err(super::misrouted(cmd)),
        }
    }

    fn prepare_filter(&self, kernel: FilterKernel, channel: Option<usize>) -> anyhow::Result<Work> {
        let c = self.channel(channel)?;
        let ch: SceneChannel = self.scene.channels[c].clone();
        let assets = self.assets.clone();
        let device = self.cl_device.clone();
        let opts = FilterOptions::default();
        // A user kernel needs OpenCL; a built-in only when its measured default is OpenCL.
        let wants_cl = resolve_backend(&kernel, &opts, true)? == Backend::Opencl;
        let source = match &kernel {
            FilterKernel::User { source, .. } => source.clone(),
            FilterKernel::Builtin(_) => String::new(),
        };
        Ok(Box::new(move |ctx: &JobCtx| {
            let label = kernel.label();
            let vol = ctx.read_channel(&ch)?;
            ctx.progress(0.2, "opening the OpenCL device");
            // OpenCL contexts and queues are made on this (the job's) thread.
            let cl = if wants_cl {
                match crate::compute::open(device.as_deref(), &assets) {
                    Ok(cl) => cl,
                    Err(e) => return Ok(failed(label, source, Vec::new(), e.into())),
                }
            } else {
                None
            };
            ctx.check()?;
            ctx.progress(0.3, format!("running {label} on {}", ch.name));
            let run = filter_volume(cl.as_ref(), &assets, &vol, &kernel, &opts);
            ctx.check()?;
            let source_name = ch.name.clone();
            Ok(match run {
                Ok(out) => Box::new(move |s: &mut AppState| {
                    s.still_channel(c, &source_name, &format!("{label} ran"), "added")?;
                    let n = add_result(s, c, out.volume);
                    let summary = format!(
                        "{label} on channel {c} ({source_name}) -> channel {n} ({}), {} in {:.0} ms",
                        s.scene.channels[n].name,
                        match out.backend {
                            Backend::Opencl => "OpenCL",
                            Backend::Rust => "Rust",
                        },
                        out.elapsed_ms
                    );
                    s.kernel_report = Some(KernelReport {
                        name: label,
                        ok: true,
                        summary: summary.clone(),
                        messages: Vec::new(),
                        source,
                    });
                    Ok(CommandOutcome::text(summary))
                }) as Apply,
                Err(e) => {
                    let messages = match &e {
                        FilterError::Build { log, file, .. } => build_messages(log, file),
                        _ => Vec::new(),
                    };
                    let err = anyhow::Error::new(e);
                    let summary = match messages.iter().find(|m| m.is_error()) {
                        Some(m) => format!(
                            "{label} did not build: line {}: {}{}",
                            m.line,
                            m.text,
                            match messages.iter().filter(|m| m.is_error()).count() {
                                1 => String::new(),
                                n => format!(" (and {} more)", n - 1),
                            }
                        ),
                        None => format!("{err:#}"),
                    };
                    failed_with(label, source, messages, err, summary)
                }
            })
        }))
    }
}

/// A failed run: the report reaches the state, the scene stays as it was.
fn failed(label: String, source: String, messages: Vec<BuildMessage>, err: anyhow::Error) -> Apply {
    let summary = format!("{err:#}");
    failed_with(label, source, messages, err, summary)
}

fn failed_with(
    label: String,
    source: String,
    messages: Vec<BuildMessage>,
    err: anyhow::Error,
    summary: String,
) -> Apply {
    Box::new(move |s: &mut AppState| {
        s.kernel_report = Some(KernelReport {
            name: label,
            ok: false,
            summary,
            messages,
            source,
        });
        Err(err)
    })
}

/// Adds a filter's result to the scene as FluoRender does: a `_CL` channel next to the source
/// (its groups, its settings), the source hidden; a result with the source's name replaces
/// the source's voxels. Returns the result's channel, which becomes the current one.
fn add_result(s: &mut AppState, c: usize, vol: crate::volume::Volume) -> usize {
    let in_place = vol.name == s.scene.channels[c].name;
    let n = if in_place {
        s.scene.channels[c].source = Arc::new(vol);
        // The brush's selector read the old voxels.
        s.selectors.remove(&c);
        c
    } else {
        let settings = s.scene.channels[c].settings.clone();
        s.scene.channels.push(SceneChannel {
            name: vol.name.clone(),
            source: Arc::new(vol),
            settings,
        });
        let n = s.scene.channels.len() - 1;
        for g in &mut s.scene.groups {
            if g.channels.contains(&c) {
                g.channels.push(n);
            }
        }
        s.scene.channels[c].settings.visible = false;
        n
    };
    s.selected = n;
    s.modified = true;
    n
}
