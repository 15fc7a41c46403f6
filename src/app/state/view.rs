//! The camera and the view: orbit, pan, zoom, view settings (mix, background, tone, fog,
//! projection) and the default view.

use super::{AppState, CommandOutcome};
use crate::app::AppCommand;

impl AppState {
    /// The commands of [`crate::app::Area::View`].
    pub(super) fn apply_view(&mut self, cmd: &AppCommand) -> anyhow::Result<CommandOutcome> {
        Ok(match cmd {
            AppCommand::Orbit { dx, dy } => {
                self.scene.camera.orbit(*dx, *dy);
                CommandOutcome::text(format!("orbit {dx}°, {dy}°"))
            }
            AppCommand::Pan { dx, dy } => {
                self.scene.camera.pan(*dx, *dy, self.size[1]);
                CommandOutcome::text(format!("pan {dx}, {dy} px"))
            }
            AppCommand::Zoom { factor } => {
                self.scene.camera.zoom(*factor);
                CommandOutcome::text(format!("zoom ×{factor}"))
            }
            AppCommand::SetView {
                mix,
                background,
                tone,
                fog,
                perspective,
                aov,
            } => {
                let sc = &mut self.scene;
                if let Some(m) = mix {
                    sc.mix = *m;
                }
                if let Some(b) = background {
                    sc.background = b.map(|v| v.clamp(0.0, 1.0));
                }
                if let Some(t) = tone {
                    sc.tone = *t;
                }
                if let Some(f) = fog {
                    sc.fog = *f;
                }
                if let Some(p) = perspective {
                    sc.camera.perspective = *p;
                }
                if let Some(a) = aov {
                    sc.camera.aov = crate::scene::range::AOV
                        .check(*a)
                        .map_err(|e| anyhow::anyhow!("aov {a}° {}", e.rule))?;
                }
                CommandOutcome::text("view settings changed")
            }
            AppCommand::ResetView => {
                let keep = (self.scene.camera.perspective, self.scene.camera.aov);
                self.scene.camera = match self.scene.channels.first() {
                    Some(c) => crate::scene::Camera::fit(c.source.dims(), c.source.spacing()),
                    None => crate::scene::Camera::fit([1, 1, 1], [1.0; 3]),
                };
                (self.scene.camera.perspective, self.scene.camera.aov) = keep;
                CommandOutcome::text("view reset")
            }
            _ => return Err(super::misrouted(cmd)),
        })
    }
}
